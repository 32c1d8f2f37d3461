#include "cadapt/controller.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "cadapt/two_link_arm.hpp"
#include "fast_tanh.hpp"
#include "law_steps.hpp"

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
  if (!(o_.dead_zone >= 0.0)) {
    throw std::invalid_argument("controller.dead_zone: expected a number >= 0, found " +
                                std::to_string(o_.dead_zone));
  }
  if (o_.project) {
    require_size(o_.theta_min, p_, "controller.projection.theta_min");
    require_size(o_.theta_max, p_, "controller.projection.theta_max");
    require_size(o_.fc_min, n_, "controller.projection.fc_min");
    require_size(o_.fc_max, n_, "controller.projection.fc_max");
    require_size(o_.fv_min, n_, "controller.projection.fv_min");
    require_size(o_.fv_max, n_, "controller.projection.fv_max");
  }
  require_size(o_.theta0, p_, "controller.initial.theta");
  require_size(o_.fc0, n_, "controller.initial.fc");
  require_size(o_.fv0, n_, "controller.initial.fv");

  Gamma1_inv_ = g_.Gamma1.inverse();
  Gamma2_inv_ = g_.Gamma2.inverse();
  Gamma3_inv_ = g_.Gamma3.inverse();

  // Preallocate every state and workspace once.
  Y_ = Mat::Zero(n_, p_);
  step_.resize(n_, p_);
  tau_prev_ = Vec::Zero(n_);
  q_tilde_ = dq_tilde_ = dq_r_ = ddq_r_ = yc_ = yv_ = tmp_n_ = tmp_n2_ = s_dz_ = Vec::Zero(n_);
  r_p_ = lyap_p_ = lyap_p2_ = Vec::Zero(p_);
  lyap_n_ = lyap_n2_ = Vec::Zero(n_);
  diag_.s = diag_.e = Vec::Zero(n_);
  diag_.theta = o_.theta0;
  diag_.fc = o_.fc0;
  diag_.fv = o_.fv0;
  two_link_ = dynamic_cast<const TwoLinkArm*>(model_.get());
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
  if (two_link_ && !o_.composite_friction_terms && !(o_.dead_zone > 0.0)) {
    update_two_link(q, dq, ref, tau);
    if (o_.project) project_estimates();
    return;
  }
  const double Ts = o_.sample_time;
  const double k = g_.tanh_slope;
  Vec& theta = diag_.theta;
  Vec& fc = diag_.fc;
  Vec& fv = diag_.fv;
  Vec& s = diag_.s;

  // Tracking errors (27)–(29): q̃, s, q̇_r, q̈_r (needed first when the friction filters take q̇_r).
  detail::sliding_variables(q, dq, ref, g_.Lambda, q_tilde_, dq_tilde_, s, dq_r_, ddq_r_);

  // Step 2: advance the swapping filters to t_k (W, W_C, W_v, y).
  detail::advance_filters(filter_, o_.friction_filter_argument, q, dq, dq_r_, tau_prev_);
  const Mat& W = filter_.W();
  // Prediction error (15): e = W θ̂ + W_C θ̂_C + W_v θ̂_v − y.
  tmp_n2_ = filter_.W_C().cwiseProduct(fc) + filter_.W_v().cwiseProduct(fv) - filter_.y();
  diag_.e = tmp_n2_;
  diag_.e.noalias() += W * theta;

  // Step 3: control law (40) with the estimated feed-forward.
  detail::feedforward_regressor(*model_, o_.regressor, q, dq, dq_r_, ddq_r_, Y_);
  for (int i = 0; i < n_; ++i) yc_[i] = detail::saturating_tanh(k * dq_r_[i]);
  yv_ = dq_r_;
  tau.noalias() = Y_ * theta;
  tau += yc_.cwiseProduct(fc) + yv_.cwiseProduct(fv);
  tau.noalias() -= g_.K_D * s;

  // Step 4: saturation; the saturated torque is what the plant receives and what y filters.
  // std::clamp keeps a NaN a NaN, so a diverged law is never hidden behind the limits.
  for (int i = 0; i < n_; ++i) tau[i] = std::clamp(tau[i], -o_.torque_limits[i], o_.torque_limits[i]);
  tau_prev_ = tau;

  // Step 5: advance the estimates by one period; the tracking terms see s, or s_Δ with a dead zone.
  const Vec& s_a = detail::dead_zone(s, o_.dead_zone, s_dz_);
  r_p_.noalias() = Y_.transpose() * s_a;  // tracking term Y_SLᵀ s
  if (o_.use_prediction_error) {
    // (37): implicit (Γ1⁻¹ + T_s Wᵀκ W) θ̂⁺ = Γ1⁻¹ θ̂ − T_s (Y_SLᵀ s + Wᵀ κ (W_C θ̂_C + W_v θ̂_v − y)),
    // or forward Euler θ̂⁺ = θ̂ − T_s Γ1 (Y_SLᵀ s + Wᵀ κ e).
    detail::composite_step(o_.update, W, g_.kappa, g_.Gamma1, Gamma1_inv_, diag_.e, tmp_n2_, Ts,
                           r_p_, theta, step_);
  } else {
    theta.noalias() -= Ts * (g_.Gamma1 * r_p_);
  }
  if (o_.estimate_friction) {
    // (41)–(42), forward Euler: θ̂_C⁺ = θ̂_C − T_s Γ2 Y_C(q̇_r)ᵀ s, θ̂_v⁺ = θ̂_v − T_s Γ3 Y_v(q̇_r)ᵀ s.
    // With the composite friction terms: + W_Cᵀ κ e, + W_vᵀ κ e (e of period k).
    if (o_.composite_friction_terms) tmp_n2_.noalias() = g_.kappa * diag_.e;
    tmp_n_ = yc_.cwiseProduct(s_a);
    if (o_.composite_friction_terms) tmp_n_ += filter_.W_C().cwiseProduct(tmp_n2_);
    fc.noalias() -= Ts * (g_.Gamma2 * tmp_n_);
    tmp_n_ = yv_.cwiseProduct(s_a);
    if (o_.composite_friction_terms) tmp_n_ += filter_.W_v().cwiseProduct(tmp_n2_);
    fv.noalias() -= Ts * (g_.Gamma3 * tmp_n_);
  }
  if (o_.project) project_estimates();
}

