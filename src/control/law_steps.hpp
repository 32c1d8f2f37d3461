#pragma once
// Internal (not installed): the steps of docs/theory.md §6.1 that the paper's law (controller.cpp)
// and the lumped baseline (baselines.cpp) share, written once as templates over the sizes: N joints
// and P estimates known at compile time (the two-link arm: fixed-size, unrolled, in registers) or
// Eigen::Dynamic (any arm). The same source serves both; nothing here allocates.
//
// The small linear algebra is spelled out as loops that form every sum left to right over its
// inner index (y = A x: ((A_i0 x_0 + A_i1 x_1) + A_i2 x_2) + …), the order of Eigen's own
// run-time-size kernels at these sizes, so that every instantiation computes the same numbers
// (tests/control/controller_test.cpp compares them).

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "cadapt/control/controller.hpp"
#include "cadapt/control/trajectory.hpp"

namespace cadapt::detail {

/// A fixed- or run-time-size view (Eigen::Map) of a dynamic vector or matrix: no copy.
template <class T, class Storage>
Eigen::Map<T> view(Storage& x) {
  return Eigen::Map<T>(x.data(), x.rows(), x.cols());
}
/// A read-only view, as `view`.
template <class T, class Storage>
Eigen::Map<const T> cview(const Storage& x) {
  return Eigen::Map<const T>(x.data(), x.rows(), x.cols());
}

/// Scratch of type T for one call: a local object for a fixed size (on the stack, kept in
/// registers once the loops are unrolled), a view of the preallocated `storage` for a run-time
/// size.
template <class T, class Storage>
auto scratch(Storage& storage) {
  if constexpr (T::SizeAtCompileTime != Eigen::Dynamic) {
    return T();
  } else {
    return Eigen::Map<T>(storage.data(), storage.rows(), storage.cols());
  }
}

/// Σ_j A(i, j) x_j, summed left to right.
template <class MA, class VX>
double row_dot(const MA& A, Eigen::Index i, const VX& x) {
  double acc = A(i, 0) * x[0];
  for (Eigen::Index j = 1; j < A.cols(); ++j) acc = acc + A(i, j) * x[j];
  return acc;
}
/// Σ_i A(i, j) x_i, summed left to right (the j-th entry of Aᵀ x).
template <class MA, class VX>
double col_dot(const MA& A, Eigen::Index j, const VX& x) {
  double acc = A(0, j) * x[0];
  for (Eigen::Index i = 1; i < A.rows(); ++i) acc = acc + A(i, j) * x[i];
  return acc;
}
/// y = A x.
template <class MA, class VX, class VY>
void matvec(const MA& A, const VX& x, VY& y) {
  for (Eigen::Index i = 0; i < A.rows(); ++i) y[i] = row_dot(A, i, x);
}
/// y = Aᵀ x.
template <class MA, class VX, class VY>
void matTvec(const MA& A, const VX& x, VY& y) {
  for (Eigen::Index j = 0; j < A.cols(); ++j) y[j] = col_dot(A, j, x);
}

/// Tracking errors (27)–(29): q̃ = q − q_d, q̃̇ = q̇ − q̇_d, s = q̃̇ + Λ q̃, q̇_r = q̇_d − Λ q̃,
/// q̈_r = q̈_d − Λ q̃̇. Outputs are views of preallocated storage.
template <class CVN, class CMNN, class VT, class VN>
void sliding_variables(const CVN& q, const CVN& dq, const TrajectoryPoint& ref, const CMNN& Lambda,
                       VT& q_tilde, VT& dq_tilde, VN& s, VN& dq_r, VN& ddq_r) {
  const Eigen::Index n = q.size();
  for (Eigen::Index i = 0; i < n; ++i) {
    q_tilde[i] = q[i] - ref.q[i];
    dq_tilde[i] = dq[i] - ref.dq[i];
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const double Lqt = row_dot(Lambda, i, q_tilde);
    s[i] = dq_tilde[i] + Lqt;
    dq_r[i] = ref.dq[i] - Lqt;
    ddq_r[i] = ref.ddq[i] - row_dot(Lambda, i, dq_tilde);
  }
}

/// The three regressors of one period (docs/theory.md §6.1, step 1): Y = Y_SL(q, q̇, q̇_r, q̈_r),
/// Yp = Y_p(q, q̇), Yh = Y_h(q, q̇) in one pass (RegressorForm::kSlotineLi), or the paper's literal
/// Y = Y_SL(q, q̇_r, q̇_r, q̈_r) (11) with Y_p and Y_h on their own.
inline void period_regressors(const RobotModel& model, ModelData& data, RegressorForm form,
                              const VecCRef& q, const VecCRef& dq, const VecCRef& dq_r,
                              const VecCRef& ddq_r, MatRef Y, MatRef Yp, MatRef Yh) {
  if (form == RegressorForm::kSlotineLi) {
    model.regressors(data, q, dq, dq_r, ddq_r, Y, Yp, Yh);
  } else {
    model.regressor(data, q, dq_r, dq_r, ddq_r, Y);
    model.momentum_regressor(data, q, dq, Yp);
    model.remainder_regressor(data, q, dq, Yh);
  }
}

/// The sliding variable seen by the adaptation laws: s itself, or with a dead zone of width
/// δ > 0 (docs/theory.md §5.3 option) s_Δ,i = s_i − δ sat(s_i/δ), i.e. 0 while |s_i| ≤ δ and s_i ∓
/// δ beyond (continuous in s; Slotine and Li, Applied Nonlinear Control, §8.5). A NaN stays a NaN.
/// Writes `out` (s's size).
template <class VN, class OutN>
void dead_zone(const VN& s, double delta, OutN& out) {
  if (!(delta > 0.0)) {
    out = s;
    return;
  }
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    out[i] = std::abs(s[i]) <= delta ? 0.0 : s[i] - std::copysign(delta, s[i]);
  }
}

