#include "cadapt/ident/log_data.hpp"

#include <fmt/format.h>

#include <cmath>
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

Mat joint_matrix(const CsvColumns& csv, const std::string& prefix, int n, const std::string& file) {
  const auto K = static_cast<Eigen::Index>(csv.rows);
  Mat m(n, K);
  for (int i = 0; i < n; ++i) {
    const std::string name = fmt::format("{}{}", prefix, i + 1);
    const auto& col = csv.data[static_cast<std::size_t>(csv.find(name))];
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

void check_times(const std::string& file, LogData& log) {
  const Eigen::Index K = log.t.size();
  if (K < 3) {
    throw LogError(
        fmt::format("{}: {} data rows; at least 3 are needed (and many more to "
                    "identify anything)",
                    file, K));
  }
  for (Eigen::Index k = 0; k < K; ++k) {
    if (!std::isfinite(log.t[k])) {
      throw LogError(
          fmt::format("{}: data row {} (line {}), column 't': {} is not a finite "
                      "number",
                      file, k + 1, k + 2, log.t[k]));
    }
    beyond_bound(log.t[k], file, k, "t");
  }
  const double dt = (log.t[K - 1] - log.t[0]) / static_cast<double>(K - 1);
  for (Eigen::Index k = 1; k < K; ++k) {
    const double step = log.t[k] - log.t[k - 1];
    if (!(dt > 0.0) || std::abs(step - dt) > 1e-4 * dt) {
      throw LogError(
          fmt::format("{}: data row {} (line {}): t = {} after {}; the times must "
                      "increase by one spacing ({:.6g} s on average; a log with gaps "
                      "or rows out of order cannot be filtered)",
                      file, k + 1, k + 2, log.t[k], log.t[k - 1], dt));
    }
  }
  log.sample_time = dt;
}

}  // namespace

LogData read_log(const std::filesystem::path& path, int joints, int parameters,
                 LogSignals signals) {
  const std::regex wanted("t|(qm|dqm|q|dq|tau|theta|fc|fv)[0-9]+");
  const CsvColumns csv =
      read_csv(path, [&](const std::string& name) { return std::regex_match(name, wanted); });
  return log_from_columns(csv, path.string(), joints, parameters, signals);
}

LogData log_from_columns(const CsvColumns& csv, const std::string& source, int joints,
                         int parameters, LogSignals signals) {
  const std::string& file = source;
  if (!has_column(csv.header, "t") || csv.find("t") < 0) {
    throw LogError(
        fmt::format("{}: no column 't' (time [s]); a log has the columns t, q1 …, "
                    "dq1 …, tau1 … (docs/cli.md)",
                    file));
  }
  LogData log;
  log.source = file;
  const bool measured = signals == LogSignals::kMeasured && has_column(csv.header, "qm1") &&
                        has_column(csv.header, "dqm1");
  log.position_prefix = measured ? "qm" : "q";
  log.velocity_prefix = measured ? "dqm" : "dq";
  for (const std::string& prefix : {log.position_prefix, log.velocity_prefix, std::string("tau")}) {
    check_joint_columns(file, csv.header, prefix, joints);
  }
  const auto& t = csv.data[static_cast<std::size_t>(csv.find("t"))];
  log.t = Eigen::Map<const Vec>(t.data(), static_cast<Eigen::Index>(t.size()));
  check_times(file, log);
  log.q = joint_matrix(csv, log.position_prefix, joints, file);
  log.dq = joint_matrix(csv, log.velocity_prefix, joints, file);
  log.tau = joint_matrix(csv, "tau", joints, file);
  log.theta_online = last_row(csv, "theta", parameters);
  log.fc_online = last_row(csv, "fc", joints);
  log.fv_online = last_row(csv, "fv", joints);
  return log;
}

void differentiate_positions(LogData& log, double cutoff) {
  const Eigen::Index K = log.num_samples();
  const double T = log.sample_time;
  Mat v(log.q.rows(), K);
  v.col(0) = (log.q.col(1) - log.q.col(0)) / T;
  v.col(K - 1) = (log.q.col(K - 1) - log.q.col(K - 2)) / T;
  for (Eigen::Index k = 1; k + 1 < K; ++k)
    v.col(k) = (log.q.col(k + 1) - log.q.col(k - 1)) / (2 * T);
  if (cutoff > 0.0) {
    const double a = std::exp(-2.0 * std::numbers::pi * cutoff * T);
    for (Eigen::Index k = 1; k < K; ++k) v.col(k) = a * v.col(k - 1) + (1.0 - a) * v.col(k);
    for (Eigen::Index k = K - 1; k-- > 0;) v.col(k) = a * v.col(k + 1) + (1.0 - a) * v.col(k);
  }
  log.dq = v;
  log.velocity_prefix = "d(" + log.position_prefix + ")";
}

}  // namespace cadapt
