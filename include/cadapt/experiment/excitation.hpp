#pragma once
/// @file excitation.hpp
/// `cadapt excite` on a configuration (docs/identification.md, "Exciting trajectories"): the
/// configured trajectory as a multisine, the limits from the safety keys, the optimization and
/// the files — what the command line and the Python module both call.

#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "cadapt/ident/excite.hpp"
#include "cadapt/io/figures.hpp"

namespace cadapt {

/// `cadapt excite`'s options.
struct ExciteSettings {
  /// |q̈| limit per joint [rad/s²] (empty: the configured trajectory's bound, docs/theory.md
  /// §7.1, in the multisine form).
  std::vector<double> max_acceleration;
  double margin = 0.1;  ///< Distance kept from safety.position_min/max [rad].
  /// The speed bound's limit as a fraction of safety.velocity_max, in (0, 1].
  double speed_fraction = 0.8;
  double sample_time = 0.01;   ///< Spacing of the samples stacked [s].
  int max_evaluations = 2000;  ///< The optimizer's budget.
  /// The nominal torque's limit as a fraction of robot.torque_limits, in (0, 1]; 0: no torque
  /// limit.
  double torque_fraction = 0.8;
  ExciteCriterion criterion = ExciteCriterion::kCondition;  ///< What is optimized.
  /// Simulate the configured controller on the result (the trackability check).
  bool check = true;
  /// Set (e.g. from a SIGINT handler): the optimization ends with StopRequested.
  const std::atomic<bool>* stop_request = nullptr;
};

/// The trackability check: the configured controller, plant and supervisor (`cadapt simulate`'s
/// pipeline) run on the optimized trajectory.
struct TrackabilityCheck {
  bool run = false;  ///< False when skipped (ExciteSettings::check).
  Metrics metrics;   ///< The run's (status, stop, tail RMS, saturation time, …).
  /// The run completed (no supervisor stop, no divergence) and no joint spent time at its torque
  /// limit.
  bool trackable = false;
  std::string verdict;  ///< One line saying so, or why not.
};

/// What `cadapt excite` found for a configuration.
struct Excitation {
  ExciteOptions options;
  ExcitationLimits limits;
  ExciteResult result;
  bool limits_hold = false;      ///< The optimized trajectory's bounds within `limits` (within()).
  double torque_fraction = 0.0;  ///< ExciteSettings::torque_fraction used.
  TrackabilityCheck check;
};

/// The configured trajectory (trajectory.*: multisine or sine, starting at plant.initial_q) in
/// the multisine form.
SmoothMultisineParameters configured_multisine(const Config& cfg);

/// `cfg` with its trajectory.* replaced by the multisine `p` (type multisine, c, c3, c5,
/// phase1, phase3, phase5): what `cadapt simulate CONFIG excitation.yaml` runs.
Config with_excitation(Config cfg, const SmoothMultisineParameters& p);

/// Runs the configured controller on `cfg` (with_excitation() applied) and judges it.
TrackabilityCheck check_trackability(const Config& cfg,
                                     const std::atomic<bool>* stop_request = nullptr);

/// Optimizes the configured trajectory's amplitudes and phases for `cfg`'s controller model
/// over simulation.duration (excite()), with the torque limit checked on the truth model
/// (robot.truth: the URDF's, the twin's θ*) and the friction truth's equivalent Coulomb and
/// viscous coefficients, then (settings.check) the trackability check. Throws
/// std::invalid_argument for settings out of range or a max_acceleration of another length
/// than the joints ("max-acceleration: 3 values for 2 joints"), std::runtime_error without
/// NLopt, StopRequested when stopped.
Excitation excite_configured(const Config& cfg, const Robot& robot, const ExciteSettings& settings);

/// excitation.yaml: the optimized trajectory.* keys, as `cadapt simulate CONFIG
/// excitation.yaml` reads them.
std::string excitation_yaml(const ExciteResult& r);
/// report.md of an excitation.
std::string excitation_markdown(const Excitation& e);
/// excitation.json: criteria, limits, torque peaks and the check (non-finite numbers null).
std::string excitation_json(const Excitation& e);
/// Writes excitation.yaml, excitation.json, report.md, motion.csv (t, q, dq, ddq of both
/// trajectories every 0.02 s) and, when `figures`, figures/ into `dir`. Throws OutputError if a
/// file cannot be written; a missing or failing gnuplot is the FiguresResult.
FiguresResult write_excitation(const std::filesystem::path& dir, const Excitation& e, bool figures);

}  // namespace cadapt
