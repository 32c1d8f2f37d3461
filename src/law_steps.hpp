#pragma once
// Internal (not installed): the steps of SPEC §6 that the paper's law (controller.cpp) and the
// lumped baseline (baselines.cpp) share, written once.

#include <cmath>

#include "cadapt/controller.hpp"
#include "cadapt/robot_model.hpp"
#include "cadapt/swapping_filter.hpp"
#include "cadapt/trajectory.hpp"

namespace cadapt::detail {

/// Tracking errors (27)–(29): q̃ = q − q_d, q̃̇ = q̇ − q̇_d, s = q̃̇ + Λ q̃, q̇_r = q̇_d − Λ q̃,
/// q̈_r = q̈_d − Λ q̃̇. Outputs are preallocated; does not allocate.
inline void sliding_variables(const VecCRef& q, const VecCRef& dq, const TrajectoryPoint& ref,
                              const Mat& Lambda, Vec& q_tilde, Vec& dq_tilde, Vec& s, Vec& dq_r,
                              Vec& ddq_r) {
  q_tilde = q - ref.q;
  dq_tilde = dq - ref.dq;
  s = dq_tilde;
  s.noalias() += Lambda * q_tilde;
  dq_r = ref.dq;
  dq_r.noalias() -= Lambda * q_tilde;
  ddq_r = ref.ddq;
  ddq_r.noalias() -= Lambda * dq_tilde;
}

/// The sliding variable seen by the adaptation laws: s itself, or with a dead zone of width
/// δ > 0 (SPEC §5 option) s_Δ,i = s_i − δ sat(s_i/δ), i.e. 0 while |s_i| ≤ δ and s_i ∓ δ beyond
/// (continuous in s; Slotine and Li, Applied Nonlinear Control, §8.5). A NaN stays a NaN.
/// Returns s or `out` (preallocated to s's size); does not allocate.
inline const Vec& dead_zone(const Vec& s, double delta, Vec& out) {
  if (!(delta > 0.0)) return s;
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    out[i] = std::abs(s[i]) <= delta ? 0.0 : s[i] - std::copysign(delta, s[i]);
  }
  return out;
}

/// §6 step 2: advances the swapping filters to t_k with the torque of the last period; the
/// friction filters take the measured q̇ or q̇_r (`friction_filter_argument`).
inline void advance_filters(SwappingFilter& filter, FrictionFilterArgument argument,
                            const VecCRef& q, const VecCRef& dq, const Vec& dq_r,
                            const Vec& tau_prev) {
  if (argument == FrictionFilterArgument::kMeasured) {
    filter.update(q, dq, dq, tau_prev);
  } else {
    filter.update(q, dq, dq_r, tau_prev);
  }
}

/// The feed-forward regressor of the law (40): Y_SL(q, q̇, q̇_r, q̈_r) (`slotine_li`) or the
/// paper's literal Y(q, q̇_r, q̇_r, q̈_r) (`paper`).
inline void feedforward_regressor(const RobotModel& model, RegressorForm form, const VecCRef& q,
                                  const VecCRef& dq, const Vec& dq_r, const Vec& ddq_r, Mat& Y) {
  if (form == RegressorForm::kSlotineLi) {
    model.regressor(q, dq, dq_r, ddq_r, Y);
  } else {
    model.regressor(q, dq_r, dq_r, ddq_r, Y);
  }
}

/// §6 step 5 of a composite law on the m estimates θ, with r = Yᵀ s (the tracking term, m) on
/// entry (overwritten):
///   implicit: (Γ⁻¹ + T_s Wᵀκ W) θ⁺ = Γ⁻¹ θ − T_s (r + Wᵀ κ e_rest), e_rest = e − W θ the part
///             of the prediction error that does not depend on θ (SPEC §6, premultiplied by Γ⁻¹:
///             symmetric positive definite, solved by Cholesky);
///   euler:    θ⁺ = θ − T_s Γ (r + Wᵀ κ e).
/// Does not allocate (w sized for n, m).
inline void composite_step(UpdateMethod update, const Mat& W, const Mat& kappa, const Mat& Gamma,
                           const Mat& Gamma_inv, const Vec& e, const Vec& e_rest, double Ts,
                           Vec& r, Vec& theta, CompositeStepWorkspace& w) {
  if (update == UpdateMethod::kImplicit) {
    w.kappa_e.noalias() = kappa * e_rest;
    r.noalias() += W.transpose() * w.kappa_e;
    w.kW.noalias() = kappa * W;
    w.A.noalias() = W.transpose() * w.kW;
    w.A *= Ts;
    w.A += Gamma_inv;
    w.rhs.noalias() = Gamma_inv * theta;
    w.rhs -= Ts * r;
    w.llt.compute(w.A);
    w.llt.solveInPlace(w.rhs);
    theta = w.rhs;
  } else {
    w.kappa_e.noalias() = kappa * e;
    r.noalias() += W.transpose() * w.kappa_e;
    theta.noalias() -= Ts * (Gamma * r);
  }
}

}  // namespace cadapt::detail
