// The feasible fit's solver (docs/theory.md §11.6): Ipopt's primal-dual interior point on the
// Cholesky-factor form (feasible_problem.hpp) with the exact Hessian of its Lagrangian; the
// armatures, the friction and the factors' diagonals are bounded (≥ 0). Ctrl-C and progress
// through Ipopt's intermediate callback.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cadapt/stop.hpp"
#include "ident/feasible_problem.hpp"

#ifdef CADAPT_HAS_IPOPT
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#endif

namespace cadapt::detail {

bool ipopt_available() {
#ifdef CADAPT_HAS_IPOPT
  return true;
#else
  return false;
#endif
}

#ifndef CADAPT_HAS_IPOPT
SolveOutcome solve_feasible(const FeasibleProblem&, Vec&, const FeasibleOptions&) {
  throw std::runtime_error(
      "cadapt identify --feasible needs Ipopt, and this cadapt was built without it: install "
      "coinor-libipopt-dev (scripts/install-deps.sh) and rebuild");
}
#else
namespace {

using Ipopt::Index;
using Ipopt::Number;

class Nlp : public Ipopt::TNLP {
 public:
  Nlp(const FeasibleProblem& pr, Vec& w, const FeasibleOptions& o) : pr_(pr), w_(w), o_(o) {}
  int evaluations = 0, iterations = 0;
  bool stopped = false;
  // The last regular iteration's constraint violation, dual infeasibility and step (∞-norms).
  double last_inf_pr = HUGE_VAL, last_inf_du = HUGE_VAL, last_step = HUGE_VAL;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    const Index D = pr_.num_standard() + pr_.nf;
    n = pr_.dim();
    m = pr_.num_constraints();
    nnz_jac = 11 * m;
    nnz_h = D * (D + 1) / 2 + 55 * pr_.n;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* lo, Number* hi, Index m, Number* g_lo,
                       Number* g_hi) override {
    const Index S = pr_.num_standard(), U0 = S + pr_.nf;
    for (Index i = 0; i < n; ++i) {
      const bool armature = i >= 10 * pr_.n && i < S;
      const bool friction = i >= S && i < S + pr_.bounded;
      const bool diagonal = i >= U0 && detail::factor_diagonal(static_cast<int>((i - U0) % 10));
      lo[i] = armature || friction || diagonal ? 0.0 : -2e19;
      hi[i] = 2e19;
    }
    for (Index j = 0; j < m; ++j) g_lo[j] = g_hi[j] = 0.0;
    return true;
  }
  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    for (Index i = 0; i < n; ++i) x[i] = w_[i];
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    ++evaluations;
    f = pr_.cost(x, nullptr);
    return std::isfinite(f);
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* g) override {
    pr_.cost(x, g);
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    pr_.constraints(x, g);
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* row, Index* col,
                  Number* values) override {
    const Index U0 = pr_.num_standard() + pr_.nf;
    Index k = 0;
    for (int b = 0; b < pr_.n; ++b) {
      const Eigen::Matrix<double, 10, 10> J =
          values ? pr_.factor_jacobian(x, b) : Eigen::Matrix<double, 10, 10>::Zero();
      for (int c = 0; c < 10; ++c) {
        const Index r = 10 * b + c;
        if (values) {
          values[k++] = 1.0;  // ∂c/∂s
          for (int e = 0; e < 10; ++e) values[k++] = J(c, e);
        } else {
          row[k] = r;
          col[k++] = r;
          for (int e = 0; e < 10; ++e, ++k) {
            row[k] = r;
            col[k] = U0 + 10 * b + e;
          }
        }
      }
    }
    return true;
  }
  bool eval_h(Index, const Number*, bool, Number sigma, Index, const Number* lambda, bool, Index,
              Index* row, Index* col, Number* values) override {
    const Index D = pr_.num_standard() + pr_.nf;
    Index k = 0;
    for (Index i = 0; i < D; ++i) {
      for (Index j = 0; j <= i; ++j, ++k) {
        if (values) {
          values[k] = sigma * pr_.Q(i, j);
        } else {
          row[k] = i;
          col[k] = j;
        }
      }
    }
    for (int b = 0; b < pr_.n; ++b) {
      const Eigen::Matrix<double, 10, 10> H =
          values ? FeasibleProblem::factor_curvature(
                       Eigen::Map<const spatial::Params10>(lambda + 10 * b))
                 : Eigen::Matrix<double, 10, 10>::Zero();
      for (int e = 0; e < 10; ++e) {
        for (int f = 0; f <= e; ++f, ++k) {
          if (values) {
            values[k] = H(e, f);
          } else {
            row[k] = D + 10 * b + e;
            col[k] = D + 10 * b + f;
          }
        }
      }
    }
    return true;
  }
  bool intermediate_callback(Ipopt::AlgorithmMode mode, Index iter, Number, Number inf_pr,
                             Number inf_du, Number, Number d_norm, Number, Number, Number, Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    iterations = iter;
    if (mode == Ipopt::RegularMode) {
      last_inf_pr = inf_pr;
      last_inf_du = inf_du;
      last_step = d_norm;
    }
    if (stop_requested(o_.stop_request)) {
      stopped = true;
      return false;
    }
    if (o_.progress) {
      // The KKT error's decades from the first iterate's to the tolerance.
      const double err = std::max({inf_pr, inf_du, o_.tolerance});
      if (iter == 0) first_ = err;
      const double span = std::log(std::max(first_, o_.tolerance) / o_.tolerance);
      o_.progress(span > 0.0 ? std::clamp(std::log(first_ / err) / span, 0.0, 1.0) : 1.0);
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    for (Index i = 0; i < n; ++i) w_[i] = x[i];
  }

 private:
  const FeasibleProblem& pr_;
  Vec& w_;
  const FeasibleOptions& o_;
  double first_ = 1.0;
};

}  // namespace

