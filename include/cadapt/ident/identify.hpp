#pragma once
/// @file identify.hpp
/// Offline identification of the base parameters and the friction from a log
/// (docs/identification.md): the log's positions, velocities and torques go through the
/// controller's own swapping filter (docs/theory.md §4), which gives, at every sample,
/// the acceleration-free linear regression
///   W θ + W_C θ_C + W_v θ_v = y,
/// stacked over the whole log and solved by least squares, weighted per joint by its residual
/// variance (two steps).
///
/// The C++ API: `identify(log, model, options)` → IdentificationResult; `predict(...)` for
/// a second log (validation); `feasible_fit` (feasible.hpp) for physically consistent values.
/// None of it is real-time code.

#include <atomic>
#include <string>
#include <vector>

#include "cadapt/ident/log_data.hpp"
#include "cadapt/model/robot_model.hpp"
#include "cadapt/stop.hpp"

namespace cadapt {

/// How a log is identified.
struct IdentifyOptions {
  double lambda_f = 130.0;    ///< Bandwidth λ_f of the swapping filter [rad/s] (the controller's).
  double tanh_slope = 100.0;  ///< Slope k of the friction regressor tanh(k x) [s/rad].
  /// Separate Coulomb levels for positive and negative velocity (θ_C+, θ_C−) instead of one.
  bool asymmetric_coulomb = false;
  /// Per-joint torque offsets b_i (a torque sensor's bias: τ_logged = τ + b) as n more unknowns,
  /// after the viscous coefficients ("tau_offset1", …).
  bool torque_offsets = false;
  /// Samples of the first `settle` seconds run the filter but are not stacked (the filter
  /// forgets a wrong initial state as e^{−λ_f t}). < 0: 5/λ_f.
  double settle = -1.0;
  /// Rank tolerance: a singular value of the column-scaled, weighted stacked regressor counts
  /// when above `rank_tolerance` times the largest.
  double rank_tolerance = 1e-6;
  /// A parameter whose relative standard deviation exceeds this is reported as poorly excited.
  double poorly_excited = 0.1;
  /// Contiguous batches for the standard deviations (batch means: the residuals of a filtered
  /// regression are correlated over many samples, docs/identification.md). ≥ 2.
  int batches = 30;
  /// Set (e.g. from a SIGINT handler): identify() and predict() throw StopRequested within
  /// 1024 samples. nullptr: never.
  const std::atomic<bool>* stop_request = nullptr;
};

/// One identified quantity.
struct ParameterEstimate {
  std::string name;    ///< As the model names it (base parameters), or "fc1", "fv2", "fc_pos1", …
  double value = 0.0;  ///< Estimate.
  double std = 0.0;    ///< Standard deviation (NaN when not identifiable from this log).
  double rel_std = 0.0;  ///< std / |value| (NaN when not identifiable or the value is 0).
  bool excited = true;   ///< False: in or near the null space of the data (value not reliable).
};

/// What identify() found.
struct IdentificationResult {
  int joints = 0;           ///< n.
  int base_parameters = 0;  ///< p (the model's parameters).
  bool asymmetric_coulomb = false;
  /// Every unknown: the p base parameters, then the Coulomb levels (n, or n for q̇ ≥ 0 then n for
  /// q̇ < 0 with `asymmetric_coulomb`), then the viscous coefficients (n), then the torque offsets
  /// (n, torque_offsets).
  std::vector<ParameterEstimate> parameters;
  Vec x;               ///< The estimates in that order.
  Mat covariance;      ///< Their covariance (NaN rows/columns for unidentifiable ones).
  Vec theta;           ///< Base parameters (p).
  Vec fc;              ///< Coulomb levels θ_C (n) [N·m]; with asymmetric_coulomb their means.
  Vec fc_pos, fc_neg;  ///< asymmetric_coulomb: θ_C+ and θ_C− (n) [N·m]; empty otherwise.
  Vec fv;              ///< Viscous coefficients θ_v (n) [N·m·s/rad].
  Vec tau_offset;  ///< Torque offsets (n) [N·m] with IdentifyOptions::torque_offsets; else empty.
  Vec tau_offset_std;  ///< Their standard deviations.
  /// Standard deviations of theta, fc (of the means with asymmetric_coulomb), fc_pos, fc_neg
  /// and fv (NaN where not identifiable).
  Vec theta_std, fc_std, fc_pos_std, fc_neg_std, fv_std;
  Vec joint_sigma;  ///< Residual standard deviation per joint of the first (unweighted) step [N·m].
  Vec residual_rms;  ///< RMS of y − ŷ per joint of the final fit [N·m].
  double condition_number =
      0.0;                   ///< Of the weighted stacked regressor, columns scaled to unit norm.
  int rank = 0;              ///< Its numerical rank (of parameters().size() columns).
  Vec singular_values;       ///< Its singular values, largest first.
  long samples = 0;          ///< Samples stacked (after the settling time).
  double sample_time = 0.0;  ///< The log's spacing [s].
  /// The combinations of parameters the data do not determine (one per missing rank), each as
  /// "0.71 theta2 − 0.71 theta3"-like text, largest coefficients first.
  std::vector<std::string> unexcited;
  /// Everything a reader must know before trusting the numbers (rank deficiency, poorly
  /// excited parameters), one line each.
  std::vector<std::string> warnings;
  /// Per joint i, the triangular factor [R_i z_i; 0 ρ_i] ((P+1) × (P+1)) of the unweighted stack
  /// [A_i | y_i]: ‖A_i x − y_i‖² = ‖R_i x − z_i‖² + ρ_i² for any x (feasible_fit works on them).
  std::vector<Mat> joint_factors;
};

/// Identifies `model`'s base parameters and the friction of the controller's model (tanh
/// Coulomb + viscous per joint) from `log` (measured by read_log). The model gives the
/// regressors only (a kinematics-only model is enough). Throws LogError if the log is shorter
/// than the settling time plus as many samples as unknowns, or of another joint count.
IdentificationResult identify(const LogData& log, const RobotModel& model,
                              const IdentifyOptions& options = {});

/// The filtered torque of a log and its prediction by identified values.
struct TorquePrediction {
  Vec t;      ///< Sample times (K − skipped) [s].
  Mat y;      ///< Filtered applied torque y = F[τ] (n × K') [N·m].
  Mat y_hat;  ///< W θ + W_C θ_C + W_v θ_v with the identified values (n × K') [N·m].
  Vec rms;    ///< RMS of y − ŷ per joint [N·m].
  /// RMS of τ − τ̂ per joint, the torque itself (not filtered by F) against the inverse dynamics
  /// d(Y_p θ)/dt + Y_h θ + friction, d/dt the central difference, over the same samples but the
  /// last of each segment [N·m].
  Vec torque_rms;
};

/// Runs the swapping filter over `log` and predicts its filtered torque with `result`'s values
/// (the samples of the settling time left out, as in identify). Same options as identify.
TorquePrediction predict(const LogData& log, const RobotModel& model,
                         const IdentificationResult& result, const IdentifyOptions& options = {});

}  // namespace cadapt
