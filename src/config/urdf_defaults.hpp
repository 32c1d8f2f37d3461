#pragma once
// The robot factory's defaults (robot.cpp): the keys fixed by the sizes alone, and those derived
// from a URDF arm (urdf_defaults.cpp; docs/theory.md §10.9, docs/configuration.md "Derived from
// the robot").

#include <map>
#include <string>

#include "cadapt/config/config.hpp"
#include "cadapt/model/chain_arm.hpp"

namespace cadapt::detail {

/// The keys whose defaults follow from the sizes alone (n joints, p parameters), whatever the
/// robot: the initial velocity and estimates zero, kappa = I, the estimate boxes, the Comedi
/// channels 0..n-1 with positive counting.
void size_only_defaults(Config& d, Eigen::Index n, Eigen::Index p);

/// The sigmoid friction truth (plant.friction.sigmoid_phi*) with the Coulomb levels of `f`'s
/// paper model: φ1 = F_C+ + F_C−, φ2 = 10 s/rad, φ3 such that the law saturates at F_C+ and
/// −F_C− (docs/theory.md §10.9).
void sigmoid_defaults(Config::Plant::Friction& f);

/// The nominal initial estimate: truth_k (1 + error u_k), u_k uniform in [−1, 1) from `seed`.
Vec nominal_estimate(const Vec& truth, double error, int seed);

/// Every per-joint and per-parameter key of a configuration for the arm `arm` (its truth, the
/// URDF's parameters and limits). Reads from `config` the settings the defaults depend on:
/// simulation.sample_time and duration, trajectory.type, the trajectory keys it sets (the gains
/// are scaled along the trajectory that will run), plant.initial_q if set, and the
/// controller.initial.* choice of the initial estimate.
/// `why` (if given) receives, per derived key path, the rule and its numbers (Robot::derivations).
Config urdf_defaults(const ChainArm& arm, const Config& config,
                     std::map<std::string, std::string>* why = nullptr);

}  // namespace cadapt::detail
