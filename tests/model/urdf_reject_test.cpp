// Every class of URDF that is not a usable arm is rejected with a UrdfError whose message names
// the link, joint or file at fault (the command line turns it into exit status 2).

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "cadapt/model/urdf.hpp"
#include "urdf_builder.hpp"

#ifdef CADAPT_SANITIZED
// urdfdom 3.0 leaks the links of a document whose joints form a cycle with no root: its failure
// path drops a model whose links hold each other by shared_ptr. Not cadapt's memory; tell
// LeakSanitizer so (the rest of the suite runs with leak detection on).
extern "C" const char* __lsan_default_suppressions() { return "leak:liburdfdom_model"; }
#endif

namespace cadapt {
namespace {

namespace u = test::urdf;

// Loading `xml` throws a UrdfError containing every needle.
void expect_rejected(const std::string& xml, std::initializer_list<std::string> needles,
                     const UrdfOptions& options = {}) {
  try {
    load_urdf_string(xml, options);
    ADD_FAILURE() << "accepted:\n" << xml;
  } catch (const UrdfError& e) {
    for (const std::string& n : needles) {
      EXPECT_NE(std::string(e.what()).find(n), std::string::npos)
          << "message lacks '" << n << "': " << e.what();
    }
  }
}

const std::string kArmTail = u::link("l2", u::inertial(1.0)) +
                             u::joint("j2", "revolute", "l1", "l2", "0 0 0.1", "0 0 0", "0 1 0");

std::string arm_with_l1(const std::string& l1_inner) {
  return u::robot(u::link("base") + u::link("l1", l1_inner) +
                  u::joint("j1", "revolute", "base", "l1") + kArmTail);
}

TEST(UrdfReject, NoMovingJoint) {
  expect_rejected(u::robot(u::link("base") + u::link("l1", u::inertial(1.0)) +
                           u::joint("j1", "fixed", "base", "l1")),
                  {"no moving joint", "base"});
}

TEST(UrdfReject, LinkWithoutInertiaWhereOneIsNeeded) {
  // The last link carries nothing: joint j2 moves no mass.
  expect_rejected(u::robot(u::link("base") + u::link("l1", u::inertial(1.0)) +
                           u::joint("j1", "revolute", "base", "l1") + u::link("l2") +
                           u::joint("j2", "revolute", "l1", "l2")),
                  {"j2", "l2", "no mass"});
  // A massless link on the chain is fine when a link beyond it has mass ...
  EXPECT_NO_THROW(load_urdf_string(arm_with_l1("")));
  // ... unless the joint after it is coaxial, so nothing resists j1 alone: M is singular.
  expect_rejected(
      u::robot(u::link("base") + u::link("l1") + u::joint("j1", "revolute", "base", "l1") +
               u::link("l2", u::inertial(1.0)) + u::joint("j2", "revolute", "l1", "l2", "0 0 0")),
      {"j2", "singular"});
}

TEST(UrdfReject, NonPositiveMass) {
  expect_rejected(arm_with_l1(u::inertial(-1.0)), {"link 'l1'", "mass -1"});
  expect_rejected(arm_with_l1(u::inertial(0.0)), {"link 'l1'", "mass 0"});
}

// <inertial> with the mass and the three principal moments as written (std::to_string would
// print 1e-300 as 0.000000).
std::string raw_inertial(const std::string& mass, const std::string& moment) {
  return "<inertial><mass value='" + mass + "'/><inertia ixx='" + moment + "' iyy='" + moment +
         "' izz='" + moment + "' ixy='0' ixz='0' iyz='0'/></inertial>";
}

TEST(UrdfReject, MassOutsideThePhysicalRange) {
  // 1e150 kg overflowed M's Cholesky factor and 1e300 kg was called "a link without inertia";
  // 1e-300 kg underflowed it (reported as a key of the derived gains): all refused at the link.
  expect_rejected(arm_with_l1(raw_inertial("1e150", "0.01")),
                  {"link 'l1'", "mass 1e+150 kg", "[1e-09, 1e+06] kg"});
  expect_rejected(arm_with_l1(raw_inertial("1e300", "0.01")), {"link 'l1'", "mass 1e+300 kg"});
  expect_rejected(arm_with_l1(raw_inertial("1e-300", "1e-300")), {"link 'l1'", "mass 1e-300 kg"});
  expect_rejected(arm_with_l1(raw_inertial("1", "1e7")),
                  {"link 'l1'", "inertia too large", "at most 1e+06 kg m^2"});
  // Within the ranges, but an arm whose joints turn next to nothing: named at the joint.
  expect_rejected(u::robot(u::link("base") + u::link("l1", raw_inertial("1e-6", "1e-15")) +
                           u::joint("j1", "revolute", "base", "l1") +
                           u::link("l2", raw_inertial("1e-6", "1e-15")) +
                           u::joint("j2", "revolute", "l1", "l2", "0 0 0", "0 0 0", "0 0 1")),
                  {"joint 'j1'", "moves no inertia", "no mass or inertia"});
}

TEST(UrdfReject, InertiaFarFromPositiveSemiDefinite) {
  // Principal moments −0.01, 0.01, 0.01: the nearest physical inertia (0, 0.01, 0.01) is 58 %
  // away, beyond what is repaired, in both modes.
  for (const InertiaCheck check : {InertiaCheck::repair, InertiaCheck::strict}) {
    UrdfOptions o;
    o.inertia_check = check;
    expect_rejected(arm_with_l1(u::inertial(1.0, "0 0 0", "0 0 0", 0.01, -0.01, 0.01, 0, 0, 0)),
                    {"link 'l1'", "not positive semi-definite", "-0.01", "57.7"}, o);
  }
}

TEST(UrdfReject, InertiaFarFromTheTriangleInequality) {
  // 0.01 + 0.01 < 0.05: the nearest physical inertia (0.02, 0.02, 0.04) differs by 33 %.
  for (const InertiaCheck check : {InertiaCheck::repair, InertiaCheck::strict}) {
    UrdfOptions o;
    o.inertia_check = check;
    expect_rejected(arm_with_l1(u::inertial(1.0, "0 0 0", "0 0 0", 0.01, 0.01, 0.05, 0, 0, 0)),
                    {"link 'l1'", "triangle inequality", "0.05", "33.3", "more than the 10 %"}, o);
  }
}

TEST(UrdfReject, StrictRefusesASmallTriangleViolation) {
  UrdfOptions o;
  o.inertia_check = InertiaCheck::strict;
  // 1 + 1 < 2.05: repaired by default (urdf_test), refused under strict.
  expect_rejected(arm_with_l1(u::inertial(1.0, "0 0 0", "0 0 0", 0.01, 0.01, 0.0205, 0, 0, 0)),
                  {"link 'l1'", "triangle inequality", "0.0205", "strict"}, o);
}

TEST(UrdfReject, ClosedLoop) {
  // l2 is the child of two joints.
  expect_rejected(u::robot(u::link("base") + u::link("l1", u::inertial(1.0)) +
                           u::joint("j1", "revolute", "base", "l1") + kArmTail +
                           u::joint("j3", "revolute", "base", "l2")),
                  {"'l2'", "'j2'", "'j3'", "loop"});
  // A cycle with no root at all.
  expect_rejected(
      u::robot(u::link("a", u::inertial(1.0)) + u::link("b", u::inertial(1.0)) +
               u::joint("ab", "revolute", "a", "b") + u::joint("ba", "revolute", "b", "a")),
      {"loop"});
}

TEST(UrdfReject, MalformedDocument) {
  expect_rejected("<robot name='r'><link name='a'>", {"malformed"});
  expect_rejected("", {"malformed"});
  expect_rejected("<notarobot/>", {"malformed"});
  // An unreadable number (urdfdom would read it as 0 and go on).
  expect_rejected(arm_with_l1("<inertial><mass value='1kg'/><inertia ixx='1' iyy='1' izz='1' "
                              "ixy='0' ixz='0' iyz='0'/></inertial>"),
                  {"malformed", "1kg"});
}

TEST(UrdfReject, NonFiniteNumbers) {
  expect_rejected(arm_with_l1(u::inertial(1.0, "nan 0 0")), {"malformed", "nan"});
  expect_rejected(u::robot(u::link("base") + u::link("l1", u::inertial(1.0)) +
                           u::joint("j1", "revolute", "base", "l1", "0 inf 0") + kArmTail),
                  {"malformed", "j1"});
  expect_rejected(u::robot(u::link("base") + u::link("l1", u::inertial(1.0)) +
                           u::joint("j1", "revolute", "base", "l1", "0 0 0", "0 0 0", "0 0 1",
                                    "<limit lower='-1' upper='1' effort='nan' velocity='1'/>") +
                           kArmTail),
                  {"j1"});
}

TEST(UrdfReject, ZeroAxis) {
  expect_rejected(
      u::robot(u::link("base") + u::link("l1", u::inertial(1.0)) +
               u::joint("j1", "revolute", "base", "l1", "0 0 0.1", "0 0 0", "0 0 0") + kArmTail),
      {"joint 'j1'", "axis"});
}

TEST(UrdfReject, BadLimits) {
  expect_rejected(u::robot(u::link("base") + u::link("l1", u::inertial(1.0)) +
                           u::joint("j1", "revolute", "base", "l1", "0 0 0", "0 0 0", "0 0 1",
                                    "<limit lower='1' upper='-1' effort='1' velocity='1'/>") +
                           kArmTail),
                  {"joint 'j1'", "lower limit 1 > upper limit -1"});
}

TEST(UrdfReject, BaseAndTipLinks) {
  const std::string doc = arm_with_l1(u::inertial(1.0));
  UrdfOptions o;
  o.base_link = "nope";
  expect_rejected(doc, {"base link 'nope'"}, o);
  o.base_link = "l2";
  expect_rejected(doc, {"no moving joint below base link 'l2'"}, o);
  o.base_link = "l1";
  o.tip_link = "base";
  expect_rejected(doc, {"tip link 'base' is not below base link 'l1'"}, o);
  o = {};
  o.tip_link = "nope";
  expect_rejected(doc, {"tip link 'nope'"}, o);
  o.tip_link = "base";
  expect_rejected(doc, {"no moving joint between base link 'base' and tip link 'base'"}, o);
}

TEST(UrdfReject, AmbiguousTipListsTheCandidates) {
  // Two arms on one base.
  expect_rejected(
      u::robot(u::link("base") + u::link("left", u::inertial(1.0)) +
               u::joint("jl", "revolute", "base", "left") + u::link("right", u::inertial(1.0)) +
               u::joint("jr", "revolute", "base", "right")),
      {"branch at link 'base'", "'left'", "'right'"});
}

TEST(UrdfReject, MimicJointOnTheChain) {
  UrdfOptions o;
  o.tip_link = "panda_rightfinger";
  try {
    load_urdf_file(std::string(CADAPT_SOURCE_DIR) + "/models/panda.urdf", o);
    ADD_FAILURE() << "accepted";
  } catch (const UrdfError& e) {
    EXPECT_NE(std::string(e.what()).find("panda_finger_joint2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mimic"), std::string::npos) << e.what();
  }
}

TEST(UrdfReject, FloatingJointOnTheChain) {
  expect_rejected(u::robot(u::link("base") + u::link("l1", u::inertial(1.0)) +
                           u::joint("free", "floating", "base", "l1") + kArmTail),
                  {"joint 'free'", "floating"}, UrdfOptions{"", "l2", {0, 0, -9.81}, {}});
}

TEST(UrdfReject, MissingFile) {
  try {
    load_urdf_file("/nonexistent/arm.urdf");
    ADD_FAILURE() << "accepted";
  } catch (const UrdfError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/arm.urdf"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos) << e.what();
  }
}

TEST(UrdfReject, UnreadableFile) {
  if (::geteuid() == 0) GTEST_SKIP() << "root reads files without read permission";
  const std::string path = std::filesystem::temp_directory_path() /
                           ("cadapt_noread_" + std::to_string(::getpid()) + ".urdf");
  { std::ofstream(path) << arm_with_l1(u::inertial(1.0)); }
  ::chmod(path.c_str(), 0);
  EXPECT_THROW(load_urdf_file(path), UrdfError);
  std::filesystem::remove(path);
}

TEST(UrdfReject, HostileSizes) {
  // Elements nested deeper than any URDF needs (urdfdom's parser would recurse per level).
  std::string deep = "<robot name='r'>";
  for (int k = 0; k < 1000; ++k) deep += "<a>";
  for (int k = 0; k < 1000; ++k) deep += "</a>";
  expect_rejected(deep + "</robot>", {"nested 1001 deep"});
  // A chain longer than kMaxChainJoints.
  std::string links = u::link("l0");
  auto numbered = [](const char* prefix, int k) {  // += : GCC 12 warns falsely on "l" + ...
    std::string s = prefix;
    s += std::to_string(k);
    return s;
  };
  for (int k = 1; k <= kMaxChainJoints + 1; ++k) {
    links += u::link(numbered("l", k), u::inertial(1.0));
    links += u::joint(numbered("j", k), "continuous", numbered("l", k - 1), numbered("l", k),
                      "0 0 0.1", "0 0 0", "0 1 0");
  }
  expect_rejected(u::robot(links), {"65 moving joints", "at most 64"});
}

TEST(UrdfReject, ArmatureOfTheWrongSize) {
  UrdfOptions o;
  o.armature = {0.1};
  expect_rejected(arm_with_l1(u::inertial(1.0)), {"1 armature values", "2 joints"}, o);
  o.armature = {0.1, -0.1};
  expect_rejected(arm_with_l1(u::inertial(1.0)), {"j2", "armature"}, o);
}

}  // namespace
}  // namespace cadapt
