#pragma once
// The two-link arm behind another type. SimulatedPlant and CompositeAdaptiveController take a
// fixed-size fast path when their model is a TwoLinkArm; given this wrapper they cannot tell and
// take the generic path through the virtual RobotModel interface, the oracle of the fast paths.

#include "cadapt/two_link_arm.hpp"

namespace cadapt::test {

/// Forwards every call to a TwoLinkArm (SPEC §9 parameters unless given).
class OpaqueArm final : public RobotModel {
 public:
  explicit OpaqueArm(const TwoLinkParameters& p = {}) : arm_(p) {}
  int num_joints() const override { return 2; }
  int num_parameters() const override { return 4; }
  std::string name() const override { return "opaque_two_link"; }
  Vec parameters() const override { return arm_.parameters(); }
  void mass_matrix(const VecCRef& q, MatRef M) const override { arm_.mass_matrix(q, M); }
  void coriolis_matrix(const VecCRef& q, const VecCRef& dq, MatRef C) const override {
    arm_.coriolis_matrix(q, dq, C);
  }
  void gravity(const VecCRef& q, VecRef g) const override { arm_.gravity(q, g); }
  void regressor(const VecCRef& q, const VecCRef& dq, const VecCRef& v, const VecCRef& a,
                 MatRef Y) const override {
    arm_.regressor(q, dq, v, a, Y);
  }
  void momentum_regressor(const VecCRef& q, const VecCRef& dq, MatRef Yp) const override {
    arm_.momentum_regressor(q, dq, Yp);
  }
  void remainder_regressor(const VecCRef& q, const VecCRef& dq, MatRef Yh) const override {
    arm_.remainder_regressor(q, dq, Yh);
  }

 private:
  TwoLinkArm arm_;
};

}  // namespace cadapt::test
