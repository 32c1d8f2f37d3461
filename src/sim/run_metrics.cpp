#include "sim/run_metrics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace cadapt::detail {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kBand = 1e-3;  // the 1 mrad band of settle_time [rad]

std::vector<double> to_std(const Vec& v) { return {v.data(), v.data() + v.size()}; }

// (est − truth)/truth, NaN where the truth is 0.
std::vector<double> relative_error(const Vec& est, const Vec& truth) {
  std::vector<double> r(static_cast<std::size_t>(est.size()));
  for (Eigen::Index i = 0; i < est.size(); ++i) {
    r[static_cast<std::size_t>(i)] = truth[i] != 0.0 ? (est[i] - truth[i]) / truth[i] : kNaN;
  }
  return r;
}
}  // namespace

std::vector<std::string> log_columns(int n, int p) {
  std::vector<std::string> cols{"t"};
  auto add = [&](const char* base, int count) {
    for (int i = 1; i <= count; ++i) cols.push_back(fmt::format("{}{}", base, i));
  };
  for (const char* b : {"q", "qd", "dq", "dqd", "qm", "dqm", "tau"}) add(b, n);
  add("theta", p);
  for (const char* b : {"fc", "fv", "s", "e"}) add(b, n);
  cols.push_back("V");
  add("fc_true", n);
  add("fv_true", n);
  cols.push_back("theta_err_norm");
  return cols;
}

std::size_t fill_log_row(const LogRowValues& v, int n, int p, double* row) {
  std::size_t c = 0;
  row[c++] = v.t;
  auto put = [&](const Vec& x, int count) {
    for (int i = 0; i < count; ++i) row[c++] = x.size() ? x[i] : 0.0;
  };
  put(v.q, n);
  put(v.ref.q, n);
  put(v.dq, n);
  put(v.ref.dq, n);
  put(v.q_m, n);
  put(v.dq_m, n);
  put(v.tau, n);
  put(v.theta, p);
  put(v.fc, n);
  put(v.fv, n);
  put(v.d.s, n);
  put(v.d.e, n);
  row[c++] = v.V;
  put(v.fc_true, n);
  put(v.fv_true, n);
  row[c++] = v.theta_err_norm;
  return c;
}

MetricsAccumulator::MetricsAccumulator(int n, const Vec& torque_limits, double Ts,
                                       double tail_start)
    : n_(n),
      limits_(torque_limits),
      Ts_(Ts),
      tail_start_(tail_start),
      sum_e2_(Vec::Zero(n)),
      max_e_(Vec::Zero(n)),
      sum_e2_tail_(Vec::Zero(n)),
      max_e_tail_(Vec::Zero(n)),
      sum_tau2_(Vec::Zero(n)),
      max_tau_(Vec::Zero(n)),
      sat_(Vec::Zero(n)),
      energy_(Vec::Zero(n)),
      last_out_(static_cast<std::size_t>(n), -1) {}

void MetricsAccumulator::add(long k, double t, const Vec& err, const Vec& tau, const Vec& dq) {
  const bool tail = t >= tail_start_;
  for (int i = 0; i < n_; ++i) {
    const double e2 = err[i] * err[i];
    sum_e2_[i] += e2;
    max_e_[i] = std::max(max_e_[i], std::abs(err[i]));
    if (tail) {
      sum_e2_tail_[i] += e2;
      max_e_tail_[i] = std::max(max_e_tail_[i], std::abs(err[i]));
    }
    sum_tau2_[i] += tau[i] * tau[i];
    max_tau_[i] = std::max(max_tau_[i], std::abs(tau[i]));
    if (std::abs(tau[i]) >= limits_[i] * (1.0 - 1e-12)) sat_[i] += Ts_;
    energy_[i] += std::abs(tau[i] * dq[i]) * Ts_;
    if (std::abs(err[i]) >= kBand) last_out_[static_cast<std::size_t>(i)] = k;
  }
  if (tail) ++count_tail_;
  ++steps_;
}

void MetricsAccumulator::add_lyapunov(long k, double V) {
  if (k == 0) V_initial_ = V;
  if (k > 0) V_max_inc_ = std::max(V_max_inc_, V - V_prev_);
  V_prev_ = V;
  V_ = V;
}

void MetricsAccumulator::finish(bool stopped, Metrics& m) const {
  m.tail_start = tail_start_;
  m.steps = steps_;
  const double inv_n = steps_ > 0 ? 1.0 / static_cast<double>(steps_) : 0.0;
  // A run stopped before the tail has no tail statistics (NaN, written as null).
  const double inv_tail = count_tail_ > 0 ? 1.0 / static_cast<double>(count_tail_) : kNaN;
  m.rms_error = to_std((sum_e2_ * inv_n).cwiseSqrt());
  m.max_abs_error = to_std(max_e_);
  m.rms_error_tail = to_std((sum_e2_tail_ * inv_tail).cwiseSqrt());
  m.max_abs_error_tail = to_std(count_tail_ > 0 ? max_e_tail_ : Vec(max_e_tail_ * inv_tail));
  m.rms_tau = to_std((sum_tau2_ * inv_n).cwiseSqrt());
  m.max_abs_tau = to_std(max_tau_);
  m.saturation_time = to_std(sat_);
  m.energy = to_std(energy_);
  // The first sample time after which |q̃_i| stays below the band to the end; NaN if the run
  // stopped or the error did not stay in the band over the whole tail window (t ≥ tail_start):
  // an entry shorter than the window that judges the steady state is chance, not settling (a
  // 60 s run that dips into the band in its last milliseconds "settled at 60.00 s" before).
  m.settle_time.clear();
  for (int i = 0; i < n_; ++i) {
    const long lo = last_out_[static_cast<std::size_t>(i)];
    const double t_in = static_cast<double>(lo + 1) * Ts_;
    m.settle_time.push_back(stopped || lo >= steps_ - 1 || t_in > tail_start_ + 0.5 * Ts_ ? kNaN
                                                                                          : t_in);
  }
  m.V_initial = V_initial_;
  m.V_final = V_;
  m.V_max_increase = V_max_inc_;
}

