// The property of issue 21 on arms nobody tuned: a few seeded random arms (tools/random_arm.hpp,
// the arms of tools/arm_survey and docs/arms.md), each run 20 s with only robot.urdf set,
// complete without a safety stop and track within 3 mrad (tail RMS) on every joint. The seeds
// span 2 to 7 joints and what failed before the rules of docs/theory.md §10.9 (docs/arms.md):
// 107 (2 joints) and 4 (3) tripped the velocity limit in their first 6 ms; 7 (4) tracked its
// light wrist at 10.7 mrad (now 1.9); 13 (5) needs K_D shrunk along the trajectory; 47 (6) had
// no valid safety.damping; 6 (7 joints) is a 7-DOF arm that tracks (0.9 mrad); 59 (3) and 130 (5)
// stopped in their first 40 ms before the start-up fall was bounded over the joints still falling
// (a stuck shoulder, a learnt neighbour); 151 (7) needs home moved for its fall; 286 (2), a seed
// of the arms not looked at while the rules were made, stopped at 30 ms on its light joint 2's
// velocity limit: the adaptation, driven by the heavy joint 1's fall, kicked it to 2.6 times its
// own fall bound, which the start-up run of the derivation now sees (urdf_startup.cpp).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "random_arm.hpp"

namespace cadapt {
namespace {

namespace fs = std::filesystem;

class RandomArmRun : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(RandomArmRun, CompletesAndTracksWithOnlyItsUrdf) {
  const std::uint64_t seed = GetParam();
  const tools::RandomArm arm = tools::random_arm(seed);
  const fs::path file =
      fs::temp_directory_path() / ("cadapt_random_arm_run_" + std::to_string(seed) + ".urdf");
  {
    std::ofstream f(file);
    f << arm.urdf;
  }
  const Config c = parse_config(
      "", {"robot.model=urdf", "robot.urdf=" + file.string(), "simulation.duration=20"});
  const Metrics m = simulate(c);  // (reads the URDF again)
  fs::remove(file);
  ASSERT_EQ(m.status, "completed")
      << "seed " << seed << ": " << m.stop_reason << " at " << m.stop_time << " s";
  ASSERT_EQ(m.rms_error_tail.size(), static_cast<std::size_t>(arm.joints));
  for (int i = 0; i < arm.joints; ++i) {
    EXPECT_LE(m.rms_error_tail[static_cast<std::size_t>(i)], 3e-3)
        << "seed " << seed << ", joint " << i + 1;
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, RandomArmRun,
                         ::testing::Values(107, 4, 7, 13, 47, 6, 59, 130, 151, 286));

}  // namespace
}  // namespace cadapt
