// The safety supervisor (every reason it trips for, the safe actions, latching), fault injection
// (what the supervisor does for each fault type), and parameter projection under noise without
// persistent excitation over a one-hour run.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "cadapt/config/factory.hpp"
#include "cadapt/io/csv_log.hpp"
#include "cadapt/io/metrics_json.hpp"
#include "cadapt/safety/supervisor.hpp"

namespace cadapt {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

SafetyLimits twin_limits() {
  SafetyLimits l;
  l.position_min = Vec::Constant(2, -3.0);
  l.position_max = Vec::Constant(2, 3.0);
  l.velocity_max = Vec::Constant(2, 10.0);
  l.max_position_step = Vec::Constant(2, 0.05);
  l.max_tracking_error = Vec::Constant(2, 0.5);
  l.theta_min = Vec::Constant(4, -10.0);
  l.theta_max = Vec::Constant(4, 10.0);
  l.fc_min = Vec::Constant(2, -10.0);
  l.fc_max = Vec::Constant(2, 10.0);
  l.fv_min = Vec::Constant(2, -10.0);
  l.fv_max = Vec::Constant(2, 10.0);
  l.max_saturation_time = 0.1;
  l.damping = Eigen::Vector2d(20.0, 2.0);
  return l;
}

struct Case {
  Vec q = Vec::Zero(2), dq = Vec::Zero(2), qd = Vec::Zero(2), tau = Vec::Zero(2);
  ControllerDiagnostics d;
  Case() {
    d.theta = Vec::Zero(4);
    d.fc = Vec::Zero(2);
    d.fv = Vec::Zero(2);
  }
};

// One check after a clean first period; returns the supervisor for inspection.
SafetySupervisor check_once(const Case& c, SafetyLimits lim = twin_limits()) {
  SafetySupervisor sup(2, 4, lim, Eigen::Vector2d(200.0, 30.0), 1e-3);
  sup.reset(Vec::Zero(2));
  Vec tau = c.tau;
  sup.check(0.001, c.q, c.dq, c.qd, c.d, tau);
  return sup;
}

void expect_trip(const Case& c, SafetyReason reason, int joint) {
  const SafetySupervisor sup = check_once(c);
  EXPECT_TRUE(sup.tripped());
  EXPECT_EQ(sup.event().reason, reason) << to_string(sup.event().reason);
  EXPECT_EQ(sup.event().joint, joint);
  EXPECT_DOUBLE_EQ(sup.event().time, 0.001);
}

TEST(SafetySupervisor, EveryReason) {
  Case c;
  EXPECT_FALSE(check_once(c).tripped());
  c.q[1] = kNaN;
  expect_trip(c, SafetyReason::kNonFiniteMeasurement, 1);
  c = Case{};
  c.tau[0] = kNaN;
  expect_trip(c, SafetyReason::kNonFiniteCommand, 0);
  c = Case{};
  c.q[1] = 0.06;  // from 0 in one period
  c.qd[1] = 0.06;
  expect_trip(c, SafetyReason::kEncoderJump, 1);
  c = Case{};
  c.d.theta[2] = kNaN;
  expect_trip(c, SafetyReason::kEstimateNonFinite, -1);
  c = Case{};
  c.dq[0] = -11.0;
  expect_trip(c, SafetyReason::kVelocityLimit, 0);
  c = Case{};
  c.qd[1] = 0.6;
  expect_trip(c, SafetyReason::kTrackingError, 1);
  c = Case{};
  c.d.fc[1] = 11.0;
  expect_trip(c, SafetyReason::kEstimateOutOfBounds, 1);
  c = Case{};
  c.d.theta[3] = -11.0;
  expect_trip(c, SafetyReason::kEstimateOutOfBounds, 3);

  // Position limit: a supervisor whose previous reading is near the limit.
  SafetySupervisor sup(2, 4, twin_limits(), Eigen::Vector2d(200.0, 30.0), 1e-3);
  sup.reset(Eigen::Vector2d(2.99, 0.0));
  Case p;
  p.q << 3.01, 0.0;
  p.qd = p.q;
  Vec tau = p.tau;
  sup.check(0.001, p.q, p.dq, p.qd, p.d, tau);
  EXPECT_EQ(sup.event().reason, SafetyReason::kPositionLimit);
  EXPECT_EQ(sup.event().joint, 0);
}

TEST(SafetySupervisor, SaturationTimeoutAfterConfiguredTime) {
  SafetySupervisor sup(2, 4, twin_limits(), Eigen::Vector2d(200.0, 30.0), 1e-3);
  sup.reset(Vec::Zero(2));
  Case c;
  int periods = 0;
  while (!sup.tripped() && periods < 1000) {
    Vec tau = Eigen::Vector2d(0.0, 30.0);  // joint 2 pinned at its limit
    sup.check(periods * 1e-3, c.q, c.dq, c.qd, c.d, tau);
    ++periods;
  }
  EXPECT_EQ(sup.event().reason, SafetyReason::kSaturationTimeout);
  EXPECT_EQ(sup.event().joint, 1);
  EXPECT_EQ(periods, 101);  // 0.1 s at the limit is allowed, the next period is not
}

TEST(SafetySupervisor, SafeActionsAndLatching) {
  Case c;
  c.dq << 1.0, -20.0;  // velocity fault on joint 2
  SafetyLimits lim = twin_limits();
  lim.velocity_max = Vec::Constant(2, 30.0);
  lim.max_tracking_error = Vec();  // disabled
  c.q[0] = kNaN;                   // the first fault found is the one kept
  SafetySupervisor sup(2, 4, lim, Eigen::Vector2d(200.0, 30.0), 1e-3);
  sup.reset(Vec::Zero(2));
  Vec tau = Eigen::Vector2d(50.0, 5.0);
  EXPECT_FALSE(sup.check(0.5, c.q, c.dq, c.qd, c.d, tau));
  EXPECT_EQ(sup.event().reason, SafetyReason::kNonFiniteMeasurement);
  // Damping τ = −K_D q̇ on the plausible joint 2, within its safe torque min(30, 2 · 30) = 30 N·m
  // (+40 wanted); joint 1's reading is not finite, so it gets none.
  EXPECT_DOUBLE_EQ(tau[0], 0.0);
  EXPECT_DOUBLE_EQ(tau[1], 30.0);
  EXPECT_DOUBLE_EQ(sup.safe_torque()[0], 200.0);  // min(200, 20 · 30)
  EXPECT_DOUBLE_EQ(sup.safe_torque()[1], 30.0);   // min(30, 2 · 30)
  // Latched: a later, clean period keeps the safe action and the first event.
  Case clean;
  tau = Eigen::Vector2d(50.0, 5.0);
  EXPECT_FALSE(sup.check(0.6, clean.q, clean.dq, clean.qd, clean.d, tau));
  EXPECT_EQ(sup.event().time, 0.5);
  EXPECT_EQ(tau.norm(), 0.0);  // q̇ = 0 → no damping torque
  // Zero-torque action; an external trip.
  lim.action = SafeAction::kZeroTorque;
  SafetySupervisor zero(2, 4, lim, Eigen::Vector2d(200.0, 30.0), 1e-3);
  zero.reset(Vec::Zero(2));
  zero.trip(1.0, SafetyReason::kExternal);
  tau = Eigen::Vector2d(50.0, 5.0);
  zero.check(1.001, clean.q, clean.dq, clean.qd, clean.d, tau);
  EXPECT_EQ(tau.norm(), 0.0);
  EXPECT_EQ(to_string(zero.event().reason), "external_stop");
}

TEST(SafetySupervisor, TheSafeActionUsesOnlyPlausibleReadings) {
  // A spoofed state: both positions read 1e6 rad, with the velocities an estimator would make
  // of that. Damping on it used to command (−200, −30) N·m, the limits; neither reading is
  // plausible, so neither joint gets torque.
  SafetySupervisor sup(2, 4, twin_limits(), Eigen::Vector2d(200.0, 30.0), 1e-3);
  sup.reset(Vec::Zero(2));
  Case c;
  c.q << 1e6, 1e6;
  c.dq << 7e8, 7e8;
  c.qd = Vec::Zero(2);
  Vec tau = Eigen::Vector2d(50.0, 5.0);
  sup.check(0.001, c.q, c.dq, c.qd, c.d, tau);
  EXPECT_EQ(sup.event().reason, SafetyReason::kEncoderJump);
  EXPECT_EQ(tau[0], 0.0);
  EXPECT_EQ(tau[1], 0.0);

  // An encoder glitch on joint 2 (0.2 rad for one period) while both joints move at −1 rad/s:
  // the jump trips the supervisor, the velocity estimate rings (+140, −100, −30, −9, …). Joint 2
  // gets no torque until its reading has been plausible (|q̇| ≤ 10 rad/s, no jump) for
  // retrust_time = 5 periods; joint 1 is damped throughout. A second lapse (a spike beyond
  // velocity_max in the hold) marks joint 2's sensor as failing: no torque from then on.
  SafetyLimits lim = twin_limits();
  lim.max_tracking_error = Vec();
  lim.retrust_time = 0.005;
  SafetySupervisor g(2, 4, lim, Eigen::Vector2d(200.0, 30.0), 1e-3);
  g.reset(Vec::Zero(2));
  const double v2[] = {140.0, -100.0, -30.0, -9.0, -3.0, -1.5, -1.1, -1.0, -1.0,
                       12.0,  -1.0,   -1.0,  -1.0, -1.0, -1.0, -1.0, -1.0, -1.0};
  const double glitch[] = {0.2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  for (int k = 0; k < 18; ++k) {
    Case p;
    const double t = (k + 1) * 1e-3;
    p.q << -t, -t + glitch[k];
    p.qd = p.q;
    p.dq << -1.0, v2[k];
    tau = Eigen::Vector2d(50.0, 5.0);
    g.check(t, p.q, p.dq, p.qd, p.d, tau);
    ASSERT_TRUE(g.tripped());
    EXPECT_DOUBLE_EQ(tau[0], 20.0) << "period " << k;  // −20 · (−1)
    // Plausible from period 3 (−9 rad/s) on: trusted again at the 5th plausible period (k = 7),
    // until the second lapse at k = 9, for good.
    const bool damped = (k >= 7 && k <= 8);
    EXPECT_EQ(g.trusted(1), damped) << "period " << k;
    EXPECT_DOUBLE_EQ(tau[1], damped ? -2.0 * v2[k] : 0.0) << "period " << k;
  }
}

// A false but plausible reading (joint 1 reads +9 rad/s, below velocity_max, while the arm is
// at rest) cannot be told from a true one: the damping action commands −D_1 · 9 = −180 N·m, the
// bound docs/safety.md gives for it (within the safe torque min(torque limit, D · velocity_max)
// = 200 N·m). What that torque can do is bounded by safety.damping's own check (D_i ≤ J_i /
// T_s, config_test): one period of it changes the twin's joint 1 (J_1 ≥ 0.728 kg m²) by at
// most 1e-3 · 180 / 0.728 = 0.25 rad/s, less than the 9 rad/s it was meant to stop.
TEST(SafetySupervisor, APlausibleFalseReadingGetsTheDampingOfThatReading) {
  SafetySupervisor sup(2, 4, twin_limits(), Eigen::Vector2d(200.0, 30.0), 1e-3);
  sup.reset(Vec::Zero(2));
  sup.trip(0.0, SafetyReason::kExternal);
  Case c;
  c.dq << 9.0, 0.0;
  Vec tau = Eigen::Vector2d(50.0, 5.0);
  // Trusted once plausible for retrust_time (6 periods at 1 kHz) after the trip.
  for (int k = 1; k <= 6; ++k) sup.check(k * 1e-3, c.q, c.dq, c.qd, c.d, tau);
  ASSERT_TRUE(sup.trusted(0));
  EXPECT_DOUBLE_EQ(tau[0], -180.0);
  EXPECT_EQ(tau[1], 0.0);
  EXPECT_LE(std::abs(tau[0]), sup.safe_torque()[0]);
  EXPECT_DOUBLE_EQ(sup.safe_torque()[0], 200.0);
  EXPECT_LT(1e-3 * std::abs(tau[0]) / 0.728, 9.0);
}

TEST(SafetySupervisor, DisabledNeverTrips) {
  SafetyLimits lim = twin_limits();
  lim.enabled = false;
  Case c;
  c.q[0] = kNaN;
  EXPECT_FALSE(check_once(c, lim).tripped());
}

// --- fault injection in the simulated loop ---------------------------------------------------

Metrics run_with_fault(const std::string& fault, MemoryLog* log = nullptr) {
  return simulate(parse_config("", {"simulation.duration=10", "faults=[" + fault + "]"}), log);
}

TEST(FaultInjection, NanStopsTheArmAtOnce) {
  MemoryLog log;
  const Metrics m = run_with_fault("{type: nan, joint: 1, at: 2.0}", &log);
  EXPECT_EQ(m.status, "stopped");
  EXPECT_EQ(m.safety_reason, "non_finite_measurement");
  EXPECT_EQ(m.safety_joint, 1);
  EXPECT_NEAR(m.safety_time, 2.0, 1e-9);
  // The log is kept up to the end of the 0.5 s hold; from the fault on the torque is the damping
  // action (joint 1's reading is NaN, so it gets no torque at all).
  EXPECT_NEAR(log.series("t").back(), 2.5, 1e-9);
  const auto tau1 = log.series("tau1");
  for (std::size_t k = 2000; k < tau1.size(); ++k) ASSERT_EQ(tau1[k], 0.0) << "row " << k;
}

TEST(FaultInjection, GlitchIsAnEncoderJump) {
  const Metrics m =
      run_with_fault("{type: glitch, joint: 2, at: 3.0, duration: 0, magnitude: 0.2}");
  EXPECT_EQ(m.safety_reason, "encoder_jump");
  EXPECT_EQ(m.safety_joint, 2);
  EXPECT_NEAR(m.safety_time, 3.0, 1e-9);
}

TEST(FaultInjection, DropoutEndsInATrackingErrorStop) {
  // A frozen joint-1 encoder is invisible by itself; the controller then drives the arm away and
  // the tracking-error bound stops it (joint 2 first, 0.23 s later, when written).
  const Metrics m = run_with_fault("{type: dropout, joint: 1, at: 2.0}");
  EXPECT_EQ(m.safety_reason, "tracking_error");
  EXPECT_GT(m.safety_time, 2.0);
  EXPECT_LT(m.safety_time, 3.0);
}

TEST(FaultInjection, TorqueLossEndsInATrackingErrorStop) {
  const Metrics m = run_with_fault("{type: torque_loss, joint: 2, at: 2.0}");
  EXPECT_EQ(m.safety_reason, "tracking_error");
  EXPECT_EQ(m.safety_joint, 2);
  EXPECT_LT(m.safety_time, 3.0);
}

TEST(FaultInjection, SmallNoiseIsToleratedLargeNoiseIsNot) {
  const Metrics small = run_with_fault("{type: noise, joint: 1, at: 0, std: 0.0001}");
  EXPECT_EQ(small.status, "completed");
  EXPECT_TRUE(small.safety_reason.empty());
  const Metrics large = run_with_fault("{type: noise, joint: 1, at: 1.0, std: 0.05}");
  EXPECT_EQ(large.status, "stopped");
  // 5 cm of noise per sample looks like 50 rad/s to the velocity estimator.
  EXPECT_EQ(large.safety_reason, "velocity_limit");
  EXPECT_NEAR(large.safety_time, 1.0, 1e-9);
}

TEST(FaultInjection, ForwardEulerDivergenceIsCaughtBeforeNaN) {
  const Metrics m = simulate(parse_config("", {"controller.update=euler"}));
  EXPECT_EQ(m.status, "stopped");
  EXPECT_FALSE(m.safety_reason.empty());
  EXPECT_LT(m.safety_time, 2.0);
}

TEST(FaultInjection, ATripStopsTheRunWhateverTimeIsLeft) {
  // A fault 0.2 s before the end (the 0.5 s hold cannot finish) and one in the very last
  // period: both runs are stopped by the trip, as one at 2 s is. They used to say "completed".
  for (const double at : {4.8, 5.0}) {
    SCOPED_TRACE(at);
    const Metrics m =
        simulate(parse_config("", {"simulation.duration=5",
                                   fmt::format("faults=[{{type: nan, joint: 1, at: {}}}]", at)}));
    EXPECT_EQ(m.status, "stopped");
    EXPECT_EQ(m.stop_reason, "non_finite_measurement");
    EXPECT_NEAR(m.stop_time, at, 1e-9);
    EXPECT_EQ(m.safety_reason, "non_finite_measurement");
    EXPECT_TRUE(std::isnan(m.settle_time[0]));  // a stopped run has no settle time
  }
}

// --- the safe action never adds energy ----------------------------------------------------------

// Mechanical energy of the true arm, ½ q̇ᵀ M(q) q̇ + P(q) − P(q_ref), from the model's M and g
// only: the potential difference is the line integral of the gravity torque g = ∂P/∂q along the
// segment from q_ref to q (8-point Gauss–Legendre; g is a sum of sines, so this is exact to
// rounding for segments of a few radians).
double energy(const RobotModel& model, const Vec& q, const Vec& dq, const Vec& q_ref) {
  static constexpr double kX[] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                  0.9602898564975363};
  static constexpr double kW[] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                  0.1012285362903763};
  const Eigen::Index n = q.size();
  const auto data = model.make_data();
  Mat M(n, n);
  model.mass_matrix(*data, q, M);
  const Vec dqv = q - q_ref;
  Vec g(n);
  double P = 0.0;
  for (int j = 0; j < 4; ++j) {
    for (const double x : {-kX[j], kX[j]}) {
      model.gravity(*data, q_ref + 0.5 * (1.0 + x) * dqv, g);
      P += 0.5 * kW[j] * g.dot(dqv);
    }
  }
  return 0.5 * dq.dot(M * dq) + P;
}

