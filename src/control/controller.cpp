#include "cadapt/control/controller.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "control/fast_tanh.hpp"
#include "control/law_steps.hpp"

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
      filter_(model_->num_joints(), model_->num_parameters(), g_.lambda_f, g_.tanh_slope,
              o_.sample_time) {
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
  if (o_.adaptation != AdaptationLaw::kGradient) {
    if (!o_.use_prediction_error) {
      throw std::invalid_argument(
          "controller.adaptation: least_squares and memory need the prediction error "
          "(controller.type composite_friction or composite)");
    }
    if (o_.update != UpdateMethod::kImplicit) {
      throw std::invalid_argument(
          "controller.update: euler applies to controller.adaptation gradient only");
    }
  }
  const auto finite_in = [](double v, double lo, double hi, bool open_lo, const char* key) {
    if (!std::isfinite(v) || v > hi || (open_lo ? !(v > lo) : !(v >= lo))) {
      std::ostringstream msg;
      msg << key << ": expected a number " << (open_lo ? "> " : ">= ") << lo << " and <= " << hi
          << ", found " << v;
      throw std::invalid_argument(msg.str());
    }
  };
  if (o_.adaptation == AdaptationLaw::kLeastSquares) {
    finite_in(o_.ls_forgetting * o_.sample_time, 0.0, 0.1, false,
              "controller.least_squares.forgetting (times simulation.sample_time)");
    finite_in(o_.ls_initial_gain, 0.0, 1e12, true, "controller.least_squares.initial_gain");
    finite_in(o_.ls_gain_bound, 0.0, 1e12, true, "controller.least_squares.gain_bound");
    finite_in(o_.ls_prediction_weight, 0.0, 1e6, true,
              "controller.least_squares.prediction_weight");
  }
  if (o_.adaptation == AdaptationLaw::kMemory) {
    finite_in(o_.memory_forgetting * o_.sample_time, 0.0, 0.1, true,
              "controller.memory.forgetting (times simulation.sample_time)");
    finite_in(o_.memory_weight, 0.0, 1e6, false, "controller.memory.weight");
  }
  require_size(o_.theta0, p_, "controller.initial.theta");
  require_size(o_.fc0, n_, "controller.initial.fc");
  require_size(o_.fv0, n_, "controller.initial.fv");

  Gamma1_inv_ = g_.Gamma1.inverse();
  Gamma2_inv_ = g_.Gamma2.inverse();
  Gamma3_inv_ = g_.Gamma3.inverse();

  // Preallocate every state and workspace once.
  data_ = model_->make_data();
  Y_ = Yp_ = Yh_ = Mat::Zero(n_, p_);
  step_ = std::make_unique<detail::CompositeStepWorkspace>();
  step_->resize(n_, p_);
  // Many more parameters than joints: the implicit update by the Woodbury identity (an n×n
  // instead of a p×p factorization per period, docs/theory.md §6.5).
  if (p_ > 2 * n_) step_->use_woodbury(g_.Gamma1, g_.kappa, o_.sample_time);
  gamma1_diagonal_ = g_.Gamma1.isDiagonal(0.0);
  if (o_.adaptation != AdaptationLaw::kGradient) {
    law_ = std::make_unique<detail::LawWorkspace>();
    // least_squares weighs the prediction error with c κ (docs/theory.md §6.8).
    ls_kappa_ =
        (o_.adaptation == AdaptationLaw::kLeastSquares ? o_.ls_prediction_weight : 1.0) * g_.kappa;
    law_->resize(n_, p_, ls_kappa_, o_.sample_time);
  }
  if (o_.adaptation == AdaptationLaw::kLeastSquares) {
    P_ = o_.ls_initial_gain * g_.Gamma1;
    C_C_ = C_v_ = Mat::Zero(p_, n_);
    fc_last_ = o_.fc0;
    fv_last_ = o_.fv0;
  }
  if (o_.adaptation == AdaptationLaw::kMemory) {
    M_ = Mat::Zero(p_, p_);
    M_C_ = M_v_ = Mat::Zero(p_, n_);
    m_y_ = Vec::Zero(p_);
  }
  tau_prev_ = Vec::Zero(n_);
  q_tilde_ = dq_tilde_ = dq_r_ = ddq_r_ = yc_ = tmp_n_ = tmp_n2_ = s_dz_ = Vec::Zero(n_);
  r_p_ = lyap_p_ = lyap_p2_ = Vec::Zero(p_);
  lyap_n_ = lyap_n2_ = Vec::Zero(n_);
  diag_.s = diag_.e = Vec::Zero(n_);
  diag_.theta = o_.theta0;
  diag_.fc = o_.fc0;
  diag_.fv = o_.fv0;
  // The law's instantiation for these sizes.
  update_fn_ = n_ == 2 && p_ == 4
                   ? &CompositeAdaptiveController::update_sized<2, 4>
                   : &CompositeAdaptiveController::update_sized<Eigen::Dynamic, Eigen::Dynamic>;
}

