#include "cadapt/ident/log_data.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <regex>

#include "cadapt/io/csv_read.hpp"

namespace cadapt {
namespace {

// Number of columns prefix1, prefix2, … present from 1 without a gap (and the largest index
// present at all, to name a log of another arm).
struct Run {
  int consecutive = 0;
  int largest = 0;
};
Run indexed_run(const std::vector<std::string>& header, const std::string& prefix) {
  Run r;
  const std::regex pattern(prefix + "([1-9][0-9]{0,3})");
  std::vector<bool> present(10000, false);
  for (const std::string& name : header) {
    std::smatch m;
    if (std::regex_match(name, m, pattern)) {
      const int i = std::stoi(m[1].str());
      present[static_cast<std::size_t>(i)] = true;
      r.largest = std::max(r.largest, i);
    }
  }
  while (r.consecutive + 1 < 10000 && present[static_cast<std::size_t>(r.consecutive + 1)]) {
    ++r.consecutive;
  }
  return r;
}

bool has_column(const std::vector<std::string>& header, const std::string& name) {
  return std::find(header.begin(), header.end(), name) != header.end();
}

// The joint count of the log's `prefix` columns must be `joints`.
void check_joint_columns(const std::string& file, const std::vector<std::string>& header,
                         const std::string& prefix, int joints) {
  const Run r = indexed_run(header, prefix);
  if (r.consecutive == joints && r.largest == joints) return;
  if (r.largest == 0) {
    throw LogError(
        fmt::format("{}: no column '{}1': the columns {}1 … {}{} are expected (one per "
                    "joint of the model)",
                    file, prefix, prefix, prefix, joints));
  }
  if (r.consecutive != r.largest) {
    throw LogError(fmt::format("{}: column '{}{}' is missing (found {}1 … {}{} with a gap)", file,
                               prefix, r.consecutive + 1, prefix, prefix, r.largest));
  }
  if (r.largest < joints) {
    throw LogError(
        fmt::format("{}: column '{}{}' is missing (found {}1 … {}{}; the model has {} "
                    "joints: a log of another robot?)",
                    file, prefix, r.largest + 1, prefix, prefix, r.largest, joints));
  }
  throw LogError(
      fmt::format("{}: columns {}1 … {}{} are a log of a {}-joint arm; the model has "
                  "{} joints (another robot's log?)",
                  file, prefix, prefix, r.largest, r.largest, joints));
}

// A value beyond kLogMagnitudeMax: refused naming its row and column, before the fit squares it.
void beyond_bound(double x, const std::string& file, Eigen::Index k, const std::string& name) {
  if (std::abs(x) <= kLogMagnitudeMax) return;
  throw LogError(
      fmt::format("{}: data row {} (line {}), column '{}': {:g} is larger in magnitude "
                  "than {:g} (no reading of an arm is; the least squares would "
                  "overflow on it: a corrupt row?)",
                  file, k + 1, k + 2, name, x, kLogMagnitudeMax));
}

// `shown`: the --columns pattern the messages name the columns by (empty: prefix1 …).
Mat joint_matrix(const CsvColumns& csv, const std::string& prefix, int n, const std::string& file,
                 const std::string& shown = "") {
  const auto K = static_cast<Eigen::Index>(csv.rows);
  Mat m(n, K);
  for (int i = 0; i < n; ++i) {
    const std::string own = fmt::format("{}{}", prefix, i + 1);
    const std::string name = shown.empty() ? own : ColumnMap::expand(shown, i);
    const auto& col = csv.data[static_cast<std::size_t>(csv.find(own))];
    for (Eigen::Index k = 0; k < K; ++k) {
      const double x = col[static_cast<std::size_t>(k)];
      if (!std::isfinite(x)) {
        // The header is line 1 (blank lines before it are not counted here).
        throw LogError(
            fmt::format("{}: data row {} (line {}), column '{}': {} is not a finite "
                        "number (a log to identify from has no NaN or infinite rows)",
                        file, k + 1, k + 2, name, x));
      }
      beyond_bound(x, file, k, name);
      m(i, k) = x;
    }
  }
  return m;
}

// The online estimates of the last row, when the log has exactly `count` such columns.
Vec last_row(const CsvColumns& csv, const std::string& prefix, int count) {
  if (indexed_run(csv.header, prefix).largest != count || csv.rows == 0) return {};
  Vec v(count);
  for (int i = 0; i < count; ++i) {
    const long j = csv.find(fmt::format("{}{}", prefix, i + 1));
    if (j < 0) return {};
    v[i] = csv.data[static_cast<std::size_t>(j)].back();
  }
  return v.allFinite() ? v : Vec();
}

// t finite, bounded and strictly increasing: a row out of order or a duplicate stamp is an error
// naming the row (the grid is built from the order of the rows).
void check_stamps(const std::string& file, const Vec& t, const std::string& name) {
  const Eigen::Index K = t.size();
  if (K < 3) {
    throw LogError(
        fmt::format("{}: {} data rows; at least 3 are needed (and many more to "
                    "identify anything)",
                    file, K));
  }
  for (Eigen::Index k = 0; k < K; ++k) {
    if (!std::isfinite(t[k])) {
      throw LogError(
          fmt::format("{}: data row {} (line {}), column '{}': {} is not a finite "
                      "number",
                      file, k + 1, k + 2, name, t[k]));
    }
    beyond_bound(t[k], file, k, name);
  }
  for (Eigen::Index k = 1; k < K; ++k) {
    if (!(t[k] > t[k - 1])) {
      throw LogError(fmt::format(
          "{}: data row {} (line {}): t = {} after {}; the times must increase ({}: rows out of "
          "order cannot be put on a time grid)",
          file, k + 1, k + 2, t[k], t[k - 1],
          t[k] == t[k - 1] ? "a duplicate stamp" : "a row out of order"));
    }
  }
}

bool same(const Mat& m, Eigen::Index a, Eigen::Index b) { return m.col(a) == m.col(b); }

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Replaces the values of `m` at the columns flagged `stale` by the linear interpolation (in
// grid slots) of the nearest unflagged columns before and after within the same segment; a run
// of flagged columns at a segment's end keeps the last fresh value.
void repair_stale(Mat& m, const std::vector<char>& stale, const std::vector<long>& slot,
                  const std::vector<long>& segment_of) {
  const auto J = static_cast<long>(stale.size());
  long j = 0;
  while (j < J) {
    if (!stale[static_cast<std::size_t>(j)]) {
      ++j;
      continue;
    }
    long e = j;
    while (e < J && stale[static_cast<std::size_t>(e)]) ++e;
    const long a = j - 1;  // fresh before (j ≥ 1: row 0 is never stale)
    const auto sa = static_cast<std::size_t>(a);
    const bool next = e < J && segment_of[static_cast<std::size_t>(e)] == segment_of[sa];
    for (long r = j; r < e; ++r) {
      const auto sr = static_cast<std::size_t>(r);
      if (segment_of[sr] != segment_of[sa] || !next) {
        m.col(r) = m.col(a);
        continue;
      }
      const auto se = static_cast<std::size_t>(e);
      const double w =
          static_cast<double>(slot[sr] - slot[sa]) / static_cast<double>(slot[se] - slot[sa]);
      m.col(r) = (1.0 - w) * m.col(a) + w * m.col(e);
    }
    j = e;
  }
}

// Puts the rows of `log` (t, q, dq, tau as read) on the grid of their nominal period
// (docs/identification.md, "Time base").
void place_on_grid(const std::string& file, LogData& log, const TimeBaseOptions& opt) {
  const Vec& s = log.t;
  const Eigen::Index K = s.size();
  TimeBase& tb = log.time_base;
  tb = TimeBase{};
  tb.rows = K;
  tb.max_fill = opt.max_fill;
  // Stale rows: every value read equals the previous row's (a re-read of the same sample).
  std::vector<char> full(static_cast<std::size_t>(K), 0);
  for (Eigen::Index k = 1; k < K; ++k) {
    full[static_cast<std::size_t>(k)] =
        same(log.q, k, k - 1) && same(log.dq, k, k - 1) && same(log.tau, k, k - 1);
  }
  std::vector<Eigen::Index> kept;
  for (Eigen::Index k = 0; k < K; ++k) {
    if (!full[static_cast<std::size_t>(k)]) kept.push_back(k);
  }
  tb.stale_rows = K - static_cast<long>(kept.size());
  if (kept.size() < 3) {  // an arm at rest all along, or a hostile file: no time base to find
    throw LogError(fmt::format(
        "{}: {} of {} rows repeat the previous row in every value; {} left, at least 3 are "
        "needed to find the sample time",
        file, tb.stale_rows, K, kept.size()));
  }
  std::vector<double> spacing;
  for (std::size_t j = 1; j < kept.size(); ++j) spacing.push_back(s[kept[j]] - s[kept[j - 1]]);
  // A first period: the mean of the spacings within half a period of their median (refined
  // below from the rows the motion places).
  const double spacing_median = median(spacing);
  double T0 = 0.0;
  long one_period = 0;
  for (const double d : spacing) {
    if (d > 0.5 * spacing_median && d < 1.5 * spacing_median) T0 += d, ++one_period;
  }
  T0 = one_period > 0 ? T0 / static_cast<double>(one_period) : spacing_median;
  tb.stamp_median = spacing_median;
  // The position resolution: the smallest nonzero step of any joint.
  double resolution = std::numeric_limits<double>::infinity();
  for (std::size_t j = 1; j < kept.size(); ++j) {
    const Vec d = (log.q.col(kept[j]) - log.q.col(kept[j - 1])).cwiseAbs();
    for (Eigen::Index i = 0; i < d.size(); ++i) {
      if (d[i] > 0.0) resolution = std::min(resolution, d[i]);
    }
  }
  if (!std::isfinite(resolution)) resolution = 0.0;
  // A group repeated alone: positions that cannot have stayed (the velocity moves them more
  // than two resolution steps in a period), velocities or torques not all zero.
  const auto J = static_cast<long>(kept.size());
  std::vector<char> sq(static_cast<std::size_t>(J), 0), sdq = sq, stau = sq;
  for (long j = 1; j < J; ++j) {
    const Eigen::Index a = kept[static_cast<std::size_t>(j - 1)],
                       b = kept[static_cast<std::size_t>(j)];
    const auto sj = static_cast<std::size_t>(j);
    const double speed = log.dq.col(b).cwiseAbs().maxCoeff();
    sq[sj] = same(log.q, a, b) && speed * T0 > 2.0 * resolution && speed > 0.0;
    sdq[sj] = same(log.dq, a, b) && !log.dq.col(b).isZero(0.0);
    stau[sj] = same(log.tau, a, b) && !log.tau.col(b).isZero(0.0);
  }
  for (long j = 0; j < J; ++j) {
    const auto sj = static_cast<std::size_t>(j);
    tb.stale_q += sq[sj];
    tb.stale_dq += sdq[sj];
    tb.stale_tau += stau[sj];
  }
  // The slot of each kept row: the number of periods from its predecessor as Δq / q̇ gives it
  // (trapezoidal: Δq = T m (q̇_a + q̇_b)/2, the median over the joints moving at least a quarter
  // of the fastest one's speed), when that is within 0.25 of a whole number and within 0.75 of
  // the stamps' (fractional) count; else the stamps' count, rounded.
  // The velocity's noise per joint, robustly: the median |second difference| of white noise of
  // σ is 0.6745 √6 σ.
  Vec noise = Vec::Zero(log.dq.rows());
  if (J >= 3) {
    for (Eigen::Index i = 0; i < noise.size(); ++i) {
      std::vector<double> d2;
      for (long j = 2; j < J; ++j) {
        d2.push_back(std::abs(log.dq(i, kept[static_cast<std::size_t>(j)]) -
                              2.0 * log.dq(i, kept[static_cast<std::size_t>(j - 1)]) +
                              log.dq(i, kept[static_cast<std::size_t>(j - 2)])));
      }
      noise[i] = median(d2) / (0.6745 * std::sqrt(6.0));
    }
  }
  // The periods from row j − 1 to row j as the motion gives them (0: not decisive): Δq = m T
  // (q̇_a + q̇_b)/2 (trapezoidal), the median over the joints fast enough for it to be within a
  // few % despite the velocity's noise and the positions' resolution, within 0.25 of a whole m.
  const auto motion_periods = [&](long j) -> long {
    if (sq[static_cast<std::size_t>(j)] || sq[static_cast<std::size_t>(j - 1)]) return 0;
    const Eigen::Index a = kept[static_cast<std::size_t>(j - 1)],
                       b = kept[static_cast<std::size_t>(j)];
    const Vec v = 0.5 * (log.dq.col(a) + log.dq.col(b));
    const double fastest = v.cwiseAbs().maxCoeff();
    if (!(fastest * T0 > std::max(20.0 * resolution, 1e-9))) return 0;
    std::vector<double> ratio;
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      if (std::abs(v[i]) >= 0.25 * fastest && std::abs(v[i]) >= 10.0 * noise[i] &&
          std::abs(v[i]) * T0 >= 20.0 * resolution) {
        ratio.push_back((log.q(i, b) - log.q(i, a)) / (v[i] * T0));
      }
    }
    if (ratio.empty()) return 0;
    const double r = median(ratio);
    const long mr = std::lround(r);
    return mr >= 1 && std::abs(r - static_cast<double>(mr)) <= 0.25 ? mr : 0;
  };
  // The period from the rows the motion places (Σ Δt / Σ m: unbiased by missed samples, which a
  // mean of the stamps' spacings is not), then the motion's m again with it.
  {
    double sum_dt = 0.0;
    long sum_m = 0;
    for (long j = 1; j < J; ++j) {
      const long mr = motion_periods(j);
      if (mr == 0) continue;
      sum_dt += s[kept[static_cast<std::size_t>(j)]] - s[kept[static_cast<std::size_t>(j - 1)]];
      sum_m += mr;
    }
    if (sum_m > J / 4) T0 = sum_dt / static_cast<double>(sum_m);
  }
  std::vector<long> slot(static_cast<std::size_t>(J), 0), segment_of(slot);
  long segment = 0;
  constexpr std::size_t kWindow = 256;
  std::vector<double> window{s[kept[0]]};  // stamp − slot · T0 of the last kWindow rows
  double window_sum = s[kept[0]];
  for (long j = 1; j < J; ++j) {
    const Eigen::Index a = kept[static_cast<std::size_t>(j - 1)],
                       b = kept[static_cast<std::size_t>(j)];
    const double dt = s[b] - s[a];
    // The stamps' slot: against the grid line of the last kWindow rows (their mean of stamp −
    // slot · T0), which averages a logger's jitter out and follows a slow drift of its clock.
    const double anchor = window_sum / static_cast<double>(window.size());
    const double stamp_periods =
        (s[b] - anchor) / T0 - static_cast<double>(slot[static_cast<std::size_t>(j - 1)]);
    const long m_stamp = std::max<long>(1, std::lround(stamp_periods));
    long m = m_stamp;
    const long mr = motion_periods(j);
    if (mr > 0 && std::abs(static_cast<double>(mr) - stamp_periods) < 0.75) {
      m = mr;
      ++tb.slots_from_motion;
      if (mr != m_stamp) ++tb.slot_disagreements;
    }
    tb.longest_gap = std::max(tb.longest_gap, dt);
    if (m - 1 > opt.max_fill) {
      ++segment;
      ++tb.gaps;
    } else {
      tb.filled += m - 1;
    }
    slot[static_cast<std::size_t>(j)] = slot[static_cast<std::size_t>(j - 1)] + m;
    segment_of[static_cast<std::size_t>(j)] = segment;
    const double offset = s[b] - T0 * static_cast<double>(slot[static_cast<std::size_t>(j)]);
    if (window.size() == kWindow) {
      window_sum -= window[static_cast<std::size_t>(j) % kWindow];
      window[static_cast<std::size_t>(j) % kWindow] = offset;
    } else {
      window.push_back(offset);
    }
    window_sum += offset;
  }
  // The period: the least-squares line of the stamps over the slots (the logger's measure of
  // the robot's clock), and the stamps' jitter about it.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (long j = 0; j < J; ++j) {
    const double x = static_cast<double>(slot[static_cast<std::size_t>(j)]);
    const double y = s[kept[static_cast<std::size_t>(j)]] - s[kept[0]];
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  const double Jd = static_cast<double>(J);
  const double T = (Jd * sxy - sx * sy) / (Jd * sxx - sx * sx);
  const double t0 = s[kept[0]] + (sy - T * sx) / Jd;
  tb.period = T;
  double ss = 0;
  for (long j = 0; j < J; ++j) {
    const double e = s[kept[static_cast<std::size_t>(j)]] -
                     (t0 + T * static_cast<double>(slot[static_cast<std::size_t>(j)]));
    ss += e * e;
    tb.jitter_max = std::max(tb.jitter_max, std::abs(e));
  }
  tb.jitter_rms = std::sqrt(ss / Jd);
  // The stale groups repaired on the kept rows, then the grid filled.
  Mat q(log.q.rows(), J), dq(q.rows(), J), tau(q.rows(), J);
  for (long j = 0; j < J; ++j) {
    q.col(j) = log.q.col(kept[static_cast<std::size_t>(j)]);
    dq.col(j) = log.dq.col(kept[static_cast<std::size_t>(j)]);
    tau.col(j) = log.tau.col(kept[static_cast<std::size_t>(j)]);
  }
  repair_stale(q, sq, slot, segment_of);
  repair_stale(dq, sdq, slot, segment_of);
  repair_stale(tau, stau, slot, segment_of);
  const long total = J + tb.filled;
  log.t.resize(total);
  log.q.resize(q.rows(), total);
  log.dq.resize(q.rows(), total);
  log.tau.resize(q.rows(), total);
  log.segment_starts.clear();
  long k = 0;
  for (long j = 0; j < J; ++j) {
    const auto sj = static_cast<std::size_t>(j);
    if (j == 0 || segment_of[sj] != segment_of[sj - 1]) {
      log.segment_starts.push_back(k);
    } else {
      // Missing samples between j − 1 and j: linear in the slot.
      const long m = slot[sj] - slot[sj - 1];
      for (long f = 1; f < m; ++f, ++k) {
        const double w = static_cast<double>(f) / static_cast<double>(m);
        log.t[k] = t0 + T * static_cast<double>(slot[sj - 1] + f);
        log.q.col(k) = (1.0 - w) * q.col(j - 1) + w * q.col(j);
        log.dq.col(k) = (1.0 - w) * dq.col(j - 1) + w * dq.col(j);
        log.tau.col(k) = (1.0 - w) * tau.col(j - 1) + w * tau.col(j);
      }
    }
    log.t[k] = t0 + T * static_cast<double>(slot[sj]);
    log.q.col(k) = q.col(j);
    log.dq.col(k) = dq.col(j);
    log.tau.col(k) = tau.col(j);
    ++k;
  }
  log.sample_time = T;
}

// The regular case as before: one spacing to 1e-4 relative and nothing stale; otherwise the grid.
void build_time_base(const std::string& file, LogData& log, const TimeBaseOptions& opt) {
  const Eigen::Index K = log.t.size();
  const double dt = (log.t[K - 1] - log.t[0]) / static_cast<double>(K - 1);
  bool regular = true;
  for (Eigen::Index k = 1; k < K && regular; ++k) {
    const double step = log.t[k] - log.t[k - 1];
    regular = std::abs(step - dt) <= 1e-4 * dt;
    regular =
        regular && !(same(log.q, k, k - 1) && same(log.dq, k, k - 1) && same(log.tau, k, k - 1));
  }
  if (regular) {
    log.sample_time = dt;
    log.segment_starts = {0};
    log.time_base = TimeBase{};
    log.time_base.rows = K;
    log.time_base.period = dt;
    log.time_base.stamp_median = dt;
    log.time_base.longest_gap = dt;
    log.time_base.max_fill = opt.max_fill;
    return;
  }
  place_on_grid(file, log, opt);
  log.time_base.regular = false;
}

}  // namespace

std::string ColumnMap::expand(const std::string& pattern, int i) {
  std::string s = pattern;
  for (const auto& [key, value] : {std::pair<std::string, int>{"{i}", i + 1}, {"{i0}", i}}) {
    for (auto at = s.find(key); at != std::string::npos; at = s.find(key)) {
      s.replace(at, key.size(), std::to_string(value));
    }
  }
  return s;
}

ColumnMap parse_column_map(const std::string& spec) {
  ColumnMap m;
  m.active = true;
  std::size_t start = 0;
  while (start <= spec.size()) {
    const std::size_t end = std::min(spec.find(',', start), spec.size());
    const std::string item = spec.substr(start, end - start);
    start = end + 1;
    if (item.empty()) continue;
    const auto eq = item.find('=');
    const std::string key = item.substr(0, eq),
                      value = eq == std::string::npos ? "" : item.substr(eq + 1);
    if (eq == std::string::npos || value.empty()) {
      throw std::invalid_argument(fmt::format("--columns: '{}': expected key=value", item));
    }
    if (key == "t" || key == "q" || key == "dq" || key == "tau") {
      if (key != "t" && value.find("{i}") == std::string::npos &&
          value.find("{i0}") == std::string::npos) {
        throw std::invalid_argument(fmt::format(
            "--columns {}={}: a joint column's name needs {{i}} (1, 2, ...) or {{i0}} (0, 1, ...)",
            key, value));
      }
      (key == "t" ? m.t : key == "q" ? m.q : key == "dq" ? m.dq : m.tau) = value;
      continue;
    }
    if (key == "t_scale" || key == "q_scale" || key == "dq_scale" || key == "tau_scale") {
      double x = 0.0;
      if (value == "deg") {
        x = std::numbers::pi / 180.0;
      } else {
        std::size_t used = 0;
        try {
          x = std::stod(value, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != value.size() || !std::isfinite(x) || x == 0.0) {
          throw std::invalid_argument(
              fmt::format("--columns {}={}: expected a finite nonzero number or deg", key, value));
        }
      }
      (key == "t_scale"    ? m.t_scale
       : key == "q_scale"  ? m.q_scale
       : key == "dq_scale" ? m.dq_scale
                           : m.tau_scale) = x;
      continue;
    }
    throw std::invalid_argument(fmt::format(
        "--columns: unknown key '{}' (expected t, q, dq, tau, t_scale, q_scale, dq_scale, "
        "tau_scale)",
        key));
  }
  return m;
}

namespace {

// The columns a map reads for `joints` joints, as (group, names).
std::vector<std::string> mapped_names(const ColumnMap& m, int joints) {
  std::vector<std::string> names{m.t};
  for (const std::string* p : {&m.q, &m.dq, &m.tau}) {
    for (int i = 0; i < joints; ++i) names.push_back(ColumnMap::expand(*p, i));
  }
  return names;
}

// The table with a map's columns renamed to cadapt's own (t, q1 …, dq1 …, tau1 …) and scaled;
// a missing column named as the map names it. Non-finite values are kept for the checks (the
// messages then name the canonical column and the map's name beside it).
CsvColumns apply_map(const CsvColumns& csv, const ColumnMap& m, int joints,
                     const std::string& file) {
  CsvColumns out;
  out.rows = csv.rows;
  const auto add = [&](const std::string& from, const std::string& to, double scale,
                       const char* key) {
    const long j = csv.find(from);
    if (j < 0) {
      throw LogError(fmt::format("{}: no column '{}' (--columns {}={})", file, from, key,
                                 key == std::string("t")    ? m.t
                                 : key == std::string("q")  ? m.q
                                 : key == std::string("dq") ? m.dq
                                                            : m.tau));
    }
    out.header.push_back(to);
    out.kept.push_back(out.header.size() - 1);
    std::vector<double> v = csv.data[static_cast<std::size_t>(j)];
    for (double& x : v) x *= scale;
    out.data.push_back(std::move(v));
  };
  add(m.t, "t", m.t_scale, "t");
  for (int i = 0; i < joints; ++i)
    add(ColumnMap::expand(m.q, i), fmt::format("q{}", i + 1), m.q_scale, "q");
  for (int i = 0; i < joints; ++i)
    add(ColumnMap::expand(m.dq, i), fmt::format("dq{}", i + 1), m.dq_scale, "dq");
  for (int i = 0; i < joints; ++i)
    add(ColumnMap::expand(m.tau, i), fmt::format("tau{}", i + 1), m.tau_scale, "tau");
  return out;
}

}  // namespace

LogData read_log(const std::filesystem::path& path, int joints, int parameters, LogSignals signals,
                 const TimeBaseOptions& grid, const ColumnMap& columns) {
  const std::regex wanted("t|(qm|dqm|q|dq|tau|theta|fc|fv)[0-9]+");
  const std::vector<std::string> mapped =
      columns.active ? mapped_names(columns, joints) : std::vector<std::string>();
  const CsvColumns csv = read_csv(path, [&](const std::string& name) {
    return columns.active ? std::find(mapped.begin(), mapped.end(), name) != mapped.end()
                          : std::regex_match(name, wanted);
  });
  return log_from_columns(csv, path.string(), joints, parameters, signals, grid, columns);
}

LogData log_from_columns(const CsvColumns& input, const std::string& source, int joints,
                         int parameters, LogSignals signals, const TimeBaseOptions& grid,
                         const ColumnMap& columns) {
  const std::string& file = source;
  const CsvColumns mapped = columns.active ? apply_map(input, columns, joints, file) : CsvColumns();
  const CsvColumns& csv = columns.active ? mapped : input;
  if (!has_column(csv.header, "t") || csv.find("t") < 0) {
    throw LogError(
        fmt::format("{}: no column 't' (time [s]); a log has the columns t, q1 …, "
                    "dq1 …, tau1 … (docs/cli.md)",
                    file));
  }
  LogData log;
  log.source = file;
  const bool measured = !columns.active && signals == LogSignals::kMeasured &&
                        has_column(csv.header, "qm1") && has_column(csv.header, "dqm1");
  log.position_prefix = measured ? "qm" : "q";
  log.velocity_prefix = measured ? "dqm" : "dq";
  for (const std::string& prefix : {log.position_prefix, log.velocity_prefix, std::string("tau")}) {
    check_joint_columns(file, csv.header, prefix, joints);
  }
  const auto& t = csv.data[static_cast<std::size_t>(csv.find("t"))];
  log.t = Eigen::Map<const Vec>(t.data(), static_cast<Eigen::Index>(t.size()));
  const bool m = columns.active;
  check_stamps(file, log.t, m ? columns.t : "t");
  log.q = joint_matrix(csv, log.position_prefix, joints, file, m ? columns.q : "");
  log.dq = joint_matrix(csv, log.velocity_prefix, joints, file, m ? columns.dq : "");
  log.tau = joint_matrix(csv, "tau", joints, file, m ? columns.tau : "");
  if (m) {
    log.position_prefix = columns.q;
    log.velocity_prefix = columns.dq;
  }
  build_time_base(file, log, grid);
  log.theta_online = last_row(csv, "theta", parameters);
  log.fc_online = last_row(csv, "fc", joints);
  log.fv_online = last_row(csv, "fv", joints);
  return log;
}

bool LogData::segment_start(long k) const {
  return std::binary_search(segment_starts.begin(), segment_starts.end(), k);
}

LogData slice_log(const LogData& log, long begin, long end) {
  LogData out = log;
  const long K = end - begin;
  out.t = log.t.segment(begin, K);
  out.q = log.q.middleCols(begin, K);
  out.dq = log.dq.middleCols(begin, K);
  out.tau = log.tau.middleCols(begin, K);
  out.segment_starts = {0};
  for (const long s : log.segment_starts) {
    if (s > begin && s < end) out.segment_starts.push_back(s - begin);
  }
  return out;
}

void zero_phase_lowpass(Mat& x, const std::vector<long>& segment_starts, double T, double cutoff) {
  if (!(cutoff > 0.0)) return;
  if (!(cutoff * T < 0.5)) {
    throw std::invalid_argument(
        fmt::format("low-pass cutoff {:g} Hz: not below the Nyquist frequency {:g} Hz of the log",
                    cutoff, 0.5 / T));
  }
  // Second-order Butterworth by the bilinear transform, prewarped to `cutoff`.
  const double k = std::tan(std::numbers::pi * cutoff * T), r2 = std::sqrt(2.0);
  const double norm = 1.0 / (1.0 + r2 * k + k * k);
  const double b0 = k * k * norm, b1 = 2.0 * b0, b2 = b0;
  const double a1 = 2.0 * (k * k - 1.0) * norm, a2 = (1.0 - r2 * k + k * k) * norm;
  const long K = x.cols();
  for (std::size_t s = 0; s < segment_starts.size(); ++s) {
    const long b = segment_starts[s];
    const long e = s + 1 < segment_starts.size() ? segment_starts[s + 1] : K;
    for (Eigen::Index i = 0; i < x.rows(); ++i) {
      const auto pass = [&](long from, long to, long step) {
        double x1 = x(i, from), x2 = x1, y1 = x1, y2 = x1;  // at rest at the first value
        for (long j = from; j != to; j += step) {
          const double in = x(i, j);
          const double out = b0 * in + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
          x2 = x1, x1 = in, y2 = y1, y1 = out;
          x(i, j) = out;
        }
      };
      pass(b, e, 1);
      pass(e - 1, b - 1, -1);
    }
  }
}

void differentiate_positions(LogData& log, double cutoff) {
  const Eigen::Index K = log.num_samples();
  const double T = log.sample_time;
  Mat v(log.q.rows(), K);
  // Each segment on its own (a gap between segments is not differentiated across).
  for (std::size_t s = 0; s < log.segment_starts.size(); ++s) {
    const long b = log.segment_starts[s];
    const long e = s + 1 < log.segment_starts.size() ? log.segment_starts[s + 1] : K;
    if (e - b < 2) {
      v.col(b).setZero();
      continue;
    }
    v.col(b) = (log.q.col(b + 1) - log.q.col(b)) / T;
    v.col(e - 1) = (log.q.col(e - 1) - log.q.col(e - 2)) / T;
    for (Eigen::Index k = b + 1; k + 1 < e; ++k)
      v.col(k) = (log.q.col(k + 1) - log.q.col(k - 1)) / (2 * T);
    if (cutoff > 0.0) {
      const double a = std::exp(-2.0 * std::numbers::pi * cutoff * T);
      for (Eigen::Index k = b + 1; k < e; ++k) v.col(k) = a * v.col(k - 1) + (1.0 - a) * v.col(k);
      for (Eigen::Index k = e - 1; k-- > b;) v.col(k) = a * v.col(k + 1) + (1.0 - a) * v.col(k);
    }
  }
  log.dq = v;
  log.velocity_prefix = "d(" + log.position_prefix + ")";
}

}  // namespace cadapt
