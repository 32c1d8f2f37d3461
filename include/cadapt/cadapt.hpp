#pragma once
/// @file cadapt.hpp
/// Everything of the public API in one include.

#include "cadapt/baselines.hpp"
#include "cadapt/benchmark.hpp"
#include "cadapt/config.hpp"
#include "cadapt/controller.hpp"
#include "cadapt/friction.hpp"
#include "cadapt/mujoco_plant.hpp"
#include "cadapt/plant.hpp"
#include "cadapt/robot_model.hpp"
#include "cadapt/sensors.hpp"
#include "cadapt/swapping_filter.hpp"
#include "cadapt/simulation.hpp"
#include "cadapt/trajectory.hpp"
#include "cadapt/two_link_arm.hpp"
#include "cadapt/types.hpp"
