#pragma once
/// @file identification.hpp
/// `cadapt identify` on a configuration (docs/identification.md): the configuration's robot and
/// filter turned into the options of the ident layer, the log read and its velocity formed, the
/// report assembled — what the command line and the Python module both call, so that they agree
/// by construction.

#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "cadapt/ident/report.hpp"

namespace cadapt {

/// How a log is read and identified (`cadapt identify`'s options).
struct IdentifySettings {
  LogSignals signals = LogSignals::kMeasured;  ///< --signals measured | true.
  /// --velocity central (true: the positions' zero-phase derivative, differentiate_positions)
  /// or log (false: the log's velocity columns).
  bool central_velocity = true;
  double velocity_cutoff = 100.0;  ///< --velocity-cutoff [Hz] (0: no low-pass).
  /// --lowpass [Hz]: the zero-phase low-pass of the velocity (measured or differentiated;
  /// zero_phase_lowpass): < 0 chosen from the log's spectrum (choose_lowpass), 0 none.
  double lowpass = -1.0;
  /// --lowpass-torque: the same low-pass on the torques too (default: not; the swapping filter
  /// low-passes them already and a Coulomb step must stay as sharp as its regressor).
  bool lowpass_torque = false;
  bool lowpass_from_fit = false;  ///< `lowpass` is the identified log's choice (validation).
  /// --holdout: the last `holdout` of the log (in time, 0 ≤ holdout < 1) is not fitted but
  /// predicted (as a --validate log).
  double holdout = 0.0;
  TimeBaseOptions grid;  ///< --max-fill.
  ColumnMap columns;     ///< --columns (inactive: cadapt's own column names).
  /// The configuration's control period [s] (0: unknown): an irregular log's grid, when its
  /// period (measured by the logger's clock) is within 1 % of it, takes it (the samples are on
  /// the controller's clock; the logger's differs by its drift).
  double control_period = 0.0;
  bool asymmetric = false;      ///< --asymmetric.
  bool torque_offsets = false;  ///< --torque-offsets: per-joint torque sensor offsets.
  bool feasible = false;        ///< --feasible (needs Ipopt, else std::runtime_error).
  double settle = -1.0;         ///< --settle [s] (< 0: 5/λ_f).
  /// Set (e.g. from a SIGINT handler): the identification ends with StopRequested (the
  /// feasible fit, if asked for, at its next iteration).
  const std::atomic<bool>* stop_request = nullptr;
  /// The feasible fit's progress (FeasibleOptions::progress). Empty: none.
  std::function<void(double fraction)> feasible_progress;
};

/// The settings a validation log is read with after `identified` was: the same, the automatic
/// low-pass replaced by the cutoff chosen on `identified` (both logs filtered alike).
IdentifySettings validation_settings(const IdentifySettings& settings, const LogData& identified);

/// The low-pass cutoff the spectrum of a log's velocity asks for (docs/identification.md,
/// "Signals"; LowpassChoice says the rule).
LowpassChoice choose_lowpass(const LogData& log, double lambda_f);

/// The configuration a log is identified with when none is given: the `config.yaml` next to
/// the log (as simulate and run write it), or empty (the built-in defaults).
std::filesystem::path log_configuration(const std::filesystem::path& log);

/// The log as identification reads it for `model`: read_log (or log_from_columns on `table`),
/// then the velocity `settings` ask for. Throws LogError / CsvError (bad input).
/// `lambda_f` [rad/s] is the filter's bandwidth (the automatic low-pass is bounded by it); the
/// low-pass chosen is the log's `lowpass`.
LogData identification_log(const std::filesystem::path& path, const RobotModel& model,
                           const IdentifySettings& settings, double lambda_f);
LogData identification_log(const CsvColumns& table, const std::string& source,
                           const RobotModel& model, const IdentifySettings& settings,
                           double lambda_f);

/// Everything `cadapt identify` reports on `log` (and predicts of `validation`), with the
/// configuration's controller model, filter bandwidth and tanh slope; `log_file` and
/// `validation_file` name them in the report. Throws std::invalid_argument for a velocity
/// cutoff that is negative or not finite, LogError for a log too short for its settling.
IdentificationReport identify_configured(const Config& cfg, const Robot& robot, const LogData& log,
                                         const std::string& log_file, const LogData* validation,
                                         const std::string& validation_file,
                                         const IdentifySettings& settings);

}  // namespace cadapt
