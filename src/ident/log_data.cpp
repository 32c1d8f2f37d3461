#include "cadapt/ident/log_data.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <regex>

#include "cadapt/io/csv_read.hpp"
#include "ident/log_grid.hpp"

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
  detail::build_time_base(file, log, grid);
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

}  // namespace cadapt
