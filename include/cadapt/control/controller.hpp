#pragma once
/// @file controller.hpp
/// Joint-space tracking controllers. The lifecycle follows ros2_control: construct (configure:
/// read gains, allocate) → `reset` (activate at a state) → `update` once per period (real-time
/// safe) → destroy.

#include <limits>
#include <memory>
#include <string>

#include "cadapt/control/swapping_filter.hpp"
#include "cadapt/control/trajectory.hpp"
#include "cadapt/model/robot_model.hpp"

namespace cadapt {

namespace detail {
struct CompositeStepWorkspace;
struct LawWorkspace;
}  // namespace detail

/// Signals a controller exposes for logging, each sized at construction; a signal that does not
/// apply to a controller type is left empty (size 0).
struct ControllerDiagnostics {
  Vec s;      ///< Sliding variable s = q̃̇ + Λ q̃ (n) [rad/s].
  Vec e;      ///< Prediction (identification) error e (15) (n) [N·m].
  Vec theta;  ///< Inertial parameter estimates θ̂ (p).
  Vec fc;     ///< Coulomb-like friction estimates θ̂_C (n) [N·m].
  Vec fv;     ///< Viscous friction estimates θ̂_v (n) [N·m·s/rad].
};

/// A joint-space tracking controller for n joints, run once per sample period.
class Controller {
 public:
  virtual ~Controller() = default;
  /// Number of joints n.
  virtual int num_joints() const = 0;
  /// Type name as in the configuration (`controller.type`).
  virtual std::string type() const = 0;
  /// Activates the controller at time t0 [s] and measured state (q0, q̇0); resets all internal
  /// states and estimates to their configured initial values. Not real-time safe.
  virtual void reset(double t0, const VecCRef& q0, const VecCRef& dq0) = 0;
  /// One control period at time t [s]: measured positions q (n) [rad] and velocities dq (n)
  /// [rad/s], desired motion `ref`; writes the torque command (n) [N·m], already saturated to the
  /// actuator limits. Real-time safe: no allocation, no locks, no I/O.
  virtual void update(double t, const VecCRef& q, const VecCRef& dq, const TrajectoryPoint& ref,
                      VecRef tau) = 0;
  /// Internal signals after the last `update`.
  const ControllerDiagnostics& diagnostics() const { return diag_; }

  // Optional capabilities, for monitors and logs (a controller without one returns null/NaN).

  /// The swapping filter of the last update (W, W_C, W_v, y), or null.
  virtual const SwappingFilter* swapping_filter() const { return nullptr; }
  /// The slope Λ (n×n) of the sliding variable s = q̃̇ + Λ q̃, or null.
  virtual const Mat* sliding_gain() const { return nullptr; }
  /// Whether `lyapunov` is defined for this controller.
  virtual bool has_lyapunov() const { return false; }
  /// Lyapunov function (43) of the current estimates against the given truth (see
  /// CompositeAdaptiveController::lyapunov), or NaN where the controller has none.
  virtual double lyapunov(const MatCRef& /*M*/, const VecCRef& /*s*/, const VecCRef& /*theta_true*/,
                          const VecCRef& /*fc_true*/, const VecCRef& /*fv_true*/) const {
    return std::numeric_limits<double>::quiet_NaN();
  }

