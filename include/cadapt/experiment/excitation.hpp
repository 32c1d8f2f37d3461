#pragma once
/// @file excitation.hpp
/// `cadapt excite` on a configuration (docs/identification.md, "Exciting trajectories"): the
/// configured trajectory as a multisine, the limits from the safety keys, the optimization and
/// the files — what the command line and the Python module both call.

#include <atomic>
#include <filesystem>
#include <functional>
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
  /// The slowest damping rate λ_min(M(q_d)⁻¹ K_D) the motion may reach, as a fraction of the
  /// slowest one along the configured trajectory, ≥ 0; 0: no damping limit. K_D is
  /// controller.gains.K_D (pd_gravity: Kv; computed_torque: no limit).
  double damping_fraction = 0.5;
  ExciteCriterion criterion = ExciteCriterion::kCondition;  ///< What is optimized.
  /// Simulate the configured controller on the result (the trackability check).
  bool check = true;
  /// The sources the configuration was loaded from (load_config(config_paths, overrides)): the
  /// check loads them again with the optimized trajectory.* as the last overrides, so that the
  /// keys derived along the trajectory (a URDF arm's Γ1) are derived along the new one, as
  /// `cadapt simulate CONFIG excitation.yaml` derives them.
  std::vector<std::string> config_paths, overrides;
  /// Set (e.g. from a SIGINT handler): the optimization ends with StopRequested.
  const std::atomic<bool>* stop_request = nullptr;
  /// Told the optimization's fraction done after each evaluation (may be empty).
  std::function<void(double fraction)> progress;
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
  bool limits_hold = false;       ///< The optimized trajectory's bounds within `limits` (within()).
  double torque_fraction = 0.0;   ///< ExciteSettings::torque_fraction used.
  double damping_fraction = 0.0;  ///< ExciteSettings::damping_fraction used (0: not limited).
  TrackabilityCheck check;
};

/// The configured trajectory (trajectory.*: multisine or sine, starting at plant.initial_q) in
/// the multisine form.
SmoothMultisineParameters configured_multisine(const Config& cfg);

/// The multisine `p` as overrides of trajectory.* ("trajectory.type=multisine", c, c3, c5,
/// phase1, phase3, phase5; numbers in shortest round-trip form): excitation.yaml's keys.
std::vector<std::string> excitation_overrides(const SmoothMultisineParameters& p);

/// Runs `cfg` (`cadapt simulate`'s pipeline: build_scenario, simulate) and judges whether the
/// controller tracked its trajectory.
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
/// `figures_progress` is told the fraction of the figures rendered while gnuplot runs.
FiguresResult write_excitation(const std::filesystem::path& dir, const Excitation& e, bool figures,
                               const std::function<void(double)>& figures_progress = {});

}  // namespace cadapt
