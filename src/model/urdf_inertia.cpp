// A URDF link's rotational inertia against the physics (docs/theory.md §10.6): any mass
// distribution of density ≥ 0 has principal moments that satisfy the triangle inequality
// (λ_i + λ_j ≥ λ_k; adding two of them gives λ_i ≥ 0, so they are positive semi-definite too).
// A point mass (all zero) is one. A small violation, as CAD exports make, is repaired by the
// nearest physical inertia; a large one is refused.

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>

#include "urdf_internal.hpp"

namespace cadapt::detail {
namespace {

using spatial::Matrix3;
using spatial::Vector3;

constexpr double kRoundOff = 1e-9;  // relative violation accepted as it is (both modes)

// Row k of the triangle inequalities N λ ≥ 0: λ_i + λ_j − λ_k (all ones, −1 at k).
Vector3 row(int k) {
  Vector3 n = Vector3::Ones();
  n[k] = -1.0;
  return n;
}

bool physical(const Vector3& l, double tolerance) {
  for (int k = 0; k < 3; ++k) {
    if (row(k).dot(l) < -tolerance) return false;
  }
  return true;
}

std::string moments_text(const Vector3& l) {
  return number(l[0]) + ", " + number(l[1]) + ", " + number(l[2]) + " kg m^2";
}

}  // namespace

Vector3 nearest_physical_moments(const Vector3& l) {
  // The Euclidean projection onto the polyhedral cone {λ : N λ ≥ 0}: the projections onto the
  // faces of every set of active rows (the three rows are independent: all three active is λ = 0),
  // the nearest of those that are feasible. Eight small solves, exact.
  Vector3 best = Vector3::Zero();  // all three active
  double best_distance = l.squaredNorm();
  for (int set = 0; set < 7; ++set) {  // 0: none active, then each non-empty proper subset
    std::array<int, 3> active{};
    int m = 0;
    for (int k = 0; k < 3; ++k) {
      if (set & (1 << k)) active[static_cast<std::size_t>(m++)] = k;
    }
    Eigen::Matrix<double, Eigen::Dynamic, 3, 0, 3, 3> N(m, 3);
    for (int a = 0; a < m; ++a) N.row(a) = row(active[static_cast<std::size_t>(a)]).transpose();
    // λ' = λ − Nᵀ (N Nᵀ)⁻¹ N λ: the nearest point with the active rows at 0.
    const Vector3 candidate =
        m == 0 ? l : Vector3(l - N.transpose() * (N * N.transpose()).ldlt().solve(N * l));
    if (!physical(candidate, 1e-12 * l.cwiseAbs().maxCoeff())) continue;
    const double distance = (candidate - l).squaredNorm();
    if (distance < best_distance) {
      best = candidate;
      best_distance = distance;
    }
  }
  return best;
}

Matrix3 physical_inertia(const Matrix3& I, InertiaCheck check, const std::string& where,
                         std::vector<std::string>& warnings) {
  const Eigen::SelfAdjointEigenSolver<Matrix3> eig(I);
  const Vector3 l = eig.eigenvalues();  // ascending
  const double size = l.norm();         // ‖I‖_F
  if (size == 0.0) return I;            // a point mass
  // Within round-off the inertia is kept bit for bit (the files that loaded before still do).
  if (physical(l, kRoundOff * size)) return I;
  // The nearest physical inertia in the Frobenius norm keeps the principal axes and projects the
  // moments (the set is convex and depends on the moments only).
  const Vector3 fixed = nearest_physical_moments(l);
  const double change = (fixed - l).norm() / size;  // = ‖I′ − I‖_F / ‖I‖_F
  const bool negative = l[0] < -kRoundOff * size;
  const std::string found =
      "inertia " +
      std::string(negative ? "is not positive semi-definite" : "breaks the triangle inequality") +
      " (principal moments " + moments_text(l) +
      (negative ? "" : "; expected the two smaller to add up to at least the largest") + ")";
  if (change > kInertiaRepairLimit) {
    throw UrdfError(where + ": " + found + ": the nearest physical inertia differs by " +
                    number(100.0 * change) + " %, more than the " +
                    number(100.0 * kInertiaRepairLimit) + " % repaired");
  }
  if (check == InertiaCheck::strict) {
    throw UrdfError(where + ": " + found + ": the nearest physical inertia differs by " +
                    number(100.0 * change) + " % (strict inertia check: not repaired)");
  }
  warnings.push_back(where + ": " + found + ": repaired to the nearest physical inertia, " +
                     "principal moments " + moments_text(fixed) + " about the same axes (" +
                     number(100.0 * change) + " % change)");
  const Matrix3& V = eig.eigenvectors();
  return V * fixed.asDiagonal() * V.transpose();
}

}  // namespace cadapt::detail