/// Saturation to ±limits (std::clamp keeps a NaN a NaN, so a diverged law is never hidden
/// behind the limits).
template <class VN, class CVN>
void saturate(VN& tau, const CVN& limits) {
  for (Eigen::Index i = 0; i < tau.size(); ++i) tau[i] = std::clamp(tau[i], -limits[i], limits[i]);
}

/// Workspace of one composite update of m estimates with n joints, sized once by `resize` (used
/// for run-time sizes; fixed sizes work on the stack).
///
/// The implicit update solves (Γ⁻¹ + T_s Wᵀ κ W) θ⁺ = b. With many more estimates than joints
/// (m > 2n, e.g. a 7-joint arm's ~50 base parameters) the matrix is a rank-n correction of the
/// constant Γ⁻¹, and the Woodbury identity (docs/theory.md §6.5)
///   (Γ⁻¹ + T_s Wᵀ κ W)⁻¹ = Γ − Γ Wᵀ ((T_s κ)⁻¹ + W Γ Wᵀ)⁻¹ W Γ
/// needs an n×n Cholesky factor instead of an m×m one.
struct CompositeStepWorkspace {
  Vec kappa_e;          ///< n: κ times a prediction error.
  Mat kW, A;            ///< n×m κW and m×m Γ⁻¹ + T_s Wᵀ κ W.
  Vec rhs;              ///< m: right-hand side, then the solution.
  Eigen::LLT<Mat> llt;  ///< Cholesky factor of A (run-time sizes).
  // The Woodbury form (run-time sizes with m > 2n).
  bool woodbury = false;        ///< Solve by the Woodbury identity.
  bool gamma_diagonal = false;  ///< Γ is diagonal: Γ x costs m, not m².
  Mat kappa_inv_Ts;             ///< n×n (T_s κ)⁻¹.
  Mat GWt, S;                   ///< m×n Γ Wᵀ and n×n (T_s κ)⁻¹ + W Γ Wᵀ.
  Vec u, Wu;                    ///< m: θ − T_s Γ r; n: W u.
  Eigen::LLT<Mat> llt_n;        ///< Cholesky factor of S.

  /// n joints, m estimates.
  void resize(Eigen::Index n, Eigen::Index m) {
    kappa_e = Vec::Zero(n);
    kW = Mat::Zero(n, m);
    A = Mat::Zero(m, m);
    rhs = Vec::Zero(m);
    llt.compute(Mat::Identity(m, m));  // sizes the factor once (and sets its status)
  }
  /// Switches to the Woodbury form for the gains Γ (m×m) and κ (n×n) and the period T_s.
  void use_woodbury(const Mat& Gamma, const Mat& kappa, double Ts) {
    const Eigen::Index n = kappa.rows(), m = Gamma.rows();
    woodbury = true;
    gamma_diagonal = Gamma.isDiagonal(0.0);
    kappa_inv_Ts = (Ts * kappa).inverse();
    GWt = Mat::Zero(m, n);
    S = Mat::Zero(n, n);
    u = Vec::Zero(m);
    Wu = Vec::Zero(n);
    llt_n.compute(Mat::Identity(n, n));
  }
};