void fill_estimate_metrics(const Vec& theta, const Vec& theta_true, const Vec& fc, const Vec& fv,
                           const Vec& fc_true, const Vec& fv_true, Metrics& m) {
  m.theta_true = to_std(theta_true);
  if (theta.size()) {
    m.theta_final = to_std(theta);
    m.theta_rel_error = relative_error(theta, theta_true);
    m.theta_error_norm_final = (theta - theta_true).norm();
  }
  m.fc_true = to_std(fc_true);
  m.fv_true = to_std(fv_true);
  if (fc.size()) {
    m.fc_final = to_std(fc);
    m.fv_final = to_std(fv);
    m.fc_rel_error = relative_error(fc, fc_true);
    m.fv_rel_error = relative_error(fv, fv_true);
  }
}

RunMonitor::RunMonitor(const Controller& ctrl, std::shared_ptr<const RobotModel> model,
                       std::shared_ptr<const FrictionModel> friction, const Vec& torque_limits,
                       double Ts, double tail_start)
    : ctrl_(ctrl),
      friction_(std::move(friction)),
      n_(model->num_joints()),
      p_(model->num_parameters()),
      acc_(n_, torque_limits, Ts, tail_start),
      V_(kNaN),
      Ts_(Ts) {
  set_model(std::move(model));
  const ControllerDiagnostics& d = ctrl_.diagnostics();
  theta_k_ = d.theta;
  fc_k_ = d.fc;
  fv_k_ = d.fv;
  err_ = s_ = fc_true_ = fv_true_ = Vec::Zero(n_);
  M_ = Mat::Zero(n_, n_);
}

void RunMonitor::set_model(std::shared_ptr<const RobotModel> model) {
  model_ = std::move(model);
  data_ = model_->make_data();
  theta_true_ = model_->parameters();
  theta_true_norm_ = theta_true_.norm();
}

void RunMonitor::observe(long k, double t, const Vec& q, const Vec& dq,
                         const TrajectoryPoint& ref) {
  // The estimates that produce τ_k, and V_k = V(s_k, θ̂_k) (the sequence the Lyapunov test
  // checks) from the arm's state.
  const ControllerDiagnostics& d = ctrl_.diagnostics();
  theta_k_ = d.theta;
  fc_k_ = d.fc;
  fv_k_ = d.fv;
  err_ = q - ref.q;
  friction_->equivalent_coefficients(t, fc_true_, fv_true_);
  if (ctrl_.has_lyapunov()) {
    s_ = dq - ref.dq;
    s_.noalias() += *ctrl_.sliding_gain() * err_;
    model_->mass_matrix(*data_, q, M_);
    V_ = ctrl_.lyapunov(M_, s_, theta_true_, fc_true_, fv_true_);
    acc_.add_lyapunov(k, V_);
  }
  theta_err_ = theta_k_.size() ? (theta_k_ - theta_true_).norm() : 0.0;
  // Measured learning (NaN compares false: a NaN estimate counts as above both bands).
  if (theta_k_.size()) {
    const double rel = theta_err_ / theta_true_norm_;
    if (!(rel < 0.10)) last_above_10_ = k;
    if (!(rel < 0.05)) last_above_5_ = k;
  }
  observed_ = k + 1;
}

std::size_t RunMonitor::fill_row(double t, const Vec& q, const TrajectoryPoint& ref, const Vec& dq,
                                 const Vec& q_m, const Vec& dq_m, const Vec& tau,
                                 double* row) const {
  const LogRowValues v{t,
                       q,
                       ref,
                       dq,
                       q_m,
                       dq_m,
                       tau,
                       theta_k_,
                       fc_k_,
                       fv_k_,
                       ctrl_.diagnostics(),
                       V_,
                       fc_true_,
                       fv_true_,
                       theta_err_};
  return fill_log_row(v, n_, p_, row);
}

void RunMonitor::finish(bool stopped, double t_end, Metrics& m) const {
  m.joints = n_;
  m.parameters = p_;
  m.joint_names = model_->joint_names();
  m.parameter_names = model_->parameter_names();
  acc_.finish(stopped, m);
  Vec fc_true = Vec::Zero(n_), fv_true = Vec::Zero(n_);
  friction_->equivalent_coefficients(t_end, fc_true, fv_true);
  fill_estimate_metrics(theta_k_, theta_true_, fc_k_, fv_k_, fc_true, fv_true, m);
  // The first sample time after the last period above the band; NaN if that is the last one.
  const auto learn_time = [&](long last_above) {
    if (theta_k_.size() == 0 || observed_ == 0 || last_above >= observed_ - 1) return kNaN;
    return static_cast<double>(last_above + 1) * Ts_;
  };
  m.theta_learn_time_10 = learn_time(last_above_10_);
  m.theta_learn_time_5 = learn_time(last_above_5_);
}

}  // namespace cadapt::detail
