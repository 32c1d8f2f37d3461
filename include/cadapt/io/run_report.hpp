#pragma once
/// @file run_report.hpp
/// The summary of one run on the terminal for an arm of any size (`cadapt simulate` and `cadapt
/// run` use it for every arm but the paper's twin, whose summary keeps the paper's layout): one
/// row per joint, and the parameter estimates summarised rather than listed.

#include <string>

#include "cadapt/sim/metrics.hpp"

namespace cadapt {

/// One row per joint, named by `metrics.joint_names` (joint index if absent): RMS tracking
/// error over the run and the tail, max |q̃| over the tail [mrad], RMS and max |τ| [N·m], time
/// to the 1 mrad band [s], and, when the friction was estimated, θ̂_C and θ̂_v with the truth's
/// equivalent coefficients beside them. Every line starts with two spaces and ends with '\n'.
std::string joint_table(const Metrics& metrics);

/// Whether component k of θ has a relative error worth reporting: its truth is at least
/// kRelativeErrorFloor times the largest |θ*_j|. A component near zero (a product of inertia of
/// a nearly symmetric link, a first moment of a centred one) has relative errors of thousands of
/// percent that say nothing about the fit; its absolute error is in the vector's norm.
inline constexpr double kRelativeErrorFloor = 1e-4;
bool relative_error_applies(const Metrics& metrics, std::size_t k);

/// The parameter estimates in a few lines (empty if none were estimated): their number, the
/// relative error of the vector ‖θ̂ − θ*‖/‖θ*‖, the median and largest relative error of the
/// components whose relative error applies (relative_error_applies), and the `worst` of them,
/// each with its index, estimate, truth and name (`metrics.parameter_names`, shortened to fit a
/// line). Every line starts with two spaces and ends with '\n'.
std::string parameter_digest(const Metrics& metrics, int worst = 5);

}  // namespace cadapt
