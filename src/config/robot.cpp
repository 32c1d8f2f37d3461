// The robot factory keyed by robot.model: the truth model, the controller's model, the MJCF, and
// the robot's defaults for the per-joint and per-parameter keys of a configuration; and the
// resolution of the keys a configuration leaves empty from those defaults.

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <stdexcept>

#include "cadapt/config/factory.hpp"
#include "cadapt/io/input_file.hpp"
#include "cadapt/model/chain_arm.hpp"
#include "cadapt/model/two_link_arm.hpp"
#include "cadapt/model/urdf.hpp"
#include "cadapt/sim/mujoco_plant.hpp"
#include "config/config_validate.hpp"
#include "config/config_visit.hpp"
#include "config/urdf_defaults.hpp"

namespace cadapt {

namespace detail {

// The keys whose defaults follow from the sizes alone, whatever the robot: the initial velocity
// and estimates zero, kappa = I, the estimate boxes (projection [0, 1e3], supervisor ±1e3), the
// Comedi channels 0..n-1 with positive counting.
void size_only_defaults(Config& d, Eigen::Index n, Eigen::Index p) {
  d.plant.initial_dq = Vec::Zero(n);
  d.controller.gains.kappa = Mat::Identity(n, n);
  auto& pr = d.controller.projection;
  pr.theta_min = Vec::Zero(p);
  pr.theta_max = Vec::Constant(p, 1e3);
  pr.fc_min = pr.fv_min = Vec::Zero(n);
  pr.fc_max = pr.fv_max = Vec::Constant(n, 1e3);
  d.controller.initial.theta = Vec::Zero(p);
  d.controller.initial.fc = d.controller.initial.fv = Vec::Zero(n);
  auto& sf = d.safety;
  sf.theta_min = Vec::Constant(p, -1e3);
  sf.theta_max = Vec::Constant(p, 1e3);
  sf.fc_min = sf.fv_min = Vec::Constant(n, -1e3);
  sf.fc_max = sf.fv_max = Vec::Constant(n, 1e3);
  auto& cm = d.hardware.comedi;
  cm.ao_channels = cm.counter_channels = Vec::LinSpaced(n, 0.0, static_cast<double>(n - 1));
  cm.encoder_sign = Vec::Ones(n);
  // multisine: the phases of (51), sin ωt + cos 3ωt + sin 5ωt.
  auto& t = d.trajectory;
  t.phase1 = t.phase5 = Vec::Zero(n);
  t.phase3 = Vec::Constant(n, 1.5707963267948966);  // π/2
}

void sigmoid_defaults(Config::Plant::Friction& f) {
  const Vec jump = f.coulomb_pos + f.coulomb_neg;  // φ1: the jump between the two levels
  f.sigmoid_phi1 = jump;
  f.sigmoid_phi2 = Vec::Constant(jump.size(), 10.0);
  // σ(φ2 φ3) = F_C− / φ1: the saturation levels φ1 (1 − σ(φ2 φ3)) = F_C+, −φ1 σ(φ2 φ3) = −F_C−.
  f.sigmoid_phi3 = Vec(jump.size());
  for (Eigen::Index i = 0; i < jump.size(); ++i) {
    const bool both = f.coulomb_neg[i] > 0.0 && f.coulomb_pos[i] > 0.0;
    f.sigmoid_phi3[i] =
        both ? std::log(f.coulomb_neg[i] / f.coulomb_pos[i]) / f.sigmoid_phi2[i] : 0.0;
  }
}

Vec nominal_estimate(const Vec& truth, double error, int seed) {
  // splitmix64 (the same numbers on every platform), u uniform in [−1, 1).
  std::uint64_t state = static_cast<std::uint64_t>(static_cast<std::uint32_t>(seed));
  const auto uniform = [&state] {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return 2.0 * (static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53) - 1.0;
  };
  Vec out(truth.size());
  for (Eigen::Index k = 0; k < truth.size(); ++k) out[k] = truth[k] * (1.0 + error * uniform());
  return out;
}

}  // namespace detail

namespace {

Vec values(std::initializer_list<double> v) {
  Vec out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (const double x : v) out[i++] = x;
  return out;
}

Mat diagonal(std::initializer_list<double> v) { return values(v).asDiagonal(); }

// The paper's digital twin (docs/theory.md §2.4; gains §5.7): the experiment's actuators,
// friction, encoders, gains, trajectory (51), safety limits and DAQ scaling.
Config two_link_defaults() {
  Config d;
  detail::size_only_defaults(d, 2, 4);
  d.robot.torque_limits = values({200.0, 30.0});
  d.robot.armature = Vec::Zero(2);
  d.plant.initial_q = Vec::Zero(2);
  auto& f = d.plant.friction;
  f.coulomb_pos = values({7.0, 1.7});
  f.coulomb_neg = values({6.0, 1.4});
  f.viscous = values({2.3, 0.18});
  f.static_level = values({9.0, 2.2});
  f.stribeck_velocity = values({0.05, 0.05});
  f.lugre_sigma0 = values({1e4, 2e3});
  f.lugre_sigma1 = values({150.0, 8.0});
  detail::sigmoid_defaults(f);
  d.sensors.encoder_counts = values({1024000.0, 655360.0});
  auto& g = d.controller.gains;
  g.Lambda = diagonal({3.0, 3.0});
  g.K_D = diagonal({100.0, 10.0});
  g.Gamma1 = diagonal({0.23, 0.86080155, 0.65305335, 0.3});
  g.Gamma2 = diagonal({48.0, 18.48});
  g.Gamma3 = diagonal({36.0, 6.15});
  g.Kp = diagonal({300.0, 30.0});
  g.Kv = diagonal({100.0, 10.0});
  g.Lambda_ct = diagonal({20.0, 20.0});
  auto& t = d.trajectory;
  t.b = values({1.0471975511965976, 1.0471975511965976});    // π/3
  t.c = values({0.26179938779914941, 0.19634954084936207});  // π/12, π/16
  t.d = values({0.3, 0.4});
  t.omega = values({1.5, 1.0});
  t.c3 = t.c5 = t.c;
  auto& sf = d.safety;
  sf.position_min = Vec::Constant(2, -3.14159);
  sf.position_max = Vec::Constant(2, 3.14159);
  sf.velocity_max = Vec::Constant(2, 10.0);
  sf.max_position_step = Vec::Constant(2, 0.05);
  sf.max_tracking_error = Vec::Constant(2, 0.5);
  sf.damping = values({20.0, 2.0});
  auto& cm = d.hardware.comedi;
  cm.volts_per_nm = values({0.05, 0.3});
  cm.counts_per_rev = values({1024000.0, 655360.0});
  return d;
}

TwoLinkParameters two_link_parameters(const Config::Robot& r) {
  TwoLinkParameters p;
  p.l1 = r.l1;
  p.l2 = r.l2;
  p.lc1 = r.lc1;
  p.lc2 = r.lc2;
  p.m1 = r.m1;
  p.m2 = r.m2;
  p.I1 = r.I1;
  p.I2 = r.I2;
  p.gravity = r.gravity;
  return p;
}

// "a, b, c" of the joint names, for messages.
std::string joint_list(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& x : names) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// The chain of robot.urdf (robot.base_link, robot.tip_link, robot.armature, robot.gravity along
// −z of the URDF's root). A URDF that is not a usable arm is a ConfigError naming robot.urdf.
std::shared_ptr<const ChainModel> urdf_chain(const Config::Robot& r) {
  if (r.urdf.empty()) {
    throw ConfigError("robot.urdf",
                      "robot.urdf: expected the URDF file of the arm for "
                      "robot.model: urdf, found none");
  }
  UrdfOptions o;
  o.base_link = r.base_link;
  o.tip_link = r.tip_link;
  o.gravity = spatial::Vector3(0.0, 0.0, -r.gravity);
  o.inertia_check = r.inertia_check == Config::Robot::InertiaCheck::kStrict ? InertiaCheck::strict
                                                                            : InertiaCheck::repair;
  ChainSpec spec;
  try {
    spec = urdf_chain_spec(read_urdf_file(r.urdf), o, printable_name(r.urdf));
  } catch (const UrdfError& e) {
    throw ConfigError("robot.urdf", fmt::format("robot.urdf: {}", e.what()));
  }
  const auto n = static_cast<Eigen::Index>(spec.joints.size());
  if (r.armature.size() != 0) {
    if (r.armature.size() != n) {
      std::vector<std::string> names;
      for (const auto& j : spec.joints) names.push_back(j.name);
      throw ConfigError("robot.armature",
                        fmt::format("robot.armature: expected {} values (one per joint: {}), "
                                    "found {}",
                                    n, joint_list(names), r.armature.size()));
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!(r.armature[i] >= 0.0) || !std::isfinite(r.armature[i])) {
        throw ConfigError(
            "robot.armature",
            fmt::format("robot.armature[{}]: expected a number >= 0 (joint {}), "
                        "found {}",
                        i, spec.joints[static_cast<std::size_t>(i)].name, r.armature[i]));
      }
      spec.joints[static_cast<std::size_t>(i)].armature = r.armature[i];
    }
  }
  try {
    return std::make_shared<const ChainModel>(std::move(spec));
  } catch (const std::invalid_argument& e) {
    throw ConfigError("robot.urdf", fmt::format("robot.urdf: {}: {}", r.urdf, e.what()));
  }
}

}  // namespace

