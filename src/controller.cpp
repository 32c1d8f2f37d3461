#include "cadapt/controller.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace cadapt {

void require_spd(const Mat& m, Eigen::Index rows, const std::string& what) {
  if (m.rows() != rows || m.cols() != rows) {
    std::ostringstream msg;
    msg << what << ": expected a " << rows << "x" << rows << " matrix, found " << m.rows() << "x"
        << m.cols();
    throw std::invalid_argument(msg.str());
  }
  if (!m.allFinite()) throw std::invalid_argument(what + ": contains a non-finite value");
  const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) {
    throw std::invalid_argument(what + ": must be symmetric");
  }
  Eigen::LLT<Mat> llt(m);
  if (llt.info() != Eigen::Success) {
    throw std::invalid_argument(what + ": must be positive definite");
  }
}

namespace {
Vec or_zero(const Vec& v, Eigen::Index n) { return v.size() == 0 ? Vec::Zero(n) : v; }

void require_size(const Vec& v, Eigen::Index n, const std::string& what) {
  if (v.size() != n) {
    throw std::invalid_argument(what + ": expected " + std::to_string(n) + " values, found " +
                                std::to_string(v.size()));
  }
}
}  // namespace

CompositeAdaptiveController::CompositeAdaptiveController(std::shared_ptr<const RobotModel> model,
                                                         CompositeGains gains,
                                                         CompositeOptions options)
    : model_(std::move(model)),
      g_(std::move(gains)),
      o_(std::move(options)),
      filter_(model_, g_.lambda_f, g_.tanh_slope, o_.sample_time) {
  n_ = model_->num_joints();
  p_ = model_->num_parameters();
  // Validate gains and options (bad user input: exceptions naming the key).
  require_spd(g_.Lambda, n_, "controller.gains.Lambda");
  require_spd(g_.K_D, n_, "controller.gains.K_D");
  require_spd(g_.Gamma1, p_, "controller.gains.Gamma1");
  require_spd(g_.kappa, n_, "controller.gains.kappa");
  require_spd(g_.Gamma2, n_, "controller.gains.Gamma2");
  require_spd(g_.Gamma3, n_, "controller.gains.Gamma3");
  if (!(o_.sample_time > 0.0)) {
    throw std::invalid_argument("simulation.sample_time: must be > 0");
  }
  require_size(o_.torque_limits, n_, "robot.torque_limits");
  if (!(o_.torque_limits.array() > 0.0).all()) {
    throw std::invalid_argument("robot.torque_limits: every limit must be > 0");
  }
  o_.theta0 = or_zero(o_.theta0, p_);
  o_.fc0 = or_zero(o_.fc0, n_);
  o_.fv0 = or_zero(o_.fv0, n_);
  require_size(o_.theta0, p_, "controller.initial.theta");
  require_size(o_.fc0, n_, "controller.initial.fc");
  require_size(o_.fv0, n_, "controller.initial.fv");

  Gamma1_inv_ = g_.Gamma1.inverse();
  Gamma2_inv_ = g_.Gamma2.inverse();
  Gamma3_inv_ = g_.Gamma3.inverse();

  // Preallocate every state and workspace once.
  Y_ = kW_ = Mat::Zero(n_, p_);
  A_ = Mat::Zero(p_, p_);
  tau_prev_ = Vec::Zero(n_);
  q_tilde_ = dq_tilde_ = dq_r_ = ddq_r_ = yc_ = yv_ = tmp_n_ = tmp_n2_ = Vec::Zero(n_);
  r_p_ = rhs_p_ = lyap_p_ = lyap_p2_ = Vec::Zero(p_);
  lyap_n_ = lyap_n2_ = Vec::Zero(n_);
  llt_ = Eigen::LLT<Mat>(p_);
  diag_.s = diag_.e = Vec::Zero(n_);
  diag_.theta = o_.theta0;
  diag_.fc = o_.fc0;
  diag_.fv = o_.fv0;
}

std::string CompositeAdaptiveController::type() const {
  if (!o_.use_prediction_error) return o_.estimate_friction ? "slotine_li_friction" : "slotine_li";
  return o_.estimate_friction ? "composite_friction" : "composite";
}

void CompositeAdaptiveController::reset(double /*t0*/, const VecCRef& /*q0*/,
                                        const VecCRef& /*dq0*/) {
  filter_.reset();
  diag_.theta = o_.theta0;
  diag_.fc = o_.fc0;
  diag_.fv = o_.fv0;
  diag_.s.setZero();
  diag_.e.setZero();
  tau_prev_.setZero();
}

