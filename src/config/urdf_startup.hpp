#pragma once
// The damping of a URDF arm's defaults and its start-up (urdf_startup.cpp; docs/theory.md §10.9):
// the bound of the start-up fall, K_D's inertia along the trajectory, and the start-up run the
// safety thresholds must let through.

#include <vector>

#include "cadapt/config/config.hpp"
#include "cadapt/control/trajectory.hpp"
#include "cadapt/model/chain_arm.hpp"

namespace cadapt::detail {

/// The start-up fall per unit of ω_D [rad/s²] of K_D = ω_D M̄: for each joint, the largest over
/// the sets of joints still falling (the others held) of |M̄_SS⁻¹ g_S| + |M̄_SS⁻¹| min(F_S, |g|).
Vec fall_per_rate(const Mat& m_bar, const Vec& g_home, const Vec& static_level);

/// The largest matrix below ratio · M(q) at every pose of `poses`, M(q_home) where none is that
/// light (shrunk only in the directions in which M(q) is lighter).
Mat lower_inertia(const ChainArm& arm, const Mat& m_home, const std::vector<Vec>& poses,
                  double ratio);

/// The smallest eigenvalue of M(q_home)⁻¹ M̄ (1: M̄ = M(q_home)), for the notes.
double shrink_of(const Mat& m_home, const Mat& m_bar);

/// The largest measured speed and tracking error of each joint over the start-up.
struct StartUpPeaks {
  Vec speed;  ///< max |q̇_m,i| [rad/s]
  Vec error;  ///< max |q_m,i − q_d,i| [rad]
  bool finite = true;
};

/// The first `span` seconds of the closed loop of `config` with the keys it leaves empty taken
/// from `defaults` (every per-joint and per-parameter key of which is set) on `arm`'s rigid body:
/// its controller, friction truth and sensors, the analytic plant of `simulate` (RK4,
/// simulation.substeps), the desired motion `traj`, no supervisor. Throws what building the
/// controller throws on a key of a wrong size.
StartUpPeaks startup_peaks(const ChainArm& arm, const Config& config, const Config& defaults,
                           const SmoothMultisineParameters& traj, double span);

}  // namespace cadapt::detail
