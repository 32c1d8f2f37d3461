// report.html: the page's HTML (tables and configuration as escaped HTML, readable without
// scripts), the data as JSON in a <script type="application/json"> element, the libraries and
// the page's own script (html_report_script.cpp) inlined.

#include "cadapt/io/html_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "cadapt/io/checked_write.hpp"
#include "cadapt/io/json.hpp"
#include "io/html_report_internal.hpp"

namespace fs = std::filesystem;

namespace cadapt {
namespace {

// ---- escaping ------------------------------------------------------------------------------

// Text for HTML content or a quoted attribute.
std::string html(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

namespace detail {

// A JSON string that is safe inside a <script> element (cadapt/io/json.hpp).
std::string script_json_string(const std::string& v) { return json_script_string(v); }

// A library's text made safe to inline in a <script> or <style> element: "</" followed by
// "script" or "style" (any case) becomes "<\/", "<!--" becomes "<\!--" (both mean the same in
// the string literals and regular expressions where they can occur in a library).
std::string inline_safe(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  auto lower_at = [&](std::size_t i, const char* word) {
    for (std::size_t k = 0; word[k]; ++k) {
      if (i + k >= text.size() || std::tolower(static_cast<unsigned char>(text[i + k])) != word[k])
        return false;
    }
    return true;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '<' && (lower_at(i, "</script") || lower_at(i, "</style"))) {
      out += "<\\/";
      ++i;  // skip '/'
      continue;
    }
    if (text[i] == '<' && lower_at(i, "<!--")) {
      out += "<\\!";
      ++i;  // skip '!'
      continue;
    }
    out += text[i];
  }
  return out;
}

}  // namespace detail

namespace {

using detail::script_json_string;

std::string number(double v, int digits) {
  if (!std::isfinite(v)) return "null";
  return fmt::format("{:.{}g}", v, digits);
}

std::string numbers(const std::vector<double>& v, int digits) {
  std::string s = "[";
  s.reserve(v.size() * 8 + 2);
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) s += ',';
    s += number(v[i], digits);
  }
  return s + ']';
}

std::string strings(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) s += ',';
    s += script_json_string(v[i]);
  }
  return s + ']';
}

// Significant digits of a series' times: 7 up to 1000 s, one more per decade beyond, so that
// every time keeps four decimals (samples a millisecond apart stay apart in long runs).
int time_digits(const std::vector<double>& t) {
  double top = 0.0;
  for (const double x : t) {
    if (std::isfinite(x)) top = std::max(top, std::abs(x));
  }
  return top < 1000.0 ? 7 : std::min(17, 4 + 1 + static_cast<int>(std::floor(std::log10(top))));
}

// A link that starts with two slashes (or backslashes, which browsers read as slashes) names
// another host: "//host/x" is not a file beside the page.
bool names_a_host(const std::string& href) {
  const auto slash = [](char c) { return c == '/' || c == '\\'; };
  return href.size() >= 2 && slash(href[0]) && slash(href[1]);
}

std::string chart_json(const ReportChart& c) {
  std::string s = fmt::format(
      "{{\"title\":{},\"ylabel\":{},\"xlabel\":{},\"logy\":{},\"linked\":{},\"points\":{},"
      "\"series\":[",
      script_json_string(c.title), script_json_string(c.ylabel), script_json_string(c.xlabel),
      c.log_y ? "true" : "false", c.linked ? "true" : "false", c.points ? "true" : "false");
  for (std::size_t k = 0; k < c.series.size(); ++k) {
    const ReportSeries& r = c.series[k];
    s += fmt::format(
        "{}{{\"name\":{},\"joint\":{},\"parameter\":{},\"run\":{},\"dashed\":{},\"t\":{},"
        "\"y\":{}}}",
        k ? "," : "", script_json_string(r.name), r.joint, r.parameter, script_json_string(r.run),
        r.dashed ? "true" : "false", numbers(r.t, time_digits(r.t)), numbers(r.y, 5));
  }
  return s + "]}";
}

