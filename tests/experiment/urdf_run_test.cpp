// Whole runs on URDF arms (robot.model: urdf): the twin's URDF reproduces the paper's run, the
// Panda and the UR5 track with their derived defaults, MuJoCo and the analytic plant agree on the
// Panda, and an arm no test has seen runs with only robot.urdf set.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "cadapt/config/factory.hpp"
#include "cadapt/sim/mujoco_plant.hpp"
#include "model/random_urdf.hpp"
#include "test_support.hpp"

namespace cadapt {
namespace {

namespace fs = std::filesystem;

const std::string kModels = std::string(CADAPT_SOURCE_DIR) + "/models/";

Config urdf_config(const std::string& file, std::vector<std::string> more = {}) {
  std::vector<std::string> o{"robot.model=urdf", "robot.urdf=" + file};
  o.insert(o.end(), more.begin(), more.end());
  return parse_config("", o);
}

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (const double x : v) m = std::max(m, std::isfinite(x) ? std::abs(x) : HUGE_VAL);
  return m;
}

// The twin's θ* = (β3 + β6, −β5, β6, −β2) of the base parameters of models/two_link.urdf
// (docs/theory.md §10.8).
std::vector<double> twin_theta(const std::vector<double>& b) {
  return {b[2] + b[5], -b[4], b[5], -b[1]};
}

// The twin through robot.model: urdf with the twin's every per-joint key and the paper's Γ1
// carried to the base parameters, Γ_β = A Γ Aᵀ (+ 10⁻⁹ on β1, β4, β7, which the twin's
// structure lacks, all zero in truth): the same run as robot.model: two_link.
TEST(UrdfRun, TheTwinsUrdfReproducesThePaperRun) {
  const Config twin = parse_config("");
  Config u = twin;
  u.robot.model = Config::Robot::Model::kUrdf;
  u.robot.urdf = kModels + "two_link.urdf";
  u.controller.projection.theta_min = u.controller.projection.theta_max = Vec();
  u.safety.theta_min = u.safety.theta_max = Vec();
  u.controller.initial.theta = Vec();
  const Vec g = twin.controller.gains.Gamma1.diagonal();
  Mat G = Mat::Zero(7, 7);  // A Γ Aᵀ: β2 = −θ4, β3 = θ1 − θ3, β5 = −θ2, β6 = θ3
  G(1, 1) = g[3];
  G(2, 2) = g[0] + g[2];
  G(2, 5) = G(5, 2) = -g[2];
  G(4, 4) = g[1];
  G(5, 5) = g[2];
  G(0, 0) = G(3, 3) = G(6, 6) = 1e-9;
  u.controller.gains.Gamma1 = G;
  const Metrics a = simulate(twin);
  const Metrics b = simulate(u);
  ASSERT_EQ(a.status, "completed");
  ASSERT_EQ(b.status, "completed");
  ASSERT_EQ(b.theta_true.size(), 7u);
  // The base map, on the truth.
  const std::vector<double> truth = twin_theta(b.theta_true);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(truth[k], a.theta_true[k], 1e-12) << "theta" << k + 1;
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(b.rms_error_tail[i], a.rms_error_tail[i], 0.02 * a.rms_error_tail[i]) << i;
  }
  const std::vector<double> est = twin_theta(b.theta_final);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(est[k], a.theta_final[k], 0.02 * std::abs(a.theta_final[k])) << "theta" << k + 1;
  }
  for (const int k : {0, 3, 6}) EXPECT_LT(std::abs(b.theta_final[k]), 1e-6) << "beta" << k + 1;
}

// A run on a URDF arm with its derived defaults: completed, every joint's tail RMS below `band`
// [rad], the estimates finite and within 100 times the largest truth, V finite.
void expect_tracks(const Metrics& m, double band) {
  ASSERT_EQ(m.status, "completed") << m.stop_reason << " " << m.safety_reason;
  for (std::size_t i = 0; i < m.rms_error_tail.size(); ++i) {
    EXPECT_LT(m.rms_error_tail[i], band) << "joint " << i + 1;
  }
  EXPECT_LT(max_abs(m.theta_final), 100.0 * max_abs(m.theta_true));
  EXPECT_LT(max_abs(m.fc_final), 100.0 * max_abs(m.fc_true) + 1.0);
  EXPECT_LT(max_abs(m.fv_final), 10.0);
  EXPECT_TRUE(std::isfinite(m.V_final));
}

