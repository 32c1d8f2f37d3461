// report.html: the min/max thinning keeps every extreme of every pixel column, strings from
// configurations and URDF files cannot end the page's <script> early, and a page written
// without the JavaScript libraries still holds the tables and the configuration.

#include "cadapt/io/html_report.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "../../src/io/html_report_internal.hpp"

namespace cadapt {
namespace {

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

// Oracle: for every pixel column, the extremes over the raw samples equal those over the kept
// samples (so no spike is lost), on seeded random signals with spikes.
TEST(ThinMinmax, KeepsTheExtremesOfEveryColumn) {
  std::mt19937 rng(24);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_int_distribution<int> pick(0, 59999);
  for (int trial = 0; trial < 20; ++trial) {
    const std::size_t n = 60000, columns = 1200;
    std::vector<double> t(n), y(n);
    for (std::size_t k = 0; k < n; ++k) {
      t[k] = 1e-3 * static_cast<double>(k);
      y[k] = std::sin(t[k]) + 0.01 * noise(rng);
    }
    for (int s = 0; s < 5; ++s) y[static_cast<std::size_t>(pick(rng))] += 50.0 * noise(rng);
    const std::vector<std::size_t> keep = thin_minmax(t, y, columns);
    ASSERT_TRUE(std::is_sorted(keep.begin(), keep.end()));
    EXPECT_EQ(keep.front(), 0u);
    EXPECT_EQ(keep.back(), n - 1);
    EXPECT_LE(keep.size(), 2 * columns + 2);
    const double span = t.back() - t.front();
    for (std::size_t c = 0; c < columns; ++c) {
      const double a = span * static_cast<double>(c) / columns;
      const double b = span * static_cast<double>(c + 1) / columns;
      double lo = INFINITY, hi = -INFINITY, klo = INFINITY, khi = -INFINITY;
      for (std::size_t k = 1; k + 1 < n; ++k) {
        if (t[k] > a && t[k] <= b) {
          lo = std::min(lo, y[k]);
          hi = std::max(hi, y[k]);
        }
      }
      for (const std::size_t k : keep) {
        if (k > 0 && k + 1 < n && t[k] > a && t[k] <= b) {
          klo = std::min(klo, y[k]);
          khi = std::max(khi, y[k]);
        }
      }
      ASSERT_EQ(lo, klo) << "column " << c;
      ASSERT_EQ(hi, khi) << "column " << c;
    }
  }
}

TEST(ThinMinmax, ShortSignalsAreKeptWholeAndConstantsAreTwoPoints) {
  const std::vector<double> t{0, 1, 2, 3}, y{1, 5, 2, 0};
  EXPECT_EQ(thin_minmax(t, y, 100), (std::vector<std::size_t>{0, 1, 2, 3}));
  std::vector<double> tt(10000), c(10000, 3.0);
  for (std::size_t k = 0; k < tt.size(); ++k) tt[k] = static_cast<double>(k);
  EXPECT_EQ(thin_minmax(tt, c, 100), (std::vector<std::size_t>{0, 9999}));
}

TEST(ThinMinmax, KeepsGaps) {
  std::vector<double> t(10000), y(10000, 1.0);
  for (std::size_t k = 0; k < t.size(); ++k) t[k] = static_cast<double>(k);
  y[5000] = NAN;
  const auto keep = thin_minmax(t, y, 100);
  EXPECT_NE(std::find(keep.begin(), keep.end(), 5000u), keep.end());
}

TEST(HtmlReport, ScriptStringsCannotCloseTheScript) {
  const std::string hostile = "link</script><script>alert(1)</script><!-- \"'\\&\n\u2028";
  const std::string j = detail::script_json_string(hostile);
  EXPECT_EQ(j.find('<'), std::string::npos);
  EXPECT_EQ(j.find('>'), std::string::npos);
  EXPECT_EQ(j.find('\n'), std::string::npos);
  EXPECT_EQ(j.find("\u2028"), std::string::npos);
  EXPECT_NE(j.find("\\u003c/script\\u003e"), std::string::npos);
  EXPECT_EQ(detail::script_json_string(std::string("a\xff") + "b"), "\"a\\ufffdb\"");
  EXPECT_EQ(detail::inline_safe("x='</SCRIPT>';y='<!--'"), "x='<\\/SCRIPT>';y='<\\!--'");
}

HtmlReport hostile_report() {
  HtmlReport r;
  r.title = "run <b>&</b>";
  r.notes = {"note </script>"};
  r.tables.push_back(
      {"T</script>", {"joint", "v"}, {{"j</script><img src=x onerror=alert(1)>", "1"}}});
  ReportChart c{"chart </script>", "y", {}, false};
  c.series.push_back(thinned_series("joint</script><script>alert(1)</script>", {0, 1}, {1, 2}));
  r.charts.push_back(c);
  r.joint_names = {"</script>"};
  r.configuration = "name: </pre></script><script>alert(1)</script>";
  r.links = {{"run </a>", "runs/a/report.html"},
             {"bad", "javascript:alert(1)"},
             {"network", "//evil.example/x"},
             {"backslashes", "\\\\evil.example\\x"},
             {"mixed", "/\\evil.example/x"}};
  return r;
}

TEST(HtmlReport, HostileNamesStayText) {
  ReportLibraries libs;
  libs.dygraphs_js = "/*dygraphs*/";
  libs.three_js = "/*three*/";
  const std::string page = render_html_report(hostile_report(), libs);
  // The only </script> tags are those the page writes itself: one per <script> element.
  EXPECT_EQ(count(page, "</script>"), count(page, "<script"));
  EXPECT_EQ(page.find("<img src=x"), std::string::npos);
  EXPECT_EQ(page.find("<b>"), std::string::npos);
  EXPECT_EQ(page.find("javascript:alert"), std::string::npos);
  EXPECT_EQ(page.find("evil.example"), std::string::npos);  // another host: text, no link
  EXPECT_NE(page.find(">network<"), std::string::npos);
  EXPECT_NE(page.find("href=\"runs/a/report.html\""), std::string::npos);
  EXPECT_NE(page.find("&lt;/pre&gt;&lt;/script&gt;"), std::string::npos);
  EXPECT_NE(page.find("/*dygraphs*/"), std::string::npos);
}

TEST(HtmlReport, TimesKeepFourDecimalsInLongRuns) {
  HtmlReport r;
  r.title = "long";
  ReportChart c{"c", "y", {}, false};
  c.series.push_back(thinned_series("a", {12345.001, 12345.002, 12345.004}, {1, 2, 3}));
  c.series.push_back(thinned_series("b", {0.5, 1.25}, {1, 2}));
  r.charts.push_back(c);
  ReportLibraries libs;
  libs.dygraphs_js = "/*dygraphs*/";
  const std::string page = render_html_report(r, libs);
  EXPECT_NE(page.find("[12345.001,12345.002,12345.004]"), std::string::npos);
  EXPECT_NE(page.find("[0.5,1.25]"), std::string::npos);
}

TEST(HtmlReport, WithoutTheLibrariesAPlainPageAndNoScripts) {
  const ReportLibraries none;
  HtmlReport r = hostile_report();
  r.images = {"figures/fig04.png"};
  const std::string page = render_html_report(r, none);
  EXPECT_EQ(page.find("cadapt-data"), std::string::npos);     // no data, no page script
  EXPECT_NE(page.find("libjs-dygraphs"), std::string::npos);  // says what to install
  EXPECT_NE(page.find("<table>"), std::string::npos);
  EXPECT_NE(page.find("<img src=\"figures/fig04.png\""), std::string::npos);
  EXPECT_NE(page.find("name: &lt;/pre&gt;"), std::string::npos);
}

}  // namespace
}  // namespace cadapt
