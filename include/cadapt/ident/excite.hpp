#pragma once
/// @file excite.hpp
/// Exciting trajectories (docs/identification.md, "Exciting trajectories"): the amplitudes and
/// phases of the multisine q_di = σ_i (b_i + Σ_h A_ih sin(h ω_i t + φ_ih)), h = 1, 3, 5, chosen to
/// minimize the condition number (or maximize the log determinant of the information matrix) of
/// the stacked regressor of identification, under joint position, velocity, acceleration and
/// torque limits. Solved with NLopt (subplex) when cadapt was built with it
/// (`excite_available()`).

#include <atomic>
#include <functional>
#include <limits>
#include <memory>
#include <string>

#include "cadapt/control/trajectory.hpp"
#include "cadapt/model/robot_model.hpp"
#include "cadapt/stop.hpp"

namespace cadapt {

/// What the motion may reach, per joint (n each): excite() keeps the trajectory's bounds over all
/// t within them (and so its extremes at the samples).
struct ExcitationLimits {
  Vec q_min, q_max;  ///< Positions [rad].
  Vec dq_max;        ///< |q̇| [rad/s].
  Vec ddq_max;       ///< |q̈| [rad/s²].
  /// |τ| of the nominal inverse dynamics (ExciteOptions::nominal) at every sample [N·m]; empty:
  /// no torque limit.
  Vec tau_max;
  /// The controller's damping K_D (n × n) [N·m·s/rad]; empty: no damping limit. With it, every
  /// sample keeps λ_min(M(q_d)⁻¹ K_D) ≥ min_damping_rate (M of ExciteOptions::nominal).
  Mat damping;
  double min_damping_rate = 0.0;  ///< [1/s].
};

/// What excite() scores a trajectory by.
enum class ExciteCriterion {
  kCondition,  ///< Minimize the condition number of the column-scaled stacked regressor.
  kLogDet,     ///< Maximize (1/P) log det of the information matrix per sample (D-optimal).
};

/// "cond" | "logdet".
const char* to_string(ExciteCriterion c);

/// The arm a motion is expected to need the torque of: τ = M(q) q̈ + C(q, q̇) q̇ + g(q) + fc ∘
/// tanh(k q̇) + fv ∘ q̇, with k = ExciteOptions::tanh_slope.
struct NominalDynamics {
  std::shared_ptr<const RobotModel> model;  ///< Rigid body with its parameters (the URDF's).
  Vec fc;                                   ///< Coulomb levels (n) [N·m].
  Vec fv;                                   ///< Viscous coefficients (n) [N·m·s/rad].
};

/// How a trajectory is scored and optimized.
struct ExciteOptions {
  double duration = 60.0;      ///< The trajectory's length [s].
  double sample_time = 0.01;   ///< Spacing of the samples stacked [s].
  double tanh_slope = 100.0;   ///< k of the Coulomb column tanh(k q̇) [s/rad].
  int max_evaluations = 2000;  ///< Of the objective.
  ExciteCriterion criterion = ExciteCriterion::kCondition;  ///< What is optimized.
  /// The model the torque limit (ExcitationLimits::tau_max) is checked with; needed when
  /// tau_max is set.
  NominalDynamics nominal;
  /// Set (e.g. from a SIGINT handler): excite() throws StopRequested at the next evaluation.
  /// nullptr: never.
  const std::atomic<bool>* stop_request = nullptr;
  /// Told evaluations done / max_evaluations (at most 1) after each evaluation (may be empty).
  std::function<void(double fraction)> progress;
};

/// The extremes of a trajectory over [0, duration] at the samples (n each): the same four
/// per-joint values as its bounds over all t (docs/theory.md §7.1).
using TrajectoryExtremes = TrajectoryBounds;

/// The number of samples scored, t_k = k · sample_time over [0, duration]. Throws
/// std::invalid_argument unless both are > 0 and there are at most 1e7 samples.
long excite_sample_count(const ExciteOptions& options);

/// Condition number of the stacked [Y(q_d, q̇_d, q̈_d) | tanh(k q̇_d) | q̇_d] (the rigid-body
/// regressor (11) and the friction columns), each column scaled to unit norm — the matrix
/// identification stacks, up to the filter, if the arm tracked q_d exactly.
double excitation_condition_number(const RobotModel& model, const Trajectory& trajectory,
                                   const ExciteOptions& options);

/// Both criteria of one trajectory: the condition number above and the log determinant,
/// (1/P) log det(Σ_k A_kᵀ A_k / K) with A_k the unscaled rows of sample k (P columns, K samples),
/// the mean log eigenvalue of the information matrix per sample (−inf when singular). Changing
/// the units of a parameter shifts it by a constant: its maximizer does not depend on them.
struct ExcitationScores {
  double condition = 0.0;  ///< Condition number (column-scaled); +inf when rank deficient.
  double logdet = 0.0;     ///< (1/P) log det of the information matrix per sample.
};
ExcitationScores excitation_scores(const RobotModel& model, const Trajectory& trajectory,
                                   const ExciteOptions& options);

/// The nominal dynamics' torque τ at `x` (n) [N·m]: M(q) q̈ + C(q, q̇) q̇ + g(q) + fc ∘
/// tanh(tanh_slope q̇) + fv ∘ q̇.
Vec nominal_torque(const NominalDynamics& nominal, const TrajectoryPoint& x, double tanh_slope);

/// Per joint, max over the samples of |τ_i| for the nominal dynamics (n) [N·m].
Vec excitation_torque_peaks(const NominalDynamics& nominal, const Trajectory& trajectory,
                            const ExciteOptions& options);

/// The slowest damping rate of the closed loop's velocity error along `trajectory`: the minimum
/// over the samples of λ_min(M(q_d)⁻¹ K_D) [1/s] (M of `nominal`; K_D = `damping`, n × n).
double excitation_damping_rate(const NominalDynamics& nominal, const Mat& damping,
                               const Trajectory& trajectory, const ExciteOptions& options);

/// The largest common factor s ∈ [0, 1] of all harmonic amplitudes of `p` for which the nominal
/// torque keeps `limits.tau_max` and λ_min(M⁻¹K_D) keeps `limits.min_damping_rate` at every
/// sample (each check only when set; 1 when neither is), by bisection (8 halvings after s = 1
/// fails: s within 2^-8 below the boundary found; neither is monotone in s in general, the s
/// returned always keeps the limits). Throws std::invalid_argument (naming the joint for the
/// torque) when s = 0 — the offset, start and smooth start alone — already breaks one.
double largest_dynamics_scale(const SmoothMultisineParameters& p, const ExcitationLimits& limits,
                              const ExciteOptions& options);
/// largest_dynamics_scale() with the torque limit `tau_max` alone.
double largest_torque_scale(const SmoothMultisineParameters& p, const Vec& tau_max,
                            const ExciteOptions& options);

/// The extremes of `trajectory` at the samples of `options`.
TrajectoryExtremes trajectory_extremes(const Trajectory& trajectory, const ExciteOptions& options);

/// Whether `e` (extremes at the samples, or the bounds over all t) lies within `limits` (to
/// 1e-9 relative).
bool within(const TrajectoryExtremes& e, const ExcitationLimits& limits);

/// Per joint, the largest factor s ∈ [0, 1] by which the harmonic amplitudes of `p` (multisine
/// form) can be scaled so that the trajectory's bounds over all t (docs/theory.md §7.1, the ones
/// a configuration is validated with) stay within `limits`. Throws std::invalid_argument naming
/// the joint and the limit when even s = 0 (the offset and the smooth start alone) crosses one.
Vec largest_amplitude_scales(const SmoothMultisineParameters& p, const ExcitationLimits& limits);

/// What excite() found.
struct ExciteResult {
  SmoothMultisineParameters initial, optimized;  ///< Both in the multisine form.
  double condition_initial = 0.0, condition_optimized = 0.0;
  double logdet_initial = 0.0, logdet_optimized = 0.0;      ///< excitation_scores().logdet.
  ExciteCriterion criterion = ExciteCriterion::kCondition;  ///< The one optimized.
  /// Peak nominal |τ| per joint at the samples (n each; empty without a torque limit) [N·m].
  Vec torque_peaks_initial, torque_peaks_optimized;
  /// The common amplitude factor the torque and damping limits imposed on the result (1: not
  /// active).
  double torque_scale = 1.0;
  /// excitation_damping_rate() of both (NaN without a damping limit) [1/s].
  double damping_rate_initial = std::numeric_limits<double>::quiet_NaN();
  double damping_rate_optimized = std::numeric_limits<double>::quiet_NaN();
  /// The extremes at the samples, and the bounds over all t, of both trajectories.
  TrajectoryExtremes extremes_initial, extremes_optimized;
  TrajectoryBounds bounds_initial, bounds_optimized;
  /// Whether `initial` keeps the limits; if not, the search starts from it scaled into them.
  bool initial_within_limits = true;
  int evaluations = 0;
  std::string stop_reason;  ///< NLopt's.
};

/// Whether cadapt was built with NLopt (else excite() throws std::runtime_error saying so).
bool excite_available();

/// `initial` in the multisine form: its harmonic amplitudes and phases filled, if it has none,
/// from c and the phases of (51), or (c, 0, 0) and zero phases for the single sine.
SmoothMultisineParameters as_multisine(SmoothMultisineParameters initial);

/// Optimizes options.criterion over the n × 3 amplitudes and phases of `initial` (b, d, ω
/// kept) subject to `limits`: every candidate has each joint's amplitudes scaled by
/// largest_amplitude_scales(), then all by largest_torque_scale() when limits.tau_max is set,
/// before it is scored, so the result's bounds and sampled torques keep the limits.
/// It is never worse than a start within the limits (that start is returned if nothing better
/// was found). Throws std::invalid_argument for limits of the wrong size or an empty range, and
/// when a joint's motion without its multisine (offset and smooth start) already leaves a limit.
ExciteResult excite(const RobotModel& model, const SmoothMultisineParameters& initial,
                    const ExcitationLimits& limits, const ExciteOptions& options = {});

}  // namespace cadapt
