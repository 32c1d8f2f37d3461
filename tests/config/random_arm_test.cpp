// The random-arm generator of tools/random_arm.hpp (tools/arm_survey, docs/arms.md): the same arm
// from the same seed, every arm within the stated ranges, a loadable URDF whose defaults derive.

#include "random_arm.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <vector>

#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "cadapt/control/trajectory.hpp"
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

// The largest |(K_SS^-1 (g_S - f_S))_i| over every set S of joints still falling (the others
// held) and every vertex f of the friction's box |f_j| <= min(F_S,j, |g_j|): the maximum of the
// modulus of a linear function over a box is at a vertex, so this enumerates what
// docs/theory.md §10.9's closed form |K_SS^-1 g_S| + |K_SS^-1| f bounds.
Vec fall_by_vertices(const Mat& K, const Vec& g, const Vec& fs) {
  const auto n = K.rows();
  Vec top = Vec::Zero(n);
  for (unsigned mask = 1; mask < (1u << n); ++mask) {
    std::vector<Eigen::Index> S;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (mask & (1u << i)) S.push_back(i);
    }
    const auto k = static_cast<Eigen::Index>(S.size());
    Mat A(k, k);
    for (Eigen::Index a = 0; a < k; ++a) {
      for (Eigen::Index b = 0; b < k; ++b) {
        A(a, b) = K(S[static_cast<std::size_t>(a)], S[static_cast<std::size_t>(b)]);
      }
    }
    const Mat inv = A.inverse();
    for (unsigned v = 0; v < (1u << k); ++v) {
      Vec r(k);
      for (Eigen::Index a = 0; a < k; ++a) {
        const auto j = S[static_cast<std::size_t>(a)];
        const double f = std::min(fs[j], std::abs(g[j]));
        r[a] = g[j] - ((v & (1u << a)) ? f : -f);
      }
      const Vec s = (inv * r).cwiseAbs();
      for (Eigen::Index a = 0; a < k; ++a) {
        top[S[static_cast<std::size_t>(a)]] = std::max(top[S[static_cast<std::size_t>(a)]], s[a]);
      }
    }
  }
  return top;
}

TEST(RandomArm, TheSpeedThresholdCoversTheStartUpFall) {
  // With theta(0) = 0 the arm falls under gravity until K_D s holds it: K_D = w_D M_bar, w_D from
  // 0.2 / T_s up to 0.4 / T_s as the fall needs, M_bar <= M(home) shrunk where the arm gets
  // lighter along the trajectory (docs/theory.md §10.9). Seed 1 stopped on its wrist's speed
  // limit at 9 ms with 200/s, seed 59 when its stuck shoulder left the elbow to fall at twice
  // the decoupled |M^-1 g| / w_D (docs/arms.md). safety.velocity_max is the URDF's limit, or at
  // least 1.5 times the fall where that is more (this checks the closed form of the bound the
  // defaults use against an enumeration of the friction box's vertices).
  const fs::path file = fs::temp_directory_path() / "cadapt_random_arm_fall_test.urdf";
  int raised = 0;
  for (std::uint64_t seed : {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 59}) {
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
    const Mat& K = c.controller.gains.K_D;
    // K_D <= w_D M(home) <= 0.4 / T_s M(home): no mode at home is faster than the cap.
    const Eigen::GeneralizedSelfAdjointEigenSolver<Mat> at_home(K, M, Eigen::EigenvaluesOnly);
    const double rate = at_home.eigenvalues().maxCoeff();
    EXPECT_GT(at_home.eigenvalues().minCoeff(), 0.0);
    EXPECT_LE(rate, 400.0 * (1 + 1e-9));
    const Vec fs = c.plant.friction.static_level;
    const Vec fall = fall_by_vertices(K, gravity(arm, home), fs);
    const Vec decoupled = K.ldlt().solve(gravity(arm, home)).cwiseAbs();
    for (int i = 0; i < arm.num_joints(); ++i) {
      const double limit = drawn.velocity[static_cast<std::size_t>(i)];
      EXPECT_GE(c.safety.velocity_max[i], limit);
      EXPECT_LE(1.5 * fall[i], c.safety.velocity_max[i] * (1 + 1e-9)) << "joint " << i + 1;
      EXPECT_GE(fall[i], decoupled[i] * (1 - 1e-9));
    }
    if (seed == 59) {  // the elbow of the stuck shoulder
      EXPECT_GT(fall[1], 1.5 * decoupled[1]);
    }
    raised += (c.safety.velocity_max -
               Vec(Eigen::Map<const Vec>(drawn.velocity.data(), arm.num_joints())))
                  .maxCoeff() > 0.0;
  }
  EXPECT_GT(raised, 0);
  fs::remove(file);
}