/// The implicit update in the Woodbury form: θ⁺ = u − Γ Wᵀ S⁻¹ W u with u = θ − T_s Γ r (which
/// is Γ b for b = Γ⁻¹ θ − T_s r) and S = (T_s κ)⁻¹ + W Γ Wᵀ. Does not allocate.
template <class CMNP, class CMPP, class VR, class VP>
void woodbury_step(const CMNP& W, const CMPP& Gamma, double Ts, const VR& r, VP& theta,
                   CompositeStepWorkspace& w) {
  if (w.gamma_diagonal) {
    const auto g = Gamma.diagonal();
    w.u = theta - Ts * g.cwiseProduct(r);
    w.GWt = g.asDiagonal() * W.transpose();
  } else {
    w.u = theta;
    w.u.noalias() -= Ts * (Gamma * r);
    w.GWt.noalias() = Gamma * W.transpose();
  }
  w.S = w.kappa_inv_Ts;
  w.S.noalias() += W * w.GWt;
  w.llt_n.compute(w.S);
  w.Wu.noalias() = W * w.u;
  w.llt_n.solveInPlace(w.Wu);
  theta = w.u;
  theta.noalias() -= w.GWt * w.Wu;
}

/// Solves A x = b in place (b → x) for a symmetric positive definite A, reading its lower
/// triangle: A = F Fᵀ column by column (unblocked Cholesky), F z = b, Fᵀ x = z. `F` is P×P
/// scratch. The operations and their order are those of Eigen's LLT up to 4×4.
template <class MA, class MF, class VB>
void cholesky_solve(const MA& A, MF& F, VB& b) {
  const Eigen::Index m = A.rows();
  for (Eigen::Index c = 0; c < m; ++c) {
    double x = A(c, c);
    if (c > 0) {
      double sq = F(c, 0) * F(c, 0);
      for (Eigen::Index j = 1; j < c; ++j) sq = sq + F(c, j) * F(c, j);
      x = x - sq;
    }
    x = std::sqrt(x);
    F(c, c) = x;
    for (Eigen::Index i = c + 1; i < m; ++i) {
      double a = A(i, c);
      if (c > 0) {
        double dot = F(i, 0) * F(c, 0);
        for (Eigen::Index j = 1; j < c; ++j) dot = dot + F(i, j) * F(c, j);
        a = a - dot;
      }
      F(i, c) = a / x;
    }
    // Step c of the forward substitution F z = b, as soon as column c of F is known.
    if (b[c] != 0.0) {
      b[c] /= F(c, c);
      for (Eigen::Index i = c + 1; i < m; ++i) b[i] -= b[c] * F(i, c);
    }
  }
  // Fᵀ x = z, from the last row up.
  if (b[m - 1] != 0.0) b[m - 1] /= F(m - 1, m - 1);
  for (Eigen::Index i = m - 2; i >= 0; --i) {
    double dot = F(i + 1, i) * b[i + 1];
    for (Eigen::Index k = i + 2; k < m; ++k) dot = dot + F(k, i) * b[k];
    b[i] -= dot;
    if (b[i] != 0.0) b[i] /= F(i, i);
  }
}