// The Panda scenario (configs/panda.yaml: sigmoid friction, 60 s): measured tail RMS 0.17–0.49
// mrad per joint (0.57–1.55 before Λ = 0.02 / T_s, docs/arms.md); the band is 3 mrad.
TEST(UrdfRun, PandaTracksWithItsDerivedDefaults) {
  const Config c = load_config(std::string(CADAPT_SOURCE_DIR) + "/configs/panda.yaml");
  const Metrics m = simulate(c);
  ASSERT_EQ(m.rms_error_tail.size(), 7u);
  expect_tracks(m, 3e-3);
}

// The UR5 scenario, shortened to 30 s (measured tail RMS 0.22–0.29 mrad at 60 s, 0.79–0.97
// before Λ = 0.02 / T_s); band 3 mrad.
TEST(UrdfRun, Ur5TracksWithItsDerivedDefaults) {
  const Config c =
      load_config(std::string(CADAPT_SOURCE_DIR) + "/configs/ur5.yaml", {"simulation.duration=30"});
  const Metrics m = simulate(c);
  ASSERT_EQ(m.rms_error_tail.size(), 6u);
  expect_tracks(m, 3e-3);
}

// MuJoCo (RK4 on the MJCF of the chain; the friction held over each step, docs/mujoco.md) and
// the analytic plant on the Panda, 5 s. Under computed torque (a contracting loop) the tracking
// errors agree within 5 % (measured: 1 %, 4.5 % on joint 7, the lightest, where holding the
// friction over a step matters most). Under the adaptive law, whose 48 estimates amplify any
// difference: within 15 % (measured 5.1 %, joints 1 and 3), and the estimates within 5 % of the
// largest (measured 2.1 %).
TEST(UrdfRun, MujocoAndAnalyticPlantsAgreeOnThePanda) {
  if (!mujoco_available()) GTEST_SKIP() << "this build of cadapt has no MuJoCo";
  const std::string file = std::string(CADAPT_SOURCE_DIR) + "/configs/panda.yaml";
  for (const std::string type : {"computed_torque", "composite_friction"}) {
    SCOPED_TRACE(type);
    const std::vector<std::string> o{"simulation.duration=5", "controller.type=" + type};
    std::vector<std::string> mj = o;
    mj.push_back("plant.backend=mujoco");
    const Metrics a = simulate(load_config(file, o));
    const Metrics m = simulate(load_config(file, mj));
    ASSERT_EQ(a.status, "completed");
    ASSERT_EQ(m.status, "completed");
    const double band = type == "computed_torque" ? 0.05 : 0.15;
    for (int i = 0; i < 7; ++i) {
      EXPECT_NEAR(m.rms_error[i], a.rms_error[i], band * a.rms_error[i]) << "joint " << i + 1;
    }
    if (a.theta_final.empty()) continue;
    const double scale = max_abs(a.theta_final);
    for (std::size_t k = 0; k < a.theta_final.size(); ++k) {
      EXPECT_NEAR(m.theta_final[k], a.theta_final[k], 0.05 * scale) << "beta" << k + 1;
    }
  }
}

// A seeded random 4-joint arm (random axes, origins, inertias, revolute, continuous and
// prismatic joints) runs 20 s with only robot.model and robot.urdf set.
TEST(UrdfRun, AnUnseenArmRunsWithOnlyItsUrdf) {
  std::mt19937_64 rng(test::seed());
  const test::RandomUrdf arm = test::random_urdf(rng, 4, /*branches=*/false);
  const fs::path file = fs::temp_directory_path() / "cadapt_urdf_run_test_arm.urdf";
  {
    std::ofstream f(file);
    f << arm.xml;
  }
  const Metrics m = simulate(urdf_config(file.string(), {"simulation.duration=20"}));
  fs::remove(file);
  ASSERT_EQ(m.rms_error_tail.size(), 4u);
  expect_tracks(m, 2e-2);
}

}  // namespace
}  // namespace cadapt