// The start-up run of the derivation (urdf_startup.cpp) raises safety.velocity_max where the
// closed loop's first 0.3 s is faster than the URDF allows (arm 286's joint 2, kicked by the
// adaptation), to 1.5 times the run's peak speed; and a
// configuration whose run would be too long (the most substeps, the shortest period) or whose
// period is refused skips it at once instead of hanging the derivation.
TEST(RandomArm, TheStartUpRunRaisesTheSpeedLimitAndIsSkippedWhenTooLong) {
  const fs::path file = fs::temp_directory_path() / "cadapt_random_arm_startup_test.urdf";
  const tools::RandomArm drawn = tools::random_arm(286);
  {
    std::ofstream f(file);
    f << drawn.urdf;
  }
  const std::vector<std::string> urdf{"robot.model=urdf", "robot.urdf=" + file.string()};
  auto with = [&](std::vector<std::string> extra) {
    extra.insert(extra.begin(), urdf.begin(), urdf.end());
    return parse_config("", extra);
  };
  const Config c = with({});
  const ChainArm arm(std::make_shared<const ChainModel>(load_urdf_file(file.string())));
  const Vec fall = fall_by_vertices(c.controller.gains.K_D, gravity(arm, c.plant.initial_q),
                                    c.plant.friction.static_level);
  const double limit2 = drawn.velocity[1];
  EXPECT_LT(1.5 * fall[1], limit2);             // the bound alone keeps joint 2's limit …
  EXPECT_GT(c.safety.velocity_max[1], limit2);  // … the run raises it
  // The most substeps accepted, or the shortest period accepted (3·10⁶ RK4 steps, over an hour
  // for a 7-joint arm at 10⁻⁶ s): no run, the bound-based threshold (the URDF's limit here).
  for (const std::vector<std::string>& sets :
       {std::vector<std::string>{"simulation.substeps=10000"},
        std::vector<std::string>{"simulation.sample_time=1e-6", "simulation.pe_window=0.1"}}) {
    SCOPED_TRACE(sets.front());
    EXPECT_EQ(with(sets).safety.velocity_max[1], limit2);
  }
  // A period below the smallest accepted: named by validation, not a run of 3·10¹¹ periods.
  EXPECT_THROW(with({"simulation.sample_time=1e-12"}), ConfigError);
  fs::remove(file);
}

TEST(RandomArm, EveryModeOfTheDampingAlongTheTrajectoryIsWithinTheCap) {
  // eig(M(q)^-1 K_D) <= 0.7 / T_s at the 200 samples of the trajectory the defaults use, over
  // the first 20 s (docs/theory.md §10.9), and within 5 % of it between them; K_D is SPD.
  const fs::path file = fs::temp_directory_path() / "cadapt_random_arm_modes_test.urdf";
  double top = 0.0;
  for (std::uint64_t seed : {9, 13, 21, 61, 148}) {
    SCOPED_TRACE(seed);
    const tools::RandomArm drawn = tools::random_arm(seed);
    {
      std::ofstream f(file);
      f << drawn.urdf;
    }
    const Config c = parse_config(
        "", {"robot.model=urdf", "robot.urdf=" + file.string(), "simulation.duration=20"});
    const ChainArm arm(std::make_shared<const ChainModel>(load_urdf_file(file.string())));
    const Mat& K = c.controller.gains.K_D;
    EXPECT_EQ(Eigen::LLT<Mat>(K).info(), Eigen::Success);
    const SmoothMultisineTrajectory trajectory(
        trajectory_parameters(c.trajectory, c.plant.initial_q));
    TrajectoryPoint pt(arm.num_joints());
    for (int j = 0; j < 200; ++j) {  // the derivation's samples, and the midpoints after them
      for (const int mid : {0, 1}) {
        trajectory.evaluate(20.0 * (j + 0.5 + 0.5 * mid) / 200.0, pt);
        const Eigen::GeneralizedSelfAdjointEigenSolver<Mat> es(K, mass_matrix(arm, pt.q),
                                                               Eigen::EigenvaluesOnly);
        const double mode = es.eigenvalues().maxCoeff();
        EXPECT_LE(mode, (mid ? 1.05 : 1.0 + 1e-9) * 700.0) << "sample " << j << ", " << mid;
        top = std::max(top, mode);
      }
    }
  }
  EXPECT_GT(top, 600.0);  // the cap binds on these arms
  fs::remove(file);
}

}  // namespace
}  // namespace cadapt
