#pragma once
// Seeded random serial arms as URDF text, for the tests and tools/arm_survey (docs/arms.md):
// arms nobody tuned the derived defaults on. 2–7 revolute joints with random axis directions,
// origins and frames; link lengths 3 cm to 0.5 m, masses 0.1 to 15 kg with physical inertias;
// joint ranges, velocity limits 0.3 to 4 rad/s, efforts from just above what gravity needs to
// generous. splitmix64 draws: the same arm from the same seed on every platform.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "cadapt/model/chain_arm.hpp"
#include "cadapt/model/urdf.hpp"

namespace cadapt::tools {

/// Ranges of the random arms (the defaults: the ranges stated above).
struct RandomArmRanges {
  int min_joints = 2, max_joints = 7;
  double min_length = 0.03, max_length = 0.5;         ///< Joint-to-joint offsets [m].
  double min_mass = 0.1, max_mass = 15.0;             ///< Per link [kg].
  double min_half_range = 0.5, max_half_range = 3.0;  ///< Half the position range [rad].
  double min_velocity = 0.3, max_velocity = 4.0;      ///< Velocity limits [rad/s].
  /// Effort = factor · max(largest |g_i| over poses within the limits, M_ii(home) · 1 rad/s²),
  /// factor from min to max (log-uniform): 1.3 is just above what holding the arm needs.
  double min_effort_factor = 1.3, max_effort_factor = 10.0;
};

/// One random arm: its URDF and what it was drawn with.
struct RandomArm {
  std::uint64_t seed = 0;
  int joints = 0;
  std::string urdf;
  std::vector<double> velocity, effort, gravity_max;  ///< Per joint.
  std::vector<double> mass;                           ///< Per link.
};

namespace detail {

class Draw {
 public:
  explicit Draw(std::uint64_t seed) : state_(seed) {}
  double uniform() {  // [0, 1)
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double log_uniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
  std::array<double, 3> unit() {  // uniform on the sphere
    const double z = uniform(-1.0, 1.0), phi = uniform(0.0, 2.0 * std::numbers::pi);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    return {r * std::cos(phi), r * std::sin(phi), z};
  }

 private:
  std::uint64_t state_;
};

inline std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}
inline std::string triple(double a, double b, double c) {
  return num(a) + " " + num(b) + " " + num(c);
}

struct LinkDraw {
  double length = 0.0, mass = 0.0, half_range = 0.0, centre = 0.0, velocity = 0.0, factor = 0.0;
  std::array<double, 3> offset_dir{}, rpy{}, axis{}, com_dir{}, inertia_rpy{}, moments{};
  double com_share = 0.0;
};

inline std::string arm_urdf(const std::string& name, const std::vector<LinkDraw>& links,
                            const std::vector<double>& effort) {
  std::string s =
      "<?xml version=\"1.0\"?>\n<robot name=\"" + name + "\">\n  <link name=\"base\"/>\n";
  for (std::size_t i = 0; i < links.size(); ++i) {
    const LinkDraw& l = links[i];
    const std::string link = "link" + std::to_string(i + 1);
    const std::string parent = i == 0 ? "base" : "link" + std::to_string(i);
    // The joint sits at the end of the previous link (the first one above the base).
    const double d = i == 0 ? 0.1 : links[i - 1].length;
    const auto& o = i == 0 ? std::array<double, 3>{0.0, 0.0, 1.0} : links[i - 1].offset_dir;
    s += "  <joint name=\"joint" + std::to_string(i + 1) + "\" type=\"revolute\">\n";
    s += "    <parent link=\"" + parent + "\"/>\n    <child link=\"" + link + "\"/>\n";
    s += "    <origin xyz=\"" + triple(d * o[0], d * o[1], d * o[2]) + "\" rpy=\"" +
         triple(l.rpy[0], l.rpy[1], l.rpy[2]) + "\"/>\n";
    s += "    <axis xyz=\"" + triple(l.axis[0], l.axis[1], l.axis[2]) + "\"/>\n";
    s += "    <limit lower=\"" + num(l.centre - l.half_range) + "\" upper=\"" +
         num(l.centre + l.half_range) + "\" velocity=\"" + num(l.velocity) + "\" effort=\"" +
         num(effort[i]) + "\"/>\n  </joint>\n";
    // The centre of mass along the link (towards the next joint), the inertia of a body about
    // that size: moments (b + c, a + c, a + b) m L²/12 with a, b, c in [0.05, 1].
    const double c = l.com_share * l.length;
    const double k = l.mass * (l.length * l.length + 0.0025) / 12.0;
    const auto& m = l.moments;
    s += "  <link name=\"" + link + "\">\n    <inertial>\n      <origin xyz=\"" +
         triple(c * l.offset_dir[0], c * l.offset_dir[1], c * l.offset_dir[2]) + "\" rpy=\"" +
         triple(l.inertia_rpy[0], l.inertia_rpy[1], l.inertia_rpy[2]) + "\"/>\n";
    s += "      <mass value=\"" + num(l.mass) + "\"/>\n";
    s += "      <inertia ixx=\"" + num(k * (m[1] + m[2])) + "\" iyy=\"" + num(k * (m[0] + m[2])) +
         "\" izz=\"" + num(k * (m[0] + m[1])) + "\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>\n";
    s += "    </inertial>\n  </link>\n";
  }
  return s + "</robot>\n";
}

}  // namespace detail

/// The random arm of `seed` (ranges `r`).
inline RandomArm random_arm(std::uint64_t seed, const RandomArmRanges& r = {}) {
  using detail::Draw;
  Draw draw(seed * 0x2545F4914F6CDD1Dull + 1);
  RandomArm arm;
  arm.seed = seed;
  arm.joints = r.min_joints + static_cast<int>(draw.uniform() * (r.max_joints - r.min_joints + 1));
  arm.joints = std::min(arm.joints, r.max_joints);
  const double pi = std::numbers::pi;
  std::vector<detail::LinkDraw> links(static_cast<std::size_t>(arm.joints));
  for (auto& l : links) {
    l.length = draw.log_uniform(r.min_length, r.max_length);
    l.offset_dir = draw.unit();
    l.rpy = {draw.uniform(-pi, pi), draw.uniform(-pi / 2, pi / 2), draw.uniform(-pi, pi)};
    l.axis = draw.unit();
    l.mass = draw.log_uniform(r.min_mass, r.max_mass);
    l.com_share = draw.uniform(0.2, 0.8);
    l.inertia_rpy = {draw.uniform(-pi, pi), draw.uniform(-pi / 2, pi / 2), draw.uniform(-pi, pi)};
    l.moments = {draw.uniform(0.05, 1.0), draw.uniform(0.05, 1.0), draw.uniform(0.05, 1.0)};
    l.half_range = draw.uniform(r.min_half_range, r.max_half_range);
    l.centre = draw.uniform(-0.5, 0.5) * (pi - l.half_range > 0 ? pi - l.half_range : 0.0);
    l.velocity = draw.log_uniform(r.min_velocity, r.max_velocity);
    l.factor = draw.log_uniform(r.min_effort_factor, r.max_effort_factor);
  }
  const std::string name = "random_arm_" + std::to_string(seed);
  // Efforts from the arm's own gravity: load it once without them (0: no limit).
  const std::vector<double> none(links.size(), 0.0);
  const ChainArm unlimited(
      std::make_shared<const ChainModel>(load_urdf_string(detail::arm_urdf(name, links, none))));
  const int n = arm.joints;
  Vec home(n), gmax = Vec::Zero(n);
  for (int i = 0; i < n; ++i) home[i] = links[static_cast<std::size_t>(i)].centre;
  Draw poses(seed ^ 0xD1B54A32D192ED03ull);
  for (int k = 0; k < 64; ++k) {
    Vec q(n);
    for (int i = 0; i < n; ++i) {
      const auto& l = links[static_cast<std::size_t>(i)];
      q[i] = poses.uniform(l.centre - l.half_range, l.centre + l.half_range);
    }
    gmax = gmax.cwiseMax(gravity(unlimited, q).cwiseAbs());
  }
  const Mat M = mass_matrix(unlimited, home);
  for (int i = 0; i < n; ++i) {
    const auto& l = links[static_cast<std::size_t>(i)];
    arm.gravity_max.push_back(gmax[i]);
    arm.effort.push_back(l.factor * std::max(gmax[i], M(i, i) * 1.0));
    arm.velocity.push_back(l.velocity);
    arm.mass.push_back(l.mass);
  }
  arm.urdf = detail::arm_urdf(name, links, arm.effort);
  return arm;
}

}  // namespace cadapt::tools