void CompositeAdaptiveController::project_estimates() {
  // Box projection (SPEC §5 option): each estimate is clipped to its configured interval.
  diag_.theta = diag_.theta.cwiseMax(o_.theta_min).cwiseMin(o_.theta_max);
  diag_.fc = diag_.fc.cwiseMax(o_.fc_min).cwiseMin(o_.fc_max);
  diag_.fv = diag_.fv.cwiseMax(o_.fv_min).cwiseMin(o_.fv_max);
}

// The two-link fast path: `update` above on scalars and fixed-size arrays, each sum formed in
// the order Eigen's dynamic-size kernels form it (products left to right over the inner index,
// y += A x as y + (A x)), so that the results are bit-identical to the generic path.
void CompositeAdaptiveController::update_two_link(const VecCRef& q, const VecCRef& dq,
                                                  const TrajectoryPoint& ref, VecRef tau) {
  const double Ts = o_.sample_time;
  const double k = g_.tanh_slope;
  const Mat& L = g_.Lambda;
  double* theta = diag_.theta.data();
  double* fc = diag_.fc.data();
  double* fv = diag_.fv.data();
  double* s = diag_.s.data();
  double* e = diag_.e.data();

  // Tracking errors (27)–(29): q̃ = q − q_d, s = q̃̇ + Λ q̃, q̇_r = q̇_d − Λ q̃, q̈_r = q̈_d − Λ q̃̇.
  const double qm[2] = {q[0], q[1]}, dqm[2] = {dq[0], dq[1]};
  double qt[2], dqt[2], dq_r[2], ddq_r[2];
  for (int i = 0; i < 2; ++i) {
    qt[i] = qm[i] - ref.q[i];
    dqt[i] = dqm[i] - ref.dq[i];
  }
  for (int i = 0; i < 2; ++i) {
    const double Lqt = L(i, 0) * qt[0] + L(i, 1) * qt[1];
    s[i] = dqt[i] + Lqt;
    dq_r[i] = ref.dq[i] - Lqt;
    ddq_r[i] = ref.ddq[i] - (L(i, 0) * dqt[0] + L(i, 1) * dqt[1]);
  }

  // Step 2: the swapping filters with Y_p, Y_h from the one evaluation of the trig of q.
  const TwoLinkTrig tr = TwoLinkArm::trig(qm[0], qm[1]);
  TwoLinkRegressor Y, Yp, Yh;
  two_link_->momentum_regressor(tr, dqm, Yp);
  two_link_->remainder_regressor(tr, dqm, Yh);
  if (o_.friction_filter_argument == FrictionFilterArgument::kMeasured) {
    filter_.update_with_regressors(Yp, Yh, dq, tau_prev_);
  } else {
    filter_.update_with_regressors(Yp, Yh, Eigen::Map<const Eigen::Vector2d>(dq_r), tau_prev_);
  }
  const Mat& W = filter_.W();
  const Vec& WC = filter_.W_C();
  const Vec& Wv = filter_.W_v();
  const Vec& y = filter_.y();
  // Prediction error (15): e = W θ̂ + W_C θ̂_C + W_v θ̂_v − y.
  double ew[2];  // W_C θ̂_C + W_v θ̂_v − y
  for (int i = 0; i < 2; ++i) {
    ew[i] = (WC[i] * fc[i] + Wv[i] * fv[i]) - y[i];
    e[i] = ew[i] +
           (((W(i, 0) * theta[0] + W(i, 1) * theta[1]) + W(i, 2) * theta[2]) + W(i, 3) * theta[3]);
  }

  // Step 3's regressor, Y_SL(q, q̇, q̇_r, q̈_r) or the paper's Y_SL(q, q̇_r, q̇_r, q̈_r).
  if (o_.regressor == RegressorForm::kSlotineLi) {
    two_link_->regressor(tr, dqm, dq_r, ddq_r, Y);
  } else {
    two_link_->regressor(tr, dq_r, dq_r, ddq_r, Y);
  }

  // Step 5 is started before the torque (it only reads the estimates of period k): the
  // right-hand side r = Y_SLᵀ s + Wᵀ κ (…) and, for the implicit update, the Cholesky factor of
  // Γ1⁻¹ + T_s Wᵀ κ W with the forward substitution done column by column as the factor
  // appears, so that this chain of square roots and divisions overlaps the control law's work.
  const Mat& kap = g_.kappa;
  const Mat& Gi = Gamma1_inv_;
  const bool implicit = o_.use_prediction_error && o_.update == UpdateMethod::kImplicit;
  double r[4];
  for (int j = 0; j < 4; ++j) r[j] = Y(0, j) * s[0] + Y(1, j) * s[1];
  if (o_.use_prediction_error) {
    // Implicit: Wᵀ κ (W_C θ̂_C + W_v θ̂_v − y); forward Euler: Wᵀ κ e.
    const double* err = implicit ? ew : e;
    const double t0 = kap(0, 0) * err[0] + kap(0, 1) * err[1];
    const double t1 = kap(1, 0) * err[0] + kap(1, 1) * err[1];
    for (int j = 0; j < 4; ++j) r[j] = r[j] + (W(0, j) * t0 + W(1, j) * t1);
  }
  double F[4][4] = {}, b[4] = {};
  if (implicit) {
    // (Γ1⁻¹ + T_s Wᵀκ W) θ̂⁺ = Γ1⁻¹ θ̂ − T_s (Y_SLᵀ s + Wᵀ κ (W_C θ̂_C + W_v θ̂_v − y)) = b.
    double kW[2][4], A[4][4];
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 4; ++j) kW[i][j] = kap(i, 0) * W(0, j) + kap(i, 1) * W(1, j);
    }
