#pragma once
/// @file log_data.hpp
/// The signals offline identification reads from a log (docs/identification.md, "The data"):
/// time, joint positions and velocities as the encoders and the velocity estimate gave them, and
/// the torque that reached the joints.

#include <filesystem>
#include <stdexcept>
#include <string>

#include "cadapt/io/csv_read.hpp"
#include "cadapt/types.hpp"

namespace cadapt {

/// A log that cannot be identified from (bad input, exit status 2): what() names the file, the
/// column or line, what was found and what was expected.
struct LogError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// The largest magnitude of a value identification reads from a log (t [s], positions [rad],
/// velocities [rad/s], torques [N·m]). No arm's reading comes near it, and below it the squares
/// and products the stacked least squares forms of them (velocities squared in the regressors,
/// their squares summed over up to 10⁹ samples) stay far from overflow; a value beyond it (a
/// corrupt row, 1e308) would make the whole fit NaN.
inline constexpr double kLogMagnitudeMax = 1e9;

/// Which position and velocity columns are the measurements.
enum class LogSignals {
  /// `qm*`, `dqm*` (what the controller saw: quantized encoders, velocity estimate) when the log
  /// has them, else `q*`, `dq*` (a log of `cadapt run`, whose `q*` are the encoder readings, or
  /// any CSV of measurements). The default.
  kMeasured,
  /// `q*`, `dq*`: in a log of `cadapt simulate`, the plant's true state (a diagnostic: no arm
  /// gives it).
  kTrue,
};

/// The samples of one log, uniformly spaced.
struct LogData {
  std::string source;           ///< The file, for messages.
  std::string position_prefix;  ///< Columns read as positions: "qm" or "q".
  std::string velocity_prefix;  ///< Columns read as velocities: "dqm" or "dq".
  Vec t;                        ///< Sample times t_k (K) [s].
  double sample_time = 0.0;     ///< Their spacing (t_{K−1} − t_0)/(K − 1) [s].
  Mat q;                        ///< Positions (n × K), column k at t_k [rad].
  Mat dq;                       ///< Velocities (n × K) [rad/s].
  Mat tau;                      ///< Torque applied over [t_k, t_{k+1}) (n × K) [N·m].
  /// The online estimates in the log's last row (`theta*`, `fc*`, `fv*`), when it has p, n and
  /// n such columns; empty otherwise.
  Vec theta_online, fc_online, fv_online;

  int num_joints() const { return static_cast<int>(q.rows()); }
  long num_samples() const { return static_cast<long>(t.size()); }
};

/// Replaces the log's velocities by the central differences of its positions, (q_{k+1} −
/// q_{k−1}) / 2T (one-sided at the ends), low-passed forward and backward by a first-order
/// filter of `cutoff` Hz (zero phase; ≤ 0: no low-pass). Offline the velocity need not lag: a
/// causal estimate such as the controller's (docs/theory.md §6.3) biases the regression
/// (docs/identification.md, "Velocity"). Sets velocity_prefix to "d(<position prefix>)".
void differentiate_positions(LogData& log, double cutoff);

/// Reads `path` for an arm of `joints` joints and `parameters` base parameters: columns `t`,
/// the positions and velocities `signals` selects (1 … joints each) and `tau1` … `tau<joints>`.
/// Throws LogError (CsvError for a file that is not a numeric CSV table) for a missing column, a
/// log of another number of joints, a non-finite value in a column read or one larger in
/// magnitude than kLogMagnitudeMax (naming its line), fewer than 3 rows, or times that are not
/// increasing with one spacing (to 1e-4 relative).
LogData read_log(const std::filesystem::path& path, int joints, int parameters,
                 LogSignals signals = LogSignals::kMeasured);

/// What read_log does after reading the file, on a table already in memory (e.g. a run's log
/// kept by the Python module): the same checks and messages, `source` naming the table in them
/// (its "line" numbers are those of the same table as a CSV file, the header line 1). Every
/// column of `csv.header` a check names must be among its kept columns.
LogData log_from_columns(const CsvColumns& csv, const std::string& source, int joints,
                         int parameters, LogSignals signals = LogSignals::kMeasured);

}  // namespace cadapt
