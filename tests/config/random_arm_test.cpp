// The random-arm generator of tools/random_arm.hpp (tools/arm_survey, docs/arms.md): the same arm
// from the same seed, every arm within the stated ranges, a loadable URDF whose defaults derive.

#include "random_arm.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "cadapt/config/config.hpp"
#include "cadapt/model/chain_arm.hpp"
#include "cadapt/model/urdf.hpp"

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

TEST(RandomArm, TheDampingHoldsTheStartUpFallWithinHalfTheSpeedLimits) {
  // With theta(0) = 0 the arm falls under gravity until K_D s holds it, at |K_D^-1 g(home)|:
  // K_D = w_D M(home) with w_D from 0.2 / T_s up to 0.4 / T_s as that needs, scaled down where its
  // fastest mode along the trajectory would pass 0.8 / T_s (docs/theory.md §10.9). Seed 1 stopped
  // on its wrist's speed limit at 9 ms with 200/s (docs/arms.md). Where the damping cannot hold
  // the fall within half the URDF's limit, safety.velocity_max is at least 1.5 times the fall.
  const fs::path file = fs::temp_directory_path() / "cadapt_random_arm_fall_test.urdf";
  int raised = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    SCOPED_TRACE(seed);
    const tools::RandomArm drawn = tools::random_arm(seed);
    {
      std::ofstream f(file);
      f << drawn.urdf;
    }
    const Config c = parse_config("", {"robot.model=urdf", "robot.urdf=" + file.string()});
    const ChainArm arm(std::make_shared<const ChainModel>(load_urdf_file(file.string())));
    const Vec& home = c.plant.initial_q;
    const Mat M = mass_matrix(arm, home);
    const double rate = c.controller.gains.K_D(0, 0) / M(0, 0);
    EXPECT_LE((c.controller.gains.K_D - rate * M).cwiseAbs().maxCoeff(), 1e-9 * M.norm());
    EXPECT_GT(rate, 0.0);
    EXPECT_LE(rate, 400.0 * (1 + 1e-12));
    const Vec fall = c.controller.gains.K_D.ldlt().solve(gravity(arm, home)).cwiseAbs();
    for (int i = 0; i < arm.num_joints(); ++i) {
      const double limit = drawn.velocity[static_cast<std::size_t>(i)];
      EXPECT_GE(c.safety.velocity_max[i], limit);
      EXPECT_LE(1.5 * fall[i], c.safety.velocity_max[i] * (1 + 1e-9)) << "joint " << i + 1;
      if (rate >= 200.0 * (1 - 1e-12) && rate < 400.0 * (1 - 1e-12)) {  // raised, not capped
        EXPECT_LE(fall[i], 0.5 * limit * (1 + 1e-9)) << "joint " << i + 1;
      }
    }
    raised += rate > 200.0 * (1 + 1e-12);
  }
  EXPECT_GT(raised, 0);
  fs::remove(file);
}

}  // namespace
}  // namespace cadapt