TEST(SafeAction, TheEnergyFunctionIsConservedByTheFrictionlessArm) {
  // The oracle of the test below: with τ = 0 and no friction the arm's energy is constant.
  const Config cfg = load_config();
  const Scenario sc = build_scenario(cfg);
  SimulatedPlant arm(sc.model, std::make_shared<NoFriction>(2), cfg.robot.torque_limits);
  const Vec q0 = Eigen::Vector2d(0.3, -0.4);
  arm.reset(q0, Eigen::Vector2d(1.0, -2.0));
  const double E0 = energy(*sc.model, arm.q(), arm.dq(), q0);
  double worst = 0.0, moved = 0.0;
  for (int k = 0; k < 2000; ++k) {
    arm.step(Vec::Zero(2), 1e-3, 10);
    worst = std::max(worst, std::abs(energy(*sc.model, arm.q(), arm.dq(), q0) - E0));
    moved = std::max(moved, (arm.q() - q0).norm());
  }
  EXPECT_GT(moved, 1.0);  // a real swing, with potential and kinetic energy exchanged
  EXPECT_LT(worst, 1e-7 * std::abs(E0));
}

TEST(SafeAction, TheArmsEnergyDoesNotGrowDuringTheHoldForAnyFault) {
  // For every fault type, and a spoofed state (both encoders read 10⁶ rad for 0.2 s), the true
  // mechanical energy during the 0.5 s hold never exceeds its value at the trip. Before the fix
  // the damping acted on the corrupted velocity estimate: the energy rose by 0.93 J (noise of
  // 50 mrad), 0.27 J (10 mrad) and 11 J (the spoof, which drew the torque limits).
  const std::vector<std::string> faults{
      "{type: nan, joint: 1, at: 2.0}",
      "{type: glitch, joint: 2, at: 3.0, duration: 0, magnitude: 0.2}",
      "{type: dropout, joint: 1, at: 2.0}",
      "{type: torque_loss, joint: 2, at: 2.0}",
      "{type: noise, joint: 1, at: 1.0, std: 0.05}",
      "{type: noise, joint: 1, at: 1.0, std: 0.01}",
      "{type: glitch, joint: 1, at: 2.0, duration: 0.2, magnitude: 1e6}, "
      "{type: glitch, joint: 2, at: 2.0, duration: 0.2, magnitude: 1e6}"};
  for (const auto& f : faults) {
    SCOPED_TRACE(f);
    const Config cfg =
        parse_config("", {"simulation.duration=10", "log.decimation=1", "faults=[" + f + "]"});
    const Scenario sc = build_scenario(cfg);
    MemoryLog log;
    const Metrics m = simulate(cfg, &log);
    ASSERT_EQ(m.status, "stopped");
    ASSERT_FALSE(m.safety_reason.empty());
    const auto t = log.series("t"), q1 = log.series("q1"), q2 = log.series("q2"),
               dq1 = log.series("dq1"), dq2 = log.series("dq2");
    const auto trip = static_cast<std::size_t>(std::lround(m.safety_time / 1e-3));
    ASSERT_NEAR(t[trip], m.safety_time, 1e-9);
    ASSERT_GE(t.size(), trip + 500);  // the hold ran
    const Vec q_ref = Eigen::Vector2d(q1[trip], q2[trip]);
    const double E0 = energy(*sc.model, q_ref, Eigen::Vector2d(dq1[trip], dq2[trip]), q_ref);
    double rise = -1e300;
    for (std::size_t k = trip; k < t.size(); ++k) {
      const double E =
          energy(*sc.model, Eigen::Vector2d(q1[k], q2[k]), Eigen::Vector2d(dq1[k], dq2[k]), q_ref);
      rise = std::max(rise, E - E0);
    }
    EXPECT_LE(rise, 1e-9 * std::max(1.0, E0)) << "energy at the trip " << E0 << " J";
  }
}