std::string scene_json(const ReportScene& sc) {
  return fmt::format(
      "{{\"joints\":{},\"joint_names\":{},\"lower\":{},\"upper\":{},\"t\":{},\"actual\":{},"
      "\"desired\":{},\"q\":{},\"qd\":{}}}",
      sc.joints, strings(sc.joint_names), numbers(sc.lower, 7), numbers(sc.upper, 7),
      numbers(sc.t, time_digits(sc.t) - 1), numbers(sc.actual, 4), numbers(sc.desired, 4),
      numbers(sc.q, 4), numbers(sc.qd, 4));
}

std::string data_json(const HtmlReport& r, bool with_scene) {
  std::string s = fmt::format(
      "{{\"title\":{},\"joint_names\":{},\"parameter_names\":{},\"run_names\":{},\"charts\":[",
      script_json_string(r.title), strings(r.joint_names), strings(r.parameter_names),
      strings(r.run_names));
  for (std::size_t i = 0; i < r.charts.size(); ++i) {
    if (i) s += ',';
    s += chart_json(r.charts[i]);
  }
  s += "],\"scene\":";
  s += with_scene && r.scene ? scene_json(*r.scene) : "null";
  return s + "}";
}

// Whether a cell reads as a number (right-aligned) rather than text (left-aligned, wrapped).
bool numeric_cell(const std::string& c) {
  if (c.empty() || c == "-") return true;
  const char f = c[0];
  return std::isdigit(static_cast<unsigned char>(f)) || f == '+' || f == '-' || f == '.';
}

