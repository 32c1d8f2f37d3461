#include "cadapt/two_link_arm.hpp"

#include <cmath>

namespace cadapt {

Vec two_link_theta(const TwoLinkParameters& p) {
  Vec theta(4);
  theta << p.I1 + p.m1 * p.lc1 * p.lc1 + p.I2 + p.m2 * p.lc2 * p.lc2 + p.m2 * p.l1 * p.l1,
      p.m2 * p.lc2, p.I2 + p.m2 * p.lc2 * p.lc2, p.m1 * p.lc1 + p.m2 * p.l1;
  return theta;
}

TwoLinkArm::TwoLinkArm(const TwoLinkParameters& params) : params_(params) {}

void TwoLinkArm::mass_matrix(const VecCRef& q, MatRef M) const {
  const auto& p = params_;
  const double c2 = std::cos(q[1]);
  // SPEC §2 (the paper's lc1² inside m2(...) corrected to lc2²).
  M(0, 0) = p.m1 * p.lc1 * p.lc1 + p.m2 * (p.l1 * p.l1 + p.lc2 * p.lc2 + 2.0 * p.l1 * p.lc2 * c2) +
            p.I1 + p.I2;
  M(0, 1) = p.m2 * (p.lc2 * p.lc2 + p.l1 * p.lc2 * c2) + p.I2;
  M(1, 0) = M(0, 1);
  M(1, 1) = p.m2 * p.lc2 * p.lc2 + p.I2;
}

void TwoLinkArm::coriolis_matrix(const VecCRef& q, const VecCRef& dq, MatRef C) const {
  const auto& p = params_;
  const double h = p.m2 * p.l1 * p.lc2 * std::sin(q[1]);
  C(0, 0) = -h * dq[1];
  C(0, 1) = -h * (dq[0] + dq[1]);
  C(1, 0) = h * dq[0];
  C(1, 1) = 0.0;
}

void TwoLinkArm::gravity(const VecCRef& q, VecRef g) const {
  const auto& p = params_;
  const double s12 = std::sin(q[0] + q[1]);
  g[0] = (p.m1 * p.lc1 + p.m2 * p.l1) * p.gravity * std::sin(q[0]) + p.m2 * p.lc2 * p.gravity * s12;
  g[1] = p.m2 * p.lc2 * p.gravity * s12;
}

void TwoLinkArm::regressor(const VecCRef& q, const VecCRef& dq, const VecCRef& v, const VecCRef& a,
                           MatRef Y) const {
  const double l1 = params_.l1;
  const double g = params_.gravity;
  const double c2 = std::cos(q[1]);
  const double s2 = std::sin(q[1]);
  const double g12 = g * std::sin(q[0] + q[1]);
  // SPEC §3.1, Y_SL θ* = M a + C(q, q̇) v + g.
  Y(0, 0) = a[0];
  Y(0, 1) = l1 * c2 * (2.0 * a[0] + a[1]) - l1 * s2 * (dq[1] * v[0] + (dq[0] + dq[1]) * v[1]) + g12;
  Y(0, 2) = a[1];
  Y(0, 3) = g * std::sin(q[0]);
  Y(1, 0) = 0.0;
  Y(1, 1) = l1 * c2 * a[0] + l1 * s2 * dq[0] * v[0] + g12;
  Y(1, 2) = a[0] + a[1];
  Y(1, 3) = 0.0;
}

void TwoLinkArm::momentum_regressor(const VecCRef& q, const VecCRef& dq, MatRef Yp) const {
  const double l1c2 = params_.l1 * std::cos(q[1]);
  // SPEC §3.2, Y_p θ* = M q̇.
  Yp(0, 0) = dq[0];
  Yp(0, 1) = l1c2 * (2.0 * dq[0] + dq[1]);
  Yp(0, 2) = dq[1];
  Yp(0, 3) = 0.0;
  Yp(1, 0) = 0.0;
  Yp(1, 1) = l1c2 * dq[0];
  Yp(1, 2) = dq[0] + dq[1];
  Yp(1, 3) = 0.0;
}

void TwoLinkArm::remainder_regressor(const VecCRef& q, const VecCRef& dq, MatRef Yh) const {
  const double g = params_.gravity;
  const double g12 = g * std::sin(q[0] + q[1]);
  // SPEC §3.2, Y_h θ* = g − Cᵀ q̇ (the paper's (13) loses the sign and the transpose).
  Yh(0, 0) = 0.0;
  Yh(0, 1) = g12;
  Yh(0, 2) = 0.0;
  Yh(0, 3) = g * std::sin(q[0]);
  Yh(1, 0) = 0.0;
  Yh(1, 1) = g12 + params_.l1 * std::sin(q[1]) * (dq[0] * dq[0] + dq[0] * dq[1]);
  Yh(1, 2) = 0.0;
  Yh(1, 3) = 0.0;
}

}  // namespace cadapt
