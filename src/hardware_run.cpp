#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <stdexcept>

#include "cadapt/hardware.hpp"

namespace cadapt {

HardwareRunResult run_on_hardware(Scenario& sc, HardwareInterface& hw,
                                  const HardwareRunOptions& o, LogSink* sink,
                                  const std::atomic<bool>* stop) {
  const Config& cfg = sc.config;
  const RobotModel& model = *sc.model;
  Controller& ctrl = *sc.controller;
  const int n = model.num_joints();
  const int p = model.num_parameters();
  if (hw.num_joints() != n) throw std::invalid_argument("hardware: joint count differs from model");
  if (cfg.sensors.velocity == "ideal" && !hw.provides_velocity()) {
    throw std::invalid_argument(fmt::format(
        "sensors.velocity: 'ideal' needs measured velocities, which hardware '{}' does not "
        "provide; use 'filtered'", hw.name()));
  }
  const double Ts = o.realtime.period;
  if (std::abs(Ts - cfg.simulation.sample_time) > 1e-12) {
    throw std::invalid_argument(fmt::format(
        "realtime.period: expected simulation.sample_time ({} s), the period the controller is "
        "discretized for, found {} s", cfg.simulation.sample_time, Ts));
  }
  const long N = std::lround(o.duration / Ts);
  const double tail_start = o.duration * 2.0 / 3.0;
  const Vec theta_true = model.parameters();
  const auto* composite = dynamic_cast<const CompositeAdaptiveController*>(&ctrl);
  const Mat& Lambda = cfg.controller.gains.Lambda;
  const Vec& limits = cfg.robot.torque_limits;
  SafetySupervisor sup(n, p, o.safety, limits, Ts);

  HardwareRunResult res;
  // Everything the loop touches is sized here.
  Vec q_hw = Vec::Zero(n), dq_hw = Vec::Zero(n), q_m = Vec::Zero(n), dq_m = Vec::Zero(n),
      tau = Vec::Zero(n), err = Vec::Zero(n), s_true = Vec::Zero(n), fc_true = Vec::Zero(n),
      fv_true = Vec::Zero(n);
  Mat M = Mat::Zero(n, n);
  TrajectoryPoint ref(n);
  const ControllerDiagnostics& d = ctrl.diagnostics();
  Vec theta_k = d.theta, fc_k = d.fc, fv_k = d.fv;
  Vec sum_e2 = Vec::Zero(n), max_e = Vec::Zero(n), sum_e2_tail = Vec::Zero(n),
      max_e_tail = Vec::Zero(n), sum_tau2 = Vec::Zero(n), max_tau = Vec::Zero(n),
      sat = Vec::Zero(n), energy = Vec::Zero(n);
  long count_tail = 0, steps_done = 0, missed_run = 0;
  double V = 0.0, V_prev = 0.0, V_initial = 0.0, V_max_inc = 0.0, stop_time = 0.0;

  // Log columns: simulate's.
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
  std::vector<double> row(cols.size(), 0.0);
  LogRing ring(std::max<std::size_t>(o.log_ring_rows, 16), cols.size());
  std::unique_ptr<LogWriterThread> writer;
  if (sink) writer = std::make_unique<LogWriterThread>(ring, *sink, cols);
  const int decimation = std::max(cfg.log.decimation, 1);

  // Start: the arm's state is the initial state of estimator and controller.
  hw.start(q_hw, dq_hw);
  if (!hw.provides_velocity()) dq_hw.setZero();
  sc.sensors->reset(q_hw, dq_hw);
  ctrl.reset(0.0, q_hw, dq_hw);
  {
    Vec q0m(n);
    for (int i = 0; i < n; ++i) q0m[i] = sc.sensors->quantize(i, q_hw[i]);
    sup.reset(q0m);
  }
  res.timing.warnings = apply_realtime_settings(o.realtime);

  bool first = true;
  auto body = [&](long k) -> bool {
    const double t = static_cast<double>(k) * Ts;
    // Read: period 0 uses the answer to start().
    const bool fresh = first || hw.read(q_hw, dq_hw);
    first = false;
    if (fresh) {
      missed_run = 0;
      res.last_fresh_period = k;
    } else {
      ++missed_run;
      ++res.missed_replies;
      if (missed_run > o.max_missed) {
        sup.trip(t, SafetyReason::kExternal, -1, static_cast<double>(missed_run));
      }
    }
    if (stop && stop->load(std::memory_order_relaxed)) sup.trip(t, SafetyReason::kExternal);
    const Vec& dq_src = hw.provides_velocity() ? dq_hw : dq_m;
    sc.sensors->measure(q_hw, dq_src, q_m, dq_m);
    sc.trajectory->evaluate(t, ref);

    // Diagnostics at t_k with θ̂_k (as simulate, from the arm's q and q̇ instead of the truth).
    theta_k = d.theta;
    fc_k = d.fc;
    fv_k = d.fv;
    const Vec& dq_best = hw.provides_velocity() ? dq_hw : dq_m;
    err = q_hw - ref.q;
    s_true = dq_best - ref.dq;
    s_true.noalias() += Lambda * err;
    sc.friction->equivalent_coefficients(t, fc_true, fv_true);
    if (composite) {
      model.mass_matrix(q_hw, M);
      V = composite->lyapunov(M, s_true, theta_true, fc_true, fv_true);
      if (k == 0) V_initial = V;
      if (k > 0) V_max_inc = std::max(V_max_inc, V - V_prev);
      V_prev = V;
    }
    const double theta_err = theta_k.size() ? (theta_k - theta_true).norm() : 0.0;

    // Control law, then the supervisor between the controller and the actuators.
    if (!sup.tripped()) ctrl.update(t, q_m, dq_m, ref, tau);
    sup.check(t, q_m, dq_m, ref.q, d, tau);
    hw.write(tau);

    if (k < N) {
      for (int i = 0; i < n; ++i) {
        const double e2 = err[i] * err[i];
        sum_e2[i] += e2;
        max_e[i] = std::max(max_e[i], std::abs(err[i]));
        if (t >= tail_start) {
          sum_e2_tail[i] += e2;
          max_e_tail[i] = std::max(max_e_tail[i], std::abs(err[i]));
        }
        sum_tau2[i] += tau[i] * tau[i];
        max_tau[i] = std::max(max_tau[i], std::abs(tau[i]));
        if (std::abs(tau[i]) >= limits[i] * (1.0 - 1e-12)) sat[i] += Ts;
        energy[i] += std::abs(tau[i] * dq_best[i]) * Ts;
      }
      if (t >= tail_start) ++count_tail;
      ++steps_done;
    }
    if (writer && k % decimation == 0) {
      std::size_t c = 0;
      row[c++] = t;
      auto put = [&](const Vec& v, int count) {
        for (int i = 0; i < count; ++i) row[c++] = v.size() ? v[i] : 0.0;
      };
      put(q_hw, n);
      put(ref.q, n);
      put(dq_best, n);
      put(ref.dq, n);
      put(q_m, n);
      put(dq_m, n);
      put(tau, n);
      put(theta_k, p);
      put(fc_k, n);
      put(fv_k, n);
      put(d.s, n);
      put(d.e, n);
      row[c++] = composite ? V : std::numeric_limits<double>::quiet_NaN();
      put(fc_true, n);
      put(fv_true, n);
      row[c++] = theta_err;
      ring.push(row.data());
    }
    if (sup.tripped()) {
      res.stop_period = k;
      stop_time = t;
      return false;  // the safe torque was written this period; stop below
    }
    return true;
  };
  res.timing = [&] {
    auto w = res.timing.warnings;
    TimingStatistics st = run_periodic(o.realtime, N + 1, body);
    st.warnings = std::move(w);
    return st;
  }();
  hw.stop();
  res.log_dropped = ring.dropped();
  if (writer) writer->finish();

  // Summaries (as simulate's).
  res.safety = sup.event();
  Metrics& m = res.metrics;
  m.joints = n;
  m.parameters = p;
  m.duration = o.duration;
  m.tail_start = tail_start;
  m.steps = steps_done;
  if (sup.tripped()) {
    m.status = "stopped";
    m.stop_reason = std::string(to_string(sup.event().reason));
    m.stop_time = stop_time;
    const auto& e = sup.event();
    if (e.reason == SafetyReason::kExternal && e.value > 0.0) {
      res.stop_detail = fmt::format("no reply from the hardware for {} consecutive period(s)",
                                    static_cast<long>(e.value));
    } else if (e.reason == SafetyReason::kExternal) {
      res.stop_detail = "interrupted (signal)";
    } else {
      res.stop_detail = fmt::format("{} (joint {}, value {:g})", to_string(e.reason),
                                    e.joint + 1, e.value);
    }
  } else {
    m.stop_time = std::numeric_limits<double>::quiet_NaN();
  }
  auto vec = [](const Vec& v) { return std::vector<double>(v.data(), v.data() + v.size()); };
  const double inv_n = steps_done > 0 ? 1.0 / static_cast<double>(steps_done) : 0.0;
  const double inv_tail = count_tail > 0 ? 1.0 / static_cast<double>(count_tail)
                                         : std::numeric_limits<double>::quiet_NaN();
  m.rms_error = vec((sum_e2 * inv_n).cwiseSqrt());
  m.max_abs_error = vec(max_e);
  m.rms_error_tail = vec((sum_e2_tail * inv_tail).cwiseSqrt());
  m.max_abs_error_tail = vec(count_tail > 0 ? max_e_tail : Vec(max_e_tail * inv_tail));
  m.rms_tau = vec((sum_tau2 * inv_n).cwiseSqrt());
  m.max_abs_tau = vec(max_tau);
  m.saturation_time = vec(sat);
  m.energy = vec(energy);
  m.theta_true = vec(theta_true);
  auto rel = [](const Vec& est, const Vec& truth) {
    std::vector<double> r(static_cast<std::size_t>(est.size()));
    for (Eigen::Index i = 0; i < est.size(); ++i) {
      r[static_cast<std::size_t>(i)] = truth[i] != 0.0 ? (est[i] - truth[i]) / truth[i]
                                                       : std::numeric_limits<double>::quiet_NaN();
    }
    return r;
  };
  if (theta_k.size()) {
    m.theta_final = vec(theta_k);
    m.theta_rel_error = rel(theta_k, theta_true);
    m.theta_error_norm_final = (theta_k - theta_true).norm();
  }
  sc.friction->equivalent_coefficients(sup.tripped() ? stop_time : o.duration, fc_true, fv_true);
  m.fc_true = vec(fc_true);
  m.fv_true = vec(fv_true);
  if (fc_k.size()) {
    m.fc_final = vec(fc_k);
    m.fv_final = vec(fv_k);
    m.fc_rel_error = rel(fc_k, fc_true);
    m.fv_rel_error = rel(fv_k, fv_true);
  }
  m.V_initial = V_initial;
  m.V_final = V;
  m.V_max_increase = V_max_inc;
  return res;
}

}  // namespace cadapt
