#pragma once
/// @file robot_model.hpp
/// The robot-model interface: what every controller and plant in cadapt needs to know of an arm.
///
/// An implementation describes an n-joint arm whose rigid-body dynamics
///   M(q) q̈ + C(q, q̇) q̇ + g(q) = τ            (SPEC §2, paper (1) without friction)
/// are linear in p base parameters θ* (paper Property 1). C is built from Christoffel symbols, so
/// Ṁ − 2C is skew-symmetric and Ṁ = C + Cᵀ.
///
/// Real-time contract: every method taking output references is real-time safe (no allocation,
/// no locks, no I/O) provided the outputs are already of the right size.

#include <string>

#include "cadapt/types.hpp"

namespace cadapt {

/// Rigid-body model of an n-joint arm, linearly parameterized by p base parameters.
class RobotModel {
 public:
  virtual ~RobotModel() = default;

  /// Number of joints n.
  virtual int num_joints() const = 0;
  /// Number of base (inertial/geometric) parameters p.
  virtual int num_parameters() const = 0;
  /// Short human-readable name of the model, e.g. "two_link".
  virtual std::string name() const = 0;

  /// True base parameters θ* (p) of this model [units per parameter, see the implementation].
  virtual Vec parameters() const = 0;

  /// Inertia matrix M(q) (n×n) [kg·m²]. Real-time safe.
  virtual void mass_matrix(const VecCRef& q, MatRef M) const = 0;
  /// Coriolis/centrifugal matrix C(q, q̇) (n×n) [kg·m²/s], Christoffel form. Real-time safe.
  virtual void coriolis_matrix(const VecCRef& q, const VecCRef& dq, MatRef C) const = 0;
  /// Gravity torque g(q) (n) [N·m]. Real-time safe.
  virtual void gravity(const VecCRef& q, VecRef g) const = 0;

  /// Slotine–Li regressor Y_SL(q, q̇, v, a) (n×p) with Y_SL θ* = M(q) a + C(q, q̇) v + g(q)
  /// (SPEC §3.1). With v = q̇, a = q̈ it is the paper's Y(q, q̇, q̈) (11). Real-time safe.
  virtual void regressor(const VecCRef& q, const VecCRef& dq, const VecCRef& v, const VecCRef& a,
                         MatRef Y) const = 0;
  /// Momentum regressor Y_p(q, q̇) (n×p) with Y_p θ* = M(q) q̇ (SPEC §3.2). Real-time safe.
  virtual void momentum_regressor(const VecCRef& q, const VecCRef& dq, MatRef Yp) const = 0;
  /// Remainder regressor Y_h(q, q̇) (n×p) with Y_h θ* = g(q) − Cᵀ(q, q̇) q̇ (SPEC §3.2).
  /// Real-time safe.
  virtual void remainder_regressor(const VecCRef& q, const VecCRef& dq, MatRef Yh) const = 0;
};

}  // namespace cadapt