// --- projection soak ---------------------------------------------------------------------------

// Tracks the range of every estimate over every row.
class EstimateRange final : public LogSink {
 public:
  void begin(const std::vector<std::string>& columns) override {
    for (std::size_t i = 0; i < columns.size(); ++i) {
      const auto& c = columns[i];
      if (c.rfind("theta", 0) == 0 && c.find("err") == std::string::npos) idx_.push_back(i);
      if (c == "fc1" || c == "fc2" || c == "fv1" || c == "fv2") idx_.push_back(i);
    }
    lo_.assign(idx_.size(), 1e300);
    hi_.assign(idx_.size(), -1e300);
  }
  void row(const double* v, std::size_t) override {
    for (std::size_t j = 0; j < idx_.size(); ++j) {
      lo_[j] = std::min(lo_[j], v[idx_[j]]);
      hi_[j] = std::max(hi_[j], v[idx_[j]]);
    }
  }
  std::vector<std::size_t> idx_;
  std::vector<double> lo_, hi_;  // theta1..4, fc1, fc2, fv1, fv2
};

TEST(Projection, EstimatesStayInTheirBoxOverOneHourOfNoiseWithoutExcitation) {
  // A set-point (c = 0: not persistently exciting) and encoder noise: the classic recipe for
  // parameter drift. Without projection the Coulomb estimates drift away (to hundreds of N·m, and
  // the supervisor stops the run on a saturated torque); with it, every estimate stays in its box
  // for the whole hour and the run completes.
  std::vector<std::string> base{"simulation.duration=3600",
                                "trajectory.c=[0, 0]",
                                "log.decimation=10",
                                "faults=[{type: noise, joint: 1, at: 0, std: 0.0002}, "
                                "{type: noise, joint: 2, at: 0, std: 0.0002, seed: 2}]",
                                "controller.projection.theta_max=[5, 1, 1, 10]",
                                "controller.projection.fc_max=[20, 5]",
                                "controller.projection.fv_max=[10, 2]"};
  const std::vector<double> lo{0, 0, 0, 0, 0, 0, 0, 0}, hi{5, 1, 1, 10, 20, 5, 10, 2};

  auto on = base;
  on.push_back("controller.projection.enabled=true");
  EstimateRange range;
  const Metrics m = simulate(parse_config("", on), &range);
  EXPECT_EQ(m.status, "completed") << m.stop_reason;
  ASSERT_EQ(range.lo_.size(), 8u);
  for (std::size_t j = 0; j < 8; ++j) {
    EXPECT_GE(range.lo_[j], lo[j]) << "estimate " << j;
    EXPECT_LE(range.hi_[j], hi[j]) << "estimate " << j;
  }

  auto off = base;
  off.push_back("simulation.duration=600");
  EstimateRange drift;
  simulate(parse_config("", off), &drift);
  bool left_the_box = false;
  for (std::size_t j = 0; j < 8; ++j) left_the_box |= drift.lo_[j] < lo[j] || drift.hi_[j] > hi[j];
  EXPECT_TRUE(left_the_box) << "the scenario no longer drifts without projection";
}

}  // namespace
}  // namespace cadapt