CompositeAdaptiveController::~CompositeAdaptiveController() = default;

void CompositeAdaptiveController::use_dynamic_sizes() {
  update_fn_ = &CompositeAdaptiveController::update_sized<Eigen::Dynamic, Eigen::Dynamic>;
}

void CompositeAdaptiveController::use_cholesky_update() { step_->woodbury = false; }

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
  if (o_.adaptation == AdaptationLaw::kLeastSquares) {
    P_ = o_.ls_initial_gain * g_.Gamma1;
    C_C_.setZero();
    C_v_.setZero();
    fc_last_ = o_.fc0;
    fv_last_ = o_.fv0;
  }
  gain_refused_ = 0;
  if (o_.adaptation == AdaptationLaw::kMemory) {
    M_.setZero();
    M_C_.setZero();
    M_v_.setZero();
    m_y_.setZero();
  }
}

void CompositeAdaptiveController::update(double /*t*/, const VecCRef& q, const VecCRef& dq,
                                         const TrajectoryPoint& ref, VecRef tau) {
  (this->*update_fn_)(q, dq, ref, tau);
}

// docs/theory.md §6.1 steps 2–5 for N joints and P parameters (Eigen::Dynamic: known at run
// time only), in three parts: the prediction error, the control law, the adaptation. Every vector
// and matrix is a view of storage sized in the constructor or, for fixed sizes, a local.
template <int N, int P>
void CompositeAdaptiveController::update_sized(const VecCRef& q, const VecCRef& dq,
                                               const TrajectoryPoint& ref, VecRef tau) {
  predict<N, P>(q, dq, ref);
  control_law<N, P>(tau);
  adapt<N, P>();
}

