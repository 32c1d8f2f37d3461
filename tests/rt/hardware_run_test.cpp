// run_on_hardware in process, on a fake arm (the twin behind the HardwareInterface): the period's
// work allocates nothing (malloc interposition, as tests/sim/realtime_test.cpp), the log reaches
// the sink through the ring, the result equals the offline simulation, and a fault trips the
// supervisor, which writes the safe torque in the same period.

#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "alloc_counter.hpp"
#include "cadapt/config/factory.hpp"
#include "cadapt/io/csv_log.hpp"
#include "cadapt/io/metrics_json.hpp"
#include "cadapt/rt/hardware.hpp"

using cadapt::test::g_allocations;

namespace cadapt {
namespace {

// The twin as hardware: write steps it one period, read returns its state. Counts the
// allocations made from the read of period `from` to the last write.
class TwinHardware final : public HardwareInterface {
 public:
  TwinHardware(Plant& plant, const Config& cfg) : plant_(plant), cfg_(cfg) {}
  int num_joints() const override { return 2; }
  std::string name() const override { return "twin"; }
  bool provides_velocity() const override { return true; }
  void start(VecRef q0, VecRef dq0) override {
    plant_.reset(cfg_.plant.initial_q, cfg_.plant.initial_dq);
    q0 = plant_.q();
    dq0 = plant_.dq();
  }
  bool read(VecRef q, VecRef dq) override {
    if (++reads_ == from) start_count_ = g_allocations.load();
    if (fail_after > 0 && reads_ >= fail_after) {
      q[0] = 1e3;  // an encoder jump
    } else {
      q = plant_.q();
    }
    dq = plant_.dq();
    last_dq = dq;
    return true;
  }
  bool write(const VecCRef& tau) override {
    last_tau = tau;
    plant_.step(tau, cfg_.simulation.sample_time, cfg_.simulation.substeps);
    end_count_ = g_allocations.load();
    return true;
  }
  void stop() override {}
  long allocations() const { return end_count_ - start_count_; }
  long from = 10, fail_after = 0;
  Vec last_tau = Vec::Zero(2), last_dq = Vec::Zero(2);

