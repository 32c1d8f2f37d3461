// The random-arm generator of tools/random_arm.hpp (tools/arm_survey, docs/arms.md): the same arm
// from the same seed, every arm within the stated ranges, a loadable URDF whose defaults derive.

#include "random_arm.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "cadapt/config/config.hpp"

namespace cadapt {
namespace {

namespace fs = std::filesystem;

TEST(RandomArm, TheSameSeedGivesTheSameArm) {
  EXPECT_EQ(tools::random_arm(7).urdf, tools::random_arm(7).urdf);
  EXPECT_NE(tools::random_arm(7).urdf, tools::random_arm(8).urdf);
}

TEST(RandomArm, EveryArmIsWithinTheStatedRanges) {
  const tools::RandomArmRanges r;
  std::set<int> sizes;
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    SCOPED_TRACE(seed);
    const tools::RandomArm arm = tools::random_arm(seed);
    ASSERT_GE(arm.joints, 2);
    ASSERT_LE(arm.joints, 7);
    sizes.insert(arm.joints);
    const ChainModel chain = load_urdf_string(arm.urdf);
    ASSERT_EQ(chain.num_joints(), arm.joints);
    EXPECT_TRUE(chain.spec().warnings.empty());  // physical inertias, nothing to repair
    for (int i = 0; i < arm.joints; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const JointLimits& l = chain.joint(i).limits;
      EXPECT_EQ(chain.joint(i).type, JointType::revolute);
      ASSERT_TRUE(l.has_position && l.has_velocity && l.has_effort);
      EXPECT_GE(l.upper - l.lower, 2.0 * r.min_half_range - 1e-9);
      EXPECT_LE(l.upper - l.lower, 2.0 * r.max_half_range + 1e-9);
      EXPECT_GE(l.velocity, r.min_velocity);
      EXPECT_LE(l.velocity, r.max_velocity);
      // Just above what gravity needs, at the least.
      EXPECT_GE(l.effort, r.min_effort_factor * arm.gravity_max[k] * (1.0 - 1e-9));
      EXPECT_GE(arm.mass[k], r.min_mass);
      EXPECT_LE(arm.mass[k], r.max_mass);
      EXPECT_NEAR(chain.body(i).inertia[0], arm.mass[k], 1e-9 * arm.mass[k]);
    }
  }
  EXPECT_EQ(sizes, (std::set<int>{2, 3, 4, 5, 6, 7}));
}

TEST(RandomArm, TheDefaultsDeriveFromTheUrdfAlone) {
  const fs::path file = fs::temp_directory_path() / "cadapt_random_arm_test.urdf";
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    SCOPED_TRACE(seed);
    const tools::RandomArm arm = tools::random_arm(seed);
    {
      std::ofstream f(file);
      f << arm.urdf;
    }
    const Config c = parse_config("", {"robot.model=urdf", "robot.urdf=" + file.string()});
    EXPECT_EQ(c.robot.torque_limits.size(), arm.joints);
    EXPECT_EQ(c.safety.velocity_max.size(), arm.joints);
  }
  fs::remove(file);
}

}  // namespace
}  // namespace cadapt
