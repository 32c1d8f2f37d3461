#pragma once
/// @file metrics.hpp
/// What a run measured (docs/theory.md §8.1), as `metrics.json` reports it.

#include <limits>
#include <string>
#include <vector>

namespace cadapt {

/// What a run measured (docs/theory.md §8.1); vectors are indexed by joint or by parameter.
struct Metrics {
  int joints = 0;      ///< n.
  int parameters = 0;  ///< p.
  /// The arm's joint names, base to tip (n; RobotModel::joint_names()).
  std::vector<std::string> joint_names;
  /// The names of its p parameters (RobotModel::parameter_names(): theta1 … theta4 for the
  /// twin, the readable expressions of the r base parameters for a chain, docs/theory.md §10.5).
  std::vector<std::string> parameter_names;
  double duration = 0.0;               ///< Simulated time [s].
  double tail_start = 0.0;             ///< Start of the tail window (last third) [s].
  long steps = 0;                      ///< Control periods run.
  std::string status = "completed";    ///< "completed", or "stopped" if the run ended early.
  std::string stop_reason;             ///< Why the run stopped (empty if completed).
  double stop_time = 0.0;              ///< When the run stopped [s] (NaN if completed).
  std::string safety_reason;           ///< Supervisor's fault (to_string(SafetyReason)), or empty.
  double safety_time = 0.0;            ///< When the supervisor tripped [s] (NaN if it did not).
  int safety_joint = 0;                ///< Joint of the fault, 1-based (0: not joint-specific).
  double safety_value = 0.0;           ///< The offending value [SI].
  std::vector<double> rms_error;       ///< RMS of q̃ = q − q_d over the run [rad].
  std::vector<double> max_abs_error;   ///< max |q̃| over the run [rad].
  std::vector<double> rms_error_tail;  ///< RMS of q̃ over the tail [rad].
  std::vector<double> max_abs_error_tail;  ///< max |q̃| over the tail [rad].
  std::vector<double> rms_tau;             ///< RMS of the applied torque [N·m].
  std::vector<double> max_abs_tau;         ///< max |τ| [N·m].
  std::vector<double> saturation_time;     ///< Time spent at the torque limit [s].
  std::vector<double> energy;              ///< ∫ |τ_i q̇_i| dt [J].
  /// Time to the 1 mrad band: the first sample time after which |q̃_i| < 1 mrad to the end [s]
  /// (NaN if the error is outside the band at the last period or the run stopped).
  std::vector<double> settle_time;
  std::vector<double> theta_final;      ///< θ̂ at the end (empty if not estimated).
  std::vector<double> theta_true;       ///< θ* of the plant.
  std::vector<double> theta_rel_error;  ///< (θ̂ − θ*)/θ* at the end.
  double theta_error_norm_final = 0.0;  ///< ‖θ̂ − θ*‖ at the end.
  /// Measured learning: the first sample time after which ‖θ̂ − θ*‖/‖θ*‖ stays below 10 % to the
  /// end of the run [s] (θ* the arm's at each period: after a payload change, the new truth); NaN
  /// (null) if it is 10 % or more at the last period, or θ is not estimated.
  double theta_learn_time_10 = std::numeric_limits<double>::quiet_NaN();
  /// The same for 5 % [s].
  double theta_learn_time_5 = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> fc_final;      ///< θ̂_C at the end [N·m].
  std::vector<double> fv_final;      ///< θ̂_v at the end [N·m·s/rad].
  std::vector<double> fc_true;       ///< Truth Coulomb level at the end (mean of F_C±) [N·m].
  std::vector<double> fv_true;       ///< Truth viscous coefficient at the end [N·m·s/rad].
  std::vector<double> fc_rel_error;  ///< (θ̂_C − fc_true)/fc_true (NaN where truth is 0).
  std::vector<double> fv_rel_error;  ///< (θ̂_v − fv_true)/fv_true (NaN where truth is 0).
  double V_initial = 0.0;            ///< Lyapunov function (43) at t = 0.
  double V_final = 0.0;              ///< Lyapunov function at the end.
  double V_max_increase = 0.0;       ///< Largest single-period increase of V.
  /// Persistent excitation: the smallest, over the run, of λ_min(∫ WᵀW dt over the last
  /// `simulation.pe_window` seconds) (the paper's (19), docs/theory.md §8.1); NaN for controllers
  /// without a swapping filter or runs shorter than the window.
  double pe_min_eig = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace cadapt
