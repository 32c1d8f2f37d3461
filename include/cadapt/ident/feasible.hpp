#pragma once
/// @file feasible.hpp
/// The physically consistent fit of `cadapt identify --feasible` (docs/theory.md §11.6): the
/// standard parameters of every body restricted to physically realizable ones — a positive-
/// definite pseudo-inertia, through the log-Cholesky parameterization of Rucker & Wensing
/// (2022) — the armatures and the friction coefficients non-negative, fitted to the same
/// weighted stack as the least-squares fit (identify.hpp) with Ipopt (exact Hessian), from the
/// least-squares fit projected onto the feasible set, and mapped back to the model's base
/// parameters θ = G π. Not real-time code.

#include <Eigen/Core>
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cadapt/ident/identify.hpp"
#include "cadapt/model/chain.hpp"
#include "cadapt/model/spatial.hpp"

namespace cadapt {

/// The pseudo-inertia J = [Σ h; hᵀ m] (4 × 4) [kg·m²] of the ten standard parameters π = (m, mx,
/// my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz) (docs/theory.md §10.1), Σ = ½ tr(Ī) 1 − Ī. A body is
/// physically realizable (a positive density) iff J ⪰ 0; J ≻ 0 for any body with volume.
Eigen::Matrix4d pseudo_inertia(const spatial::Params10& pi);
/// The inverse of pseudo_inertia: π of J (J symmetric).
spatial::Params10 standard_from_pseudo_inertia(const Eigen::Matrix4d& J);

/// The log-Cholesky coordinates φ = (α, d1, d2, d3, s12, s23, s13, t1, t2, t3) of a body:
/// J = U Uᵀ, U = e^α [e^d1 s12 s13 t1; 0 e^d2 s23 t2; 0 0 e^d3 t3; 0 0 0 1]. Every φ ∈ R¹⁰
/// gives a J ≻ 0 and every J ≻ 0 one φ (m = e^{2α}, t = the centre of mass [m]).
using LogCholesky = Eigen::Matrix<double, 10, 1>;
/// π(φ), and with `jacobian` non-null its 10 × 10 Jacobian ∂π/∂φ.
spatial::Params10 standard_from_log_cholesky(const LogCholesky& phi,
                                             Eigen::Matrix<double, 10, 10>* jacobian = nullptr);
/// φ(π) for a body whose pseudo-inertia is positive definite; throws std::invalid_argument
/// otherwise.
LogCholesky log_cholesky(const spatial::Params10& pi);
/// The nearest body (Frobenius norm of J) whose pseudo-inertia has every eigenvalue ≥ `floor`
/// (> 0): J's eigenvalues clipped at `floor`.
spatial::Params10 clip_pseudo_inertia(const spatial::Params10& pi, double floor);
/// The smallest eigenvalue of pseudo_inertia(π) [kg·m²].
double min_pseudo_inertia_eigenvalue(const spatial::Params10& pi);

/// How the model's base parameters θ follow from a chain's standard parameters: θ = G π.
struct StandardMap {
  std::shared_ptr<const ChainModel> chain;  ///< The bodies (n) and armatures; p_std = 11 n.
  Mat G;                                    ///< p × p_std.
  /// The configured robot's standard parameters (p_std): they fill what the data do not
  /// determine (the null space of G) and never change θ.
  Vec nominal;
};

/// The standard map of `robot`, a model with known parameters (the configured robot: a
/// TwoLinkArm, through its URDF form docs/theory.md §10.8, or a ChainArm, G = T). Throws
/// std::invalid_argument for another model or unknown (NaN) parameters.
StandardMap standard_map(const RobotModel& robot);

/// Settings of the feasible fit.
struct FeasibleOptions {
  /// Weight ε of the term ε ‖π − π₀‖² (bodies and armatures) that picks, among the standard
  /// parameters that fit equally well, the ones nearest the start; the data term is in units
  /// of χ² (weighted by 1/σ_i²), so ε = 1e-6 moves θ by far less than its std.
  double regularization = 1e-6;
  /// Weight w of w ‖N(π − π₀)‖², N the projector on what θ does not see (the null space of G):
  /// it keeps the unidentifiable directions at the start's (the configured robot's) values and
  /// gives the interior point curvature there; the data term does not see it.
  double null_weight = 1e-2;
  /// The start's pseudo-inertias are clipped at `clip` times their largest eigenvalue.
  double clip = 1e-3;
  /// Strict feasibility: every body's pseudo-inertia is J = U Uᵀ + μ 1 with μ = `margin` times
  /// the largest eigenvalue of the configured body's J, so its smallest eigenvalue is ≥ μ.
  double margin = 1e-6;
  int max_iterations = 3000;  ///< Ipopt's budget (a budget hit is reported, not converged).
  double tolerance = 1e-9;    ///< Ipopt's tol (its scaled KKT error).
  /// The least-squares θ̂ counts as realizable when the feasible fit's weighted cost is within
  /// this of it (χ² units: 1e-6 is a thousandth of a standard deviation).
  double realizable_chi2 = 1e-6;
  /// Set (e.g. from a SIGINT handler): feasible_fit throws StopRequested at the next
  /// iteration. nullptr: never.
  const std::atomic<bool>* stop_request = nullptr;
  /// Called after each iteration with an estimate of the fraction done in [0, 1] (the KKT
  /// error's decade between the start's and the tolerance). Empty: none.
  std::function<void(double fraction)> progress;
};

/// What feasible_fit found: the feasible values in the layout of IdentificationResult::x.
struct FeasibleResult {
  Vec x;  ///< θ (p), Coulomb (n or 2n), viscous (n), feasible; torque offsets (n) if fitted.
  Vec theta, fc, fv;    ///< As in IdentificationResult (fc: the means when asymmetric).
  Vec fc_pos, fc_neg;   ///< Asymmetric only.
  Vec tau_offset;       ///< Torque offsets (n, free), with IdentifyOptions::torque_offsets.
  Vec standard;         ///< The feasible standard parameters π (p_std): θ = G π.
  Vec min_eigenvalue;   ///< Per body, the smallest eigenvalue of its pseudo-inertia [kg·m²].
  Vec residual_rms;     ///< RMS of y − ŷ per joint [N·m].
  Vec ls_residual_rms;  ///< The same for the least-squares fit (from the same factors).
  /// The least-squares θ̂ as the standard parameters nearest the feasible ones:
  /// π_f + G⁺(θ̂ − G π_f) (equal to π_f when the feasible fit reached θ̂).
  Vec ls_standard;
  Vec ls_min_eigenvalue;  ///< Per body, of ls_standard [kg·m²].
  /// Whether ls_standard is realizable (every pseudo-inertia ≻ 0, armatures and friction ≥ 0),
  /// or the feasible fit reached θ̂ (chi2_increase ≤ realizable_chi2; ls_standard is then π_f).
  bool ls_feasible = false;
  /// What makes the least-squares fit infeasible, one line each: "body link2: min eigenvalue
  /// -0.00139 kg m^2", "fv2 = -0.013 < 0", "armature of joint2 = -0.01 < 0".
  std::vector<std::string> ls_violations;
  double chi2_increase = 0.0;  ///< Weighted cost of the feasible fit minus the LS fit's (≥ 0).
  int evaluations = 0;         ///< Objective evaluations.
  int iterations = 0;          ///< Ipopt's iterations.
  /// Ipopt's stop reason: converged ("optimal solution found", or "solved to the acceptable
  /// level"), or what stopped it ("iteration budget used", …; then `converged` is false).
  std::string stop_reason;
  bool converged = false;
  /// Per body, the strict-feasibility margin μ_b [kg m²] (min_eigenvalue ≥ μ_b).
  Vec margin;
  double relative_margin = 0.0;     ///< FeasibleOptions::margin.
  std::vector<std::string> bodies;  ///< Link names (n).
};

/// Whether cadapt was built with Ipopt (else feasible_fit throws std::runtime_error saying so).
bool feasible_available();

/// The feasible fit of the stack `ls` was fitted to (its joint_factors and joint_sigma weights),
/// starting from `ls` completed by `map.nominal` (π₀ = π_nom + G⁺(θ̂ − G π_nom)) and projected
/// (the pseudo-inertias that are not positive definite clipped, armatures and friction at ≥ 0).
/// Throws std::invalid_argument if `map` is for another number of base parameters or joints.
FeasibleResult feasible_fit(const IdentificationResult& ls, const StandardMap& map,
                            const FeasibleOptions& options = {});

}  // namespace cadapt