// Tracking errors, the regressors of the period, the swapping filters and the prediction error.
template <int N, int P>
void CompositeAdaptiveController::predict(const VecCRef& q_in, const VecCRef& dq_in,
                                          const TrajectoryPoint& ref) {
  using VecN = Eigen::Matrix<double, N, 1>;
  using VecP = Eigen::Matrix<double, P, 1>;
  using MatNP = Eigen::Matrix<double, N, P>;
  using detail::cview;
  using detail::view;
  const Eigen::Index n = N == Eigen::Dynamic ? n_ : N;
  auto q_tilde = detail::scratch<VecN>(q_tilde_), dq_tilde = detail::scratch<VecN>(dq_tilde_);
  auto s = view<VecN>(diag_.s), e = view<VecN>(diag_.e), e_rest = view<VecN>(tmp_n2_);
  auto dq_r = view<VecN>(dq_r_), ddq_r = view<VecN>(ddq_r_);  // the regressors read these

  // Tracking errors (27)–(29): q̃, s, q̇_r, q̈_r (needed first: the regressor takes q̇_r, q̈_r).
  detail::sliding_variables(
      Eigen::Map<const VecN>(q_in.data(), n), Eigen::Map<const VecN>(dq_in.data(), n), ref,
      cview<Eigen::Matrix<double, N, N>>(g_.Lambda), q_tilde, dq_tilde, s, dq_r, ddq_r);

  // The regressors of the period: Y_SL, Y_p, Y_h (docs/theory.md §6.1).
  detail::period_regressors(*model_, *data_, o_.regressor, q_in, dq_in, dq_r_, ddq_r_, Y_, Yp_,
                            Yh_);

  // Step 2: advance the swapping filters to t_k (W, W_C, W_v, y) with the torque of the last
  // period; the friction filters take the measured q̇ or q̇_r (`friction_filter_argument`).
  const bool measured = o_.friction_filter_argument == FrictionFilterArgument::kMeasured;
  filter_.update_with_regressors(Yp_, Yh_, measured ? VecCRef(dq_in) : VecCRef(dq_r_), tau_prev_);
  const auto W = cview<MatNP>(filter_.W());
  const auto W_C = cview<VecN>(filter_.W_C()), W_v = cview<VecN>(filter_.W_v());
  const auto y = cview<VecN>(filter_.y());
  const auto theta = cview<VecP>(diag_.theta);
  const auto fc = cview<VecN>(diag_.fc), fv = cview<VecN>(diag_.fv);
  // Prediction error (15): e = W θ̂ + W_C θ̂_C + W_v θ̂_v − y (e_rest: all of it but W θ̂).
  for (Eigen::Index i = 0; i < n; ++i) {
    e_rest[i] = (W_C[i] * fc[i] + W_v[i] * fv[i]) - y[i];
    e[i] = e_rest[i] + detail::row_dot(W, i, theta);
  }
}

// Step 3: the control law (40) with the estimated feed-forward, Y_C = diag tanh(k q̇_r),
// Y_v = diag q̇_r; step 4: saturation — the saturated torque is what the plant receives and what
// y filters.
template <int N, int P>
void CompositeAdaptiveController::control_law(VecRef tau_out) {
  using VecN = Eigen::Matrix<double, N, 1>;
  using detail::cview;
  using detail::row_dot;
  const Eigen::Index n = N == Eigen::Dynamic ? n_ : N;
  auto tau = Eigen::Map<VecN>(tau_out.data(), n);
  auto yc = detail::view<VecN>(yc_);
  const auto dq_r = cview<VecN>(dq_r_), s = cview<VecN>(diag_.s);
  const auto fc = cview<VecN>(diag_.fc), fv = cview<VecN>(diag_.fv);
  const auto Y = cview<Eigen::Matrix<double, N, P>>(Y_);
  const auto theta = cview<Eigen::Matrix<double, P, 1>>(diag_.theta);
  const auto K_D = cview<Eigen::Matrix<double, N, N>>(g_.K_D);
  for (Eigen::Index i = 0; i < n; ++i) {
    yc[i] = detail::saturating_tanh(g_.tanh_slope * dq_r[i]);
    const double u = row_dot(Y, i, theta) + (yc[i] * fc[i] + dq_r[i] * fv[i]);
    tau[i] = u - row_dot(K_D, i, s);
  }
  detail::saturate(tau, cview<VecN>(o_.torque_limits));
  detail::view<VecN>(tau_prev_) = tau;
}

