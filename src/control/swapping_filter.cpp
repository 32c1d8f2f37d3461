#include "cadapt/control/swapping_filter.hpp"

#include <cassert>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "control/fast_tanh.hpp"

namespace cadapt {

SwappingFilter::SwappingFilter(std::shared_ptr<const RobotModel> model, double lambda_f,
                               double tanh_slope, double sample_time)
    : SwappingFilter(model->num_joints(), model->num_parameters(), lambda_f, tanh_slope,
                     sample_time) {
  model_ = std::move(model);
  data_ = model_->make_data();
}

SwappingFilter::SwappingFilter(int n, int p, double lambda_f, double tanh_slope, double sample_time)
    : lambda_f_(lambda_f), k_(tanh_slope), Ts_(sample_time) {
  if (!(lambda_f_ > 0.0) || !std::isfinite(lambda_f_)) {
    throw std::invalid_argument("controller.gains.lambda_f: must be a finite number > 0");
  }
  if (!(k_ > 0.0) || !std::isfinite(k_)) {
    throw std::invalid_argument("controller.tanh_slope: must be a finite number > 0");
  }
  if (!(Ts_ > 0.0)) throw std::invalid_argument("simulation.sample_time: must be > 0");
  if (n < 1 || p < 1) throw std::invalid_argument("swapping filter: needs n >= 1 and p >= 1");
  const double lt = lambda_f_ * Ts_;
  if (!(lt >= kFilterRateMin && lt <= kFilterRateMax)) {
    std::ostringstream m;
    m.precision(4);
    m << "controller.gains.lambda_f: " << lambda_f_ << " rad/s at the sample time " << Ts_
      << " s gives lambda_f T_s = " << lt << "; the discrete filter represents " << kFilterRateMin
      << " to " << kFilterRateMax << ", lambda_f in [" << kFilterRateMin / Ts_ << ", "
      << kFilterRateMax / Ts_ << "] rad/s at this sample time";
    throw std::invalid_argument(m.str());
  }
  a_ = std::exp(-lt);
  b_ = 1.0 - (1.0 - a_) / lt;
  Yp_ = Yh_ = uZ_ = uZ_prev_ = Z_ = W_ = Mat::Zero(n, p);
  uC_ = uC_prev_ = uV_prev_ = WC_ = Wv_ = y_ = Vec::Zero(n);
}

void SwappingFilter::update(const VecCRef& q, const VecCRef& dq, const VecCRef& x,
                            const VecCRef& tau_prev) {
  if (!model_) throw std::logic_error("SwappingFilter::update needs the model constructor");
  model_->momentum_regressor(*data_, q, dq, Yp_);
  model_->remainder_regressor(*data_, q, dq, Yh_);
  advance(Yp_.data(), Yh_.data(), x, tau_prev);
}

void SwappingFilter::update_with_regressors(const MatCRef& Yp, const MatCRef& Yh, const VecCRef& x,
                                            const VecCRef& tau_prev) {
  assert(Yp.rows() == Yp_.rows() && Yp.cols() == Yp_.cols() && Yh.rows() == Yh_.rows() &&
         Yh.cols() == Yh_.cols() && "update_with_regressors: Y_p and Y_h must be n x p");
  if (Yp.outerStride() != Yp.rows() || Yh.outerStride() != Yh.rows()) {
    // Blocks of larger matrices: copy into the (already n×p) workspace.
    Yp_ = Yp;
    Yh_ = Yh;
    advance(Yp_.data(), Yh_.data(), x, tau_prev);
    return;
  }
  advance(Yp.data(), Yh.data(), x, tau_prev);
}

void SwappingFilter::advance(const double* Yp, const double* Yh, const VecCRef& x,
                             const VecCRef& tau_prev) {
  // Plain loops over the contiguous n×p and n storage: the same element-wise arithmetic as the
  // matrix expressions in the comments, without their per-expression overhead; for n = 2, p = 4
  // the trip counts are compile-time constants (unrolled, vectorized).
  auto run = [&]<int N, int NP>() {
    const Eigen::Index n = N ? N : uC_.size(), np = NP ? NP : uZ_.size();
    double* __restrict uZ = uZ_.data();
    double* __restrict uZp = uZ_prev_.data();
    double* __restrict Z = Z_.data();
    double* __restrict W = W_.data();
    double* __restrict uC = uC_.data();
    double* __restrict uCp = uC_prev_.data();
    double* __restrict uVp = uV_prev_.data();
    double* __restrict WC = WC_.data();
    double* __restrict Wv = Wv_.data();
    double* __restrict y = y_.data();
    const double* xs = x.data();
    const double* tp = tau_prev.data();
    // Inputs at t_k: u_Z = Y_h − λ_f Y_p, u_C = tanh(k x), u_v = x.
    for (Eigen::Index i = 0; i < np; ++i) uZ[i] = Yh[i] - lambda_f_ * Yp[i];
    for (Eigen::Index i = 0; i < n; ++i) uC[i] = detail::saturating_tanh(k_ * xs[i]);
    if (first_) {
      // Z(0) = −λ_f Y_p(q0, q̇0) makes W θ* + W_C θ_C + W_v θ_v ≡ y from t = 0 for any q̇(0).
      for (Eigen::Index i = 0; i < np; ++i) Z[i] = -lambda_f_ * Yp[i];
      for (Eigen::Index i = 0; i < n; ++i) WC[i] = Wv[i] = y[i] = 0.0;
      first_ = false;
    } else {
      // ẋ = λ_f (u − x) over one period: exact for the held torque,
      // x_k = a x_{k−1} + (1 − a) u_{k−1} + b (u_k − u_{k−1}) for inputs linear between samples.
      const double c = 1.0 - a_;
      for (Eigen::Index i = 0; i < n; ++i) {
        y[i] = a_ * y[i] + c * tp[i];                             // y = F[τ]
        WC[i] = a_ * WC[i] + c * uCp[i] + b_ * (uC[i] - uCp[i]);  // W_C = F[Y_C]
        Wv[i] = a_ * Wv[i] + c * uVp[i] + b_ * (xs[i] - uVp[i]);  // W_v = F[Y_v]
      }
      for (Eigen::Index i = 0; i < np; ++i) Z[i] = a_ * Z[i] + c * uZp[i] + b_ * (uZ[i] - uZp[i]);
    }
    for (Eigen::Index i = 0; i < np; ++i) uZp[i] = uZ[i];
    for (Eigen::Index i = 0; i < n; ++i) {
      uCp[i] = uC[i];
      uVp[i] = xs[i];
    }
    // W = λ_f Y_p + Z (12).
    for (Eigen::Index i = 0; i < np; ++i) W[i] = lambda_f_ * Yp[i] + Z[i];
  };
  if (uC_.size() == 2 && uZ_.size() == 8) {
    run.template operator()<2, 8>();
  } else {
    run.template operator()<0, 0>();
  }
}

}  // namespace cadapt
