// Real-time claims as tests: the control step and the plant step allocate nothing (the
// two-link fast paths and the generic paths), and neither does writing a log row.
//
// Every heap allocation of the process is counted (tests/alloc_counter.hpp interposes the C
// allocator over glibc's); the counter must not move across 10⁴ control + plant steps.

#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>

#include "alloc_counter.hpp"
#include "cadapt/config/factory.hpp"
#include "cadapt/io/csv_log.hpp"
#include "cadapt/io/metrics_json.hpp"
#include "cadapt/model/two_link_arm.hpp"
#include "cadapt/sim/mujoco_plant.hpp"

using cadapt::test::g_allocations;

namespace cadapt {
namespace {

class NoAllocation : public ::testing::TestWithParam<std::vector<std::string>> {};

const std::vector<std::string> kPanda{"robot.model=urdf",
                                      "robot.urdf=" CADAPT_SOURCE_DIR "/models/panda.urdf",
                                      "plant.friction.model=sigmoid"};
std::vector<std::string> with(std::vector<std::string> base, const std::string& more) {
  base.push_back(more);
  return base;
}

TEST_P(NoAllocation, ControlAndPlantSteps) {
  if (!test::alloc_counting_available())
    GTEST_SKIP() << "allocation counting is off under the sanitizers";
  Scenario sc = build_scenario(parse_config("", GetParam()));
  const int n = sc.model->num_joints();
  TrajectoryPoint ref(n);
  Vec q_m = Vec::Zero(n), dq_m = Vec::Zero(n), tau = Vec::Zero(n);
  sc.plant->reset(Vec::Zero(n), Vec::Zero(n));
  sc.sensors->reset(Vec::Zero(n), Vec::Zero(n));
  sc.controller->reset(0.0, Vec::Zero(n), Vec::Zero(n));
  const double Ts = sc.settings.sample_time;
  const long before = g_allocations.load();
  for (int k = 0; k < 10000; ++k) {
    const double t = k * Ts;
    sc.sensors->measure(sc.plant->q(), sc.plant->dq(), q_m, dq_m);
    sc.trajectory->evaluate(t, ref);
    sc.controller->update(t, q_m, dq_m, ref, tau);
    sc.plant->step(tau, Ts, sc.settings.substeps);
  }
  const long after = g_allocations.load();
  EXPECT_EQ(after - before, 0) << "allocations in 10^4 control + plant steps";
  // The counter works: an Eigen allocation and an operator new outside the loop are both seen.
  {
    Vec v(100);
    v.setZero();
    EXPECT_EQ(g_allocations.load(), after + 1);
    auto p = std::make_unique<int>(3);
    EXPECT_EQ(g_allocations.load(), after + 2);
  }
}

// The run-time-size instantiations (any arm but one with two joints and four parameters) are
// allocation-free too: the plant's RK4 and the paper's law with Eigen's LLT for the solve.
TEST(NoAllocationGenericPath, ControlAndPlantSteps) {
  if (!test::alloc_counting_available())
    GTEST_SKIP() << "allocation counting is off under the sanitizers";
  const Config cfg = load_config();
  auto model = std::make_shared<TwoLinkArm>();
  auto composite = std::make_unique<CompositeAdaptiveController>(model, paper_gains(), [] {
    CompositeOptions o;
    o.torque_limits = Eigen::Vector2d(200.0, 30.0);
    return o;
  }());
  composite->use_dynamic_sizes();
  std::unique_ptr<Controller> ctrl = std::move(composite);
  SimulatedPlant plant(model, std::make_shared<PaperFriction>(paper_friction_parameters()),
                       cfg.robot.torque_limits);
  plant.use_dynamic_sizes();
  const SmoothMultisineTrajectory traj(paper_trajectory_parameters());
  TrajectoryPoint ref(2);
  Vec tau = Vec::Zero(2);
  plant.reset(Vec::Zero(2), Vec::Zero(2));
  ctrl->reset(0.0, Vec::Zero(2), Vec::Zero(2));
  const long before = g_allocations.load();
  for (int k = 0; k < 10000; ++k) {
    const double t = k * 1e-3;
    traj.evaluate(t, ref);
    ctrl->update(t, plant.q(), plant.dq(), ref, tau);
    plant.step(tau, 1e-3, 10);
  }
  EXPECT_EQ(g_allocations.load() - before, 0) << "allocations in 10^4 generic steps";
  EXPECT_TRUE(plant.q().allFinite());
}

// The MuJoCo plant's step (in a build with MuJoCo): mj_step works in mjData's preallocated
// arena, the friction and the clipping in workspace sized at construction.
TEST(NoAllocationMujoco, PlantSteps) {
  if (!test::alloc_counting_available())
    GTEST_SKIP() << "allocation counting is off under the sanitizers";
  if (!mujoco_available()) GTEST_SKIP() << "this build of cadapt has no MuJoCo";
  const Config cfg = load_config();
  MujocoPlant plant(mjcf_two_link(), std::make_shared<PaperFriction>(paper_friction_parameters()),
                    cfg.robot.torque_limits);
  Vec tau = Vec::Zero(2);
  plant.reset(Vec::Zero(2), Vec::Zero(2));
  const long before = g_allocations.load();
  for (int k = 0; k < 10000; ++k) {
    tau[0] = 20.0 * std::sin(1e-3 * k);
    tau[1] = 3.0 * std::cos(2e-3 * k);
    plant.step(tau, 1e-3, 10);
  }
  EXPECT_EQ(g_allocations.load() - before, 0) << "allocations in 10^4 MuJoCo plant steps";
  EXPECT_TRUE(plant.q().allFinite());
}

// Logging streams through the writer's fixed buffer: a row (including the values formatted by
// fmt's fallback: NaN, infinities, tiny and huge magnitudes) allocates nothing.
TEST(NoAllocationLog, CsvRows) {
  if (!test::alloc_counting_available())
    GTEST_SKIP() << "allocation counting is off under the sanitizers";
  CsvLogWriter log("/dev/null");
  log.begin({"a", "b", "c", "d", "e", "f"});
  using limits = std::numeric_limits<double>;
  const double row[] = {1.234567891,         -1e-20, limits::quiet_NaN(),
                        -limits::infinity(), 3e300,  123456789.25};
  const long before = g_allocations.load();
  for (int k = 0; k < 100000; ++k) log.row(row, 6);  // 100 000 rows: several buffer flushes
  EXPECT_EQ(g_allocations.load() - before, 0) << "allocations in 10^5 log rows";
  log.end();
}

// A sink that keeps nothing (the loop's own row buffer is what is exercised).
class DiscardLog final : public LogSink {
 public:
  void begin(const std::vector<std::string>&) override {}
  void row(const double* values, std::size_t count) override { last_ = values[count - 1]; }
  double last_ = 0.0;
};

// The whole closed loop of `simulate` — sensors, controller, supervisor, plant, the run's
// monitors (metrics, the Lyapunov function's M(q)), the persistent-excitation report with its
// window filled and sliding, the log rows — allocates per run, never per period: a run twice
// as long makes the same number of allocations.
TEST(NoAllocationClosedLoop, AllocationsDoNotGrowWithTheRun) {
  if (!test::alloc_counting_available())
    GTEST_SKIP() << "allocation counting is off under the sanitizers";
  for (const auto& base : {std::vector<std::string>{}, kPanda}) {
    auto allocations = [&](const std::string& duration) {
      const auto set =
          with(with(base, "simulation.pe_window=0.1"), "simulation.duration=" + duration);
      Scenario sc = build_scenario(parse_config("", set));
      DiscardLog log;
      const long before = g_allocations.load();
      const Metrics m = simulate(sc, &log);
      const long count = g_allocations.load() - before;
      EXPECT_EQ(m.status, "completed");
      EXPECT_TRUE(std::isfinite(m.pe_min_eig));
      return count;
    };
    const long short_run = allocations("0.3"), long_run = allocations("0.6");
    EXPECT_EQ(long_run, short_run) << "allocations per period (" << base.size() << " --set)";
    EXPECT_GT(short_run, 0);  // the counter sees the run's own allocations
  }
}

INSTANTIATE_TEST_SUITE_P(
    EveryControllerVariant, NoAllocation,
    ::testing::Values(
        std::vector<std::string>{}, std::vector<std::string>{"controller.update=euler"},
        std::vector<std::string>{"controller.regressor=paper"},
        std::vector<std::string>{"controller.type=composite"},
        std::vector<std::string>{"controller.type=slotine_li"},
        std::vector<std::string>{"controller.type=pd_gravity"},
        std::vector<std::string>{"controller.type=computed_torque"},
        std::vector<std::string>{"controller.type=computed_torque", "controller.model_error=0.2"},
        std::vector<std::string>{"controller.type=composite_friction_lumped"},
        std::vector<std::string>{"controller.type=composite_friction_lumped",
                                 "controller.update=euler"},
        std::vector<std::string>{"controller.composite_friction_terms=true"},
        std::vector<std::string>{"controller.dead_zone=0.01"},
        std::vector<std::string>{"controller.type=composite_friction_lumped",
                                 "controller.dead_zone=0.01"},
        std::vector<std::string>{"controller.friction_filter_argument=reference"},
        // The adaptation laws (docs/theory.md §6.8), fixed-size on the twin.
        std::vector<std::string>{"controller.adaptation=least_squares"},
        std::vector<std::string>{"controller.adaptation=least_squares",
                                 "controller.least_squares.forgetting=0"},
        std::vector<std::string>{"controller.adaptation=memory"},
        std::vector<std::string>{"controller.adaptation=memory", "controller.type=composite",
                                 "controller.dead_zone=0.01"},
        std::vector<std::string>{"plant.friction.model=none", "sensors.velocity=ideal"},
        std::vector<std::string>{"plant.friction.model=stribeck"},
        std::vector<std::string>{"plant.friction.model=lugre"},
        std::vector<std::string>{"plant.friction.model=lugre",
                                 "plant.friction.variation.type=drift"},
        // The Panda from URDF (48 base parameters: the implicit update's Woodbury
        // path), its sigmoid friction, and the baselines on the chain.
        kPanda, with(kPanda, "controller.update=euler"),
        with(kPanda, "controller.type=computed_torque"), with(kPanda, "controller.type=pd_gravity"),
        with(kPanda, "controller.type=composite_friction_lumped"),
        with(kPanda, "controller.adaptation=least_squares"),
        with(kPanda, "controller.adaptation=memory")));

}  // namespace
}  // namespace cadapt
