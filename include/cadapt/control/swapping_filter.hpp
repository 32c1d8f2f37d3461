#pragma once
/// @file swapping_filter.hpp
/// The swapping technique (docs/theory.md §4, paper (12)–(15)): filtering the dynamics with
/// F = λ_f/(s + λ_f) removes the acceleration, giving y = F[τ] = W θ* + W_C θ_C + W_v θ_v with
///   W = λ_f Y_p(q, q̇) + Z,  Ż = λ_f (Y_h − λ_f Y_p − Z),  Z(0) = −λ_f Y_p(q(0), q̇(0)),
///   W_C = F[Y_C(x)],  W_v = F[Y_v(x)],  y = F[τ_applied].
/// Sampled at T_s: y exactly (torque zero-order held), the other inputs by first-order hold.

#include <memory>

#include "cadapt/model/robot_model.hpp"

namespace cadapt {

/// The range of λ_f T_s the discrete filter represents (docs/configuration.md, bounds). Below
/// kFilterRateMin, a = e^{−λ_f T_s} is so close to 1 that 1 − a keeps fewer than 10 of its 16
/// digits (the filter's gain and its first-order-hold term b lose their precision); above
/// kFilterRateMax, a is below one rounding unit of 1 (e^{−36} ≈ 2.3e−16): the filter forgets
/// everything within a period, and λ_f Y_p outgrows the filtered terms it must cancel against.
inline constexpr double kFilterRateMin = 1e-6;
inline constexpr double kFilterRateMax = 36.0;

/// Discrete swapping filter for an n-joint, p-parameter model. Storage sized at construction.
/// One implementation for every size: the element-wise loops run with compile-time trip counts
/// for the two-link arm (n = 2, p = 4) and with run-time ones otherwise.
class SwappingFilter {
 public:
  /// A filter fed with regressors by its caller (`update_with_regressors`): n joints,
  /// p parameters, `lambda_f` [rad/s] > 0, `tanh_slope` k [s/rad] > 0 of Y_C = diag(tanh(k x)),
  /// `sample_time` T_s [s] > 0, λ_f T_s within [kFilterRateMin, kFilterRateMax]. Throws
  /// std::invalid_argument otherwise.
  SwappingFilter(int n, int p, double lambda_f, double tanh_slope, double sample_time);
  /// A filter that evaluates Y_p, Y_h of `model` itself (`update`); as above otherwise.
  SwappingFilter(std::shared_ptr<const RobotModel> model, double lambda_f, double tanh_slope,
                 double sample_time);

  /// Forgets the past: the next `update` starts the filters (Z(0) = −λ_f Y_p, others 0).
  void reset() { first_ = true; }

  /// Advances the filters from t_{k−1} to t_k. `q`, `dq` (n): the state at t_k; `x` (n): the
  /// velocity fed to the friction regressors at t_k [rad/s]; `tau_prev` (n): the torque applied
  /// over [t_{k−1}, t_k) [N·m] (ignored on the first call). Needs the model constructor.
  /// Real-time safe.
  void update(const VecCRef& q, const VecCRef& dq, const VecCRef& x, const VecCRef& tau_prev);

  /// The same step with the regressors at t_k already evaluated by the caller: `Yp` = Y_p(q, q̇)
  /// and `Yh` = Y_h(q, q̇) (n×p), e.g. sharing the sines and cosines of q with the control law's
  /// regressor. Real-time safe.
  void update_with_regressors(const MatCRef& Yp, const MatCRef& Yh, const VecCRef& x,
                              const VecCRef& tau_prev);

  /// Filtered regressor W (n×p).
  const Mat& W() const { return W_; }
  /// Diagonal of the filtered Coulomb regressor W_C (n).
  const Vec& W_C() const { return WC_; }
  /// Diagonal of the filtered viscous regressor W_v (n).
  const Vec& W_v() const { return Wv_; }
  /// Filtered applied torque y (n) [N·m].
  const Vec& y() const { return y_; }
  /// Filter pole a = exp(−λ_f T_s).
  double pole() const { return a_; }

 private:
  std::shared_ptr<const RobotModel> model_;  // null: regressors come from the caller
  std::unique_ptr<ModelData> data_;
  double lambda_f_, k_, Ts_;
  double a_, b_;  // a = exp(−λ_f T_s), b = 1 − (1 − a)/(λ_f T_s) (first-order-hold weight)
  bool first_ = true;
  // The filters, from Y_p and Y_h (n×p, contiguous column-major).
  void advance(const double* Yp, const double* Yh, const VecCRef& x, const VecCRef& tau_prev);
  Mat Yp_, Yh_, uZ_, uZ_prev_, Z_, W_;
  Vec uC_, uC_prev_, uV_prev_, WC_, Wv_, y_;
};

}  // namespace cadapt
