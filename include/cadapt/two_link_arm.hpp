#pragma once
/// @file two_link_arm.hpp
/// The paper's 2-DOF planar arm in a vertical plane (SPEC §2), angles from the downward vertical.

#include "cadapt/robot_model.hpp"

namespace cadapt {

/// Physical parameters of the two-link arm (SPEC §9 gives the twin's values).
struct TwoLinkParameters {
  double l1 = 0.313;    ///< Length of link 1 [m] (the only geometry known to the controller).
  double l2 = 0.30;     ///< Length of link 2 [m] (drawing only; not in the dynamics).
  double lc1 = 0.12;    ///< Joint-1 axis to centre of mass of link 1 [m].
  double lc2 = 0.06;    ///< Joint-2 axis to centre of mass of link 2 [m].
  double m1 = 12.0;     ///< Mass of link 1 [kg].
  double m2 = 3.0;      ///< Mass of link 2 [kg].
  double I1 = 0.35;     ///< Inertia of link 1 about its centre of mass [kg·m²].
  double I2 = 0.025;    ///< Inertia of link 2 about its centre of mass [kg·m²].
  double gravity = kStandardGravity;  ///< Gravitational acceleration [m/s²].
};

/// Base parameters θ* (52) of the two-link arm: [θ1 θ2 θ3 θ4] =
/// [I1 + m1 lc1² + I2 + m2 lc2² + m2 l1²  [kg·m²],  m2 lc2  [kg·m],  I2 + m2 lc2²  [kg·m²],
///  m1 lc1 + m2 l1  [kg·m]].
Vec two_link_theta(const TwoLinkParameters& p);

/// The two-link arm of SPEC §2 (n = 2, p = 4).
///
/// M, C and g are evaluated from the physical parameters; the regressors only use l1 and g, so
/// comparing the two (tests/two_link_arm_test.cpp) is a genuine check of the parameterization.
class TwoLinkArm final : public RobotModel {
 public:
  explicit TwoLinkArm(const TwoLinkParameters& params = {});

  int num_joints() const override { return 2; }
  int num_parameters() const override { return 4; }
  std::string name() const override { return "two_link"; }
  Vec parameters() const override { return two_link_theta(params_); }
  /// Physical parameters this model was built from.
  const TwoLinkParameters& physical() const { return params_; }

  void mass_matrix(const VecCRef& q, MatRef M) const override;
  void coriolis_matrix(const VecCRef& q, const VecCRef& dq, MatRef C) const override;
  void gravity(const VecCRef& q, VecRef g) const override;
  void regressor(const VecCRef& q, const VecCRef& dq, const VecCRef& v, const VecCRef& a,
                 MatRef Y) const override;
  void momentum_regressor(const VecCRef& q, const VecCRef& dq, MatRef Yp) const override;
  void remainder_regressor(const VecCRef& q, const VecCRef& dq, MatRef Yh) const override;

 private:
  TwoLinkParameters params_;
};

}  // namespace cadapt