Robot make_robot(const Config& config) {
  detail::validate_robot_parameters(config.robot);
  Robot r;
  switch (config.robot.model) {
    case Config::Robot::Model::kTwoLink: {
      const TwoLinkParameters p = two_link_parameters(config.robot);
      r.truth = std::make_shared<TwoLinkArm>(p);
      r.mjcf = mjcf_two_link(p);
      r.defaults = two_link_defaults();
      if (config.robot.armature.size() != 0 && !config.robot.armature.isZero(0.0)) {
        throw ConfigError("robot.armature",
                          "robot.armature: robot.model two_link has no rotor "
                          "inertia (expected [] or zeros; robot.model: urdf "
                          "with models/two_link.urdf has)");
      }
      break;
    }
    case Config::Robot::Model::kUrdf: {
      const auto arm = std::make_shared<ChainArm>(urdf_chain(config.robot));
      r.truth = arm;
      r.mjcf = mjcf_chain(arm->chain());
      for (int i = 0; i < arm->num_joints(); ++i) r.limits.push_back(arm->chain().joint(i).limits);
      r.defaults = detail::urdf_defaults(*arm, config, &r.derivations);
      r.warnings = arm->chain().spec().warnings;
      break;
    }
  }
  if (!r.truth) {
    throw std::invalid_argument(fmt::format("robot.model: no robot model has the value {}",
                                            static_cast<int>(config.robot.model)));
  }
  r.controller = r.truth->kinematics_only();
  const auto& init = config.controller.initial;
  if (init.theta_from == Config::Controller::Initial::Theta::kNominal) {
    r.defaults.controller.initial.theta =
        detail::nominal_estimate(r.truth->parameters(), init.nominal_error, init.nominal_seed);
  }
  return r;
}