#pragma GCC unroll 4  // fully: the small loops below then unroll too, and F, b stay in registers
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j <= i; ++j) {  // the lower triangle is all the factorization reads
        A[i][j] = (W(0, i) * kW[0][j] + W(1, i) * kW[1][j]) * Ts + Gi(i, j);
      }
      b[i] = (((Gi(i, 0) * theta[0] + Gi(i, 1) * theta[1]) + Gi(i, 2) * theta[2]) +
              Gi(i, 3) * theta[3]) -
             Ts * r[i];
    }
    // A = F Fᵀ column by column; after column c, step c of F z = b.
#pragma GCC unroll 4  // fully: the small loops below then unroll too, and F, b stay in registers
    for (int c = 0; c < 4; ++c) {
      double x = A[c][c];
      if (c > 0) {
        double sq = F[c][0] * F[c][0];
        for (int j = 1; j < c; ++j) sq = sq + F[c][j] * F[c][j];
        x = x - sq;
      }
      x = std::sqrt(x);
      F[c][c] = x;
      for (int i = c + 1; i < 4; ++i) {
        double a = A[i][c];
        if (c > 0) {
          double dot = F[i][0] * F[c][0];
          for (int j = 1; j < c; ++j) dot = dot + F[i][j] * F[c][j];
          a = a - dot;
        }
        F[i][c] = a / x;
      }
      if (b[c] != 0.0) {
        b[c] /= F[c][c];
        for (int m = c + 1; m < 4; ++m) b[m] -= b[c] * F[m][c];
      }
    }
  }

  // Step 3: control law (40) with the estimated feed-forward.
  double yc[2];
  for (int i = 0; i < 2; ++i) yc[i] = detail::saturating_tanh(k * dq_r[i]);
  const double* yv = dq_r;
  double u[2];
  for (int i = 0; i < 2; ++i) {
    u[i] = ((Y(i, 0) * theta[0] + Y(i, 1) * theta[1]) + Y(i, 2) * theta[2]) + Y(i, 3) * theta[3];
    u[i] = u[i] + (yc[i] * fc[i] + yv[i] * fv[i]);
    u[i] = u[i] - (g_.K_D(i, 0) * s[0] + g_.K_D(i, 1) * s[1]);
  }

  // Step 4: saturation (std::clamp keeps a NaN a NaN).
  for (int i = 0; i < 2; ++i) {
    u[i] = std::clamp(u[i], -o_.torque_limits[i], o_.torque_limits[i]);
    tau[i] = u[i];
    tau_prev_[i] = u[i];
  }

  // Step 5: advance the estimates by one period.
  if (implicit) {
    // Fᵀ θ̂⁺ = z, from the last row up.
    if (b[3] != 0.0) b[3] /= F[3][3];
#pragma GCC unroll 3  // fully: the small loops below then unroll too, and F, b stay in registers
    for (int i = 2; i >= 0; --i) {
      double dot = F[i + 1][i] * b[i + 1];
      for (int m = i + 2; m < 4; ++m) dot = dot + F[m][i] * b[m];
      b[i] -= dot;
      if (b[i] != 0.0) b[i] /= F[i][i];
    }
    for (int j = 0; j < 4; ++j) theta[j] = b[j];
  } else {
    // Forward Euler of (37), θ̂⁺ = θ̂ − T_s Γ1 (Y_SLᵀ s + Wᵀ κ e); without κ (Slotine–Li),
    // θ̂⁺ = θ̂ − T_s Γ1 Y_SLᵀ s.
    const Mat& G1 = g_.Gamma1;
    for (int i = 0; i < 4; ++i) {
      theta[i] = theta[i] -
                 Ts * (((G1(i, 0) * r[0] + G1(i, 1) * r[1]) + G1(i, 2) * r[2]) + G1(i, 3) * r[3]);
    }
  }
  if (o_.estimate_friction) {
    // (41)–(42), forward Euler: θ̂_C⁺ = θ̂_C − T_s Γ2 Y_C(q̇_r)ᵀ s, θ̂_v⁺ = θ̂_v − T_s Γ3 Y_v(q̇_r)ᵀ s.
    const double tc[2] = {yc[0] * s[0], yc[1] * s[1]};
    const double tv[2] = {yv[0] * s[0], yv[1] * s[1]};
    const Mat& G2 = g_.Gamma2;
    const Mat& G3 = g_.Gamma3;
    for (int i = 0; i < 2; ++i) fc[i] = fc[i] - Ts * (G2(i, 0) * tc[0] + G2(i, 1) * tc[1]);
    for (int i = 0; i < 2; ++i) fv[i] = fv[i] - Ts * (G3(i, 0) * tv[0] + G3(i, 1) * tv[1]);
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
