#include "cadapt/two_link_arm.hpp"

#include <cmath>

namespace cadapt {

Vec two_link_theta(const TwoLinkParameters& p) {
  Vec theta(4);
  theta << p.I1 + p.m1 * p.lc1 * p.lc1 + p.I2 + p.m2 * p.lc2 * p.lc2 + p.m2 * p.l1 * p.l1,
      p.m2 * p.lc2, p.I2 + p.m2 * p.lc2 * p.lc2, p.m1 * p.lc1 + p.m2 * p.l1;
  return theta;
}

TwoLinkArm::TwoLinkArm(const TwoLinkParameters& params) : params_(params) {
  const auto& p = params_;
  // Constant factors of SPEC §2, grouped as the full expressions evaluate them.
  m11_0_ = p.m1 * p.lc1 * p.lc1;
  m11_a_ = p.l1 * p.l1 + p.lc2 * p.lc2;
  m11_b_ = 2.0 * p.l1 * p.lc2;
  m12_a_ = p.lc2 * p.lc2;
  m12_b_ = p.l1 * p.lc2;
  m22_ = p.m2 * p.lc2 * p.lc2 + p.I2;
  h_coef_ = p.m2 * p.l1 * p.lc2;
  g1_a_ = (p.m1 * p.lc1 + p.m2 * p.l1) * p.gravity;
  g2_a_ = p.m2 * p.lc2 * p.gravity;
}

void TwoLinkArm::mass_matrix(const VecCRef& q, MatRef M) const {
  // SPEC §2: M11 = m1 lc1² + m2 (l1² + lc2² + 2 l1 lc2 cos q2) + I1 + I2 (the paper's lc1²
  // inside m2(...) corrected to lc2²), M12 = M21 = m2 (lc2² + l1 lc2 cos q2) + I2,
  // M22 = m2 lc2² + I2.
  const double c2 = std::cos(q[1]);
  M(0, 0) = m11(c2);
  M(0, 1) = m12(c2);
  M(1, 0) = M(0, 1);
  M(1, 1) = m22_;
}

void TwoLinkArm::coriolis_matrix(const VecCRef& q, const VecCRef& dq, MatRef C) const {
  // SPEC §2: h = m2 l1 lc2 sin q2; C11 = −h q̇2, C12 = −h (q̇1 + q̇2), C21 = h q̇1, C22 = 0.
  const double h = h_coef_ * std::sin(q[1]);
  C(0, 0) = -h * dq[1];
  C(0, 1) = -h * (dq[0] + dq[1]);
  C(1, 0) = h * dq[0];
  C(1, 1) = 0.0;
}

void TwoLinkArm::gravity(const VecCRef& q, VecRef g) const {
  // SPEC §2: g1 = (m1 lc1 + m2 l1) g sin q1 + m2 lc2 g sin(q1 + q2), g2 = m2 lc2 g sin(q1 + q2).
  const double s12 = std::sin(q[0] + q[1]);
  g[0] = g1(std::sin(q[0]), s12);
  g[1] = g2(s12);
}

void TwoLinkArm::regressor(const VecCRef& q, const VecCRef& dq, const VecCRef& v, const VecCRef& a,
                           MatRef Y) const {
  // SPEC §3.1, Y_SL θ* = M a + C(q, q̇) v + g (the kernel in the header).
  regressor_kernel(trig(q[0], q[1]), dq, v, a, Y);
}

void TwoLinkArm::momentum_regressor(const VecCRef& q, const VecCRef& dq, MatRef Yp) const {
  // SPEC §3.2, Y_p θ* = M q̇ (only cos q2 is needed).
  TwoLinkTrig tr;
  tr.c2 = std::cos(q[1]);
  momentum_kernel(tr, dq, Yp);
}

void TwoLinkArm::remainder_regressor(const VecCRef& q, const VecCRef& dq, MatRef Yh) const {
  // SPEC §3.2, Y_h θ* = g − Cᵀ q̇ (sin q1, sin q2 and sin(q1 + q2) are needed).
  TwoLinkTrig tr;
  tr.s1 = std::sin(q[0]);
  tr.s2 = std::sin(q[1]);
  tr.s12 = std::sin(q[0] + q[1]);
  remainder_kernel(tr, dq, Yh);
}

}  // namespace cadapt
