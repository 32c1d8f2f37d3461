#pragma once
/// @file log_data.hpp
/// The signals offline identification reads from a log (docs/identification.md, "The data"):
/// time, joint positions and velocities as the encoders and the velocity estimate gave them, and
/// the torque that reached the joints.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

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

/// How the rows of a log were put on one time grid (docs/identification.md, "Time base"). A log
/// whose stamps are one spacing (to 1e-4 relative) with no stale rows is read as it is
/// (`regular`); any other is put on the grid of its nominal period.
struct TimeBase {
  bool regular = true;        ///< The stamps were one spacing and nothing was stale: read as is.
  long rows = 0;              ///< Data rows of the file.
  double period = 0.0;        ///< The grid's period T [s] (for a regular log its spacing).
  double stamp_median = 0.0;  ///< Median spacing of the stamps of the fresh rows [s].
  long stale_rows = 0;        ///< Rows repeating the previous row in every value read: dropped.
  /// Rows repeating the previous row in one group only (positions, velocities, torques): that
  /// group's values are re-read ones; they are replaced by the linear interpolation of the
  /// group's fresh neighbours on the grid.
  long stale_q = 0, stale_dq = 0, stale_tau = 0;
  long slots_from_motion = 0;   ///< Rows placed by Δq / q̇ (the others by their stamp).
  long slot_disagreements = 0;  ///< Of those, rows whose stamp rounded to another slot.
  long filled = 0;              ///< Grid samples missing within short gaps, interpolated linearly.
  long gaps = 0;             ///< Gaps longer than `max_fill` missing samples: the log split there.
  double longest_gap = 0.0;  ///< The longest spacing between consecutive samples kept [s].
  double jitter_rms = 0.0, jitter_max = 0.0;  ///< Stamp minus grid time, RMS and largest [s].
  int max_fill = 0;  ///< The largest number of missing samples interpolated.
  /// The grid's period as the stamps measure it [s]; `period` is the control period instead
  /// when within 1 % of it (`snapped`, identification_log).
  double stamp_period = 0.0;
  bool snapped = false;
};

/// The zero-phase low-pass of a log's velocity and how its cutoff was chosen
/// (docs/identification.md, "Signals"): the noise floor from the band above a quarter of the
/// Nyquist frequency, the motion's band as the lowest frequency below which the velocity keeps all
/// but 1e-4 of its noise-free power, the cutoff twice that, within [1 Hz, λ_f/2π]; 0 (none) when
/// the noise in the swapping filter's band is below 1e-4 of the velocity's RMS.
struct LowpassChoice {
  double cutoff = 0.0;           ///< [Hz]; 0: none.
  double motion_band = 0.0;      ///< [Hz].
  double noise_rms = 0.0;        ///< Estimated white velocity noise over the whole band [rad/s].
  double noise_to_signal = 0.0;  ///< In the swapping filter's band, relative to the velocity RMS.
  std::string rule;              ///< What was done, for the report.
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
  /// First sample of each contiguous segment (the first is 0): a gap separates consecutive
  /// segments, and identification restarts its filters at each (each settles on its own).
  std::vector<long> segment_starts{0};
  TimeBase time_base;     ///< How the rows were put on the grid.
  LowpassChoice lowpass;  ///< The velocity's low-pass (cutoff 0: none).
  /// First sample of the held-out part (`--holdout`; a segment start), −1: none.
  long holdout_start = -1;
  /// Whether the holdout split added a segment start (false: it fell on a gap's boundary).
  bool holdout_split_added = false;
  /// The online estimates in the log's last row (`theta*`, `fc*`, `fv*`), when it has p, n and
  /// n such columns; empty otherwise.
  Vec theta_online, fc_online, fv_online;

  int num_joints() const { return static_cast<int>(q.rows()); }
  long num_samples() const { return static_cast<long>(t.size()); }
  /// Whether sample k starts a segment (its filter restarts there).
  bool segment_start(long k) const;
};

/// How rows are put on the grid (read_log).
struct TimeBaseOptions {
  /// Gaps of up to this many missing samples are filled by linear interpolation; a longer one
  /// splits the log into segments.
  int max_fill = 4;
  /// Segments shorter than this many samples are not kept (they cannot settle).
  long min_segment = 0;
};

/// The samples from `begin` to `end` (exclusive) of `log`, with their segments.
LogData slice_log(const LogData& log, long begin, long end);

/// Which columns of a CSV are time, positions, velocities and torques, and their units
/// (`--columns`, docs/identification.md "Column mapping"). A pattern names joint i's column with
/// `{i}` (1, 2, …) or `{i0}` (0, 1, …): `/joint_states/position.{i0}`. Each group's values are
/// multiplied by its scale on reading (degrees: π/180; a motor-side quantity: the gear ratio's
/// inverse for positions and velocities, the ratio for torques).
struct ColumnMap {
  bool active = false;  ///< false: cadapt's own names (t, q1 …/qm1 …, dq1 …, tau1 …).
  std::string t = "t", q = "q{i}", dq = "dq{i}", tau = "tau{i}";
  double t_scale = 1.0, q_scale = 1.0, dq_scale = 1.0, tau_scale = 1.0;
  /// The column of joint i (0-based) for `pattern`.
  static std::string expand(const std::string& pattern, int i);
};

/// Parses `--columns`: comma-separated `key=value` with keys t, q, dq, tau (names, the joint
/// ones with {i} or {i0}) and t_scale, q_scale, dq_scale, tau_scale (a finite nonzero number
/// or `deg`, π/180). Throws std::invalid_argument naming the key.
ColumnMap parse_column_map(const std::string& spec);

/// The zero-phase low-pass of the identification's signals: a second-order Butterworth filter
/// (bilinear, prewarped) of `cutoff` Hz run forward and backward over each segment of the rows of
/// `x` (n × K, sampled at `T`), its state started at the segment's first value each way (no
/// start-up transient for a signal that starts flat). `cutoff` ≤ 0: unchanged.
void zero_phase_lowpass(Mat& x, const std::vector<long>& segment_starts, double T, double cutoff);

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
                 LogSignals signals = LogSignals::kMeasured, const TimeBaseOptions& grid = {},
                 const ColumnMap& columns = {});

/// What read_log does after reading the file, on a table already in memory (e.g. a run's log
/// kept by the Python module): the same checks and messages, `source` naming the table in them
/// (its "line" numbers are those of the same table as a CSV file, the header line 1). Every
/// column of `csv.header` a check names must be among its kept columns.
LogData log_from_columns(const CsvColumns& csv, const std::string& source, int joints,
                         int parameters, LogSignals signals = LogSignals::kMeasured,
                         const TimeBaseOptions& grid = {}, const ColumnMap& columns = {});

}  // namespace cadapt