SolveOutcome solve_feasible(const FeasibleProblem& pr, Vec& w, const FeasibleOptions& o) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");  // no banner
  app->Options()->SetNumericValue("tol", o.tolerance);
  app->Options()->SetNumericValue("constr_viol_tol", 1e-10);
  app->Options()->SetIntegerValue("max_iter", o.max_iterations);
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  // The start is the projected least squares, often on a bound (an armature clipped at 0) or
  // close to one (a thin body's factor): moved into the interior by very little.
  app->Options()->SetNumericValue("bound_push", 1e-8);
  app->Options()->SetNumericValue("bound_frac", 1e-8);
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    throw std::runtime_error("feasible fit: Ipopt could not be initialized");
  }
  auto* raw = new Nlp(pr, w, o);
  Ipopt::SmartPtr<Ipopt::TNLP> nlp = raw;
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  if (raw->stopped || status == Ipopt::User_Requested_Stop) {
    throw_if_stop_requested(o.stop_request, "the feasible fit");
  }
  if (o.progress) o.progress(1.0);
  SolveOutcome out;
  out.iterations = raw->iterations;
  out.evaluations = raw->evaluations;
  switch (status) {
    case Ipopt::Solve_Succeeded:
      out.converged = true;
      out.stop_reason = "optimal solution found";
      break;
    case Ipopt::Solved_To_Acceptable_Level:
      out.converged = true;
      out.stop_reason = "solved to the acceptable level";
      break;
    case Ipopt::Maximum_Iterations_Exceeded:
      out.stop_reason = fmt::format("iteration budget used ({})", o.max_iterations);
      break;
    case Ipopt::Maximum_CpuTime_Exceeded:
      out.stop_reason = "time budget used";
      break;
    default:
      // Stopped by the arithmetic (the step too small, the line search failed in restoration)
      // at a feasible point where the step times the dual infeasibility — a bound on what the
      // objective could still gain, in χ² units — is below 1e-12: as converged as doubles allow.
      if (raw->last_inf_pr < 1e-10 && raw->last_step * raw->last_inf_du < 1e-12) {
        out.converged = true;
        out.stop_reason = fmt::format(
            "converged to rounding (Ipopt status {}: step {:.1e} x dual infeasibility {:.1e})",
            static_cast<int>(status), raw->last_step, raw->last_inf_du);
      } else {
        out.stop_reason = fmt::format("Ipopt failed (status {})", static_cast<int>(status));
      }
      break;
  }
  if (!w.allFinite()) throw std::runtime_error("feasible fit: " + out.stop_reason);
  return out;
}
#endif

}  // namespace cadapt::detail