std::vector<std::string> robot_warnings(const Config& config) {
  if (config.robot.model != Config::Robot::Model::kUrdf) return {};
  detail::validate_robot_parameters(config.robot);
  return urdf_chain(config.robot)->spec().warnings;
}

void resolve(Config& config, const Robot& robot) {
  const detail::Dims dims = detail::dims_of(robot);
  const auto keys = detail::sized_keys(config);
  const auto defaults = detail::sized_keys(robot.defaults);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const auto& k = keys[i];
    const auto& d = defaults[i];  // the same key: both lists are in file order
    const long want = dims.of(d.size);
    const bool sized =
        d.vec ? d.vec->size() == want : d.mat->rows() == want && d.mat->cols() == want;
    if (!sized) {
      throw std::logic_error(
          fmt::format("robot factory: the defaults of robot.model {} size {} "
                      "wrongly (expected {})",
                      to_string(config.robot.model), d.path, want));
    }
    if (!k.empty()) continue;
    if (k.vec) {
      *k.vec = *d.vec;
    } else {
      *k.mat = *d.mat;
    }
  }
}

std::map<std::string, std::string> derivations(const Config& config) {
  const Robot robot = make_robot(config);
  Config c = config;
  resolve(c, robot);
  const auto keys = detail::sized_keys(c);
  const auto defaults = detail::sized_keys(robot.defaults);
  std::map<std::string, std::string> out;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const auto it = robot.derivations.find(keys[i].path);
    if (it == robot.derivations.end()) continue;
    const auto& k = keys[i];
    const auto& d = defaults[i];
    const bool same = k.vec ? *k.vec == *d.vec : *k.mat == *d.mat;
    if (same) out.insert(*it);
  }
  return out;
}

Config resolved(Config config) {
  const Robot robot = make_robot(config);
  resolve(config, robot);
  return config;
}

}  // namespace cadapt