/// docs/theory.md §6.1 step 5, §6.5 of a composite law on the P estimates θ, with r = Yᵀ s (the
/// tracking term) on entry (overwritten):
///   implicit: (Γ⁻¹ + T_s Wᵀκ W) θ⁺ = Γ⁻¹ θ − T_s (r + Wᵀ κ e_rest), e_rest = e − W θ the part
///             of the prediction error that does not depend on θ (docs/theory.md §6.5,
///             premultiplied by Γ⁻¹: symmetric positive definite, solved by Cholesky);
///   euler:    θ⁺ = θ − T_s Γ (r + Wᵀ κ e).
/// Views of the sizes of the instantiation (N joints, P estimates); `w` sized for them.
template <int N, int P, class CMNP, class CMNN, class CMPP, class VE, class VER, class VR, class VP>
void composite_step(UpdateMethod update, const CMNP& W, const CMNN& kappa, const CMPP& Gamma,
                    const CMPP& Gamma_inv, const VE& e, const VER& e_rest, double Ts, VR& r,
                    VP& theta, CompositeStepWorkspace& w) {
  using VecN = Eigen::Matrix<double, N, 1>;
  using VecP = Eigen::Matrix<double, P, 1>;
  using MatNP = Eigen::Matrix<double, N, P>;
  using MatPP = Eigen::Matrix<double, P, P>;
  auto ke = scratch<VecN>(w.kappa_e);
  const Eigen::Index n = W.rows(), m = W.cols();
  // The prediction term Wᵀ κ (…): with e_rest (implicit) or with e (forward Euler).
  if (update == UpdateMethod::kImplicit) {
    matvec(kappa, e_rest, ke);
  } else {
    matvec(kappa, e, ke);
  }
  for (Eigen::Index j = 0; j < m; ++j) r[j] = r[j] + col_dot(W, j, ke);
  if (update == UpdateMethod::kEuler) {
    for (Eigen::Index i = 0; i < m; ++i) theta[i] = theta[i] - Ts * row_dot(Gamma, i, r);
    return;
  }
  if constexpr (P == Eigen::Dynamic) {
    if (w.woodbury) {
      woodbury_step(W, Gamma, Ts, r, theta, w);
      return;
    }
  }
  // A = Γ⁻¹ + T_s Wᵀ (κ W) (lower triangle), b = Γ⁻¹ θ − T_s r.
  auto kW = scratch<MatNP>(w.kW);
  auto A = scratch<MatPP>(w.A);
  auto b = scratch<VecP>(w.rhs);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) {
      double acc = kappa(i, 0) * W(0, j);
      for (Eigen::Index k = 1; k < n; ++k) acc = acc + kappa(i, k) * W(k, j);
      kW(i, j) = acc;
    }
  }
  for (Eigen::Index i = 0; i < m; ++i) {
    for (Eigen::Index j = 0; j <= i; ++j) {
      double acc = W(0, i) * kW(0, j);
      for (Eigen::Index k = 1; k < n; ++k) acc = acc + W(k, i) * kW(k, j);
      A(i, j) = acc * Ts + Gamma_inv(i, j);
    }
    b[i] = row_dot(Gamma_inv, i, theta) - Ts * r[i];
  }
  if constexpr (P == Eigen::Dynamic) {
    w.llt.compute(w.A);  // reads the lower triangle
    w.llt.solveInPlace(w.rhs);
  } else {
    MatPP F;
    cholesky_solve(A, F, b);
  }
  theta = b;
}

/// Workspace of the least_squares and memory laws (docs/theory.md §6.8) for run-time sizes, sized
/// once by `resize`; fixed sizes work on the stack.
struct LawWorkspace {
  Mat G, H;               ///< p×n: P Wᵀ, then P Wᵀ L⁻ᵀ (S = L Lᵀ).
  Mat S;                  ///< n×n: e^{−λT} (T κ)⁻¹ + W P Wᵀ.
  Mat kappa_inv_Ts;       ///< n×n: (T κ)⁻¹.
  Mat kW;                 ///< n×p: κ W.
  Mat B, A;               ///< p×p: Wᵀ κ W and Γ1⁻¹ + T (Wᵀ κ W + w M).
  Vec v, b;               ///< p: the update direction; the right-hand side, then θ⁺.
  Eigen::LLT<Mat> llt_n;  ///< Cholesky factor of S.
  Eigen::LLT<Mat> llt_p;  ///< Cholesky factor of A.

  /// n joints, p estimates, the prediction-error weight κ and the period T.
  void resize(Eigen::Index n, Eigen::Index p, const Mat& kappa, double Ts) {
    G = H = Mat::Zero(p, n);
    S = Mat::Zero(n, n);
    kappa_inv_Ts = (Ts * kappa).inverse();
    kW = Mat::Zero(n, p);
    B = A = Mat::Zero(p, p);
    v = b = Vec::Zero(p);
    llt_n.compute(Mat::Identity(n, n));  // sizes the factors once
    llt_p.compute(Mat::Identity(p, p));
  }
};