void CompositeAdaptiveController::update(double /*t*/, const VecCRef& q, const VecCRef& dq,
                                         const TrajectoryPoint& ref, VecRef tau) {
  const double Ts = o_.sample_time;
  const double k = g_.tanh_slope;
  Vec& theta = diag_.theta;
  Vec& fc = diag_.fc;
  Vec& fv = diag_.fv;
  Vec& s = diag_.s;

  // Tracking errors (27)–(29): q̃, s, q̇_r, q̈_r (needed first when the friction filters take q̇_r).
  q_tilde_ = q - ref.q;
  dq_tilde_ = dq - ref.dq;
  s = dq_tilde_;
  s.noalias() += g_.Lambda * q_tilde_;
  dq_r_ = ref.dq;
  dq_r_.noalias() -= g_.Lambda * q_tilde_;
  ddq_r_ = ref.ddq;
  ddq_r_.noalias() -= g_.Lambda * dq_tilde_;

  // Step 2: advance the swapping filters to t_k (W, W_C, W_v, y).
  if (o_.friction_filter_argument == FrictionFilterArgument::kMeasured) {
    filter_.update(q, dq, dq, tau_prev_);
  } else {
    filter_.update(q, dq, dq_r_, tau_prev_);
  }
  const Mat& W = filter_.W();
  // Prediction error (15): e = W θ̂ + W_C θ̂_C + W_v θ̂_v − y.
  tmp_n2_ = filter_.W_C().cwiseProduct(fc) + filter_.W_v().cwiseProduct(fv) - filter_.y();
  diag_.e = tmp_n2_;
  diag_.e.noalias() += W * theta;

  // Step 3: control law (40) with the estimated feed-forward.
  if (o_.regressor == RegressorForm::kSlotineLi) {
    model_->regressor(q, dq, dq_r_, ddq_r_, Y_);
  } else {
    model_->regressor(q, dq_r_, dq_r_, ddq_r_, Y_);
  }
  for (int i = 0; i < n_; ++i) yc_[i] = std::tanh(k * dq_r_[i]);
  yv_ = dq_r_;
  tau.noalias() = Y_ * theta;
  tau += yc_.cwiseProduct(fc) + yv_.cwiseProduct(fv);
  tau.noalias() -= g_.K_D * s;

  // Step 4: saturation; the saturated torque is what the plant receives and what y filters.
  // std::clamp keeps a NaN a NaN, so a diverged law is never hidden behind the limits.
  for (int i = 0; i < n_; ++i) tau[i] = std::clamp(tau[i], -o_.torque_limits[i], o_.torque_limits[i]);
  tau_prev_ = tau;

  // Step 5: advance the estimates by one period.
  r_p_.noalias() = Y_.transpose() * s;  // tracking term Y_SLᵀ s
  if (o_.use_prediction_error) {
    if (o_.update == UpdateMethod::kImplicit) {
      // (Γ1⁻¹ + T_s Wᵀκ W) θ̂⁺ = Γ1⁻¹ θ̂ − T_s (Y_SLᵀ s + Wᵀ κ (W_C θ̂_C + W_v θ̂_v − y)):
      // SPEC §6's (I + T_s Γ1 Wᵀ κ W) θ̂⁺ = … premultiplied by Γ1⁻¹, symmetric positive definite.
      tmp_n_.noalias() = g_.kappa * tmp_n2_;
      r_p_.noalias() += W.transpose() * tmp_n_;
      kW_.noalias() = g_.kappa * W;
      A_.noalias() = W.transpose() * kW_;
      A_ *= Ts;
      A_ += Gamma1_inv_;
      rhs_p_.noalias() = Gamma1_inv_ * theta;
      rhs_p_ -= Ts * r_p_;
      llt_.compute(A_);
      llt_.solveInPlace(rhs_p_);
      theta = rhs_p_;
    } else {
      // Forward Euler of (37): θ̂⁺ = θ̂ − T_s Γ1 (Y_SLᵀ s + Wᵀ κ e).
      tmp_n_.noalias() = g_.kappa * diag_.e;
      r_p_.noalias() += W.transpose() * tmp_n_;
      theta.noalias() -= Ts * (g_.Gamma1 * r_p_);
    }
  } else {
    theta.noalias() -= Ts * (g_.Gamma1 * r_p_);
  }
  if (o_.estimate_friction) {
    // (41)–(42), forward Euler: θ̂_C⁺ = θ̂_C − T_s Γ2 Y_C(q̇_r)ᵀ s, θ̂_v⁺ = θ̂_v − T_s Γ3 Y_v(q̇_r)ᵀ s.
    tmp_n_ = yc_.cwiseProduct(s);
    fc.noalias() -= Ts * (g_.Gamma2 * tmp_n_);
    tmp_n_ = yv_.cwiseProduct(s);
    fv.noalias() -= Ts * (g_.Gamma3 * tmp_n_);
  }
}

double CompositeAdaptiveController::lyapunov(const MatCRef& M, const VecCRef& s,
                                             const VecCRef& theta_true, const VecCRef& fc_true,
                                             const VecCRef& fv_true) const {
  // Quadratic forms evaluated in preallocated workspace (the simulation calls this every period).
  lyap_n_.noalias() = M * s;
  double v = 0.5 * s.dot(lyap_n_);
  lyap_p_ = diag_.theta - theta_true;
  lyap_p2_.noalias() = Gamma1_inv_ * lyap_p_;
  v += 0.5 * lyap_p_.dot(lyap_p2_);
  if (o_.estimate_friction) {
    lyap_n2_ = diag_.fc - fc_true;
    lyap_n_.noalias() = Gamma2_inv_ * lyap_n2_;
    v += 0.5 * lyap_n2_.dot(lyap_n_);
    lyap_n2_ = diag_.fv - fv_true;
    lyap_n_.noalias() = Gamma3_inv_ * lyap_n2_;
    v += 0.5 * lyap_n2_.dot(lyap_n_);
  }
  return v;
}

CompositeGains paper_gains() {
  CompositeGains g;
  g.Lambda = Vec::Constant(2, 3.0).asDiagonal();
  g.K_D = Eigen::Vector2d(100.0, 10.0).asDiagonal();
  g.lambda_f = 130.0;
  g.Gamma1 = Eigen::Vector4d(0.23, 0.86080155, 0.65305335, 0.3).asDiagonal();
  g.kappa = Mat::Identity(2, 2);
  g.Gamma2 = Eigen::Vector2d(48.0, 18.48).asDiagonal();
  g.Gamma3 = Eigen::Vector2d(36.0, 6.15).asDiagonal();
  g.tanh_slope = 100.0;
  return g;
}

}  // namespace cadapt
