// Inverse dynamics (RNEA), gravity, M(q) (CRBA) and forward dynamics (ABA; CRBA + Cholesky)
// of a serial chain, docs/theory.md §10.2. Everything in body coordinates; inertias are applied
// from their ten parameters (spatial::inertia_times), never as 6×6 matrices, except in the ABA.

#include <cmath>
#include <limits>

#include "chain_internal.hpp"

namespace cadapt {

using spatial::Transform;
using spatial::Vector6;

namespace {

// The RNEA writing τ into `tau` (data.tau for rnea, data.nle for nonlinear_effects).
// kTransformsReady: data.X already holds the joint transforms at q (forward dynamics, after the
// CRBA), so they are not recomputed.
template <bool kTransformsReady = false>
void rnea_into(const ChainModel& model, ChainData& data, const VectorCRef& q, const VectorCRef& dq,
               const VectorCRef& ddq, Eigen::VectorXd& tau) {
  detail::assert_sizes(data, q);
  detail::assert_sizes(data, dq);
  detail::assert_sizes(data, ddq);
  const int n = data.n;
  // Forward: velocities, accelerations (gravity as the base's upward acceleration −a_g) and
  // the force each body needs, f_i = I_i a_i + v_i ×* I_i v_i.
  // (Locals carry v, a and the force down and up the chain, so they stay in registers.)
  Vector6 v = Vector6::Zero(), a = -model.gravity_acceleration();
  for (int i = 0; i < n; ++i) {
    const auto& c = model.cache(i);
    const Transform X = kTransformsReady ? data.X[i] : detail::joint_transform(c, q[i]);
    if constexpr (!kTransformsReady) data.X[i] = X;
    // Element by element: the kernels write scalars, and Eigen's packet additions reading them
    // back would stall on store forwarding.
    v = X.apply_motion(v);
    for (int k = 0; k < 6; ++k) v[k] += c.S[k] * dq[i];
    a = X.apply_motion(a);
    const Vector6 vxs = detail::cross_subspace(c, v, dq[i]);
    for (int k = 0; k < 6; ++k) a[k] += c.S[k] * ddq[i] + vxs[k];
    const auto& pi = model.body(i).inertia;
    const Vector6 Ia = spatial::inertia_times(pi, a);
    const Vector6 vxIv = spatial::cross_force(v, spatial::inertia_times(pi, v));
    for (int k = 0; k < 6; ++k) data.f[i][k] = Ia[k] + vxIv[k];
  }
  // Backward: joint torques, each body's force plus what its child passes on.
  const Eigen::VectorXd& arm = model.armature();
  Vector6 f = data.f[n - 1];
  for (int i = n - 1; i >= 0; --i) {
    tau[i] = detail::project(model.cache(i), f) + arm[i] * ddq[i];
    if (i > 0) data.X[i].transpose_force_add(f, data.f[i - 1], f);
  }
}

}  // namespace

const Eigen::VectorXd& rnea(const ChainModel& model, ChainData& data, const VectorCRef& q,
                            const VectorCRef& dq, const VectorCRef& ddq) {
  rnea_into(model, data, q, dq, ddq, data.tau);
  return data.tau;
}

const Eigen::VectorXd& nonlinear_effects(const ChainModel& model, ChainData& data,
                                         const VectorCRef& q, const VectorCRef& dq) {
  rnea_into(model, data, q, dq, data.zero, data.nle);
  return data.nle;
}

const Eigen::VectorXd& gravity(const ChainModel& model, ChainData& data, const VectorCRef& q) {
  detail::assert_sizes(data, q);
  const int n = data.n;
  // With q̇ = q̈ = 0 every acceleration is the pure linear (0, g_i), g_i = E_i g_λ, and
  // f_i = I_i (0, g_i) = (h_i × g_i, m_i g_i).
  for (int i = 0; i < n; ++i) {
    const Transform X = detail::joint_transform(model.cache(i), q[i]);
    data.X[i] = X;
    const spatial::Vector3 up = i == 0 ? spatial::Vector3(-model.spec().gravity)
                                       : spatial::Vector3(data.acc[i - 1].tail<3>());
    data.acc[i].head<3>().setZero();
    data.acc[i].tail<3>() = X.E * up;
    const auto& pi = model.body(i).inertia;
    const spatial::Vector3 gi = data.acc[i].tail<3>();
    data.f[i].head<3>() = pi.segment<3>(1).cross(gi);
    data.f[i].tail<3>() = pi[0] * gi;
  }
  for (int i = n - 1; i >= 0; --i) {
    data.g[i] = model.cache(i).S.dot(data.f[i]);
    if (i > 0) data.X[i].transpose_force_add(data.f[i], data.f[i - 1], data.f[i - 1]);
  }
  return data.g;
}

namespace {

// The CRBA from the joint transforms in data.X.
void crba_from_transforms(const ChainModel& model, ChainData& data) {
  const int n = data.n;
  // Composite inertias I^c_i = I_i + Σ children, carried to the parent as ten parameters.
  data.Ic[n - 1] = model.body(n - 1).inertia;
  for (int i = n - 1; i > 0; --i) {
    data.Ic[i - 1] = model.body(i - 1).inertia + spatial::inertia_to_parent(data.X[i], data.Ic[i]);
  }
  // Column i: the force F = I^c_i S_i seen at every joint j ≤ i gives M_ji = S_jᵀ F.
  const Eigen::VectorXd& arm = model.armature();
  for (int i = n - 1; i >= 0; --i) {
    Vector6 F = spatial::inertia_times(data.Ic[i], model.cache(i).S);
    data.M(i, i) = detail::project(model.cache(i), F) + arm[i];
    for (int j = i; j > 0; --j) {
      data.X[j].transpose_force_to(F, F);
      data.M(j - 1, i) = data.M(i, j - 1) = detail::project(model.cache(j - 1), F);
    }
  }
}

}  // namespace

const Eigen::MatrixXd& crba(const ChainModel& model, ChainData& data, const VectorCRef& q) {
  detail::assert_sizes(data, q);
  for (int i = 0; i < data.n; ++i) data.X[i] = detail::joint_transform(model.cache(i), q[i]);
  crba_from_transforms(model, data);
  return data.M;
}

const Eigen::VectorXd& aba(const ChainModel& model, ChainData& data, const VectorCRef& q,
                           const VectorCRef& dq, const VectorCRef& tau) {
  detail::assert_sizes(data, q);
  detail::assert_sizes(data, dq);
  detail::assert_sizes(data, tau);
  const int n = data.n;
  // Pass 1: velocities, velocity-product accelerations c_i, rigid-body inertias and bias forces.
  for (int i = 0; i < n; ++i) {
    const auto& jc = model.cache(i);
    data.X[i] = detail::joint_transform(jc, q[i]);
    // (Element by element where scalar kernel results are read back, as in the RNEA.)
    Vector6& v = data.v[i];
    if (i == 0) {
      v.setZero();
    } else {
      data.X[i].apply_motion_to(data.v[i - 1], v);
    }
    for (int k = 0; k < 6; ++k) v[k] += jc.S[k] * dq[i];
    const Vector6 vxs = detail::cross_subspace(jc, v, dq[i]);
    for (int k = 0; k < 6; ++k) data.c[i][k] = vxs[k];
    const auto& pi = model.body(i).inertia;
    data.IA[i] = spatial::inertia_matrix(pi);
    const Vector6 p = spatial::cross_force(v, spatial::inertia_times(pi, v));
    for (int k = 0; k < 6; ++k) data.pA[i][k] = p[k];
  }
  // Pass 2: articulated-body inertias and bias forces, tip to base.
  const Eigen::VectorXd& arm = model.armature();
  for (int i = n - 1; i >= 0; --i) {
    const Vector6& S = model.cache(i).S;
    data.U[i] = data.IA[i] * S;
    data.D[i] = S.dot(data.U[i]) + arm[i];
    data.u[i] = tau[i] - S.dot(data.pA[i]);
    if (i > 0) {
      const spatial::Matrix6 Ia = data.IA[i] - data.U[i] * data.U[i].transpose() / data.D[i];
      const Vector6 pa = data.pA[i] + Ia * data.c[i] + data.U[i] * (data.u[i] / data.D[i]);
      data.IA[i - 1] += spatial::congruence_to_parent(data.X[i], Ia);
      data.X[i].transpose_force_add(pa, data.pA[i - 1], data.pA[i - 1]);
    }
  }
  // Pass 3: accelerations, base to tip (gravity as the base's upward acceleration).
  for (int i = 0; i < n; ++i) {
    Vector6& a = data.acc[i];
    data.X[i].apply_motion_to(i == 0 ? Vector6(-model.gravity_acceleration()) : data.acc[i - 1], a);
    double Ua = 0.0;
    for (int k = 0; k < 6; ++k) {
      a[k] += data.c[i][k];
      Ua += data.U[i][k] * a[k];
    }
    data.ddq[i] = (data.u[i] - Ua) / data.D[i];
    for (int k = 0; k < 6; ++k) a[k] += model.cache(i).S[k] * data.ddq[i];
  }
  return data.ddq;
}

const Eigen::VectorXd& forward_dynamics_cholesky(const ChainModel& model, ChainData& data,
                                                 const VectorCRef& q, const VectorCRef& dq,
                                                 const VectorCRef& tau) {
  detail::assert_sizes(data, tau);
  const int n = data.n;
  // M and the nonlinear effects from one evaluation of the joint transforms (the sines and
  // cosines of q are a tenth of the plant's time).
  crba(model, data, q);
  detail::assert_sizes(data, dq);
  rnea_into<true>(model, data, q, dq, data.zero, data.nle);
  // M = L D Lᵀ (L unit lower triangular, its strictly lower part in data.L; D in data.ldl_d); a
  // non-positive pivot gives NaN accelerations. The factorization and the two solves are chains
  // of dependent operations: without square roots, and with one division per column (its
  // reciprocal multiplies the rest), they are shorter than a Cholesky factor's n square roots and
  // n (n + 1) / 2 + 2 n divisions (at n = 7 those were a third of the forward dynamics).
  // Raw column-major pointers: the stores into L cannot alias M, the inputs or the sizes.
  const double* __restrict Mp = data.M.data();
  double* __restrict Lp = data.L.data();
  double* __restrict D = data.ldl_d.data();
  double* __restrict Dinv = data.ldl_d_inv.data();
  double* __restrict t = data.ldl_row.data();
  for (int j = 0; j < n; ++j) {
    // t_k = L_jk D_k, so D_j = M_jj − Σ_k t_k L_jk and L_ij = (M_ij − Σ_k L_ik t_k) / D_j.
    double d = Mp[j + j * n];
    for (int k = 0; k < j; ++k) {
      t[k] = Lp[j + k * n] * D[k];
      d -= t[k] * Lp[j + k * n];
    }
    if (!(d > 0.0)) {
      data.ddq.setConstant(std::numeric_limits<double>::quiet_NaN());
      return data.ddq;
    }
    const double r = 1.0 / d;
    D[j] = d;
    Dinv[j] = r;
    for (int i = j + 1; i < n; ++i) {
      double s = Mp[i + j * n];
      for (int k = 0; k < j; ++k) s -= Lp[i + k * n] * t[k];
      Lp[i + j * n] = s * r;
    }
  }
  // L y = tau − nle, then Lᵀ ddq = D⁻¹ y.
  double* __restrict x = data.ddq.data();
  for (int i = 0; i < n; ++i) {
    double s = tau[i] - data.nle[i];
    for (int k = 0; k < i; ++k) s -= Lp[i + k * n] * x[k];
    x[i] = s;
  }
  for (int i = n - 1; i >= 0; --i) {
    double s = x[i] * Dinv[i];
    for (int k = i + 1; k < n; ++k) s -= Lp[k + i * n] * x[k];
    x[i] = s;
  }
  return data.ddq;
}

const Eigen::VectorXd& forward_dynamics(const ChainModel& model, ChainData& data,
                                        const VectorCRef& q, const VectorCRef& dq,
                                        const VectorCRef& tau) {
  // CRBA + Cholesky: measured faster than the ABA on the Panda (docs/performance.md).
  return forward_dynamics_cholesky(model, data, q, dq, tau);
}

}  // namespace cadapt
