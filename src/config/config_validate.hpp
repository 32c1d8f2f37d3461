#pragma once
// Validation of a configuration, one function per section (config_validate.cpp); the sizes n and
// p come from the robot's model.

#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "config/config_visit.hpp"

namespace cadapt::detail {

/// The sizes of `robot`: its joints, and the parameters of the controller's regressor.
inline Dims dims_of(const Robot& robot) {
  return {robot.controller->num_joints(), robot.controller->num_parameters(),
          robot.truth->joint_names(), robot.limits, robot.truth};
}

/// The robot's own parameters (robot.*, without the per-joint keys), checked before the robot is
/// built from them. Throws ConfigError naming the key.
void validate_robot_parameters(const Config::Robot& robot);

/// Every section of a resolved configuration, each key of a vector or matrix sized by `dims`.
/// Throws ConfigError naming the key.
void validate(const Config& config, const Dims& dims);

}  // namespace cadapt::detail