 protected:
  ControllerDiagnostics diag_;
};

/// How the composite update law (37) is discretized (docs/theory.md §6.1 step 5, §6.5).
enum class UpdateMethod {
  kImplicit,  ///< Backward Euler on the prediction term, forward Euler on the rest (default).
  kEuler,     ///< Plain forward Euler.
};

/// The adaptation law of θ̂ (docs/theory.md §6.8): the gain of the composite update.
enum class AdaptationLaw {
  kGradient,      ///< Constant gain Γ1: the paper's law (37) (default).
  kLeastSquares,  ///< Time-varying gain P, Ṗ = λ(t) P − P Wᵀ κ W P, bounded-gain forgetting.
  kMemory,        ///< Γ1 and a forgetting memory of Wᵀ κ W (composite learning).
};

/// Which regressor multiplies θ̂ in the control law (docs/theory.md §3.1).
enum class RegressorForm {
  kSlotineLi,  ///< Y_SL(q, q̇, q̇_r, q̈_r): the form the Lyapunov proof needs (default).
  kPaper,      ///< Y_SL(q, q̇_r, q̇_r, q̈_r): the paper's literal (34)–(35).
};

/// Velocity fed to the friction swapping filters W_C, W_v (docs/theory.md §4).
enum class FrictionFilterArgument {
  kMeasured,   ///< The measured q̇ (default; makes the swapping identity exact).
  kReference,  ///< The reference velocity q̇_r, as the paper writes it.
};

/// Gains of the composite adaptive controller (docs/theory.md §5.1, §5.7).
struct CompositeGains {
  Mat Lambda;  ///< Λ (n×n) SPD [1/s]: sliding-surface slope.
  Mat K_D;     ///< K_D (n×n) SPD [N·m·s/rad]: damping on s.
  Mat Gamma1;  ///< Γ1 (p×p) SPD: adaptation gain of θ̂.
  Mat kappa;   ///< κ (n×n) SPD [1/(N·m)²·...]: weight of the prediction error in (37).
  Mat Gamma2;  ///< Γ2 (n×n) SPD: adaptation gain of θ̂_C.
  Mat Gamma3;  ///< Γ3 (n×n) SPD: adaptation gain of θ̂_v.
  double lambda_f = 130.0;    ///< Swapping filter bandwidth λ_f [rad/s], > 0.
  double tanh_slope = 100.0;  ///< Slope k of the controller's tanh(k x) [s/rad], > 0.
};

/// Options of the composite adaptive controller.
struct CompositeOptions {
  UpdateMethod update = UpdateMethod::kImplicit;        ///< Discretization of (37).
  RegressorForm regressor = RegressorForm::kSlotineLi;  ///< Regressor of the control law.
  FrictionFilterArgument friction_filter_argument = FrictionFilterArgument::kMeasured;
  bool use_prediction_error = true;  ///< Composite term Wᵀ κ e in (37); false = Slotine–Li (κ=0).
  bool estimate_friction = true;  ///< Run the estimators (41)–(42); false freezes θ̂_C, θ̂_v.
  /// Composite friction terms (docs/theory.md §5.3 option): θ̂̇_C = −Γ2 (Y_Cᵀ s + W_Cᵀ κ e), likewise
  /// θ̂_v, forward Euler. Off by default; when on, `update` takes the generic path.
  bool composite_friction_terms = false;
  double sample_time = 1e-3;  ///< Control period T_s [s], > 0.
  Vec torque_limits;          ///< Actuator limits (n) [N·m], > 0.
  /// Dead zone on s in the adaptation laws (docs/theory.md §5.3 option), width δ ≥ 0 [rad/s]: the
  /// tracking terms Y_SLᵀ s, Y_Cᵀ s, Y_vᵀ s use s_Δ,i = s_i − δ sat(s_i/δ) (zero while |s_i| ≤ δ);
  /// the control law and the prediction-error term are unchanged. 0 (default) = off; when on,
  /// `update` takes the generic path.
  double dead_zone = 0.0;
  /// The adaptation law of θ̂ (docs/theory.md §6.8); least_squares and memory need the
  /// prediction error (use_prediction_error) and the implicit update.
  AdaptationLaw adaptation = AdaptationLaw::kGradient;
  /// least_squares: forgetting rate λ0 ≥ 0 [1/s] of λ(t) = λ0 max(0, 1 − tr(Γ1⁻¹ P) / (p k0)).
  double ls_forgetting = 0.02;
  /// least_squares: the gain bound k0 > 0: forgetting stops once tr(Γ1⁻¹ P) / p reaches k0.
  double ls_gain_bound = 1000.0;
  /// least_squares: P(0) = ls_initial_gain · Γ1 (> 0).
  double ls_initial_gain = 10.0;
  /// least_squares: the weight c > 0 of the prediction error in the law, c κ (docs/theory.md §6.8).
  double ls_prediction_weight = 1000.0;
  /// memory: forgetting rate σ > 0 [1/s] of the regressor memory (its time constant 1/σ).
  double memory_forgetting = 0.05;
  /// memory: weight w ≥ 0 of the memory's prediction error beside Wᵀ κ e.
  double memory_weight = 1000.0;
  bool project = false;      ///< Box projection of every estimate after each update.
  Vec theta_min, theta_max;  ///< Projection box of θ̂ (p), used when `project`.
  Vec fc_min, fc_max;        ///< Projection box of θ̂_C (n) [N·m].
  Vec fv_min, fv_max;        ///< Projection box of θ̂_v (n) [N·m·s/rad].
  Vec theta0;                ///< Initial θ̂ (p).
  Vec fc0;                   ///< Initial θ̂_C (n) [N·m].
  Vec fv0;                   ///< Initial θ̂_v (n) [N·m·s/rad].
};

/// The paper's scheme (docs/theory.md §4–§6): Slotine–Li control law with estimated feed-forward
/// (40), composite update of θ̂ from tracking and prediction errors (37) with the swapping filter
/// (12)–(15), and two independent friction estimators (41)–(42). Executes the step order of
/// docs/theory.md §6.1 in `update`.
///
/// The law is written once, as a template over the sizes: for 2 joints and 4 parameters (the
/// two-link arm) it is instantiated with fixed-size Eigen arithmetic, for any other arm with
/// run-time sizes. The model is asked for Y_SL, Y_p and Y_h in one call per period.
class CompositeAdaptiveController final : public Controller {
 public:
  /// Throws std::invalid_argument naming the offending gain or option on size mismatches,
  /// non-positive scalars or gain matrices that are not symmetric positive definite.
  CompositeAdaptiveController(std::shared_ptr<const RobotModel> model, CompositeGains gains,
                              CompositeOptions options);
  ~CompositeAdaptiveController() override;

  int num_joints() const override { return n_; }
  std::string type() const override;
  void reset(double t0, const VecCRef& q0, const VecCRef& dq0) override;
  void update(double t, const VecCRef& q, const VecCRef& dq, const TrajectoryPoint& ref,
              VecRef tau) override;

