#pragma once
// The feasible fit's problem (docs/theory.md §11.6), shared by feasible_fit.cpp (set-up,
// results) and feasible_ipopt.cpp (the solver). Internal header.
//
// Variables w = (s, t, u): s the standard parameters (π_1 … π_n, ρ; 11 n), t the friction and
// the torque offsets (nf; the first `bounded` of them, the friction, ≥ 0), u the upper-
// triangular Cholesky factor U_b of every body (10 n; its diagonal ≥ 0). The data term is the
// least squares' weighted cost, a quadratic in x = (G s, t); each body's pseudo-inertia is tied
// to its factor by the equality constraint π_b = π(U_b U_bᵀ + μ_b 1).

#include <array>
#include <string>
#include <utility>

#include "cadapt/ident/feasible.hpp"

namespace cadapt::detail {

// The (row, column) of U's k-th entry in u_b; the diagonal ones are k = 0, 4, 7, 9.
inline constexpr std::array<std::pair<int, int>, 10> kFactorEntries{
    {{0, 0}, {0, 1}, {0, 2}, {0, 3}, {1, 1}, {1, 2}, {1, 3}, {2, 2}, {2, 3}, {3, 3}}};
inline constexpr bool factor_diagonal(int k) { return k == 0 || k == 4 || k == 7 || k == 9; }

struct FeasibleProblem {
  const Mat* G = nullptr;
  Mat R;       // P × P: the weighted stack's factor (χ² units)
  Vec g0;      // Rᵀ(R x̂ − z): zero for an exact least-squares x̂
  Vec x_ls;    // x̂
  Vec margin;  // μ_b per body [kg m²]
  Vec s0;      // the regularization centre of s (the start's)
  Mat Q;       // the objective's (constant) Hessian in (s, t)
  int n = 0, p = 0, nf = 0, bounded = 0;
  double eps = 0.0;  // ε of the term ε ‖s − s0‖²
  // w of the term w (s − s0)ᵀ N (s − s0): N the projector on the null space of G (prepare()).
  double null_weight = 0.0;
  Mat N;

  int num_standard() const { return 11 * n; }
  int dim() const { return 21 * n + nf; }
  int num_constraints() const { return 10 * n; }
  void prepare();  // N and Q from G, R, ε and w
  // x = (G s, t).
  Vec unknowns(const double* w) const;
  // ‖R d‖² + 2 dᵀ g0 (d = x − x̂): the weighted cost minus the least squares' one.
  double data_cost(const Vec& x, Vec* grad_x) const;
  // The objective data_cost + ε ‖s − s0‖² + w (s − s0)ᵀN(s − s0) and its gradient (`grad`
  // non-null: dim()).
  double cost(const double* w, double* grad) const;
  // U_b of w.
  Eigen::Matrix4d factor(const double* w, int b) const;
  // π_b(U_b) = π(U_b U_bᵀ + μ_b 1): the standard parameters the factors give (11 n, with ρ).
  Vec standard_of_factors(const double* w) const;
  // The constraints c = s_b − π(U_b U_bᵀ + μ_b 1) (10 n).
  void constraints(const double* w, double* c) const;
  // ∂c_b/∂u_b (10 × 10; ∂c_b/∂s_b = 1).
  Eigen::Matrix<double, 10, 10> factor_jacobian(const double* w, int b) const;
  // ∂²(λ_bᵀ c_b)/∂u_b² (10 × 10, constant in u).
  static Eigen::Matrix<double, 10, 10> factor_curvature(const spatial::Params10& lambda);
};

struct SolveOutcome {
  bool converged = false;
  int iterations = 0, evaluations = 0;
  std::string stop_reason;
};

// Minimizes the problem from w (in place) with Ipopt. Throws StopRequested when the options'
// stop flag is set, std::runtime_error if cadapt was built without Ipopt.
SolveOutcome solve_feasible(const FeasibleProblem& problem, Vec& w, const FeasibleOptions& o);

bool ipopt_available();

}  // namespace cadapt::detail