// Step 5: the estimates advance by one period; the tracking terms see s, or s_Δ with a dead zone.
template <int N, int P>
void CompositeAdaptiveController::adapt() {
  using VecN = Eigen::Matrix<double, N, 1>;
  using VecP = Eigen::Matrix<double, P, 1>;
  using MatNN = Eigen::Matrix<double, N, N>;
  using MatPP = Eigen::Matrix<double, P, P>;
  using detail::cview;
  using detail::row_dot;
  using detail::view;
  const double Ts = o_.sample_time;
  const Eigen::Index n = N == Eigen::Dynamic ? n_ : N, p = P == Eigen::Dynamic ? p_ : P;
  auto theta = view<VecP>(diag_.theta);
  auto fc = view<VecN>(diag_.fc), fv = view<VecN>(diag_.fv);
  auto s_a = detail::scratch<VecN>(s_dz_), tmp = detail::scratch<VecN>(tmp_n_);
  auto r = detail::scratch<VecP>(r_p_);
  auto e_rest = view<VecN>(tmp_n2_);
  const auto e = cview<VecN>(diag_.e), yc = cview<VecN>(yc_), dq_r = cview<VecN>(dq_r_);
  const auto W = cview<Eigen::Matrix<double, N, P>>(filter_.W());
  const auto kappa = cview<MatNN>(g_.kappa);
  const auto Gamma1 = cview<MatPP>(g_.Gamma1);

  detail::dead_zone(cview<VecN>(diag_.s), o_.dead_zone, s_a);
  detail::matTvec(cview<Eigen::Matrix<double, N, P>>(Y_), s_a, r);  // tracking term Y_SLᵀ s
  if (o_.use_prediction_error && o_.adaptation == AdaptationLaw::kLeastSquares) {
    // docs/theory.md §6.8: P⁺ from P (information form by Woodbury), then
    // θ̂⁺ = θ̂ − T_s P⁺ (Y_SLᵀ s + Wᵀ κ_c e + ε_f), κ_c = c κ, the backward-Euler step of the
    // prediction term (ε_f: the friction cross terms below).
    auto Pm = view<MatPP>(P_);
    double tr = 0.0;
    if (gamma1_diagonal_) {
      for (Eigen::Index i = 0; i < p; ++i) tr += Gamma1_inv_(i, i) * Pm(i, i);
    } else {
      tr = cview<MatPP>(Gamma1_inv_).cwiseProduct(Pm).sum();
    }
    const double lambda =
        o_.ls_forgetting * std::max(0.0, 1.0 - tr / (static_cast<double>(p) * o_.ls_gain_bound));
    const double decay = std::exp(-lambda * Ts);
    if (!detail::least_squares_gain<N, P>(W, lambda, Ts, Pm, *law_)) ++gain_refused_;
    const auto kappa_ls = cview<MatNN>(ls_kappa_);
    detail::matvec(kappa_ls, e, tmp);
    for (Eigen::Index j = 0; j < p; ++j) r[j] = r[j] + detail::col_dot(W, j, tmp);
    // The friction cross terms: the past prediction errors re-evaluated with today's friction
    // estimates, r += e^{−λT} (C_C δ_C + C_v δ_v) / T with δ the friction estimates' change
    // since the last update; then C ← e^{−λT} C + T Wᵀ κ diag(W_C) (and W_v).
    auto C_C = view<Eigen::Matrix<double, P, N>>(C_C_),
         C_v = view<Eigen::Matrix<double, P, N>>(C_v_);
    auto fcl = view<VecN>(fc_last_), fvl = view<VecN>(fv_last_);
    const auto W_C = cview<VecN>(filter_.W_C()), W_v = cview<VecN>(filter_.W_v());
    for (Eigen::Index i = 0; i < n; ++i) {
      const double dc = (fc[i] - fcl[i]) * (decay / Ts), dv = (fv[i] - fvl[i]) * (decay / Ts);
      fcl[i] = fc[i];
      fvl[i] = fv[i];
      if (dc != 0.0) r += dc * C_C.col(i);
      if (dv != 0.0) r += dv * C_v.col(i);
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      // Column i of Wᵀ κ diag(W_C) is W_C,i Wᵀ κ_{:,i}.
      auto ci = C_C.col(i);
      auto vi = C_v.col(i);
      ci *= decay;
      vi *= decay;
      for (Eigen::Index k = 0; k < n; ++k) {
        const double kk = kappa_ls(k, i);
        if (kk == 0.0) continue;
        ci += (Ts * kk * W_C[i]) * W.row(k).transpose();
        vi += (Ts * kk * W_v[i]) * W.row(k).transpose();
      }
    }
    auto v = detail::scratch<VecP>(law_->v);
    v.noalias() = Pm * r;
    theta -= Ts * v;
  } else if (o_.use_prediction_error && o_.adaptation == AdaptationLaw::kMemory) {
    detail::memory_step<N, P>(W, kappa, cview<MatPP>(Gamma1_inv_), cview<VecN>(filter_.W_C()),
                              cview<VecN>(filter_.W_v()), cview<VecN>(filter_.y()),
                              cview<VecN>(diag_.fc), cview<VecN>(diag_.fv), e_rest,
                              o_.memory_forgetting, o_.memory_weight, Ts, r, theta, view<MatPP>(M_),
                              view<Eigen::Matrix<double, P, N>>(M_C_),
                              view<Eigen::Matrix<double, P, N>>(M_v_), view<VecP>(m_y_), *law_);
  } else if (o_.use_prediction_error) {
    // (37): implicit (Γ1⁻¹ + T_s Wᵀκ W) θ̂⁺ = Γ1⁻¹ θ̂ − T_s (Y_SLᵀ s + Wᵀ κ (W_C θ̂_C + W_v θ̂_v − y)),
    // or forward Euler θ̂⁺ = θ̂ − T_s Γ1 (Y_SLᵀ s + Wᵀ κ e).
    detail::composite_step<N, P>(o_.update, W, kappa, Gamma1, cview<MatPP>(Gamma1_inv_), e, e_rest,
                                 Ts, r, theta, *step_);
  } else {
    for (Eigen::Index i = 0; i < p; ++i) theta[i] = theta[i] - Ts * row_dot(Gamma1, i, r);
  }
  if (o_.estimate_friction) {
    // (41)–(42), forward Euler: θ̂_C⁺ = θ̂_C − T_s Γ2 Y_C(q̇_r)ᵀ s, θ̂_v⁺ = θ̂_v − T_s Γ3 Y_v(q̇_r)ᵀ s.
    // With the composite friction terms: + W_Cᵀ κ e, + W_vᵀ κ e (e of period k).
    const bool cft = o_.composite_friction_terms;
    auto& ke = e_rest;  // e_rest is no longer needed: it holds κ e from here on
    if (cft) detail::matvec(kappa, e, ke);
    const auto W_C = cview<VecN>(filter_.W_C()), W_v = cview<VecN>(filter_.W_v());
    const auto Gamma2 = cview<MatNN>(g_.Gamma2), Gamma3 = cview<MatNN>(g_.Gamma3);
    for (Eigen::Index i = 0; i < n; ++i) {
      tmp[i] = yc[i] * s_a[i];
      if (cft) tmp[i] += W_C[i] * ke[i];
    }
    for (Eigen::Index i = 0; i < n; ++i) fc[i] = fc[i] - Ts * row_dot(Gamma2, i, tmp);
    for (Eigen::Index i = 0; i < n; ++i) {
      tmp[i] = dq_r[i] * s_a[i];
      if (cft) tmp[i] += W_v[i] * ke[i];
    }
    for (Eigen::Index i = 0; i < n; ++i) fv[i] = fv[i] - Ts * row_dot(Gamma3, i, tmp);
  }
  if (o_.project) {
    // Box projection (docs/theory.md §5.3): each estimate is clipped to its configured interval.
    theta = theta.cwiseMax(cview<VecP>(o_.theta_min)).cwiseMin(cview<VecP>(o_.theta_max));
    fc = fc.cwiseMax(cview<VecN>(o_.fc_min)).cwiseMin(cview<VecN>(o_.fc_max));
    fv = fv.cwiseMax(cview<VecN>(o_.fv_min)).cwiseMin(cview<VecN>(o_.fv_max));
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
