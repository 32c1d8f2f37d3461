// robot.model: urdf (src/config/robot.cpp, urdf_defaults.cpp): the keys, the path relative to
// the configuration file, the defaults derived from the arm (docs/theory.md §10.9) checked
// against the URDF's limits and the rules they state, the initial estimate, and the errors that
// name the key, the joints and the limit crossed.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "cadapt/control/trajectory.hpp"
#include "cadapt/model/chain_arm.hpp"
#include "cadapt/model/friction.hpp"
#include "cadapt/model/urdf.hpp"
#include "config_support.hpp"

namespace cadapt {
namespace {

namespace fs = std::filesystem;

const std::string kPanda = std::string(CADAPT_SOURCE_DIR) + "/models/panda.urdf";
const std::string kUr5 = std::string(CADAPT_SOURCE_DIR) + "/models/ur5_robot.urdf";

Config urdf_config(const std::string& file, std::vector<std::string> more = {}) {
  std::vector<std::string> o{"robot.model=urdf", "robot.urdf=" + file};
  o.insert(o.end(), more.begin(), more.end());
  return parse_config("", o);
}

using test::expect_config_error;

// The defaults keep to the URDF's limits with the margins they state (80 % of the range, 60 % of
// the speed), and follow their rules.
void check_defaults(const std::string& file) {
  SCOPED_TRACE(file);
  const Config c = urdf_config(file);
  const ChainModel chain = load_urdf_file(file);
  const ChainArm arm(std::make_shared<const ChainModel>(chain));
  const int n = chain.num_joints();
  ASSERT_EQ(c.robot.torque_limits.size(), n);
  ASSERT_EQ(c.controller.gains.Gamma1.rows(), arm.num_parameters());
  SmoothMultisineParameters p;
  p.b = c.trajectory.b;
  p.c = c.trajectory.c;
  p.d = c.trajectory.d;
  p.omega = c.trajectory.omega;
  p.start = c.plant.initial_q;
  const TrajectoryBounds b = trajectory_bounds(p);
  for (int i = 0; i < n; ++i) {
    const JointLimits& l = chain.joint(i).limits;
    ASSERT_TRUE(l.has_position && l.has_velocity && l.has_effort);
    EXPECT_EQ(c.robot.torque_limits[i], l.effort);
    EXPECT_EQ(c.safety.position_min[i], l.lower);
    EXPECT_EQ(c.safety.position_max[i], l.upper);
    EXPECT_EQ(c.safety.velocity_max[i], l.velocity);
    const double mid = 0.5 * (l.lower + l.upper), half = 0.5 * (l.upper - l.lower);
    EXPECT_DOUBLE_EQ(c.plant.initial_q[i], mid);
    EXPECT_DOUBLE_EQ(c.trajectory.b[i], mid);
    EXPECT_LE(b.q_max[i] - mid, 0.8 * half * (1 + 1e-12)) << "joint " << i + 1;
    EXPECT_LE(mid - b.q_min[i], 0.8 * half * (1 + 1e-12)) << "joint " << i + 1;
    EXPECT_LE(b.dq_max[i], 0.6 * l.velocity * (1 + 1e-12)) << "joint " << i + 1;
    EXPECT_GT(c.trajectory.c[i], 0.0);
    for (int j = 0; j < i; ++j) {  // distinct frequencies, no harmonic of one on another's
      const double ratio = c.trajectory.omega[j] / c.trajectory.omega[i];
      EXPECT_GT(ratio, 1.0);
      EXPECT_LT(ratio, 5.0 / 3.0);
    }
  }
  // K_D = ω_D M̄ with M̄ ≼ M(home) (docs/theory.md §10.9): its modes at home are positive and at
  // most 0.4 / T_s; Λ = (0.02 / T_s) I; the gains symmetric positive definite (validation checks).
  const Mat M = mass_matrix(arm, c.plant.initial_q);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Mat> modes(c.controller.gains.K_D, M,
                                                            Eigen::EigenvaluesOnly);
  EXPECT_GT(modes.eigenvalues().minCoeff(), 0.0);
  EXPECT_LE(modes.eigenvalues().maxCoeff(), 400.0 * (1 + 1e-9));
  EXPECT_LE((c.controller.gains.Lambda - 20.0 * Mat::Identity(n, n)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_DOUBLE_EQ(c.hardware.comedi.volts_per_nm[0] * c.robot.torque_limits[0], 10.0);
  EXPECT_EQ(c.sensors.encoder_counts[0], 1048576.0);
}

TEST(UrdfDefaults, PandaAndUr5KeepToTheirLimits) {
  check_defaults(kPanda);
  check_defaults(kUr5);
}

TEST(UrdfDefaults, PandaFrictionIsGazEtAlsSigmoid) {
  const Config c = urdf_config(kPanda, {"plant.friction.model=sigmoid"});
  const SigmoidFrictionParameters gaz = panda_sigmoid_friction_parameters();
  EXPECT_EQ(c.plant.friction.sigmoid_phi1, gaz.phi1);
  EXPECT_EQ(c.plant.friction.sigmoid_phi2, gaz.phi2);
  EXPECT_EQ(c.plant.friction.sigmoid_phi3, gaz.phi3);
}

// Elsewhere the sigmoid saturates at the paper model's two Coulomb levels.
TEST(UrdfDefaults, OtherSigmoidsSaturateAtTheCoulombLevels) {
  for (const Config& c : {urdf_config(kUr5), parse_config("")}) {
    const auto& f = c.plant.friction;
    SigmoidFrictionParameters p{f.sigmoid_phi1, f.sigmoid_phi2, f.sigmoid_phi3, {}};
    const SigmoidFriction law(p);
    const auto n = f.coulomb_pos.size();
    Vec out(n);
    law.torque(0.0, Vec::Constant(n, 1e3), out);
    EXPECT_LE((out - f.coulomb_pos).cwiseAbs().maxCoeff(), 1e-9 * f.coulomb_pos.maxCoeff());
    law.torque(0.0, Vec::Constant(n, -1e3), out);
    EXPECT_LE((out + f.coulomb_neg).cwiseAbs().maxCoeff(), 1e-9 * f.coulomb_neg.maxCoeff());
  }
}

// A relative robot.urdf is the configuration file's folder's; one given by --set the working
// directory's; both are stored absolute.
TEST(UrdfConfig, RelativePathIsTheConfigFilesFolder) {
  const fs::path dir = fs::temp_directory_path() / "cadapt_urdf_robot_test";
  fs::create_directories(dir / "sub");
  fs::copy_file(kUr5, dir / "arm.urdf", fs::copy_options::overwrite_existing);
  {
    std::ofstream f(dir / "sub" / "c.yaml");
    f << "robot:\n  model: urdf\n  urdf: ../arm.urdf\n";
  }
  const Config c = load_config((dir / "sub" / "c.yaml").string());
  EXPECT_EQ(c.robot.urdf, (dir / "arm.urdf").lexically_normal().string());
  EXPECT_EQ(c.robot.torque_limits.size(), 6);
  // --set: relative to the working directory, where ../arm.urdf is not.
  EXPECT_THROW(load_config((dir / "sub" / "c.yaml").string(), {"robot.urdf=../arm.urdf"}),
               ConfigError);
  fs::remove_all(dir);
}

TEST(UrdfConfig, BadInputNamesTheKeyTheJointsAndTheLimit) {
  expect_config_error([] { parse_config("", {"robot.model=urdf"}); }, "robot.urdf",
                      {"robot.urdf: expected the URDF file"});
  expect_config_error([] { urdf_config("/nonexistent/arm.urdf"); }, "robot.urdf",
                      {"robot.urdf", "/nonexistent/arm.urdf"});
  expect_config_error([] { urdf_config(kPanda, {"robot.tip_link=no_such_link"}); }, "robot.urdf",
                      {"no_such_link"});
  const std::string names =
      "one per joint: shoulder_pan_joint, shoulder_lift_joint, elbow_joint, "
      "wrist_1_joint, wrist_2_joint, wrist_3_joint";
  expect_config_error([] { urdf_config(kUr5, {"robot.torque_limits=[1, 2]"}); },
                      "robot.torque_limits", {"expected 6 values (" + names + "), found 2"});
  expect_config_error([] { urdf_config(kUr5, {"robot.armature=[0.1]"}); }, "robot.armature",
                      {"expected 6 values (" + names + "), found 1"});
  expect_config_error([] { urdf_config(kUr5, {"controller.gains.K_D=[1, 1]"}); },
                      "controller.gains.K_D", {"expected a 6x6 matrix", names});
  expect_config_error([] { parse_config("", {"robot.armature=[0.1, 0]"}); }, "robot.armature",
                      {"two_link has no rotor inertia"});
  // The trajectory against the URDF's limits: the joint, the limit and the value reached.
  expect_config_error(
      [] { urdf_config(kPanda, {"trajectory.c=[0.1, 0.9, 0.1, 0.1, 0.1, 0.1, 0.1]"}); },
      "trajectory.c",
      {"joint 2 (panda_joint2)", "reaches -1.95372, below its lower limit -1.7628"});
  expect_config_error(
      [] { urdf_config(kPanda, {"plant.initial_q=[0, 0, 0, -3.1, 0, 1.8675, 0]"}); },
      "trajectory.c", {"joint 4 (panda_joint4)", "below its lower limit -3.0718"});
  expect_config_error([] { urdf_config(kPanda, {"trajectory.omega=[3, 1, 1, 1, 1, 1, 1]"}); },
                      "trajectory.omega",
                      {"joint 1 (panda_joint1)", "above its velocity limit 2.175"});
  // The multisine is checked with its own harmonics' amplitudes (5ω weighs 5 in the speed).
  const std::string c5 = "trajectory.c5=[0.3, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]";
  expect_config_error(
      [&] {
        urdf_config(kPanda, {"trajectory.type=multisine", c5});
      },
      "trajectory.omega", {"joint 1 (panda_joint1)", "above its velocity limit 2.175"});
  EXPECT_NO_THROW(urdf_config(kPanda, {"trajectory.type=smooth_multisine", c5}));  // c5 unused
}

TEST(UrdfConfig, InertiaCheckRepairsOrRefuses) {
  // The UR5 with its wrist_3_link's inertia made 2.5 % too flat (izz beyond ixx + iyy).
  std::ifstream in(kUr5);
  std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string link = "<link name=\"wrist_3_link\">";
  const auto at = xml.find("<inertia ", xml.find(link));
  ASSERT_NE(at, std::string::npos);
  xml.replace(at, xml.find("/>", at) - at,
              "<inertia ixx=\"0.0001\" ixy=\"0\" ixz=\"0\" iyy=\"0.0001\" iyz=\"0\" "
              "izz=\"0.000205\"");
  const fs::path file = fs::temp_directory_path() / "cadapt_inertia_check_test.urdf";
  {
    std::ofstream f(file);
    f << xml;
  }
  // repair (the default): loads, and the robot reports the change for the commands to print.
  const Config c = urdf_config(file.string());
  EXPECT_EQ(c.robot.inertia_check, Config::Robot::InertiaCheck::kRepair);
  const std::vector<std::string> w = robot_warnings(c);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("link 'wrist_3_link'"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("repaired"), std::string::npos) << w[0];
  EXPECT_EQ(make_robot(c).warnings, w);
  EXPECT_TRUE(robot_warnings(urdf_config(kUr5)).empty());
  // strict: refused, naming the key, the link and the rule.
  expect_config_error([&] { urdf_config(file.string(), {"robot.inertia_check=strict"}); },
                      "robot.urdf", {"wrist_3_link", "triangle inequality", "strict"});
  fs::remove(file);
}

TEST(UrdfConfig, ArmatureReachesTheModel) {
  const Config c = urdf_config(kUr5, {"robot.armature=[0.5, 0.4, 0.3, 0.2, 0.1, 0.05]"});
  const Robot r = make_robot(c);
  const Vec q = c.plant.initial_q;
  const Robot bare = make_robot(urdf_config(kUr5));
  const Mat dM = mass_matrix(*r.truth, q) - mass_matrix(*bare.truth, q);
  const Vec a = c.robot.armature;
  EXPECT_LE((dM - Mat(a.asDiagonal())).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NE(r.mjcf.find("armature"), std::string::npos);
}

// theta_from: nominal is the truth within ± nominal_error, the same for the same seed, another
// for another; explicit values win; zero (the default) keeps the twin's θ̂(0) = 0.
TEST(UrdfConfig, NominalInitialEstimate) {
  const auto theta0 = [](std::vector<std::string> o) {
    o.insert(o.begin(), {"robot.model=urdf", "robot.urdf=" + kPanda});
    return parse_config("", o).controller.initial.theta;
  };
  const Vec truth = make_robot(urdf_config(kPanda)).truth->parameters();
  EXPECT_TRUE(theta0({}).isZero(0.0));
  const Vec a = theta0({"controller.initial.theta_from=nominal"});
  const Vec b = theta0({"controller.initial.theta_from=nominal"});
  const Vec c =
      theta0({"controller.initial.theta_from=nominal", "controller.initial.nominal_seed=2"});
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  double largest = 0.0;
  for (Eigen::Index k = 0; k < truth.size(); ++k) {
    const double rel = truth[k] == 0.0 ? 0.0 : std::abs(a[k] / truth[k] - 1.0);
    EXPECT_LE(rel, 0.2 + 1e-12) << k;
    if (truth[k] == 0.0) {
      EXPECT_EQ(a[k], 0.0);
    }
    largest = std::max(largest, rel);
  }
  EXPECT_GT(largest, 0.1);  // it is perturbed
  const Vec exact =
      theta0({"controller.initial.theta_from=nominal", "controller.initial.nominal_error=0"});
  EXPECT_EQ(exact, truth);
  const Vec twin =
      parse_config("", {"controller.initial.theta_from=nominal"}).controller.initial.theta;
  EXPECT_LE((twin - make_robot(Config{}).truth->parameters()).cwiseAbs().maxCoeff(), 0.2 * 2.379);
  EXPECT_TRUE(parse_config("").controller.initial.theta.isZero(0.0));
  // Values given are kept.
  Vec mine = Vec::Constant(truth.size(), 0.5);
  std::string list = "[";
  for (Eigen::Index k = 0; k < mine.size(); ++k) list += (k ? ", " : "") + std::string("0.5");
  EXPECT_EQ(
      theta0({"controller.initial.theta_from=nominal", "controller.initial.theta=" + list + "]"}),
      mine);
}

// The written configuration reads back as itself (every derived key given).
// Every derived key says why it is what it is (Robot::derivations): cadapt config writes the
// note above the key as a comment, which changes nothing the YAML reads back; a key the
// configuration sets has no note, and the twin (the paper's values) has none.
TEST(UrdfConfig, DerivedKeysCarryTheirRuleAndNumbers) {
  const Config c = urdf_config(kUr5, {"controller.gains.Lambda=[5, 5, 5, 5, 5, 5]"});
  const auto notes = derivations(c);
  for (const char* key : {"controller.gains.K_D", "controller.gains.Gamma1", "trajectory.c",
                          "plant.initial_q", "safety.velocity_max", "safety.max_tracking_error",
                          "safety.damping", "robot.torque_limits"}) {
    EXPECT_EQ(notes.count(key), 1u) << key;
  }
  EXPECT_EQ(notes.count("controller.gains.Lambda"), 0u);  // set, not derived
  EXPECT_NE(notes.at("controller.gains.K_D").find("omega_D = 200/s"), std::string::npos)
      << notes.at("controller.gains.K_D");
  const std::string yaml = to_yaml(c, notes);
  std::size_t comments = 0;
  for (std::size_t at = 0; (at = yaml.find("# derived: ", at)) != std::string::npos; ++at) {
    ++comments;
  }
  EXPECT_EQ(comments, notes.size());
  EXPECT_EQ(to_yaml(parse_config(yaml)), to_yaml(c));
  EXPECT_TRUE(derivations(parse_config("")).empty());
  EXPECT_EQ(to_yaml(parse_config(""), derivations(parse_config(""))), to_yaml(parse_config("")));
}

TEST(UrdfConfig, WrittenConfigurationReadsBack) {
  const Config c = urdf_config(
      kPanda, {"plant.friction.model=sigmoid", "controller.initial.theta_from=nominal"});
  const std::string yaml = to_yaml(c);
  EXPECT_EQ(to_yaml(parse_config(yaml)), yaml);
}

}  // namespace
}  // namespace cadapt
