#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "cadapt/rt/hardware.hpp"
#include "sim/run_metrics.hpp"

namespace cadapt {

namespace {

// The checks of a hardware run's inputs (bad input: std::invalid_argument naming the key).
void check_inputs(const Scenario& sc, const HardwareInterface& hw, const HardwareRunOptions& o) {
  if (hw.num_joints() != sc.model->num_joints()) {
    throw std::invalid_argument("hardware: joint count differs from model");
  }
  if (sc.sensors->options().velocity == VelocityMode::kIdeal && !hw.provides_velocity()) {
    throw std::invalid_argument(fmt::format(
        "sensors.velocity: 'ideal' needs measured velocities, which hardware '{}' does not "
        "provide; use 'filtered'",
        hw.name()));
  }
  if (std::abs(o.realtime.period - sc.settings.sample_time) > 1e-12) {
    throw std::invalid_argument(fmt::format(
        "realtime.period: expected simulation.sample_time ({} s), the period the controller is "
        "discretized for, found {} s",
        sc.settings.sample_time, o.realtime.period));
  }
}

// Human-readable cause of a stop (joints from 1, as everywhere the user reads them; an
// estimate's fault has none).
std::string stop_detail(const SafetyEvent& e) {
  if (e.reason == SafetyReason::kExternal) {
    return fmt::format("no reply from the hardware for {} consecutive period(s)",
                       static_cast<long>(e.value));
  }
  if (e.reason == SafetyReason::kInterrupted) return "interrupted (signal)";
  return e.joint >= 0
             ? fmt::format("{} (joint {}, value {:g})", to_string(e.reason), e.joint + 1, e.value)
             : fmt::format("{} (value {:g})", to_string(e.reason), e.value);
}

// One hardware run: the stages of a period of simulate's loop, with the arm in place of the
// plant (read → sense → monitor → control → supervise → write → log). Everything a period
// touches is sized in the constructor.
class HardwareLoop {
 public:
  HardwareLoop(Scenario& sc, HardwareInterface& hw, const HardwareRunOptions& o, LogSink* sink,
               const std::atomic<bool>* stop)
      : sc_(sc),
        hw_(hw),
        o_(o),
        ctrl_(*sc.controller),
        n_(sc.model->num_joints()),
        Ts_(o.realtime.period),
        N_(std::lround(o.duration / Ts_)),
        sup_(n_, sc.model->num_parameters(), o.safety, sc.settings.torque_limits, Ts_),
        // The same monitor as simulate's, on the arm's measured state instead of the truth.
        monitor_(ctrl_, sc.model, sc.friction, sc.settings.torque_limits, Ts_,
                 o.duration * 2.0 / 3.0),
        columns_(detail::log_columns(n_, sc.model->num_parameters())),  // simulate's, no PE
        row_(columns_.size(), 0.0),
        ring_(std::max<std::size_t>(o.log_ring_rows, 16), columns_.size()),
        decimation_(std::max(sc.settings.log_decimation, 1)),
        stop_(stop),
        ref_(n_) {
    q_hw_ = dq_hw_ = q_m_ = dq_m_ = tau_ = Vec::Zero(n_);
    if (sink) writer_ = std::make_unique<LogWriterThread>(ring_, *sink, columns_);
  }

  long periods() const { return N_ + 1; }

  // Start: the arm's state is the initial state of estimator and controller.
  void start() {
    hw_.start(q_hw_, dq_hw_);
    if (!hw_.provides_velocity()) dq_hw_.setZero();
    sc_.sensors->reset(q_hw_, dq_hw_);
    ctrl_.reset(0.0, q_hw_, dq_hw_);
    Vec q0m(n_);
    for (int i = 0; i < n_; ++i) q0m[i] = sc_.sensors->quantize(i, q_hw_[i]);
    sup_.reset(q0m);
  }