 private:
  Plant& plant_;
  const Config& cfg_;
  long reads_ = 0, start_count_ = 0, end_count_ = 0;
};

// A sink that keeps counts only (writing allocates nothing).
class CountingSink final : public LogSink {
 public:
  void begin(const std::vector<std::string>& c) override { columns = c.size(); }
  void row(const double* v, std::size_t n) override {
    ++rows;
    last_t = v[0];
    EXPECT_EQ(n, columns);
  }
  std::size_t columns = 0;
  long rows = 0;
  double last_t = -1;
};

HardwareRunOptions options(const Config& cfg) {
  HardwareRunOptions o;
  o.realtime.period = cfg.simulation.sample_time;
  o.duration = cfg.simulation.duration;
  o.safety = safety_limits(cfg);
  return o;
}

TEST(RunOnHardware, NoAllocationInsideThePeriodAndTheOfflineResult) {
  Config cfg = load_config();
  cfg.simulation.duration = 1.0;
  Scenario sc = build_scenario(cfg);
  Scenario twin = build_scenario(cfg);  // its plant is the "arm"
  TwinHardware hw(*twin.plant, cfg);
  CountingSink sink;
  const HardwareRunResult r = run_on_hardware(sc, hw, options(cfg), &sink);
  if (test::alloc_counting_available()) {
    EXPECT_EQ(hw.allocations(), 0) << "allocations inside the periods";
  }
  EXPECT_EQ(r.metrics.status, "completed");
  EXPECT_EQ(r.timing.periods, 1001);
  EXPECT_EQ(sink.rows, 1001);
  EXPECT_DOUBLE_EQ(sink.last_t, 1.0);
  EXPECT_EQ(r.log_dropped, 0);
  const Metrics offline = simulate(cfg);
  EXPECT_EQ(r.metrics.rms_error, offline.rms_error);  // the same loop, bit for bit
  EXPECT_EQ(r.metrics.theta_final, offline.theta_final);
  EXPECT_EQ(r.metrics.max_abs_tau, offline.max_abs_tau);
  EXPECT_EQ(r.metrics.energy, offline.energy);
  EXPECT_EQ(r.metrics.V_max_increase, offline.V_max_increase);
  ASSERT_EQ(r.metrics.settle_time.size(), offline.settle_time.size());
  for (std::size_t i = 0; i < offline.settle_time.size(); ++i) {  // NaN (never settled) or equal
    EXPECT_TRUE(r.metrics.settle_time[i] == offline.settle_time[i] ||
                (std::isnan(r.metrics.settle_time[i]) && std::isnan(offline.settle_time[i])));
  }
  EXPECT_TRUE(std::isnan(r.metrics.pe_min_eig));  // the PE report is simulate's only
}

TEST(RunOnHardware, AFaultWritesTheSafeTorqueInTheSamePeriodAndStops) {
  Config cfg = load_config();
  cfg.simulation.duration = 1.0;
  Scenario sc = build_scenario(cfg);
  Scenario twin = build_scenario(cfg);
  TwinHardware hw(*twin.plant, cfg);
  hw.fail_after = 300;
  CountingSink sink;
  const HardwareRunResult r = run_on_hardware(sc, hw, options(cfg), &sink);
  EXPECT_EQ(r.metrics.status, "stopped");
  EXPECT_EQ(r.safety.reason, SafetyReason::kEncoderJump);
  EXPECT_EQ(r.stop_period, 300);  // period k makes read number k (period 0 uses start's state)
  EXPECT_EQ(sink.rows, 301);      // the log is kept up to and including the stop period
  // The last torque written is the safe action: joint 1's reading jumped (its velocity estimate
  // is huge), so no torque there — damping on it used to write −200 N·m, the limit; joint 2's
  // reading is plausible, so −K_D q̇_m, which opposes its true motion, within 2 · 10 N·m.
  EXPECT_EQ(hw.last_tau[0], 0.0);
  EXPECT_GT(std::abs(hw.last_tau[1]), 0.0);
  EXPECT_LT(hw.last_tau[1] * hw.last_dq[1], 0.0);
  EXPECT_LE(std::abs(hw.last_tau[1]), 20.0);
  // metrics.json's safety_event, as simulate writes it (joints numbered from 1).
  EXPECT_EQ(r.metrics.stop_reason, "encoder_jump");
  EXPECT_EQ(r.metrics.safety_reason, "encoder_jump");
  EXPECT_EQ(r.metrics.safety_joint, 1);
  EXPECT_DOUBLE_EQ(r.metrics.safety_time, 0.3);
  EXPECT_GT(r.metrics.safety_value, 900.0);  // the jump, 10³ rad minus where the joint was
  EXPECT_NE(to_json(r.metrics).find("\"safety_event\": {\"reason\": \"encoder_jump\""),
            std::string::npos);
}

TEST(RunOnHardware, ATripInTheLastPeriodStopsTheRun) {
  Config cfg = load_config();
  cfg.simulation.duration = 0.2;
  Scenario sc = build_scenario(cfg);
  Scenario twin = build_scenario(cfg);
  TwinHardware hw(*twin.plant, cfg);
  hw.fail_after = 200;  // the read of period N = 200, the last one
  const HardwareRunResult r = run_on_hardware(sc, hw, options(cfg));
  EXPECT_EQ(r.metrics.status, "stopped");
  EXPECT_EQ(r.metrics.stop_reason, "encoder_jump");
  EXPECT_EQ(r.stop_period, 200);
}

TEST(RunOnHardware, AStopRequestIsInterruptedNotASafetyEvent) {
  // SIGINT/SIGTERM set the flag: the safe torque is written and the run stops with
  // stop_reason "interrupted", as simulate's; an operator's stop is not a fault, so there is no
  // safety_event (simulate writes none either).
  Config cfg = load_config();
  cfg.simulation.duration = 1.0;
  Scenario sc = build_scenario(cfg);
  Scenario twin = build_scenario(cfg);
  TwinHardware hw(*twin.plant, cfg);
  const std::atomic<bool> stop{true};
  const HardwareRunResult r = run_on_hardware(sc, hw, options(cfg), nullptr, &stop);
  EXPECT_EQ(r.metrics.status, "stopped");
  EXPECT_EQ(r.metrics.stop_reason, "interrupted");
  EXPECT_EQ(r.safety.reason, SafetyReason::kInterrupted);
  EXPECT_TRUE(r.metrics.safety_reason.empty());
  EXPECT_EQ(to_json(r.metrics).find("safety_event"), std::string::npos);
  EXPECT_EQ(r.stop_period, 0);
}

// A signal that comes while the reply is awaited cuts the wait short (the read returns without
// fresh data): that is the operator's stop, not a lost connection, even with max_missed 0.
class SignalledHardware final : public HardwareInterface {
 public:
  explicit SignalledHardware(std::atomic<bool>& stop) : stop_(stop) {}
  int num_joints() const override { return 2; }
  std::string name() const override { return "signalled"; }
  bool provides_velocity() const override { return true; }
  void start(VecRef q0, VecRef dq0) override {
    q0 << 0.0, 0.0;
    dq0.setZero();
  }
  bool read(VecRef, VecRef) override {
    if (++reads_ < 5) return true;
    stop_ = true;  // the signal handler ran during this wait
    return false;
  }
  bool write(const VecCRef&) override { return true; }
  void stop() override {}

 private:
  std::atomic<bool>& stop_;
  long reads_ = 0;
};

TEST(RunOnHardware, AStopThatCutsAWaitShortIsInterruptedNotAMissedReply) {
  Config cfg = load_config();
  cfg.simulation.duration = 1.0;
  Scenario sc = build_scenario(cfg);
  std::atomic<bool> stop{false};
  SignalledHardware hw(stop);
  HardwareRunOptions o = options(cfg);
  o.max_missed = 0;
  const HardwareRunResult r = run_on_hardware(sc, hw, o, nullptr, &stop);
  EXPECT_EQ(r.metrics.stop_reason, "interrupted");
  EXPECT_EQ(r.missed_replies, 0);
  EXPECT_EQ(r.stop_period, 5);
}

}  // namespace
}  // namespace cadapt
