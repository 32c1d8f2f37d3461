// read_log and read_csv on hostile input: every refusal names the file, the place and what was
// expected; bounds hold before anything large is allocated.

#include "cadapt/ident/log_data.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>

#include "cadapt/io/csv_read.hpp"
#include "io_support.hpp"

namespace cadapt::test {
namespace {

class LogDataTest : public TempDirTest {
 protected:
  // A valid two-joint log of `rows` rows at 1 ms with extra columns around.
  std::string table(int rows) const {
    std::string s = "t,q1,q2,dq1,dq2,tau1,tau2,theta1,theta2,theta3,theta4,fc1,fc2,fv1,fv2,V\n";
    for (int k = 0; k < rows; ++k) {
      const double t = 1e-3 * k;
      s += fmt::format("{},{},{},{},{},{},{},1,2,3,4,5,6,7,8,0\n", t, std::sin(t), std::cos(t),
                       std::cos(t), -std::sin(t), 2 * t, -t);
    }
    return s;
  }
  // The message of read_log on `text` (empty if it reads).
  std::string error_of(const std::string& text, int joints = 2) {
    write_text(dir_ / "log.csv", text);
    try {
      read_log(dir_ / "log.csv", joints, 4);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  }
};

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST_F(LogDataTest, ReadsTheColumnsAndTheLastOnlineEstimates) {
  write_text(dir_ / "log.csv", table(10));
  const LogData log = read_log(dir_ / "log.csv", 2, 4);
  EXPECT_EQ(log.num_samples(), 10);
  EXPECT_NEAR(log.sample_time, 1e-3, 1e-15);
  EXPECT_EQ(log.q(1, 3), std::cos(3e-3));
  EXPECT_DOUBLE_EQ(log.tau(0, 9), 2 * 9e-3);
  ASSERT_EQ(log.theta_online.size(), 4);
  EXPECT_EQ(log.theta_online[3], 4.0);
  EXPECT_EQ(log.fv_online[1], 8.0);
}

TEST_F(LogDataTest, NamesAMissingColumn) {
  std::string t = table(10);
  t.replace(t.find("tau2"), 4, "tauX");
  const std::string e = error_of(t);
  EXPECT_TRUE(has(e, "log.csv") && has(e, "'tau2'") && has(e, "missing")) << e;
  EXPECT_TRUE(has(error_of("x,q1\n1,2\n"), "no column 't'"));
}

TEST_F(LogDataTest, NamesALogOfAnotherArm) {
  const std::string e = error_of(table(10), 3);
  EXPECT_TRUE(has(e, "the model has 3 joints") && has(e, "another robot")) << e;
  write_text(dir_ / "log.csv", table(10));
  try {
    read_log(dir_ / "log.csv", 1, 4);
    FAIL() << "no error";
  } catch (const LogError& x) {
    EXPECT_TRUE(has(x.what(), "a log of a 2-joint arm; the model has 1 joints")) << x.what();
  }
}

TEST_F(LogDataTest, NamesANanRow) {
  std::string t = table(10);
  const auto line5 = t.find("\n0.004,") + 1;
  t.replace(t.find(',', line5 + 6) + 1, 0, "nan");  // q2 of row 5 becomes "nan<value>"
  EXPECT_TRUE(has(error_of(t), "is not a number")) << error_of(t);
  std::string u = table(10);
  const auto at = u.find("\n0.004,") + 1;
  const auto q1_end = u.find(',', at + 6);
  u.replace(at + 6, q1_end - at - 6, "nan");
  const std::string e = error_of(u);
  EXPECT_TRUE(has(e, "data row 5 (line 6)") && has(e, "'q1'") && has(e, "finite")) << e;
}

// A finite value beyond kLogMagnitudeMax (one tau1 = 1e308 once made every estimate NaN) is
// named by its row and column, in every column identification reads; within it, read.
TEST_F(LogDataTest, NamesAValueTooLargeToFit) {
  const std::string good = table(10);
  const std::vector<std::string> columns = {"t", "q1", "q2", "dq1", "dq2", "tau1", "tau2"};
  for (std::size_t c = 0; c < columns.size(); ++c) {
    std::string t = good;
    std::size_t at = t.find("\n0.004,") + 1;  // data row 5, line 6
    for (std::size_t j = 0; j < c; ++j) at = t.find(',', at) + 1;
    t.replace(at, t.find(',', at) - at, c == 0 ? "-1e10" : "1e308");
    const std::string e = error_of(t);
    EXPECT_TRUE(has(e, "data row 5 (line 6), column '" + columns[c] + "'") &&
                has(e, "larger in magnitude than 1e+09"))
        << columns[c] << ": " << e;
  }
  std::string t = good;
  const std::size_t at = t.find("\n0.004,") + 1;
  const std::size_t tau1 = [&] {
    std::size_t p = at;
    for (int j = 0; j < 5; ++j) p = t.find(',', p) + 1;
    return p;
  }();
  t.replace(tau1, t.find(',', tau1) - tau1, "-1e9");
  EXPECT_EQ(error_of(t), "");
}

TEST_F(LogDataTest, NamesTimesThatAreNotIncreasingByOneSpacing) {
  std::string t = table(10);
  t.replace(t.find("0.005,"), 5, "0.003");
  const std::string e = error_of(t);
  EXPECT_TRUE(has(e, "data row 6 (line 7)") && has(e, "increase")) << e;
}

// A duplicate stamp and a row out of order stay errors naming the row (stamps that merely
// jitter are put on a grid, below).
TEST_F(LogDataTest, RefusesADuplicateStampAndARowOutOfOrder) {
  std::string t = table(10);
  t.replace(t.find("0.005,"), 5, "0.004");
  std::string e = error_of(t);
  EXPECT_TRUE(has(e, "data row 6 (line 7)") && has(e, "a duplicate stamp")) << e;
  t = table(10);
  t.replace(t.find("0.005,"), 5, "0.003");
  e = error_of(t);
  EXPECT_TRUE(has(e, "data row 6 (line 7)") && has(e, "a row out of order")) << e;
}

// A log whose rows all repeat the first (an arm at rest with constant readings, or a hostile
// file) has no time base to find: an error saying so, not a NaN sample time.
TEST_F(LogDataTest, ALogOfOneRepeatedRowIsRefused) {
  std::string t = "t,q1,q2,dq1,dq2,tau1,tau2,theta1,theta2,theta3,theta4,fc1,fc2,fv1,fv2,V\n";
  for (int k = 0; k < 50; ++k) t += fmt::format("{},0.1,0.2,0,0,1,2,1,2,3,4,5,6,7,8,0\n", 1e-3 * k);
  const std::string e = error_of(t);
  EXPECT_TRUE(has(e, "49 of 50 rows repeat the previous row") && has(e, "at least 3")) << e;
}

// A logger's record of a 1 kHz arm: the stamps jitter by up to ±0.3 ms, single samples and runs
// of up to 3 are missed, one gap of 8 samples, re-read (stale) rows and one stale group each of
// q, dq and tau. The grid must give back every sample where it was (Δq / q̇ places the rows,
// the stamps alone could not: their spacing spans 0.4–1.6 periods), the stale rows dropped and
// counted, the stale groups and the missed samples interpolated, the log split at the gap.
TEST_F(LogDataTest, PutsAJitteredLogWithStaleRowsAndGapsOnItsGrid) {
  const double T = 1e-3;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.3e-3, 0.3e-3), u(0.0, 1.0);
  const auto q = [](double t, int i) { return i == 0 ? std::sin(3 * t) : 0.5 * std::cos(2 * t); };
  const auto dq = [](double t, int i) { return i == 0 ? 3 * std::cos(3 * t) : -std::sin(2 * t); };
  const auto tau = [](double t, int i) { return i == 0 ? 1 + t : 2 - t * t; };
  std::string s = "t,q1,q2,dq1,dq2,tau1,tau2\n";
  std::string previous;
  double previous_stamp = 0;
  long missed = 0, stale = 0;
  const int K = 2000;
  std::vector<int> kept;
  for (int k = 0; k < K; ++k) {
    const double t = 0.1 + k * T;
    if (k > 0 && k < K - 1 && (k % 97 == 0 || (k > 1000 && k < 1004) || (k >= 1500 && k < 1508))) {
      ++missed;  // 1 or 3 in a row (interpolated), 8 at k = 1500 (a gap: split)
      continue;
    }
    const double stamp = t + jitter(rng);
    std::string values;
    for (auto* f : {+q, +dq, +tau}) values += fmt::format(",{:.17g},{:.17g}", f(t, 0), f(t, 1));
    // (No re-read right after a row whose group is made stale below.)
    if (!previous.empty() && u(rng) < 0.05 && k != 301 && k != 601 && k != 901) {
      s += fmt::format("{:.17g}", 0.5 * (previous_stamp + stamp)) + previous + "\n";  // re-read
      ++stale;
    }
    s += fmt::format("{:.17g}", stamp) + values + "\n";
    previous = values;
    previous_stamp = stamp;
    kept.push_back(k);
  }
  // One stale group each: row k = 300's q, k = 600's dq, k = 900's tau are the previous row's.
  const auto replace_group = [&](int k, int group) {
    const double t = 0.1 + k * T, tp = t - T;
    std::array<double (*)(double, int), 3> f = {+q, +dq, +tau};
    const std::string now = fmt::format(",{:.17g},{:.17g}", f[group](t, 0), f[group](t, 1));
    const std::string before = fmt::format(",{:.17g},{:.17g}", f[group](tp, 0), f[group](tp, 1));
    const auto at = s.find(now);
    ASSERT_NE(at, std::string::npos);
    s.replace(at, now.size(), before);
  };
  replace_group(300, 0);
  replace_group(600, 1);
  replace_group(900, 2);
  write_text(dir_ / "log.csv", s);
  const LogData log = read_log(dir_ / "log.csv", 2, 4);
  const TimeBase& tb = log.time_base;
  EXPECT_FALSE(tb.regular);
  EXPECT_EQ(tb.stale_rows, stale);
  EXPECT_EQ(tb.stale_q, 1);
  EXPECT_EQ(tb.stale_dq, 1);
  EXPECT_EQ(tb.stale_tau, 1);
  EXPECT_EQ(tb.gaps, 1);
  EXPECT_EQ(tb.filled, missed - 8);
  ASSERT_EQ(log.segment_starts.size(), 2u);
  EXPECT_EQ(log.num_samples(), K - 8);
  EXPECT_NEAR(tb.period, T, 1e-7);
  EXPECT_LT(tb.jitter_max, 0.31e-3);
  EXPECT_NEAR(tb.jitter_rms, 0.3e-3 / std::sqrt(3.0), 0.02e-3);
  // Every sample back at its time; interpolated ones (missed, stale groups) within the linear
  // interpolation error of the smooth signals (≤ (4T)² max|f''| / 8 ≈ 1.8e-5 for q1).
  const long second = log.segment_starts[1];
  for (long j = 0; j < log.num_samples(); ++j) {
    const int k = static_cast<int>(j < second ? j : j + 8);
    const double t = 0.1 + k * T;
    ASSERT_NEAR(log.t[j] - log.t[0], k * T, 1e-5) << j;  // its slot (the period fitted)
    const bool exact =
        std::binary_search(kept.begin(), kept.end(), k) && k != 300 && k != 600 && k != 900;
    const double tol = exact ? 1e-12 : 3e-5;
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(log.q(i, j), q(t, i), tol) << j;
      EXPECT_NEAR(log.dq(i, j), dq(t, i), exact ? 1e-12 : 2e-4) << j;
      EXPECT_NEAR(log.tau(i, j), tau(t, i), tol) << j;
    }
  }
  EXPECT_EQ(second, 1500);
  EXPECT_NEAR(log.t[second] - log.t[second - 1], 9 * T, 1e-6);
}

// A log read as before when its stamps are one spacing: the same samples, one segment.
TEST_F(LogDataTest, ARegularLogIsReadAsItIs) {
  write_text(dir_ / "log.csv", table(50));
  const LogData log = read_log(dir_ / "log.csv", 2, 4);
  EXPECT_TRUE(log.time_base.regular);
  EXPECT_EQ(log.num_samples(), 50);
  EXPECT_EQ(log.segment_starts, std::vector<long>{0});
  EXPECT_EQ(log.t[7], 7e-3);
}

// The zero-phase low-pass: a sine far below the cutoff passes with gain 1 and no delay, one far
// above is removed; a constant is kept exactly (the filter starts at rest on its first value).
TEST(ZeroPhaseLowpass, PassesTheBandKeepsThePhaseAndStopsTheRest) {
  const double T = 1e-3;
  const long K = 20000;
  Mat x(3, K);
  for (long k = 0; k < K; ++k) {
    const double t = k * T;
    x(0, k) = std::sin(2 * std::numbers::pi * 1.0 * t);
    x(1, k) = std::sin(2 * std::numbers::pi * 200.0 * t);
    x(2, k) = 3.0;
  }
  const Mat in = x;
  zero_phase_lowpass(x, {0}, T, 20.0);
  double pass = 0, stop = 0;
  for (long k = 2000; k < K - 2000; ++k) {
    pass = std::max(pass, std::abs(x(0, k) - in(0, k)));
    stop = std::max(stop, std::abs(x(1, k)));
  }
  EXPECT_LT(pass, 1e-5);  // |H|² = 1/(1 + (f/fc)⁴) at 1/20: 1 − 6e-6
  EXPECT_LT(stop, 1e-4);  // (20/200)⁴ ≈ 1e-4, ×… below at the bilinear's warped 200 Hz
  for (long k = 0; k < K; ++k) ASSERT_NEAR(x(2, k), 3.0, 1e-12);
  EXPECT_THROW(zero_phase_lowpass(x, {0}, T, 600.0), std::invalid_argument);
}

TEST_F(LogDataTest, RefusesTooFewRowsAndRaggedRows) {
  EXPECT_TRUE(has(error_of(table(2)), "at least 3")) << error_of(table(2));
  std::string t = table(10);
  t += "1,2\n";
  EXPECT_TRUE(has(error_of(t), "fields; the header has 16 columns")) << error_of(t);
  EXPECT_TRUE(has(error_of(""), "empty"));
}

// Spreadsheets write CRLF, some a lone CR, Excel's "CSV UTF-8" a byte-order mark: each reads as
// the LF file does (the same values, the same line numbers in messages).
TEST_F(LogDataTest, ReadsEveryLineEndAndAByteOrderMark) {
  const std::string lf = table(50);
  std::string bad_lf = lf;  // a bad time on data row 7: line 8
  bad_lf.replace(bad_lf.find("\n0.006,") + 1, 5, "0.00x");
  const auto ends = [](const std::string& text, const std::string& end) {
    std::string s;
    for (const char c : text) s += c == '\n' ? end : std::string(1, c);
    return s;
  };
  write_text(dir_ / "log.csv", lf);
  const LogData reference = read_log(dir_ / "log.csv", 2, 4);
  const std::string bom = "\xEF\xBB\xBF";
  struct Variant {
    std::string name, prefix, end;
    bool last_end = true;
  };
  for (const auto& v : std::vector<Variant>{{"CRLF", "", "\r\n"},
                                            {"CR", "", "\r"},
                                            {"BOM + LF", bom, "\n"},
                                            {"BOM + CRLF", bom, "\r\n"},
                                            {"CR without a last one", "", "\r", false}}) {
    std::string text = v.prefix + ends(lf, v.end);
    if (!v.last_end) text.pop_back();
    write_text(dir_ / "log.csv", text);
    const LogData log = read_log(dir_ / "log.csv", 2, 4);
    EXPECT_EQ(log.num_samples(), reference.num_samples()) << v.name;
    EXPECT_EQ(log.q, reference.q) << v.name;
    EXPECT_EQ(log.tau, reference.tau) << v.name;
    // A bad value on data row 7 is on line 8 whatever the line ends.
    const std::string e = error_of(v.prefix + ends(bad_lf, v.end));
    EXPECT_TRUE(has(e, "line 8, column 't'")) << v.name << ": " << e;
  }
  // Mixed line ends and empty lines (CR CR is an empty line, CR LF one line end).
  write_text(dir_ / "log.csv", "t,q1\r\n0,1\r\r1,2\n\n2,3\r\n3,4");
  const CsvColumns c = read_csv(dir_ / "log.csv", [](const std::string&) { return true; });
  EXPECT_EQ(c.rows, 4u);
  EXPECT_EQ(c.data[1], (std::vector<double>{1, 2, 3, 4}));
  // UTF-16 is refused by name, not read as a header of garbage.
  EXPECT_TRUE(has(error_of("\xFF\xFEt\0,\0q\0"), "UTF-16")) << error_of("\xFF\xFE");
}

// A CRLF split between two reads of the file (the reader reads 1 MiB at a time) is one line end.
TEST_F(LogDataTest, ACrlfAcrossTwoReadsIsOneLineEnd) {
  std::string text;
  for (const char c : table(25000)) text += c == '\n' ? std::string("\r\n") : std::string(1, c);
  const std::size_t chunk = std::size_t{1} << 20;
  ASSERT_GT(text.size(), chunk + 100);
  // Pad the header's first name (names are trimmed) so that a CR is the last byte of the first
  // read and its LF the first of the second.
  const std::size_t cr = text.rfind("\r\n", chunk - 1);
  text.insert(0, std::string(chunk - 1 - cr, ' '));
  ASSERT_EQ(text[chunk - 1], '\r');
  ASSERT_EQ(text[chunk], '\n');
  write_text(dir_ / "log.csv", text);
  EXPECT_EQ(read_log(dir_ / "log.csv", 2, 4).num_samples(), 25000);
  // And a line number after it counts that line end once.
  std::string bad = text;
  bad.replace(bad.find("\r\n24.5,") + 2, 4, "24.x");
  EXPECT_TRUE(has(error_of(bad), "line 24502, column 't'")) << error_of(bad);
}

TEST_F(LogDataTest, BoundsHoldBeforeReading) {
  write_text(dir_ / "log.csv", table(100));
  CsvLimits small;
  small.max_bytes = 1000;
  try {
    read_csv(
        dir_ / "log.csv", [](const std::string&) { return true; }, small);
    FAIL() << "no error";
  } catch (const CsvError& e) {
    EXPECT_TRUE(has(e.what(), "at most 1000 bytes")) << e.what();
  }
  CsvLimits values;
  values.max_values = 50;
  EXPECT_THROW(read_csv(
                   dir_ / "log.csv", [](const std::string&) { return true; }, values),
               CsvError);
  CsvLimits line;
  line.max_line = 20;
  EXPECT_THROW(read_csv(
                   dir_ / "log.csv", [](const std::string&) { return true; }, line),
               CsvError);
  // A folder and a FIFO are refused without blocking.
  EXPECT_THROW(read_log(dir_, 2, 4), CsvError);
  ASSERT_EQ(::mkfifo((dir_ / "fifo").c_str(), 0600), 0);
  EXPECT_THROW(read_log(dir_ / "fifo", 2, 4), CsvError);
}

}  // namespace
}  // namespace cadapt::test