std::string table_html(const ReportTable& t) {
  std::string s = t.collapsed ? fmt::format(
                                    "<details><summary><h3>{} ({} rows: click to open)</h3>"
                                    "</summary>\n",
                                    html(t.title), t.rows.size())
                              : fmt::format("<h3>{}</h3>\n", html(t.title));
  s += "<div class=\"tablewrap\"><table>\n<tr>";
  for (const auto& h : t.header) s += "<th>" + html(h) + "</th>";
  s += "</tr>\n";
  for (const auto& row : t.rows) {
    s += "<tr>";
    for (std::size_t i = 0; i < row.size(); ++i) {
      s += (i > 0 && !numeric_cell(row[i]) ? "<td class=\"text\">" : "<td>") + html(row[i]) +
           "</td>";
    }
    s += "</tr>\n";
  }
  return s + "</table></div>\n" + (t.collapsed ? "</details>\n" : "");
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return "";
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

std::vector<std::size_t> thin_minmax(const std::vector<double>& t, const std::vector<double>& y,
                                     std::size_t columns) {
  const std::size_t n = std::min(t.size(), y.size());
  std::vector<std::size_t> keep;
  if (n == 0) return keep;
  if (n <= 2 * columns + 2 || columns == 0) {
    for (std::size_t i = 0; i < n; ++i) keep.push_back(i);
  } else {
    const double t0 = t.front(), span = t[n - 1] - t0;
    keep.push_back(0);
    std::size_t i = 1;
    for (std::size_t c = 0; c < columns && i < n - 1; ++c) {
      const double end = t0 + span * static_cast<double>(c + 1) / static_cast<double>(columns);
      std::size_t lo = n, hi = n;
      bool gap = false;
      for (; i < n - 1 && (t[i] <= end || c + 1 == columns); ++i) {
        if (!std::isfinite(y[i])) {
          if (!gap) keep.push_back(i);  // the first NaN of the column marks the gap
          gap = true;
          continue;
        }
        if (lo == n || y[i] < y[lo]) lo = i;
        if (hi == n || y[i] > y[hi]) hi = i;
      }
      if (lo != n) keep.push_back(lo);
      if (hi != n && hi != lo) keep.push_back(hi);
    }
    keep.push_back(n - 1);
    std::sort(keep.begin(), keep.end());
    keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
  }
  // Interior samples of runs of equal values add nothing to the drawing.
  std::vector<std::size_t> out;
  out.reserve(keep.size());
  for (std::size_t k = 0; k < keep.size(); ++k) {
    const bool interior = k > 0 && k + 1 < keep.size() && y[keep[k]] == y[keep[k - 1]] &&
                          y[keep[k]] == y[keep[k + 1]];
    if (!interior) out.push_back(keep[k]);
  }
  return out;
}

ReportSeries thinned_series(std::string name, const std::vector<double>& t,
                            const std::vector<double>& y, std::size_t columns) {
  ReportSeries s;
  s.name = std::move(name);
  for (const std::size_t i : thin_minmax(t, y, columns)) {
    s.t.push_back(t[i]);
    s.y.push_back(y[i]);
  }
  return s;
}

namespace {
ReportLibraries load_libraries(const std::string& env_dir) {
  ReportLibraries l;
  std::vector<fs::path> dirs;
  if (!env_dir.empty()) {
    dirs.emplace_back(env_dir);  // set: only there
  } else {
    dirs.emplace_back("/usr/share/javascript");
    dirs.emplace_back("/usr/local/share/javascript");
  }
  l.searched = dirs;
  for (const fs::path& d : dirs) {
    if (l.dygraphs_js.empty()) {
      std::string js = read_file(d / "dygraphs" / "dygraph.min.js");
      if (!js.empty()) {
        l.dygraphs_js = detail::inline_safe(js);
        l.dygraphs_css = detail::inline_safe(read_file(d / "dygraphs" / "dygraph.min.css"));
      }
    }
    if (l.three_js.empty())
      l.three_js = detail::inline_safe(read_file(d / "three" / "three.min.js"));
  }
  return l;
}
}  // namespace

const ReportLibraries& report_libraries() {
  // Read once per value of $CADAPT_JAVASCRIPT_DIR (a process may change it, as Python's tests
  // do), kept for the process: the references handed out stay valid. Reports are written from
  // several threads at once (compare), hence the lock; this is not real-time code.
  static std::mutex lock;
  static std::map<std::string, ReportLibraries> loaded;
  const char* env = std::getenv("CADAPT_JAVASCRIPT_DIR");
  const std::string key = env ? env : "";
  const std::lock_guard<std::mutex> hold(lock);
  auto it = loaded.find(key);
  if (it == loaded.end()) it = loaded.emplace(key, load_libraries(key)).first;
  return it->second;
}

std::string render_html_report(const HtmlReport& r, const ReportLibraries& libs) {
  const bool plots = !libs.dygraphs_js.empty();
  const bool three = !libs.three_js.empty() && r.scene.has_value();
  std::string s;
  s += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  s += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  s += "<meta name=\"generator\" content=\"cadapt\">\n";
  s += "<title>" + html(r.title) + "</title>\n";
  // Errors of every script below (the libraries' too) and failed resources, for the status.
  s += "<script>window.cadaptErrors=[];window.addEventListener('error',function(e){"
       "window.cadaptErrors.push(e.message?String(e.message):'failed resource: '+"
       "String(e.target&&(e.target.src||e.target.href)));},true);</script>\n";
  s += "<style>\n" + std::string(detail::kReportCss) + "\n</style>\n";
  if (plots) s += "<style>\n" + libs.dygraphs_css + "\n</style>\n";
  s += "</head>\n<body>\n<header><h1>" + html(r.title) + "</h1>\n";
  for (const auto& n : r.notes) s += "<p class=\"note\">" + html(n) + "</p>\n";
  s += "</header>\n";
  if (!plots || (r.scene && !three)) {
    std::string missing;
    if (!plots) missing += "libjs-dygraphs";
    if (r.scene && libs.three_js.empty())
      missing += std::string(missing.empty() ? "" : " and ") + "libjs-three";
    s += "<p class=\"warning\">" +
         html("This report was written without " + missing +
              " (Debian packages): the interactive parts are missing. Install them (apt-get "
              "install libjs-dygraphs libjs-three) and run the command again.") +
         "</p>\n";
  }
  s += "<nav id=\"toc\"><a href=\"#summary\">Summary</a>";
  if (three) s += " · <a href=\"#replay\">3-D replay</a>";
  if (plots && !r.charts.empty()) s += " · <a href=\"#signals\">Signals</a>";
  if (!r.configuration.empty()) s += " · <a href=\"#configuration\">Configuration</a>";
  s += "</nav>\n<section id=\"summary\"><h2>Summary</h2>\n";
  for (const auto& t : r.tables) s += table_html(t);
  if (!r.links.empty()) {
    s += "<ul class=\"links\">\n";
    for (const auto& [text, href] : r.links) {
      // Relative paths only: anything with a scheme (javascript:, http:) is shown as text.
      // A leading "//" (or a backslash, which browsers read as a slash) names another host.
      const bool relative = href.find(':') == std::string::npos && !names_a_host(href);
      s += relative ? "<li><a href=\"" + html(href) + "\">" + html(text) + "</a></li>\n"
                    : "<li>" + html(text) + "</li>\n";
    }
    s += "</ul>\n";
  }
  s += "</section>\n";
  if (three) {
    s += "<section id=\"replay\"><h2>3-D replay</h2>\n<div id=\"scene-host\"></div></section>\n";
  }
  if (plots && !r.charts.empty()) {
    s += "<section id=\"signals\"><h2>Signals</h2>\n<p class=\"help\">Drag to zoom (horizontally "
         "or vertically), shift-drag to pan, double-click to zoom out; every chart follows the "
         "time range of the one zoomed. Click a chart to move the 3-D replay to that time.</p>\n"
         "<div id=\"selectors\"></div>\n<div id=\"charts\"></div></section>\n";
  }
  if (!plots && !r.images.empty()) {
    s += "<section id=\"figures\"><h2>Figures</h2>\n";
    for (const auto& img : r.images) {
      s += "<figure><img src=\"" + html(img) + "\" alt=\"" + html(img) + "\"><figcaption>" +
           html(img) + "</figcaption></figure>\n";
    }
    s += "</section>\n";
  }
  if (!r.configuration.empty()) {
    s += "<section id=\"configuration\"><h2>" + html(r.configuration_title) + "</h2>\n<pre>" +
         html(r.configuration) + "</pre></section>\n";
  }
  s += "<footer>Written by cadapt. Charts: dygraphs; 3-D: three.js (inlined from Debian's "
       "libjs-dygraphs and libjs-three).</footer>\n";
  s += "<pre id=\"cadapt-status\" hidden>{\"state\":\"static\"}</pre>\n";
  if (plots || three) {
    s += "<script type=\"application/json\" id=\"cadapt-data\">" + data_json(r, three) +
         "</script>\n";
    if (plots) s += "<script>\n" + libs.dygraphs_js + "\n</script>\n";
    if (three) s += "<script>\n" + libs.three_js + "\n</script>\n";
    s += "<script>\n" + std::string(detail::kReportScript) + "\n</script>\n";
  }
  s += "</body>\n</html>\n";
  return s;
}

HtmlReportResult write_html_report(const fs::path& file, const HtmlReport& report) {
  const ReportLibraries& libs = report_libraries();
  HtmlReportResult res;
  res.interactive = !libs.dygraphs_js.empty();
  res.replay = report.scene.has_value() && !libs.three_js.empty();
  std::string missing;
  if (!res.interactive) missing = "libjs-dygraphs";
  if (report.scene && libs.three_js.empty()) {
    missing += std::string(missing.empty() ? "" : " and ") + "libjs-three";
  }
  if (!missing.empty()) {
    res.notice = fmt::format(
        "{} written without interactive {} ({} not found in {}): apt-get install libjs-dygraphs "
        "libjs-three",
        file.filename().string(), res.interactive ? "3-D replay" : "plots", missing,
        std::getenv("CADAPT_JAVASCRIPT_DIR") && *std::getenv("CADAPT_JAVASCRIPT_DIR")
            ? "$CADAPT_JAVASCRIPT_DIR"
            : "/usr/share/javascript");
  }
  write_text_file(file, render_html_report(report, libs));
  return res;
}

}  // namespace cadapt
