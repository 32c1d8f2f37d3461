#pragma once
/// @file plant.hpp
/// The simulated arm: the `Plant` interface every physics backend implements, and the analytic
/// backend — exact rigid-body dynamics plus a friction truth model, integrated with fixed-step
/// RK4 between control samples, torque held constant (zero-order hold). The MuJoCo backend is
/// in mujoco_plant.hpp.

#include <memory>
#include <string>

#include "cadapt/model/friction.hpp"
#include "cadapt/model/robot_model.hpp"

namespace cadapt {

/// A simulated arm as the closed loop sees it (docs/theory.md §6.1 step 6): torque in, true state
/// out. Implemented by SimulatedPlant (analytic model, `plant.backend: analytic`) and MujocoPlant
/// (`plant.backend: mujoco`).
class Plant {
 public:
  virtual ~Plant() = default;
  /// Sets the state (q0, q̇0) (n) [rad, rad/s] at time t0 [s].
  virtual void reset(const VecCRef& q0, const VecCRef& dq0, double t0 = 0.0) = 0;
  /// Applies τ (n) [N·m] (clipped to the limits) for `dt` [s] in `substeps` physics steps.
  /// Real-time safe.
  virtual void step(const VecCRef& tau, double dt, int substeps) = 0;
  /// Current time [s].
  virtual double time() const = 0;
  /// Current joint positions (n) [rad].
  virtual const Vec& q() const = 0;
  /// Current joint velocities (n) [rad/s].
  virtual const Vec& dq() const = 0;
  /// Torque applied during the last step (n) [N·m], after clipping.
  virtual const Vec& applied_torque() const = 0;
  /// Actuator torque limits (n) [N·m].
  virtual const Vec& torque_limits() const = 0;
  /// Number of joints n.
  virtual int num_joints() const = 0;
  /// Backend name as in the configuration (`plant.backend`), e.g. "analytic".
  virtual std::string name() const = 0;
};

/// Throws std::invalid_argument naming `torque_limits[i]` unless `limits` has `n` values, each
/// finite and > 0: a plant clips τ_i to [−limit_i, limit_i], which with a limit ≤ 0 would turn
/// every command into one value (or reverse it) and with a NaN would clip nothing. Every plant
/// constructor calls it, so the command line, the configuration and Python share the check.
void check_torque_limits(const Vec& limits, int n);

/// M(q) q̈ + C(q, q̇) q̇ + g(q) + f(q̇, t) = sat(τ), integrated by RK4 on the model's forward
/// dynamics. The integrator is written once, as a template over the number of joints: fixed-size
/// for two joints (the twin), run-time sizes otherwise.
class SimulatedPlant final : public Plant {
 public:
  /// `torque_limits` (n) [N·m], each finite and > 0: the actuators clip the commanded torque
  /// to ±limit. Throws std::invalid_argument on size mismatches and limits that are not
  /// (check_torque_limits).
  SimulatedPlant(std::shared_ptr<const RobotModel> model,
                 std::shared_ptr<const FrictionModel> friction, Vec torque_limits);

  /// Sets the state (q0, q̇0) (n) at time t0 [s]. Throws std::invalid_argument on a size
  /// mismatch.
  void reset(const VecCRef& q0, const VecCRef& dq0, double t0 = 0.0) override;

  /// Applies τ (n) [N·m] (clipped to the limits) for `dt` [s] in `substeps` RK4 steps.
  /// Real-time safe.
  void step(const VecCRef& tau, double dt, int substeps) override;

  /// Joint acceleration q̈ (n) [rad/s²] at (t, q, q̇) under torque τ (already clipped).
  /// Real-time safe.
  void acceleration(double t, const VecCRef& q, const VecCRef& dq, const VecCRef& tau, VecRef ddq);

  /// Current time [s].
  double time() const override { return t_; }
  /// Current joint positions (n) [rad].
  const Vec& q() const override { return q_; }
  /// Current joint velocities (n) [rad/s].
  const Vec& dq() const override { return dq_; }
  /// Torque applied during the last step (n) [N·m], after clipping.
  const Vec& applied_torque() const override { return tau_applied_; }
  /// The rigid-body model.
  const RobotModel& model() const { return *model_; }
  /// Replaces the rigid-body model from now on (e.g. a payload change), same number of joints;
  /// the state is kept. Not real-time safe. Throws std::invalid_argument on a size mismatch.
  void set_model(std::shared_ptr<const RobotModel> model);
  /// The friction truth model.
  const FrictionModel& friction() const { return *friction_; }
  /// Actuator torque limits (n) [N·m].
  const Vec& torque_limits() const override { return limits_; }
  /// Number of joints n.
  int num_joints() const override { return static_cast<int>(q_.size()); }
  /// "analytic".
  std::string name() const override { return "analytic"; }
  /// Test hook: the run-time-size instantiation of the integrator whatever the number of joints
  /// (the oracle of the fixed-size one).
  void use_dynamic_sizes() { step_fn_ = &SimulatedPlant::step_sized<Eigen::Dynamic>; }

 private:
  std::shared_ptr<const RobotModel> model_;
  std::unique_ptr<ModelData> data_;
  std::shared_ptr<const FrictionModel> friction_;
  Vec limits_;
  double t_ = 0.0;
  Vec q_, dq_, tau_applied_;
  // Workspace (sized once).
  Vec f_;
  Vec k1v_, k2v_, k3v_, k4v_, k2q_, k3q_, qs_, vs_;
  // Read-only views of the state and workspace above, made once: handing a Vec to a
  // `const VecCRef&` parameter would build and destroy a temporary Ref at every call, four
  // stages per substep.
  struct Views {
    VecCRef q, dq, qs, vs, tau, f;
  };
  std::unique_ptr<Views> views_;
  void stage(double t, const VecCRef& q, const VecCRef& dq, Vec& ddq);
  // The integrator instantiated for the number of joints (see step_sized).
  using StepFn = void (SimulatedPlant::*)(double, int);
  StepFn step_fn_ = nullptr;
  template <int N>
  void step_sized(double dt, int substeps);
};

}  // namespace cadapt
