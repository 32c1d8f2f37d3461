// The analytic model against MuJoCo, the independent witness (docs/mujoco.md): rigid-body terms
// at random states, open-loop forward dynamics, and the paper scenario on both backends.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include "cadapt/config/factory.hpp"
#include "cadapt/io/csv_log.hpp"
#include "cadapt/io/metrics_json.hpp"
#include "cadapt/sim/mujoco_plant.hpp"
#include "test_support.hpp"

#ifdef CADAPT_TEST_HAS_MUJOCO
#include <mujoco/mujoco.h>
#endif

namespace cadapt {
namespace {

const std::string kShippedModel = std::string(CADAPT_SOURCE_DIR) + "/models/two_link.xml";

using cadapt::test::read_text;

#define SKIP_WITHOUT_MUJOCO() \
  if (!mujoco_available()) GTEST_SKIP() << "this build of cadapt has no MuJoCo"

TEST(Mjcf, ShippedModelIsTheGeneratorsOutput) {
  // CADAPT_REGENERATE_MODELS=1 rewrites models/two_link.xml from the generator.
  if (std::getenv("CADAPT_REGENERATE_MODELS")) {
    std::ofstream(kShippedModel, std::ios::binary) << mjcf_two_link();
  }
  EXPECT_EQ(read_text(kShippedModel), mjcf_two_link())
      << "models/two_link.xml is stale: run CADAPT_REGENERATE_MODELS=1 build/mujoco_test";
}

TEST(MujocoBackend, BuildWithoutMujocoSaysSo) {
  if (mujoco_available()) GTEST_SKIP() << "this build has MuJoCo";
  try {
    build_scenario(parse_config("", {"plant.backend=mujoco"}));
    FAIL() << "expected BackendUnavailable";
  } catch (const BackendUnavailable& e) {
    EXPECT_NE(std::string(e.what()).find("has no MuJoCo"), std::string::npos) << e.what();
  }
}

#ifdef CADAPT_TEST_HAS_MUJOCO
// docs/theory.md §1.3 frames in the shipped model, which M and the bias cannot tell from their
// mirror image: at q = 0 both links hang straight down; q1 > 0 swings link 1 counter-clockwise seen
// from the front (from −y, x to the right, z up), i.e. its tip to +x; q2 is relative to link 1.
TEST(Mjcf, FramesFollowSpec) {
  char error[1000] = "";
  mjModel* m = mj_loadXML(kShippedModel.c_str(), nullptr, error, sizeof error);
  ASSERT_NE(m, nullptr) << error;
  mjData* d = mj_makeData(m);
  const TwoLinkParameters p;
  const int link1 = mj_name2id(m, mjOBJ_BODY, "link1"), link2 = mj_name2id(m, mjOBJ_BODY, "link2");
  auto check = [&](double q1, double q2) {
    d->qpos[0] = q1;
    d->qpos[1] = q2;
    mj_kinematics(m, d);
    // Joint 2 (origin of link2) at the end of link 1; centres of mass along each link.
    const double x2 = p.l1 * std::sin(q1), z2 = -p.l1 * std::cos(q1);
    EXPECT_NEAR(d->xpos[3 * link2 + 0], x2, 1e-15);
    EXPECT_NEAR(d->xpos[3 * link2 + 2], z2, 1e-15);
    EXPECT_NEAR(d->xipos[3 * link1 + 0], p.lc1 * std::sin(q1), 1e-15);
    EXPECT_NEAR(d->xipos[3 * link1 + 2], -p.lc1 * std::cos(q1), 1e-15);
    EXPECT_NEAR(d->xipos[3 * link2 + 0], x2 + p.lc2 * std::sin(q1 + q2), 1e-15);
    EXPECT_NEAR(d->xipos[3 * link2 + 2], z2 - p.lc2 * std::cos(q1 + q2), 1e-15);
    EXPECT_NEAR(d->xipos[3 * link2 + 1], 0.0, 1e-15);  // planar: y = 0
  };
  check(0.0, 0.0);
  check(0.3, 0.0);
  check(0.3, -0.7);
  check(-2.0, 1.1);
  // Gravity straight down, g = robot.gravity.
  EXPECT_EQ(m->opt.gravity[0], 0.0);
  EXPECT_EQ(m->opt.gravity[2], -p.gravity);
  mj_deleteData(d);
  mj_deleteModel(m);
}

// MuJoCo resets its data when it meets a huge acceleration; the plant must report divergence
// (a NaN state, which stops the run) instead of carrying on from the reset state.
TEST(MujocoBackend, InstabilityBecomesNonFiniteState) {
  static int warnings = 0;
  void (*previous)(const char*) = mju_user_warning;
  mju_user_warning = [](const char*) { ++warnings; };  // silence MuJoCo's printout and log file
  MujocoPlant plant(mjcf_two_link(), std::make_shared<NoFriction>(2), Vec::Constant(2, 1e300));
  plant.reset(Vec::Zero(2), Vec::Zero(2));
  plant.step(Eigen::Vector2d(1e300, -1e300), 1e-3, 10);
  mju_user_warning = previous;
  EXPECT_GT(warnings, 0);
  EXPECT_FALSE(plant.q().allFinite());
  EXPECT_FALSE(plant.dq().allFinite());
  // A reset makes it usable again.
  plant.reset(Vec::Zero(2), Vec::Zero(2));
  plant.step(Eigen::Vector2d(1.0, 0.0), 1e-3, 10);
  EXPECT_TRUE(plant.q().allFinite());
}
#endif

// The command line on the MuJoCo backend: a short run with MuJoCo, a clear error without it.
TEST(MujocoBackend, CommandLine) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("cadapt_mujoco_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cmd = std::string("'") + CADAPT_CLI +
                          "' simulate --set plant.backend=mujoco --set simulation.duration=0.5 "
                          "--no-plots -q --out '" +
                          (dir / "run").string() + "' 2> '" + (dir / "stderr").string() + "'";
  const int raw = std::system(cmd.c_str());
  const int status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  const std::string err = read_text((dir / "stderr").string());
  if (mujoco_available()) {
    EXPECT_EQ(status, 0) << err;
    EXPECT_TRUE(fs::exists(dir / "run" / "metrics.json"));
    EXPECT_NE(read_text((dir / "run" / "config.yaml").string()).find("backend: mujoco"),
              std::string::npos);
  } else {
    EXPECT_EQ(status, 1);
    EXPECT_EQ(err,
              "cadapt: error: plant.backend: mujoco: this build of cadapt has no MuJoCo (install "
              "libmujoco-dev and rebuild)\n");
  }
  fs::remove_all(dir);
}

// M(q) and C(q, q̇) q̇ + g(q) of TwoLinkArm against mj_fullM and qfrc_bias, at seeded random
// states, for the paper's parameters and for random ones.
TEST(MujocoBackend, RigidBodyTermsAgreeWithAnalyticModel) {
  SKIP_WITHOUT_MUJOCO();
  std::mt19937_64 rng(test::seed());
  std::uniform_real_distribution<double> u(0.5, 2.0);
  double max_dM = 0.0, max_db = 0.0;
  for (int set = 0; set < 5; ++set) {
    TwoLinkParameters p;
    if (set > 0) {  // random parameters around the paper's
      p.l1 *= u(rng);
      p.l2 *= u(rng);
      p.lc1 *= u(rng);
      p.lc2 *= u(rng);
      p.m1 *= u(rng);
      p.m2 *= u(rng);
      p.I1 *= u(rng);
      p.I2 *= u(rng);
    }
    const TwoLinkArm arm(p);
    MujocoPlant mj(mjcf_two_link(p), std::make_shared<NoFriction>(2), Vec::Constant(2, 1e3));
    Mat M(2, 2), C(2, 2), M_mj(2, 2);
    Vec g(2), b_mj(2);
    for (int i = 0; i < test::cases(); ++i) {
      const Vec q = test::uniform(rng, 2, -M_PI, M_PI);
      const Vec dq = test::uniform(rng, 2, -5.0, 5.0);
      arm.mass_matrix(*arm.make_data(), q, M);
      arm.coriolis_matrix(*arm.make_data(), q, dq, C);
      arm.gravity(*arm.make_data(), q, g);
      mj.dynamics(q, dq, M_mj, b_mj);
      const Vec bias = C * dq + g;
      max_dM = std::max(max_dM, test::max_abs_diff(M, M_mj));
      max_db = std::max(max_db, test::max_abs_diff(bias, b_mj));
      ASSERT_LE(test::max_abs_diff(M, M_mj), 1e-9) << "set " << set << " q = " << q.transpose();
      ASSERT_LE(test::max_abs_diff(bias, b_mj), 1e-9)
          << "set " << set << " q = " << q.transpose() << " dq = " << dq.transpose();
    }
  }
  std::printf("max |M - M_mujoco| = %.3g kg m^2, max |Cdq + g - qfrc_bias| = %.3g N m\n", max_dM,
              max_db);
}

// One second of open-loop torque (zero-order held at 1 kHz) from a swinging start on both
// backends; returns the max-norm of the difference of the final states (q, q̇).
double open_loop_difference(const std::string& friction, int substeps,
                            const std::string& integrator = "rk4") {
  Config c = parse_config("", {"plant.friction.model=" + friction});
  c.plant.initial_q = Eigen::Vector2d(0.3, -0.5);
  c.plant.initial_dq = Eigen::Vector2d(0.5, 1.0);
  Config cm = c;
  cm.plant.backend = Config::Plant::Backend::kMujoco;
  EXPECT_TRUE(from_string(integrator, cm.plant.mujoco_integrator)) << integrator;
  Scenario a = build_scenario(c), m = build_scenario(cm);
  a.plant->reset(c.plant.initial_q, c.plant.initial_dq);
  m.plant->reset(c.plant.initial_q, c.plant.initial_dq);
  const double Ts = 1e-3;
  Vec tau(2);
  for (int k = 0; k < 1000; ++k) {
    const double t = k * Ts;
    tau << 25.0 * std::sin(3.0 * t) + 8.0, 4.0 * std::cos(5.0 * t);
    a.plant->step(tau, Ts, substeps);
    m.plant->step(tau, Ts, substeps);
  }
  EXPECT_NEAR(a.plant->time(), m.plant->time(), 1e-12);
  return std::max(test::max_abs_diff(a.plant->q(), m.plant->q()),
                  test::max_abs_diff(a.plant->dq(), m.plant->dq()));
}

TEST(MujocoBackend, OpenLoopWithoutFrictionMatchesAnalyticPlant) {
  SKIP_WITHOUT_MUJOCO();
  // Both integrate the same ODE with classical RK4 at the same step: only rounding differs.
  for (int substeps : {1, 10}) {
    const double d = open_loop_difference("none", substeps);
    std::printf("no friction, h = %g s: max state difference %.3g\n", 1e-3 / substeps, d);
    EXPECT_LE(d, 1e-9);
  }
}

TEST(MujocoBackend, OpenLoopWithFrictionConvergesWithTheStep) {
  SKIP_WITHOUT_MUJOCO();
  // MuJoCo holds the friction torque over each step's RK4 stages, our RK4 re-evaluates it: the
  // difference is first order in h (measured: about 2.5 h [rad, rad/s]). Tolerance: 5 h.
  double prev = 0.0;
  for (int substeps : {5, 10, 20, 40}) {
    const double h = 1e-3 / substeps;
    const double d = open_loop_difference("paper", substeps);
    std::printf("paper friction, h = %g s: max state difference %.3g (tolerance %.3g)\n", h, d,
                5.0 * h);
    EXPECT_LE(d, 5.0 * h);
    if (prev > 0.0) {
      EXPECT_LT(d, 0.75 * prev) << "the difference must shrink with the step";
    }
    prev = d;
  }
}

// plant.mujoco_integrator reaches MuJoCo: its semi-implicit and implicit Euler integrators are
// first order, so against our RK4 the difference halves with the step (and is far above RK4's).
TEST(MujocoBackend, IntegratorIsSetFromTheConfiguration) {
  SKIP_WITHOUT_MUJOCO();
  for (const char* integ : {"euler", "implicit"}) {
    const double d10 = open_loop_difference("none", 10, integ);
    const double d20 = open_loop_difference("none", 20, integ);
    std::printf("%s: h = 1e-4 s: %.3g, h = 5e-5 s: %.3g\n", integ, d10, d20);
    EXPECT_GT(d10, 1e-6) << integ;
    EXPECT_NEAR(d20 / d10, 0.5, 0.1) << integ;
  }
  EXPECT_THROW(parse_config("", {"plant.mujoco_integrator=euler"}), ConfigError);  // analytic
}

TEST(MujocoBackend, UserModelFileIsLoaded) {
  SKIP_WITHOUT_MUJOCO();
  Config c = parse_config(
      "", {"plant.backend=mujoco", "plant.model_file=" + kShippedModel, "simulation.duration=1"});
  const Metrics from_file = simulate(c);
  c.plant.model_file.clear();
  const Metrics generated = simulate(c);
  EXPECT_EQ(from_file.rms_error, generated.rms_error);
  EXPECT_EQ(from_file.theta_final, generated.theta_final);
}

// The file is read by cadapt (as every input file) and compiled from memory: the files it
// includes are still found relative to its folder, also one of the same name in another folder.
TEST(MujocoBackend, UserModelFileIncludesFilesRelativeToItsFolder) {
  SKIP_WITHOUT_MUJOCO();
  const auto dir = std::filesystem::temp_directory_path() /
                   ("cadapt_mjcf_include_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "parts");
  const std::string body = mjcf_two_link();
  const auto open = body.find("<worldbody>"), close = body.find("</worldbody>") + 12;
  std::ofstream(dir / "parts" / "arm.xml")
      << "<mujoco>" << body.substr(open, close - open) << "</mujoco>\n";
  std::ofstream(dir / "arm.xml") << body.substr(0, open) << "<include file=\"parts/arm.xml\"/>"
                                 << body.substr(close);
  const Config c =
      parse_config("", {"plant.backend=mujoco", "plant.model_file=" + (dir / "arm.xml").string(),
                        "simulation.duration=0.2"});
  const Metrics included = simulate(c);
  Config generated = c;
  generated.plant.model_file.clear();
  EXPECT_EQ(included.rms_error, simulate(generated).rms_error);
  std::filesystem::remove_all(dir);
}

TEST(MujocoBackend, BadModelFilesAreRejectedClearly) {
  SKIP_WITHOUT_MUJOCO();
  auto message = [](const std::vector<std::string>& sets) -> std::string {
    try {
      build_scenario(parse_config("", sets));
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(no std::invalid_argument)";
  };
  EXPECT_NE(message({"plant.backend=mujoco", "plant.model_file=/nonexistent/arm.xml"})
                .find("plant.model_file: /nonexistent/arm.xml: cannot open the MJCF file: No such "
                      "file or directory"),
            std::string::npos);
  const std::string three =
      R"(<mujoco><worldbody><body><joint/><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
    <body><joint/><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
    <body><joint/><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body></body></body></worldbody></mujoco>)";
  try {
    MujocoPlant(three, std::make_shared<NoFriction>(2), Vec::Constant(2, 1.0), "three.xml");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("three.xml: expected 2 hinge or slide joints"),
              std::string::npos)
        << e.what();
  }
  try {
    MujocoPlant("<mujoco><bad", std::make_shared<NoFriction>(2), Vec::Constant(2, 1.0), "bad.xml");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bad.xml: MuJoCo: "), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_config("", {"plant.model_file=" + kShippedModel}), ConfigError);
}

// The paper scenario (docs/theory.md §2.4) on both backends: the same tracking and estimates within
// bands.
TEST(MujocoBackend, PaperScenarioMatchesAnalyticBackend) {
  SKIP_WITHOUT_MUJOCO();
  const Metrics a = simulate(Config{});
  const Metrics m = simulate(parse_config("", {"plant.backend=mujoco"}));
  ASSERT_EQ(m.status, "completed");
  for (int i = 0; i < 2; ++i) {
    std::printf("joint %d tail RMS error: analytic %.4f mrad, mujoco %.4f mrad\n", i + 1,
                1e3 * a.rms_error_tail[i], 1e3 * m.rms_error_tail[i]);
    EXPECT_NEAR(m.rms_error_tail[i], a.rms_error_tail[i], 0.05 * a.rms_error_tail[i]);
    std::printf("joint %d fc: %.4f / %.4f, fv: %.4f / %.4f\n", i + 1, a.fc_final[i], m.fc_final[i],
                a.fv_final[i], m.fv_final[i]);
    EXPECT_NEAR(m.fc_final[i], a.fc_final[i], 0.02 * a.fc_final[i]);
    EXPECT_NEAR(m.fv_final[i], a.fv_final[i], 0.05 * a.fv_final[i]);
  }
  // θ̂ bands relative to θ*: the well-excited θ1, θ4 tightly, the weakly identified θ2, θ3
  // (docs/theory.md §8.4: 11 % and 30 % from the truth on the analytic plant) loosely.
  const double band[4] = {0.005, 0.03, 0.10, 0.005};
  for (int j = 0; j < 4; ++j) {
    std::printf("theta%d: analytic %.5f, mujoco %.5f (true %.5f)\n", j + 1, a.theta_final[j],
                m.theta_final[j], a.theta_true[j]);
    EXPECT_NEAR(m.theta_final[j], a.theta_final[j], band[j] * a.theta_true[j]);
  }
}

// Every friction truth model reaches the MuJoCo plant as it reaches the analytic one, the
// stateful LuGre included (its bristle state reset with the plant and advanced every step; it
// once stayed at z = 0 on MuJoCo, which made LuGre a stiff viscous damper there).
TEST(MujocoBackend, EveryFrictionModelMatchesAnalyticBackend) {
  SKIP_WITHOUT_MUJOCO();
  for (const char* model : {"stribeck", "lugre"}) {
    SCOPED_TRACE(model);
    const std::vector<std::string> sets{"simulation.duration=20",
                                        std::string("plant.friction.model=") + model};
    auto on_mujoco = sets;
    on_mujoco.push_back("plant.backend=mujoco");
    const Metrics a = simulate(parse_config("", sets));
    const Metrics m = simulate(parse_config("", on_mujoco));
    ASSERT_EQ(a.status, "completed");
    ASSERT_EQ(m.status, "completed") << m.stop_reason;
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(m.rms_error_tail[i], a.rms_error_tail[i], 0.05 * a.rms_error_tail[i]);
      EXPECT_NEAR(m.fc_final[i], a.fc_final[i], 0.02 * std::abs(a.fc_final[i]));
    }
  }
  // Twice on one plant: the second run starts from a reset bristle state, so it repeats the first.
  Scenario sc = build_scenario(parse_config(
      "", {"simulation.duration=2", "plant.friction.model=lugre", "plant.backend=mujoco"}));
  const Metrics first = simulate(sc);
  sc.controller->reset(0.0, sc.settings.initial_q, sc.settings.initial_dq);
  const Metrics second = simulate(sc);
  EXPECT_EQ(first.rms_error, second.rms_error);
}

}  // namespace
}  // namespace cadapt
