#include "cadapt/swapping_filter.hpp"

#include <cmath>
#include <stdexcept>

namespace cadapt {

SwappingFilter::SwappingFilter(std::shared_ptr<const RobotModel> model, double lambda_f,
                               double tanh_slope, double sample_time)
    : model_(std::move(model)), lambda_f_(lambda_f), k_(tanh_slope), Ts_(sample_time) {
  if (!(lambda_f_ > 0.0) || !std::isfinite(lambda_f_)) {
    throw std::invalid_argument("controller.gains.lambda_f: must be a finite number > 0");
  }
  if (!(k_ > 0.0) || !std::isfinite(k_)) {
    throw std::invalid_argument("controller.tanh_slope: must be a finite number > 0");
  }
  if (!(Ts_ > 0.0)) throw std::invalid_argument("simulation.sample_time: must be > 0");
  const int n = model_->num_joints();
  const int p = model_->num_parameters();
  const double lt = lambda_f_ * Ts_;
  a_ = std::exp(-lt);
  b_ = 1.0 - (1.0 - a_) / lt;
  Yp_ = Yh_ = uZ_ = uZ_prev_ = Z_ = W_ = Mat::Zero(n, p);
  uC_ = uC_prev_ = uV_prev_ = WC_ = Wv_ = y_ = Vec::Zero(n);
}

void SwappingFilter::update(const VecCRef& q, const VecCRef& dq, const VecCRef& x,
                            const VecCRef& tau_prev) {
  // Inputs at t_k: u_Z = Y_h − λ_f Y_p, u_C = tanh(k x), u_v = x.
  model_->momentum_regressor(q, dq, Yp_);
  model_->remainder_regressor(q, dq, Yh_);
  uZ_ = Yh_ - lambda_f_ * Yp_;
  for (Eigen::Index i = 0; i < x.size(); ++i) uC_[i] = std::tanh(k_ * x[i]);
  if (first_) {
    // Z(0) = −λ_f Y_p(q0, q̇0) makes W θ* + W_C θ_C + W_v θ_v ≡ y from t = 0 for any q̇(0).
    Z_ = -lambda_f_ * Yp_;
    WC_.setZero();
    Wv_.setZero();
    y_.setZero();
    first_ = false;
  } else {
    // ẋ = λ_f (u − x) over one period: exact for the held torque,
    // x_k = a x_{k−1} + (1 − a) u_{k−1} + b (u_k − u_{k−1}) for inputs linear between samples.
    y_ = a_ * y_ + (1.0 - a_) * tau_prev;
    Z_ = a_ * Z_ + (1.0 - a_) * uZ_prev_ + b_ * (uZ_ - uZ_prev_);
    WC_ = a_ * WC_ + (1.0 - a_) * uC_prev_ + b_ * (uC_ - uC_prev_);
    Wv_ = a_ * Wv_ + (1.0 - a_) * uV_prev_ + b_ * (x - uV_prev_);
  }
  uZ_prev_ = uZ_;
  uC_prev_ = uC_;
  uV_prev_ = x;
  W_ = lambda_f_ * Yp_ + Z_;
}

}  // namespace cadapt