/// The least-squares gain over one period (docs/theory.md §6.8), in the information form
/// R⁺ = e^{−λT} R + T Wᵀ κ W, R = P⁻¹, computed on P by the Woodbury identity:
///   P⁺ = e^{λT} [P − H Hᵀ],  H = P Wᵀ L⁻ᵀ,  L Lᵀ = S = e^{−λT} (T κ)⁻¹ + W P Wᵀ
/// (an n×n factorization). Works on the lower triangle and mirrors it, so P stays exactly
/// symmetric. Refuses the update (P kept, returns false) if S is not positive definite or a
/// diagonal entry of P − H Hᵀ would not stay positive (a necessary condition of positive
/// definiteness that rounding could break when P is ill-conditioned). `Pm` is full (both
/// triangles) on entry and on return.
template <int N, int P, class CMNP, class MPP>
bool least_squares_gain(const CMNP& W, double lambda, double Ts, MPP& Pm, LawWorkspace& w) {
  using MatNN = Eigen::Matrix<double, N, N>;
  using MatPN = Eigen::Matrix<double, P, N>;
  const Eigen::Index p = W.cols();
  const double decay = std::exp(-lambda * Ts);
  auto G = scratch<MatPN>(w.G);
  auto H = scratch<MatPN>(w.H);
  auto S = scratch<MatNN>(w.S);
  G.noalias() = Pm * W.transpose();
  S = decay * cview<MatNN>(w.kappa_inv_Ts);
  S.noalias() += W * G;
  H = G;
  if constexpr (N == Eigen::Dynamic) {
    w.llt_n.compute(S);
    if (w.llt_n.info() != Eigen::Success) return false;
    w.llt_n.matrixU().template solveInPlace<Eigen::OnTheRight>(H);
  } else {
    Eigen::LLT<MatNN> llt(S);
    if (llt.info() != Eigen::Success) return false;
    llt.matrixU().template solveInPlace<Eigen::OnTheRight>(H);
  }
  for (Eigen::Index i = 0; i < p; ++i) {
    const double d = Pm(i, i) - H.row(i).squaredNorm();
    if (!(d > 0.0) || !std::isfinite(d)) return false;
  }
  Pm.template selfadjointView<Eigen::Lower>().rankUpdate(H, -1.0);
  const double grow = 1.0 / decay;
  for (Eigen::Index j = 0; j < p; ++j) {
    for (Eigen::Index i = j; i < p; ++i) {
      const double x = Pm(i, j) * grow;
      Pm(i, j) = x;
      Pm(j, i) = x;
    }
  }
  return true;
}

/// The memory law's step (docs/theory.md §6.8): the memory advances by the exact discretization
/// of Ṁ = σ (Wᵀ κ W − M), likewise M_C, M_v (the friction cross terms) and m_y,
///   M⁺ = a M + (1 − a) Wᵀ κ W,  a = e^{−σT},
/// then θ̂ by backward Euler on every term in θ̂ (the prediction error and the memory's):
///   (Γ1⁻¹ + T (Wᵀ κ W + w M⁺)) θ̂⁺ = Γ1⁻¹ θ̂ − T (r + Wᵀ κ e_rest + w (M_C⁺ θ̂_C + M_v⁺ θ̂_v − m_y⁺)),
/// a p×p Cholesky solve (the matrix is symmetric positive definite: Γ1⁻¹ SPD plus PSD terms).
/// `r` is Yᵀ s on entry (overwritten).
template <int N, int P, class CMNP, class CMNN, class CMPP, class CVN, class VER, class VR,
          class VP, class MPP, class MPN, class VMP>
void memory_step(const CMNP& W, const CMNN& kappa, const CMPP& Gamma_inv, const CVN& W_C,
                 const CVN& W_v, const CVN& y, const CVN& fc, const CVN& fv, const VER& e_rest,
                 double sigma, double weight, double Ts, VR& r, VP& theta, MPP M, MPN M_C, MPN M_v,
                 VMP m_y, LawWorkspace& w) {
  using VecP = Eigen::Matrix<double, P, 1>;
  using MatNP = Eigen::Matrix<double, N, P>;
  using MatPP = Eigen::Matrix<double, P, P>;
  const Eigen::Index n = W.rows();
  const double a = std::exp(-sigma * Ts), b1 = 1.0 - a;
  auto kW = scratch<MatNP>(w.kW);
  auto B = scratch<MatPP>(w.B);
  auto A = scratch<MatPP>(w.A);
  auto rhs = scratch<VecP>(w.b);
  kW.noalias() = kappa * W;
  B.noalias() = W.transpose() * kW;
  M = a * M + b1 * B;
  for (Eigen::Index i = 0; i < n; ++i) {
    M_C.col(i) = a * M_C.col(i) + (b1 * W_C[i]) * kW.row(i).transpose();
    M_v.col(i) = a * M_v.col(i) + (b1 * W_v[i]) * kW.row(i).transpose();
  }
  m_y = a * m_y;
  m_y.noalias() += b1 * (kW.transpose() * y);
  // r ← r + Wᵀ κ e_rest + w (M_C θ̂_C + M_v θ̂_v − m_y).
  r.noalias() += kW.transpose() * e_rest;
  r.noalias() += weight * (M_C * fc);
  r.noalias() += weight * (M_v * fv);
  r -= weight * m_y;
  A = Gamma_inv + Ts * (B + weight * M);
  rhs.noalias() = Gamma_inv * theta;
  rhs -= Ts * r;
  if constexpr (P == Eigen::Dynamic) {
    w.llt_p.compute(A);
    w.llt_p.solveInPlace(rhs);
  } else {
    Eigen::LLT<MatPP> llt(A);
    llt.solveInPlace(rhs);
  }
  theta = rhs;
}

}  // namespace cadapt::detail
