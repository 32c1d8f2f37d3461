// The URDF loader: the shipped Panda and UR5 load as they are, the chain is the right one,
// fixed and locked links are merged as attached mass, limits are kept, gravity is expressed in
// the base frame — and every class of unusable URDF is rejected with a message naming it.

#include "cadapt/model/urdf.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>

#include "random_chain.hpp"
#include "test_support.hpp"
#include "urdf_builder.hpp"

namespace cadapt {
namespace {

namespace u = test::urdf;
namespace fs = std::filesystem;
using Eigen::MatrixXd;
using Eigen::VectorXd;

const std::string kModels = std::string(CADAPT_SOURCE_DIR) + "/models/";

double rel(const MatrixXd& got, const MatrixXd& want) {
  return (got - want).cwiseAbs().maxCoeff() / std::max(1.0, want.cwiseAbs().maxCoeff());
}

// M, g and C q̇ of two models agree at random states.
void expect_same_dynamics(const ChainModel& a, const ChainModel& b, double tol = 1e-12) {
  ASSERT_EQ(a.num_joints(), b.num_joints());
  std::mt19937_64 rng(test::seed());
  ChainData da(a), db(b);
  for (int c = 0; c < 10; ++c) {
    const VectorXd q = test::uniform(rng, a.num_joints(), -1.5, 1.5);
    const VectorXd dq = test::uniform(rng, a.num_joints(), -1.5, 1.5);
    EXPECT_LE(rel(crba(a, da, q), crba(b, db, q)), tol);
    EXPECT_LE(rel(nonlinear_effects(a, da, q, dq), nonlinear_effects(b, db, q, dq)), tol);
  }
}

TEST(Urdf, PandaLoadsAsShipped) {
  const ChainModel m = load_urdf_file(kModels + "panda.urdf");
  ASSERT_EQ(m.num_joints(), 7);
  EXPECT_EQ(m.spec().name, "panda");
  EXPECT_EQ(m.spec().base_link, "panda_link0");
  EXPECT_EQ(m.spec().tip_link, "panda_link7");  // the fingers branch below the hand
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(m.joint(i).name, "panda_joint" + std::to_string(i + 1));
    EXPECT_EQ(m.body(i).link, "panda_link" + std::to_string(i + 1));
    EXPECT_EQ(m.joint(i).type, JointType::revolute);
  }
  // Limits kept.
  const JointLimits& l4 = m.joint(3).limits;
  EXPECT_TRUE(l4.has_position && l4.has_velocity && l4.has_effort);
  EXPECT_EQ(l4.lower, -3.0718);
  EXPECT_EQ(l4.upper, -0.0698);
  EXPECT_EQ(l4.velocity, 2.175);
  EXPECT_EQ(l4.effort, 87.0);
  // The hand and the fingers (locked) are attached mass of link 7.
  EXPECT_NEAR(m.body(6).inertia[0], 0.735522 + 0.73 + 2 * 0.015, 1e-15);
  EXPECT_EQ(m.spec().locked_joints,
            (std::vector<std::string>{"panda_finger_joint1", "panda_finger_joint2"}));
  EXPECT_EQ(m.num_parameters(), 77);
  EXPECT_EQ(m.parameter_names()[2 * 10 + 7], "panda_link3.Ixz");
  EXPECT_EQ(m.parameter_names()[70 + 2], "panda_joint3.armature");
}

TEST(Urdf, Ur5LoadsAsShipped) {
  const ChainModel m = load_urdf_file(kModels + "ur5_robot.urdf");
  ASSERT_EQ(m.num_joints(), 6);
  EXPECT_EQ(m.spec().base_link, "world");
  EXPECT_EQ(m.spec().tip_link, "wrist_3_link");
  EXPECT_EQ(m.joint(0).name, "shoulder_pan_joint");
  EXPECT_EQ(m.joint(5).name, "wrist_3_joint");
  // Starting at base_link instead of the world (fixed, identity) changes nothing.
  UrdfOptions o;
  o.base_link = "base_link";
  expect_same_dynamics(m, load_urdf_file(kModels + "ur5_robot.urdf", o));
  // Ending at tool0 (fixed to wrist_3_link, massless) neither.
  o.tip_link = "tool0";
  const ChainModel t = load_urdf_file(kModels + "ur5_robot.urdf", o);
  EXPECT_EQ(t.spec().tip_link, "tool0");
  expect_same_dynamics(m, t);
}

TEST(Urdf, TipLinkChoosesTheChain) {
  UrdfOptions o;
  o.tip_link = "panda_leftfinger";
  const ChainModel m = load_urdf_file(kModels + "panda.urdf", o);
  ASSERT_EQ(m.num_joints(), 8);
  EXPECT_EQ(m.joint(7).name, "panda_finger_joint1");
  EXPECT_EQ(m.joint(7).type, JointType::prismatic);
  o.tip_link = "panda_link4";
  EXPECT_EQ(load_urdf_file(kModels + "panda.urdf", o).num_joints(), 4);
}

// A link split in two by a fixed joint (with a rotated inertial frame) has the dynamics of the
// same link written as one.
TEST(Urdf, FixedLinksMergeIntoTheirParent) {
  const std::string base = u::link("base");
  const std::string one = u::robot(
      base + u::link("l1", u::inertial(2.0, "0.1 0.2 0.3", "0 0 0", 0.02, 0.03, 0.04, 0, 0, 0)) +
      u::joint("j1", "revolute", "base", "l1", "0 0 0.1", "0.3 0 0", "0 1 0") +
      u::link("l2", u::inertial(1.0, "0 0 0.2")) +
      u::joint("j2", "continuous", "l1", "l2", "0.2 0 0", "0 0 0", "1 0 0"));
  // The same mass distribution: l1 massless, its mass on a fixed child rotated by 90° about z,
  // offset by (0.1, 0, 0); the inertial expressed in the child (x_child = y_parent).
  const std::string two =
      u::robot(base + u::link("l1") +
               u::joint("j1", "revolute", "base", "l1", "0 0 0.1", "0.3 0 0", "0 1 0") +
               u::link("l1b", u::inertial(2.0, "0.2 0 0.3", "0 0 0", 0.03, 0.02, 0.04, 0, 0, 0)) +
               u::joint("fix", "fixed", "l1", "l1b", "0.1 0 0", "0 0 1.5707963267948966") +
               u::link("l2", u::inertial(1.0, "0 0 0.2")) +
               u::joint("j2", "continuous", "l1", "l2", "0.2 0 0", "0 0 0", "1 0 0"));
  const ChainModel a = load_urdf_string(one), b = load_urdf_string(two);
  expect_same_dynamics(a, b);
  EXPECT_EQ(b.body(0).merged_links, std::vector<std::string>{"l1b"});
}

// An off-chain moving branch is locked at 0: the same as a fixed branch.
TEST(Urdf, OffChainJointsAreLockedAtZero) {
  auto doc = [](const std::string& branch_type) {
    return u::robot(u::link("base") + u::link("l1", u::inertial(2.0, "0 0 0.1")) +
                    u::joint("j1", "revolute", "base", "l1") +
                    u::link("l2", u::inertial(1.0, "0 0 0.2")) +
                    u::joint("j2", "revolute", "l1", "l2", "0 0 0.3", "0 0 0", "0 1 0") +
                    u::link("side", u::inertial(0.5, "0.1 0 0")) +
                    u::joint("branch", branch_type, "l1", "side", "0 0.2 0", "0 0.4 0", "1 0 0") +
                    u::link("tip") + u::joint("tool", "fixed", "l2", "tip"));
  };
  UrdfOptions o;
  o.tip_link = "l2";
  const ChainModel locked = load_urdf_string(doc("prismatic"), o);
  EXPECT_EQ(locked.spec().locked_joints, std::vector<std::string>{"branch"});
  expect_same_dynamics(locked, load_urdf_string(doc("fixed"), o));
  // Without tip_link the chain branches at l1 into j2 and the branch: it stops there.
  EXPECT_EQ(load_urdf_string(doc("prismatic")).num_joints(), 1);
  EXPECT_EQ(load_urdf_string(doc("fixed")).spec().tip_link, "l2");
}

// Gravity is given in the root frame and expressed in the base frame.
TEST(Urdf, GravityIsExpressedInTheBaseFrame) {
  const std::string doc = u::robot(
      u::link("world") + u::link("base") +
      u::joint("mount", "fixed", "world", "base", "0 0 1", "1.5707963267948966 0 0") +
      u::link("l1", u::inertial(1.0, "0.2 0 0")) + u::joint("j1", "continuous", "base", "l1"));
  UrdfOptions o;
  const ChainModel from_world = load_urdf_string(doc, o);
  o.base_link = "base";
  const ChainModel from_base = load_urdf_string(doc, o);
  // The mount is Rx(90°): the base's y axis is the world's z, so gravity is along the base's −y.
  EXPECT_LE((from_base.spec().gravity - spatial::Vector3(0.0, -9.81, 0.0)).norm(), 1e-14);
  expect_same_dynamics(from_world, from_base);
}

// "l17": a name and a number (built with +=: GCC 12 warns falsely on "l" + std::to_string(k)).
std::string numbered(const char* prefix, int k) {
  std::string s = prefix;
  s += std::to_string(k);
  return s;
}

// Links nested thousands deep through fixed joints are walked without recursion.
TEST(Urdf, DeepTreesLoad) {
  std::string links = u::link("l0") + u::link("l1", u::inertial(1.0, "0.1 0 0")) +
                      u::joint("j1", "continuous", "l0", "l1");
  const int depth = 20000;
  for (int k = 2; k <= depth; ++k) {
    links += u::link(numbered("l", k));
    links += u::joint(numbered("f", k), "fixed", numbered("l", k - 1), numbered("l", k), "0 0 0");
  }
  const ChainModel m = load_urdf_string(u::robot(links));
  EXPECT_EQ(m.num_joints(), 1);
  EXPECT_EQ(m.body(0).merged_links.size(), static_cast<std::size_t>(depth - 1));
}

// Link l1 with the <inertial> `inner` (a second link l2 carries mass), as a chain of two joints.
ChainModel arm_with_l1(const std::string& inner, const UrdfOptions& options = {}) {
  return load_urdf_string(
      u::robot(u::link("base") + u::link("l1", inner) + u::joint("j1", "revolute", "base", "l1") +
               u::link("l2", u::inertial(1.0)) +
               u::joint("j2", "revolute", "l1", "l2", "0 0 0.1", "0 0 0", "0 1 0")),
      options);
}

// The rotational inertia about the body frame's origin of a body whose centre of mass is there.
spatial::Matrix3 rotational(const ChainBody& b) {
  const spatial::Params10& p = b.inertia;  // m, mc, Ixx, Ixy, Iyy, Ixz, Iyz, Izz
  spatial::Matrix3 I;
  I << p[4], p[5], p[7], p[5], p[6], p[8], p[7], p[8], p[9];
  return I;
}

TEST(Urdf, PointMassesAndMasslessFramesLoad) {
  // A point mass (Baxter's left_gripper: 0.1 g, zero rotational inertia) is a physical body.
  for (const InertiaCheck check : {InertiaCheck::strict, InertiaCheck::repair}) {
    UrdfOptions o;
    o.inertia_check = check;
    const ChainModel m = arm_with_l1(u::inertial(0.0001, "0.1 0 0", "0 0 0", 0, 0, 0, 0, 0, 0), o);
    EXPECT_DOUBLE_EQ(m.body(0).inertia[0], 0.0001);
    EXPECT_TRUE(m.spec().warnings.empty());
    // A massless frame (mass and inertia zero) too.
    EXPECT_EQ(arm_with_l1(u::inertial(0.0, "0 0 0", "0 0 0", 0, 0, 0, 0, 0, 0), o).body(0).inertia,
              spatial::Params10::Zero());
  }
}

TEST(Urdf, ASmallInertiaViolationIsRepairedToTheNearestPhysicalInertia) {
  // Principal moments 0.01, 0.01, 0.0205 (2.5 % beyond the triangle inequality, as TALOS's gripper
  // motor), in an inertial frame turned by rpy: the nearest physical inertia moves each moment by
  // a third of the excess δ = 0.0005 towards the others, about the same axes.
  const std::string rpy = "0.3 -0.2 0.5";
  const ChainModel m = arm_with_l1(u::inertial(2.0, "0 0 0", rpy, 0.01, 0.01, 0.0205, 0, 0, 0));
  ASSERT_EQ(m.spec().warnings.size(), 1u);
  const std::string& w = m.spec().warnings[0];
  for (const std::string needle :
       {"link 'l1'", "triangle inequality", "0.0205", "repaired", "0.0101667", "0.0203333"}) {
    EXPECT_NE(w.find(needle), std::string::npos) << "lacks '" << needle << "': " << w;
  }
  const double d = 0.0005 / 3.0;
  const spatial::Matrix3 R = Eigen::AngleAxisd(0.5, spatial::Vector3::UnitZ()) *
                             Eigen::AngleAxisd(-0.2, spatial::Vector3::UnitY()) *
                             Eigen::AngleAxisd(0.3, spatial::Vector3::UnitX()).toRotationMatrix();
  const spatial::Matrix3 want =
      R * spatial::Vector3(0.01 + d, 0.01 + d, 0.0205 - d).asDiagonal() * R.transpose();
  const spatial::Matrix3 got = rotational(m.body(0));
  EXPECT_LE((got - want).cwiseAbs().maxCoeff(), 1e-15) << got;
  const spatial::Vector3 l =
      Eigen::SelfAdjointEigenSolver<spatial::Matrix3>(got).eigenvalues();  // ascending
  EXPECT_GE(l[0] + l[1] - l[2], -1e-15) << l.transpose();
  // Nearest: no physical set of moments closer to the file's (seeded samples around the repair).
  const spatial::Vector3 file(0.01, 0.01, 0.0205);
  const double distance = (l - file).norm();
  std::mt19937_64 rng(test::seed());
  std::uniform_real_distribution<double> jitter(-1e-3, 1e-3);
  int physical = 0;
  for (int k = 0; k < 20000; ++k) {
    spatial::Vector3 c = l + spatial::Vector3(jitter(rng), jitter(rng), jitter(rng));
    std::sort(c.data(), c.data() + 3);
    if (c[0] + c[1] < c[2]) continue;
    ++physical;
    EXPECT_GE((c - file).norm(), distance - 1e-15) << c.transpose();
  }
  EXPECT_GT(physical, 1000);
  // MuJoCo's balanceinertia (all three set to their mean) is farther: 5.6 mkg m^2 against 0.29.
  EXPECT_GT((spatial::Vector3::Constant(file.mean()) - file).norm(), 10.0 * distance);
}

TEST(Urdf, SharedRobotsLoad) {
  // Vendor files as their packages ship them (tests/data/robots, models/): every one loads with
  // the default repair; TALOS's gripper motor (2.5 % off) is repaired with a warning.
  const fs::path dir = fs::path(CADAPT_SOURCE_DIR) / "tests" / "data" / "robots";
  const fs::path models = fs::path(CADAPT_SOURCE_DIR) / "models";
  for (const fs::path& file :
       {models / "panda.urdf", models / "ur5_robot.urdf", dir / "ur3_robot.urdf",
        dir / "double_pendulum.urdf", dir / "talos_left_arm.urdf"}) {
    EXPECT_NO_THROW(load_urdf_file(file.string())) << file;
  }
  const ChainModel talos = load_urdf_file((dir / "talos_left_arm.urdf").string());
  ASSERT_EQ(talos.spec().warnings.size(), 1u);
  EXPECT_NE(talos.spec().warnings[0].find("gripper_left_motor_single_link"), std::string::npos);
  UrdfOptions strict;
  strict.inertia_check = InertiaCheck::strict;
  EXPECT_THROW(load_urdf_file((dir / "talos_left_arm.urdf").string(), strict), UrdfError);
  // Baxter's left arm, from the torso to the wrist and to the gripper's point mass.
  for (const char* tip : {"left_wrist", "left_gripper"}) {
    UrdfOptions o;
    o.base_link = "torso";
    o.tip_link = tip;
    const ChainModel baxter = load_urdf_file((dir / "baxter.urdf").string(), o);
    EXPECT_EQ(baxter.num_joints(), 7) << tip;
  }
}

TEST(Urdf, ReadsFilesWithinTheSizeBound) {
  const fs::path dir = fs::temp_directory_path() / ("cadapt_urdf_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path big = dir / "big.urdf";
  { std::ofstream(big) << "x"; }
  fs::resize_file(big, kMaxUrdfBytes + 1);
  try {
    read_urdf_file(big.string());
    ADD_FAILURE() << "an oversized file was read";
  } catch (const UrdfError& e) {
    EXPECT_NE(std::string(e.what()).find("16777217 bytes; URDF files are regular files of at "
                                         "most 16777216 bytes"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("big.urdf"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_urdf_file(dir.string()), UrdfError);  // a directory
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cadapt