  // Period k; false once the supervisor has tripped (the safe torque was written this period).
  bool period(long k) {
    const double t = static_cast<double>(k) * Ts_;
    read(k, t);
    if (stopping()) sup_.trip(t, SafetyReason::kInterrupted);
    const Vec& dq_src = hw_.provides_velocity() ? dq_hw_ : dq_m_;
    sc_.sensors->measure(q_hw_, dq_src, q_m_, dq_m_);
    sc_.trajectory->evaluate(t, ref_);
    const Vec& dq_best = hw_.provides_velocity() ? dq_hw_ : dq_m_;
    monitor_.observe(k, t, q_hw_, dq_best, ref_);

    // Control law, then the supervisor between the controller and the actuators.
    if (!sup_.tripped()) ctrl_.update(t, q_m_, dq_m_, ref_, tau_);
    sup_.check(t, q_m_, dq_m_, ref_.q, ctrl_.diagnostics(), tau_);
    hw_.write(tau_);

    if (k < N_) monitor_.record(k, t, tau_, dq_best);
    if (writer_ && k % decimation_ == 0) {
      monitor_.fill_row(t, q_hw_, ref_, dq_best, q_m_, dq_m_, tau_, row_.data());
      ring_.push(row_.data());
    }
    if (sup_.tripped()) {
      res_.stop_period = k;
      stop_time_ = t;
      return false;
    }
    return true;
  }

  HardwareRunResult finish(TimingStatistics timing) {
    hw_.stop();
    res_.timing = std::move(timing);
    res_.log_dropped = ring_.dropped();
    if (writer_) writer_->finish();
    res_.safety = sup_.event();
    Metrics& m = res_.metrics;
    m.duration = o_.duration;
    const bool tripped = sup_.tripped();
    const SafetyEvent& e = sup_.event();
    m.status = tripped ? "stopped" : "completed";
    m.stop_reason = tripped ? std::string(to_string(e.reason)) : std::string();
    m.stop_time = tripped ? stop_time_ : std::numeric_limits<double>::quiet_NaN();
    if (tripped) res_.stop_detail = stop_detail(e);
    // safety_event as simulate writes it: a fault the supervisor found or a lost connection. A
    // signal is the operator's stop, not a fault (simulate writes none for it either).
    if (tripped && e.reason != SafetyReason::kInterrupted) {
      m.safety_reason = std::string(to_string(e.reason));
      m.safety_time = e.time;
      m.safety_joint = e.joint + 1;
      m.safety_value = e.value;
    } else {
      m.safety_time = std::numeric_limits<double>::quiet_NaN();
    }
    monitor_.finish(tripped, tripped ? stop_time_ : o_.duration, m);
    return std::move(res_);
  }

 private:
  // Read: period 0 uses the answer to start(); a run of missed replies beyond the tolerance trips
  // the supervisor (the measurement is held meanwhile).
  void read(long k, double t) {
    const bool fresh = k == 0 || hw_.read(q_hw_, dq_hw_);
    if (fresh) {
      missed_run_ = 0;
      res_.last_fresh_period = k;
      return;
    }
    // A wait the stop request cut short is the operator's stop, not a lost connection.
    if (stopping()) return;
    ++missed_run_;
    ++res_.missed_replies;
    if (missed_run_ > o_.max_missed) {
      sup_.trip(t, SafetyReason::kExternal, -1, static_cast<double>(missed_run_));
    }
  }

  bool stopping() const { return stop_ && stop_->load(std::memory_order_relaxed); }

  Scenario& sc_;
  HardwareInterface& hw_;
  const HardwareRunOptions& o_;
  Controller& ctrl_;
  int n_;
  double Ts_;
  long N_;
  SafetySupervisor sup_;
  detail::RunMonitor monitor_;
  std::vector<std::string> columns_;
  std::vector<double> row_;
  LogRing ring_;
  std::unique_ptr<LogWriterThread> writer_;
  int decimation_;
  const std::atomic<bool>* stop_;
  TrajectoryPoint ref_;
  Vec q_hw_, dq_hw_, q_m_, dq_m_, tau_;
  long missed_run_ = 0;
  double stop_time_ = 0.0;
  HardwareRunResult res_;
};

}  // namespace

HardwareRunResult run_on_hardware(Scenario& sc, HardwareInterface& hw, const HardwareRunOptions& o,
                                  LogSink* sink, const std::atomic<bool>* stop) {
  check_inputs(sc, hw, o);
  HardwareLoop loop(sc, hw, o, sink, stop);
  loop.start();
  std::vector<std::string> warnings = apply_realtime_settings(o.realtime);
  TimingStatistics timing = run_periodic(
      o.realtime, loop.periods(), [&](long k) { return loop.period(k); }, nullptr,
      stop);  // a stop request cuts the sleep short: the next period trips at once
  timing.warnings = std::move(warnings);
  return loop.finish(std::move(timing));
}

}  // namespace cadapt
