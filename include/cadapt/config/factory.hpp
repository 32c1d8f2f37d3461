#pragma once
/// @file factory.hpp
/// Building a run from a configuration: the robot, the controller, the supervisor's limits, every
/// object of the closed loop, and the loop itself.

#include <map>
#include <memory>
#include <string>

#include "cadapt/config/config.hpp"
#include "cadapt/model/chain.hpp"
#include "cadapt/rt/comedi_interface.hpp"
#include "cadapt/sim/closed_loop.hpp"

namespace cadapt {

/// The arm of a configuration (`robot.*`, keyed by `robot.model`).
struct Robot {
  std::shared_ptr<const RobotModel> truth;       ///< The plant's rigid-body model and parameters.
  std::shared_ptr<const RobotModel> controller;  ///< Its kinematics only: what adaptive laws know.
  std::string mjcf;                              ///< MuJoCo description (MJCF) of the truth.
  /// The joints' limits (n; urdf: the URDF's, which validation checks the trajectory against;
  /// two_link: none).
  std::vector<JointLimits> limits;
  /// The robot's value of every per-joint (n) and per-parameter (p) key of a configuration: what
  /// `resolve` gives the keys a configuration leaves empty (docs/configuration.md, "Derived from
  /// the robot"). Only those keys are read; two_link: the paper's twin (docs/theory.md §2.4);
  /// urdf: derived from the arm (docs/theory.md §10.9).
  Config defaults;
  /// What loading the arm changed, one message each (urdf: the inertias repaired under
  /// robot.inertia_check: repair, naming the link and the change).
  std::vector<std::string> warnings;
  /// Why each derived default is what it is: key path (e.g. "controller.gains.K_D") → the rule
  /// and its numbers, one line (urdf: docs/theory.md §10.9; two_link: none, the paper's values).
  std::map<std::string, std::string> derivations;
};

/// Builds the arm of `config.robot` (robot.* checked first: throws ConfigError naming the key)
/// with its defaults.
Robot make_robot(const Config& config);

/// The warnings of loading `config.robot` (Robot::warnings) without deriving the defaults: for a
/// command to print before it runs. Throws ConfigError as make_robot does.
std::vector<std::string> robot_warnings(const Config& config);

/// Sets every per-joint and per-parameter key that `config` leaves empty to `robot.defaults`'s
/// value; keys already set are kept (their sizes are validate's to check). Throws
/// std::logic_error if `robot.defaults` lacks a key or sizes it wrongly (a bug of the factory).
void resolve(Config& config, const Robot& robot);

/// Robot::derivations for the keys of `config` that hold their robot's derived value (a key the
/// configuration sets to another value is left out): what `cadapt config` writes as a comment
/// above each such key. Empty for the twin.
std::map<std::string, std::string> derivations(const Config& config);

// The functions below read a configuration's per-joint keys; given a raw Config (keys left
// empty), they resolve a copy first.

/// The desired trajectory `t` (trajectory.*) started at `start` (plant.initial_q; q_d(0) = q(0)):
/// (51), its single-sine variant, or the multisine with an amplitude and a phase per harmonic.
SmoothMultisineParameters trajectory_parameters(const Config::Trajectory& t, const Vec& start);

/// The closed loop's settings of a configuration (durations, initial state, limits).
RunSettings run_settings(const Config& config);

/// The Comedi interface's options of `config.hardware.comedi` (q0 = plant.initial_q).
ComediOptions comedi_options(const Config& config);

/// The supervisor limits of `config.safety` (used by simulate and by `cadapt run` alike).
SafetyLimits safety_limits(const Config& config);

/// Builds every object of a run from `config` resolved (its empty keys derived from the robot)
/// and validated; throws ConfigError / std::invalid_argument on bad settings.
Scenario build_scenario(const Config& config);

/// The plant's friction truth of a resolved `config` (plant.friction) for n joints.
std::shared_ptr<const FrictionModel> friction_model(const Config& config, int n);

/// The joint sensors of a resolved `config` (sensors.*) for n joints.
std::unique_ptr<JointSensors> joint_sensors(const Config& config, int n);

/// Builds the controller of `config.controller` for `model`.
std::unique_ptr<Controller> make_controller(const Config& config,
                                            std::shared_ptr<const RobotModel> model);

/// The same for a `config` already resolved (its empty keys are not derived again: a key left
/// empty stays so; the derivation of a URDF arm's defaults runs its start-up with this).
std::unique_ptr<Controller> make_resolved_controller(const Config& config,
                                                     std::shared_ptr<const RobotModel> model);

/// Runs the closed loop of a configuration from t = 0 to `simulation.duration`; streams rows to
/// `sink` (if not null) and returns the metrics. The run ends early, keeping what it logged, when
/// the safety supervisor trips (after `safety.hold_time` of safe action), when the loop diverges,
/// or when `*stop_request` becomes true (e.g. from a SIGINT handler).
Metrics simulate(const Config& config, LogSink* sink = nullptr, const ProgressFn& progress = {},
                 const std::atomic<bool>* stop_request = nullptr);

}  // namespace cadapt
