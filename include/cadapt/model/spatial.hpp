#pragma once
/// @file spatial.hpp
/// Spatial (6D) algebra in Featherstone's notation (docs/theory.md §10.1): motion and force
/// vectors with the angular part on top and the linear part below, rigid transforms stored as a
/// rotation E and a translation r (never as 6×6 matrices in the algorithms), the cross products
/// crm/crf, and the ten standard inertial parameters π of a rigid body with Φ(x) π = I(π) x.
///
/// Everything here is header-only, fixed-size and allocation-free (real-time safe).

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

/// The hot kernels are always inlined: GCC otherwise keeps some out of line where an algorithm
/// calls several, and the calls measured up to 1.5× the inlined RNEA.
#define CADAPT_SPATIAL_INLINE [[gnu::always_inline]] inline

namespace cadapt::spatial {

/// 3-vector [units of the quantity].
using Vector3 = Eigen::Vector3d;
/// 3×3 matrix.
using Matrix3 = Eigen::Matrix3d;
/// Spatial motion or force vector (6): (angular; linear).
using Vector6 = Eigen::Matrix<double, 6, 1>;
/// 6×6 spatial matrix (tests, the articulated-body algorithm, the Coriolis matrix).
using Matrix6 = Eigen::Matrix<double, 6, 6>;
/// Standard inertial parameters π (10) of one body, in this order:
/// m [kg], m·cx, m·cy, m·cz [kg·m], Ixx, Ixy, Iyy, Ixz, Iyz, Izz [kg·m²] — the rotational
/// inertia about the origin of the body frame (not the centre of mass), as in Pinocchio.
using Params10 = Eigen::Matrix<double, 10, 1>;
/// Φ(x) (6×10): Φ(x) π = I(π) x.
using Matrix6x10 = Eigen::Matrix<double, 6, 10>;

/// Skew-symmetric matrix S(a) with S(a) b = a × b.
inline Matrix3 skew(const Vector3& a) {
  Matrix3 s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

// The hot kernels below are written on scalars: on 3-vectors inside 6-vectors, Eigen's packet
// code (two lanes plus one) and loops over rows measured slower than arithmetic written out,
// which the compiler schedules itself (the RNEA by a third, Y_p by 40 %; docs/performance.md).
namespace detail {
/// out[o..o+2] (+)= a[i..i+2] × b[j..j+2] on raw coefficients.
template <bool kAdd, class A, class B, class Out>
CADAPT_SPATIAL_INLINE void cross3(const A& a, int i, const B& b, int j, Out& out, int o) {
  const double x = a[i + 1] * b[j + 2] - a[i + 2] * b[j + 1];
  const double y = a[i + 2] * b[j] - a[i] * b[j + 2];
  const double z = a[i] * b[j + 1] - a[i + 1] * b[j];
  if constexpr (kAdd) {
    out[o] += x;
    out[o + 1] += y;
    out[o + 2] += z;
  } else {
    out[o] = x;
    out[o + 1] = y;
    out[o + 2] = z;
  }
}
}  // namespace detail

/// Motion cross product v × m (crm): (ω×m_ω; ω×m_v + v_lin×m_ω).
CADAPT_SPATIAL_INLINE Vector6 cross_motion(const Vector6& v, const Vector6& m) {
  Vector6 out;
  detail::cross3<false>(v, 0, m, 0, out, 0);
  detail::cross3<false>(v, 0, m, 3, out, 3);
  detail::cross3<true>(v, 3, m, 0, out, 3);
  return out;
}

/// Force cross product v ×* f = −(v×)ᵀ f (crf): (ω×n + v_lin×f; ω×f).
CADAPT_SPATIAL_INLINE Vector6 cross_force(const Vector6& v, const Vector6& f) {
  Vector6 out;
  detail::cross3<false>(v, 0, f, 0, out, 0);
  detail::cross3<true>(v, 3, f, 3, out, 0);
  detail::cross3<false>(v, 0, f, 3, out, 3);
  return out;
}

/// The 6×6 matrix of v× (crm), for tests and the non-hot algorithms.
inline Matrix6 crm_matrix(const Vector6& v) {
  Matrix6 m = Matrix6::Zero();
  m.topLeftCorner<3, 3>() = skew(v.head<3>());
  m.bottomRightCorner<3, 3>() = m.topLeftCorner<3, 3>();
  m.bottomLeftCorner<3, 3>() = skew(v.tail<3>());
  return m;
}

/// The 6×6 matrix of v×* (crf) = −(v×)ᵀ.
inline Matrix6 crf_matrix(const Vector6& v) { return -crm_matrix(v).transpose(); }

/// Plücker transform ᴮX_A from frame A to frame B: E rotates A coordinates into B coordinates,
/// r is the origin of B in A coordinates [m]. As a 6×6 motion matrix, ᴮX_A = [E 0; −E S(r) E].
struct Transform {
  Matrix3 E = Matrix3::Identity();  ///< Rotation, A coordinates → B coordinates.
  Vector3 r = Vector3::Zero();      ///< Origin of B in A coordinates [m].

  /// The transform of a frame B whose axes are R (columns, in A coordinates) and origin p.
  static Transform from_pose(const Matrix3& R, const Vector3& p) {
    Transform x;
    x.E = R.transpose();
    x.r = p;
    return x;
  }

  // Each product comes as `..._to(in, out)`, which computes every component before writing any
  // (so `out` may be `in`, a Vector6 or a column of a 6×n matrix) and writes them one by one,
  // and as a value-returning form. Callers that go on with element-wise arithmetic avoid Eigen's
  // packet loads of freshly written scalars (store-forwarding stalls, docs/performance.md).

  /// out = ᴮX_A m = (E ω; E (v − r × ω)): a motion vector from A to B coordinates.
  template <class In, class Out>
  CADAPT_SPATIAL_INLINE void apply_motion_to(const In& m, Out&& out) const {
    const double ux = m[3] - (r[1] * m[2] - r[2] * m[1]);
    const double uy = m[4] - (r[2] * m[0] - r[0] * m[2]);
    const double uz = m[5] - (r[0] * m[1] - r[1] * m[0]);
    const double w0 = E(0, 0) * m[0] + E(0, 1) * m[1] + E(0, 2) * m[2];
    const double w1 = E(1, 0) * m[0] + E(1, 1) * m[1] + E(1, 2) * m[2];
    const double w2 = E(2, 0) * m[0] + E(2, 1) * m[1] + E(2, 2) * m[2];
    out[3] = E(0, 0) * ux + E(0, 1) * uy + E(0, 2) * uz;
    out[4] = E(1, 0) * ux + E(1, 1) * uy + E(1, 2) * uz;
    out[5] = E(2, 0) * ux + E(2, 1) * uy + E(2, 2) * uz;
    out[0] = w0;
    out[1] = w1;
    out[2] = w2;
  }
  /// ᴮX_A m.
  CADAPT_SPATIAL_INLINE Vector6 apply_motion(const Vector6& m) const {
    Vector6 out;
    apply_motion_to(m, out);
    return out;
  }
  /// ᴮX_A* f = (E (n − r × f); E f): a force vector from A to B coordinates.
  CADAPT_SPATIAL_INLINE Vector6 apply_force(const Vector6& f) const {
    const double ux = f[0] - (r[1] * f[5] - r[2] * f[4]);
    const double uy = f[1] - (r[2] * f[3] - r[0] * f[5]);
    const double uz = f[2] - (r[0] * f[4] - r[1] * f[3]);
    Vector6 out;
    for (int k = 0; k < 3; ++k) {
      out[k] = E(k, 0) * ux + E(k, 1) * uy + E(k, 2) * uz;
      out[k + 3] = E(k, 0) * f[3] + E(k, 1) * f[4] + E(k, 2) * f[5];
    }
    return out;
  }
  /// ᴬX_B m = (ᴮX_A)⁻¹ m = (Eᵀ ω; Eᵀ v + r × Eᵀ ω): a motion vector from B back to A.
  CADAPT_SPATIAL_INLINE Vector6 inverse_motion(const Vector6& m) const {
    Vector6 out;
    for (int k = 0; k < 3; ++k) {
      out[k] = E(0, k) * m[0] + E(1, k) * m[1] + E(2, k) * m[2];
      out[k + 3] = E(0, k) * m[3] + E(1, k) * m[4] + E(2, k) * m[5];
    }
    detail::cross3<true>(r, 0, out, 0, out, 3);
    return out;
  }
  /// out = base + (ᴮX_A)ᵀ f, (ᴮX_A)ᵀ f = (Eᵀ n + r × Eᵀ f; Eᵀ f): a force carried from B back
  /// to A and added to `base` (the RNEA's step to the parent); `out` may be `f` or `base`.
  template <class In, class Base, class Out>
  CADAPT_SPATIAL_INLINE void transpose_force_add(const In& f, const Base& base, Out&& out) const {
    const double fx = E(0, 0) * f[3] + E(1, 0) * f[4] + E(2, 0) * f[5];
    const double fy = E(0, 1) * f[3] + E(1, 1) * f[4] + E(2, 1) * f[5];
    const double fz = E(0, 2) * f[3] + E(1, 2) * f[4] + E(2, 2) * f[5];
    const double nx = E(0, 0) * f[0] + E(1, 0) * f[1] + E(2, 0) * f[2] + (r[1] * fz - r[2] * fy);
    const double ny = E(0, 1) * f[0] + E(1, 1) * f[1] + E(2, 1) * f[2] + (r[2] * fx - r[0] * fz);
    const double nz = E(0, 2) * f[0] + E(1, 2) * f[1] + E(2, 2) * f[2] + (r[0] * fy - r[1] * fx);
    out[0] = base[0] + nx;
    out[1] = base[1] + ny;
    out[2] = base[2] + nz;
    out[3] = base[3] + fx;
    out[4] = base[4] + fy;
    out[5] = base[5] + fz;
  }
  /// out = (ᴮX_A)ᵀ f; `out` may be `f`.
  template <class In, class Out>
  CADAPT_SPATIAL_INLINE void transpose_force_to(const In& f, Out&& out) const {
    static constexpr double kZero[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    transpose_force_add(f, kZero, out);
  }
  /// (ᴮX_A)ᵀ f = ᴬX_B* f: a force vector from B back to A coordinates.
  CADAPT_SPATIAL_INLINE Vector6 transpose_force(const Vector6& f) const {
    Vector6 out;
    transpose_force_to(f, out);
    return out;
  }
  /// Composition: (this = ᶜX_B) * (other = ᴮX_A) = ᶜX_A.
  Transform operator*(const Transform& other) const {
    Transform x;
    x.E = E * other.E;
    x.r = other.r + other.E.transpose() * r;
    return x;
  }
  /// ᴬX_B.
  Transform inverse() const {
    Transform x;
    x.E = E.transpose();
    x.r = -(E * r);
    return x;
  }
  /// The 6×6 motion matrix (tests only).
  Matrix6 motion_matrix() const {
    Matrix6 x = Matrix6::Zero();
    x.topLeftCorner<3, 3>() = E;
    x.bottomRightCorner<3, 3>() = E;
    x.bottomLeftCorner<3, 3>() = -E * skew(r);
    return x;
  }
};

/// π from mass m [kg], centre of mass c [m] and rotational inertia I_c about the centre of mass
/// [kg·m²], all in the body frame (parallel-axis theorem: Ī = I_c + m S(c)ᵀ S(c)).
inline Params10 inertia_parameters(double m, const Vector3& c, const Matrix3& I_c) {
  const Matrix3 I = I_c + m * (c.squaredNorm() * Matrix3::Identity() - c * c.transpose());
  Params10 pi;
  pi << m, m * c.x(), m * c.y(), m * c.z(), I(0, 0), I(0, 1), I(1, 1), I(0, 2), I(1, 2), I(2, 2);
  return pi;
}

/// Ī (3×3): the rotational inertia about the body frame's origin stored in π [kg·m²].
inline Matrix3 rotational_inertia(const Params10& pi) {
  Matrix3 I;
  I << pi[4], pi[5], pi[7], pi[5], pi[6], pi[8], pi[7], pi[8], pi[9];
  return I;
}

/// I(π) x: the spatial inertia of π applied to the motion x, (Ī ω + h × v; m v + ω × h) with
/// h = m c.
CADAPT_SPATIAL_INLINE Vector6 inertia_times(const Params10& pi, const Vector6& x) {
  Vector6 out;
  out[0] = pi[4] * x[0] + pi[5] * x[1] + pi[7] * x[2];
  out[1] = pi[5] * x[0] + pi[6] * x[1] + pi[8] * x[2];
  out[2] = pi[7] * x[0] + pi[8] * x[1] + pi[9] * x[2];
  detail::cross3<true>(pi, 1, x, 3, out, 0);   // + h × v
  detail::cross3<false>(x, 0, pi, 1, out, 3);  // ω × h
  out[3] += pi[0] * x[3];
  out[4] += pi[0] * x[4];
  out[5] += pi[0] * x[5];
  return out;
}

/// The spatial inertia I(π) (6×6) = [Ī S(h); S(h)ᵀ m·1].
inline Matrix6 inertia_matrix(const Params10& pi) {
  Matrix6 I;
  const Matrix3 S = skew(pi.segment<3>(1));
  I.topLeftCorner<3, 3>() = rotational_inertia(pi);
  I.topRightCorner<3, 3>() = S;
  I.bottomLeftCorner<3, 3>() = S.transpose();
  I.bottomRightCorner<3, 3>() = pi[0] * Matrix3::Identity();
  return I;
}

/// Φ(x) (6×10) with Φ(x) π = I(π) x.
inline Matrix6x10 phi(const Vector6& x) {
  const double wx = x[0], wy = x[1], wz = x[2];
  Matrix6x10 F = Matrix6x10::Zero();
  F.block<3, 1>(3, 0) = x.tail<3>();
  F.block<3, 3>(0, 1) = -skew(x.tail<3>());  // h × v = −v × h
  F.block<3, 3>(3, 1) = skew(x.head<3>());   // ω × h
  // Ī ω with Ī = [Ixx Ixy Ixz; Ixy Iyy Iyz; Ixz Iyz Izz], columns Ixx, Ixy, Iyy, Ixz, Iyz, Izz.
  F(0, 4) = wx;
  F(0, 5) = wy;
  F(1, 5) = wx;
  F(1, 6) = wy;
  F(0, 7) = wz;
  F(2, 7) = wx;
  F(1, 8) = wz;
  F(2, 8) = wy;
  F(2, 9) = wz;
  return F;
}

/// Φ(x)ᵀ s (10): the row of a regressor with (Φ(x)ᵀ s) · π = sᵀ I(π) x. Symmetric in s and x.
/// This is how the regressors use Φ without forming it (24 multiplications).
CADAPT_SPATIAL_INLINE Params10 phi_transpose_times(const Vector6& s, const Vector6& x) {
  Params10 row;
  row[0] = s[3] * x[3] + s[4] * x[4] + s[5] * x[5];
  detail::cross3<false>(x, 3, s, 0, row, 1);  // v × s_ω
  detail::cross3<true>(s, 3, x, 0, row, 1);   // + s_v × ω
  row[4] = s[0] * x[0];
  row[5] = s[0] * x[1] + s[1] * x[0];
  row[6] = s[1] * x[1];
  row[7] = s[0] * x[2] + s[2] * x[0];
  row[8] = s[1] * x[2] + s[2] * x[1];
  row[9] = s[2] * x[2];
  return row;
}

/// π of a body expressed in frame A, from its π in frame B and X = ᴮX_A (I_A = Xᵀ I_B X): the
/// linear map used to merge a fixed child into its parent and to build composite inertias (the
/// CRBA's step to the parent, on every stage of the plant). Written out on scalars and on the six
/// distinct entries of the symmetric Ī (≈ 80 multiplications instead of 6×6 products).
CADAPT_SPATIAL_INLINE Params10 inertia_to_parent(const Transform& X, const Params10& pi) {
  // With R = Eᵀ (B's axes in A coordinates), p = r, h_R = R h and w = h_R + m p / 2:
  //   m_A = m, h_A = h_R + m p,
  //   Ī_A = R Ī_B Rᵀ + m S(p)ᵀS(p) + S(h_R)ᵀS(p) + S(p)ᵀS(h_R)
  //       = R Ī_B Rᵀ + 2 (pᵀw) 1 − (p wᵀ + w pᵀ)           (S(a)ᵀS(b) = aᵀb 1 − b aᵀ).
  const Matrix3& E = X.E;
  const Vector3& p = X.r;
  const double m = pi[0];
  const double hr0 = E(0, 0) * pi[1] + E(1, 0) * pi[2] + E(2, 0) * pi[3];
  const double hr1 = E(0, 1) * pi[1] + E(1, 1) * pi[2] + E(2, 1) * pi[3];
  const double hr2 = E(0, 2) * pi[1] + E(1, 2) * pi[2] + E(2, 2) * pi[3];
  const double hm = 0.5 * m;
  const double w0 = hr0 + hm * p[0], w1 = hr1 + hm * p[1], w2 = hr2 + hm * p[2];
  const double pw2 = 2.0 * (p[0] * w0 + p[1] * w1 + p[2] * w2);
  // T = Ī_B E (so Tᵀ = R Ī_B), then (R Ī_B Rᵀ)_ij = Σ_k E(k, i) T(k, j) on the lower triangle.
  const double Ixx = pi[4], Ixy = pi[5], Iyy = pi[6], Ixz = pi[7], Iyz = pi[8], Izz = pi[9];
  double T[3][3];
  for (int j = 0; j < 3; ++j) {
    T[0][j] = Ixx * E(0, j) + Ixy * E(1, j) + Ixz * E(2, j);
    T[1][j] = Ixy * E(0, j) + Iyy * E(1, j) + Iyz * E(2, j);
    T[2][j] = Ixz * E(0, j) + Iyz * E(1, j) + Izz * E(2, j);
  }
  const auto rot = [&](int i, int j) {
    return E(0, i) * T[0][j] + E(1, i) * T[1][j] + E(2, i) * T[2][j];
  };
  Params10 out;
  out[0] = m;
  out[1] = hr0 + m * p[0];
  out[2] = hr1 + m * p[1];
  out[3] = hr2 + m * p[2];
  out[4] = rot(0, 0) + pw2 - 2.0 * p[0] * w0;
  out[5] = rot(0, 1) - (p[0] * w1 + w0 * p[1]);
  out[6] = rot(1, 1) + pw2 - 2.0 * p[1] * w1;
  out[7] = rot(0, 2) - (p[0] * w2 + w0 * p[2]);
  out[8] = rot(1, 2) - (p[1] * w2 + w1 * p[2]);
  out[9] = rot(2, 2) + pw2 - 2.0 * p[2] * w2;
  return out;
}

/// Xᵀ I X for a symmetric 6×6 I in frame B and X = ᴮX_A: the same inertia seen from frame A
/// (the articulated-body algorithm's step to the parent), by 3×3 blocks instead of 6×6 products.
inline Matrix6 congruence_to_parent(const Transform& X, const Matrix6& I) {
  // X = diag(E, E)·[1 0; −S(r) 1]: rotate the blocks, then shift the reference point by r.
  const Matrix3 A = X.E.transpose() * I.topLeftCorner<3, 3>() * X.E;
  const Matrix3 B = X.E.transpose() * I.topRightCorner<3, 3>() * X.E;
  const Matrix3 D = X.E.transpose() * I.bottomRightCorner<3, 3>() * X.E;
  const Matrix3 S = skew(X.r);
  const Matrix3 BS = B * S;
  const Matrix3 SD = S * D;
  Matrix6 out;
  out.topLeftCorner<3, 3>() = A - BS - BS.transpose() - SD * S;
  out.topRightCorner<3, 3>() = B + SD;
  out.bottomLeftCorner<3, 3>() = out.topRightCorner<3, 3>().transpose();
  out.bottomRightCorner<3, 3>() = D;
  return out;
}

}  // namespace cadapt::spatial
