#pragma once
/// @file mujoco_plant.hpp
/// The MuJoCo physics backend of the plant (`plant.backend: mujoco`) and the MJCF twin of the
/// two-link arm, generated from the same parameters as the analytic model (docs/mujoco.md).
///
/// The class is always declared; in a build of cadapt without MuJoCo (find_package(mujoco)
/// failed) its constructors throw BackendUnavailable and mujoco_available() is false.

#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>

#include "cadapt/model/chain.hpp"
#include "cadapt/model/friction.hpp"
#include "cadapt/model/two_link_arm.hpp"
#include "cadapt/sim/plant.hpp"

namespace cadapt {

/// A backend was asked for that this build of cadapt does not have (the command line: exit
/// status 1, "cadapt: error: ...").
class BackendUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Largest MJCF text or file accepted [bytes] (an arm's MJCF is a few KB; meshes are files of
/// their own).
inline constexpr std::size_t kMaxMjcfBytes = std::size_t{16} << 20;

/// True if this build of cadapt has the MuJoCo backend.
bool mujoco_available();

/// MJCF text of the two-link arm of docs/theory.md §2.2 with parameters `p` (models/two_link.xml is
/// this for the defaults): hinge joints about −y (counter-clockwise seen from the front, i.e. from
/// −y with x to the right and z up), links hanging along −z at q = 0, joint 2 relative to link 1,
/// gravity (0, 0, −g), inertias I1, I2 about the centres of mass, no contacts, limits, damping,
/// armature or friction (friction is applied as a joint torque by MujocoPlant).
std::string mjcf_two_link(const TwoLinkParameters& p = {});

/// MJCF text of a serial chain (e.g. from URDF): one body per chain body at its joint's origin,
/// hinge (revolute, continuous) or slide (prismatic) joints with their axes and armature, each
/// body's mass, centre of mass and inertia (principal axes), the chain's gravity; no geoms,
/// contacts, limits or damping (friction is applied as a joint torque by MujocoPlant).
std::string mjcf_chain(const ChainModel& chain);

/// MuJoCo's integrators (mjtIntegrator), as `plant.mujoco_integrator` names them.
enum class MujocoIntegrator {
  kRK4,       ///< Classical 4th-order Runge–Kutta (default; the analytic plant's method).
  kEuler,     ///< Semi-implicit Euler.
  kImplicit,  ///< Implicit in velocity.
};

/// A plant whose physics is MuJoCo's: the torque (clipped to the limits) minus the friction truth
/// model's torque goes in through qfrc_applied, the state comes out of qpos/qvel, and each
/// control period runs `substeps` mj_step calls with opt.timestep = dt / substeps and the RK4
/// integrator (another with set_integrator). The friction torque is evaluated from the velocity
/// at the start of each MuJoCo step and held over its four RK4 stages (docs/mujoco.md discusses
/// the effect). Actuators of a user model are disabled (mjDSBL_ACTUATION): the torque is applied
/// directly to the joints.
class MujocoPlant final : public Plant {
 public:
  /// Loads the MJCF text `xml`; `origin` names it in error messages. The model must have exactly
  /// `torque_limits.size()` hinge joints (one degree of freedom each). Throws
  /// std::invalid_argument if MuJoCo rejects the model or the joints do not match, and
  /// BackendUnavailable (a std::runtime_error) if this build has no MuJoCo.
  MujocoPlant(const std::string& xml, std::shared_ptr<const FrictionModel> friction,
              Vec torque_limits, const std::string& origin = "the generated two-link model");
  /// Loads the MJCF file at `path` (include paths relative to it), otherwise as the constructor.
  /// The file is read as every input file is (cadapt/io/input_file.hpp: a regular file of at
  /// most kMaxMjcfBytes; a FIFO or a device is refused without blocking on it); the files it
  /// includes and its meshes MuJoCo reads itself. Throws std::invalid_argument naming the file.
  static std::unique_ptr<MujocoPlant> from_file(const std::string& path,
                                                std::shared_ptr<const FrictionModel> friction,
                                                Vec torque_limits);
  ~MujocoPlant() override;
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;

  void reset(const VecCRef& q0, const VecCRef& dq0, double t0 = 0.0) override;
  /// Applies τ (n) [N·m] (clipped) for `dt` [s] in `substeps` MuJoCo steps. If MuJoCo flags a
  /// bad qpos, qvel or qacc (and resets its data), the state becomes NaN so that the run stops.
  /// Real-time safe.
  void step(const VecCRef& tau, double dt, int substeps) override;
  double time() const override { return t_; }
  const Vec& q() const override { return q_; }
  const Vec& dq() const override { return dq_; }
  const Vec& applied_torque() const override { return tau_applied_; }
  const Vec& torque_limits() const override { return limits_; }
  int num_joints() const override { return static_cast<int>(limits_.size()); }
  /// "mujoco".
  std::string name() const override { return "mujoco"; }

  /// MuJoCo's rigid-body terms at (q, q̇): the inertia matrix M (n×n) [kg·m²] from mj_fullM and
  /// the bias qfrc_bias = C(q, q̇) q̇ + g(q) (n) [N·m], after mj_forward. Leaves the plant's
  /// state unchanged. Not real-time safe (for tests and cross-checks).
  void dynamics(const VecCRef& q, const VecCRef& dq, MatRef M, VecRef bias);

  /// Selects MuJoCo's integrator (RK4 unless set; the model file's choice is overridden either
  /// way). Not real-time safe; call before the run.
  void set_integrator(MujocoIntegrator integrator);

 private:
  struct Impl;
  // Takes the loaded model; checks its joints and sizes the workspace.
  MujocoPlant(std::unique_ptr<Impl> impl, std::shared_ptr<const FrictionModel> friction,
              Vec torque_limits, const std::string& origin);
  // Compiles the MJCF text `xml`, read from `file` (its folder is where included files are
  // looked for) or given as text (`file` empty).
  static std::unique_ptr<Impl> load(const std::string& xml, const std::string& file,
                                    const std::string& origin);
  std::unique_ptr<Impl> impl_;
  std::shared_ptr<const FrictionModel> friction_;
  Vec limits_;
  double t_ = 0.0;
  Vec q_, dq_, tau_applied_, v_, f_;
};

}  // namespace cadapt