  /// Lyapunov function (43), V = ½ sᵀ M s + ½ θ̃ᵀ Γ1⁻¹ θ̃ + ½ θ̃_Cᵀ Γ2⁻¹ θ̃_C + ½ θ̃_vᵀ Γ3⁻¹ θ̃_v,
  /// evaluated with the current estimates against the given truth: M (n×n) the true inertia at
  /// the true state, s (n) the true sliding variable, and the true parameters. A simulation
  /// diagnostic; allocation-free (uses the controller's own workspace, so not thread-safe).
  double lyapunov(const MatCRef& M, const VecCRef& s, const VecCRef& theta_true,
                  const VecCRef& fc_true, const VecCRef& fv_true) const override;
  /// The gradient and memory laws: V with Γ1; least_squares has no V with a constant gain.
  bool has_lyapunov() const override { return o_.adaptation != AdaptationLaw::kLeastSquares; }
  const SwappingFilter* swapping_filter() const override { return &filter_; }
  const Mat* sliding_gain() const override { return &g_.Lambda; }

  /// The swapping filter (W, W_C, W_v, y of the last update).
  const SwappingFilter& filter() const { return filter_; }
  /// Filtered regressor W (n×p) of the last update (shorthand for filter().W()).
  const Mat& W() const { return filter_.W(); }
  /// The gains.
  const CompositeGains& gains() const { return g_; }
  /// The options.
  const CompositeOptions& options() const { return o_; }

  /// least_squares: the gain P (p×p, symmetric positive definite) after the last update; empty
  /// for the other laws.
  const Mat& gain() const { return P_; }
  /// least_squares: periods whose P update was refused because it would have lost positive
  /// definiteness in floating point (P kept; docs/theory.md §6.8). 0 in every run measured.
  long gain_updates_refused() const { return gain_refused_; }
  /// memory: the memory M = σ ∫ e^{−σ(t−τ)} Wᵀ κ W dτ (p×p) after the last update; empty for the
  /// other laws.
  const Mat& memory() const { return M_; }

  /// Test hook: the same controller with the run-time-size instantiation of the law whatever
  /// the sizes (the oracle of the fixed-size one).
  void use_dynamic_sizes();
  /// Test hook: the implicit update by the p×p Cholesky factorization even where the Woodbury
  /// form would be used (more than 2n parameters).
  void use_cholesky_update();

 private:
  std::shared_ptr<const RobotModel> model_;
  std::unique_ptr<ModelData> data_;
  CompositeGains g_;
  CompositeOptions o_;
  SwappingFilter filter_;
  int n_ = 0, p_ = 0;
  Mat Gamma1_inv_, Gamma2_inv_, Gamma3_inv_;
  Vec tau_prev_;  // torque applied over the last period (after saturation)
  // Workspace.
  Mat Y_, Yp_, Yh_;
  Vec q_tilde_, dq_tilde_, dq_r_, ddq_r_, yc_, tmp_n_, tmp_n2_, s_dz_, r_p_;
  std::unique_ptr<detail::CompositeStepWorkspace> step_;
  // least_squares: the gain P, its workspace; memory: M, M_C, M_v, m_y (docs/theory.md §6.8).
  Mat P_, M_, M_C_, M_v_;
  // least_squares: κ of the law (c_κ κ), the friction cross terms C_C, C_v (p×n) and the friction
  // estimates of the last update (docs/theory.md §6.8).
  Mat ls_kappa_, C_C_, C_v_;
  Vec fc_last_, fv_last_;
  Vec m_y_;
  long gain_refused_ = 0;
  bool gamma1_diagonal_ = true;
  std::unique_ptr<detail::LawWorkspace> law_;
  mutable Vec lyap_n_, lyap_n2_, lyap_p_, lyap_p2_;  // workspace of lyapunov()
  // The law instantiated for the sizes (see update_sized).
  using UpdateFn = void (CompositeAdaptiveController::*)(const VecCRef&, const VecCRef&,
                                                         const TrajectoryPoint&, VecRef);
  UpdateFn update_fn_ = nullptr;
  template <int N, int P>
  void update_sized(const VecCRef& q, const VecCRef& dq, const TrajectoryPoint& ref, VecRef tau);
  template <int N, int P>
  void predict(const VecCRef& q, const VecCRef& dq, const TrajectoryPoint& ref);
  template <int N, int P>
  void control_law(VecRef tau);
  template <int N, int P>
  void adapt();
  template <int N, int P>
  void least_squares_step();
  template <int N, int P>
  void memory_step();
};

/// docs/theory.md §5.7 gains for the two-link twin: Λ = diag(3, 3), K_D = diag(100, 10), λ_f = 130,
/// Γ1 = diag(0.23, 0.86080155, 0.65305335, 0.3), κ = I, Γ2 = diag(48, 18.48),
/// Γ3 = diag(36, 6.15), k = 100.
CompositeGains paper_gains();

/// Throws std::invalid_argument("<what>: ...") unless `m` is `rows`×`rows`, symmetric and
/// positive definite.
void require_spd(const Mat& m, Eigen::Index rows, const std::string& what);

}  // namespace cadapt
