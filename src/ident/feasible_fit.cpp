// feasible_fit (docs/theory.md §11.6): the least-squares fit's weighted stack, minimized over
// log-Cholesky bodies (with a strict-feasibility margin), armatures ≥ 0 and friction ≥ 0; the
// problem's cost, gradient and exact Hessian here, the solver (Ipopt) in feasible_ipopt.cpp.

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cadapt/ident/feasible.hpp"
#include "ident/feasible_problem.hpp"
#include "ident/regression.hpp"

namespace cadapt {
namespace detail {

using spatial::Params10;

void FeasibleProblem::prepare() {
  const int S = num_standard();
  Mat A = Mat::Zero(p + nf, S + nf);
  A.topLeftCorner(p, S) = *G;
  A.bottomRightCorner(nf, nf).setIdentity();
  const Mat RA = R * A;
  Q = 2.0 * RA.transpose() * RA;
  // N = 1 − G⁺G: the directions of s that θ does not see.
  const Eigen::CompleteOrthogonalDecomposition<Mat> cod(*G);
  N = Mat::Identity(S, S) - cod.solve(*G);
  N = 0.5 * (N + N.transpose());
  Q.topLeftCorner(S, S) += 2.0 * null_weight * N;
  Q.topLeftCorner(S, S).diagonal().array() += 2.0 * eps;
}

Vec FeasibleProblem::unknowns(const double* w) const {
  Vec x(p + nf);
  x.head(p) = *G * Eigen::Map<const Vec>(w, num_standard());
  x.tail(nf) = Eigen::Map<const Vec>(w + num_standard(), nf);
  return x;
}

double FeasibleProblem::data_cost(const Vec& x, Vec* grad_x) const {
  const Vec d = x - x_ls;
  const Vec Rd = R * d;
  if (grad_x) *grad_x = 2.0 * (R.transpose() * Rd + g0);
  return Rd.squaredNorm() + 2.0 * d.dot(g0);
}

double FeasibleProblem::cost(const double* w, double* grad) const {
  const int S = num_standard();
  const Eigen::Map<const Vec> s(w, S);
  Vec gx;
  const Vec ds = s - s0, Nds = N * ds;
  const double f = data_cost(unknowns(w), grad ? &gx : nullptr) + eps * ds.squaredNorm() +
                   null_weight * ds.dot(Nds);
  if (grad) {
    Eigen::Map<Vec> g(grad, dim());
    g.head(S) = G->transpose() * gx.head(p) + 2.0 * eps * ds + 2.0 * null_weight * Nds;
    g.segment(S, nf) = gx.tail(nf);
    g.tail(10 * n).setZero();
  }
  return f;
}

Eigen::Matrix4d FeasibleProblem::factor(const double* w, int b) const {
  const double* u = w + num_standard() + nf + 10 * b;
  Eigen::Matrix4d U = Eigen::Matrix4d::Zero();
  for (int k = 0; k < 10; ++k) U(kFactorEntries[k].first, kFactorEntries[k].second) = u[k];
  return U;
}

Vec FeasibleProblem::standard_of_factors(const double* w) const {
  Vec s = Eigen::Map<const Vec>(w, num_standard());
  for (int b = 0; b < n; ++b) {
    const Eigen::Matrix4d U = factor(w, b);
    s.segment<10>(10 * b) =
        standard_from_pseudo_inertia(U * U.transpose() + margin[b] * Eigen::Matrix4d::Identity());
  }
  return s;
}

void FeasibleProblem::constraints(const double* w, double* c) const {
  const Vec s = standard_of_factors(w);
  for (int b = 0; b < n; ++b) {
    for (int k = 0; k < 10; ++k) c[10 * b + k] = w[10 * b + k] - s[10 * b + k];
  }
}

Eigen::Matrix<double, 10, 10> FeasibleProblem::factor_jacobian(const double* w, int b) const {
  // ∂(U Uᵀ)/∂U_e = E_e Uᵀ + U E_eᵀ; π is linear in J.
  const Eigen::Matrix4d U = factor(w, b);
  Eigen::Matrix<double, 10, 10> J;
  for (int k = 0; k < 10; ++k) {
    Eigen::Matrix4d E = Eigen::Matrix4d::Zero();
    E(kFactorEntries[k].first, kFactorEntries[k].second) = 1.0;
    const Eigen::Matrix4d EU = E * U.transpose();
    J.col(k) = -standard_from_pseudo_inertia(EU + EU.transpose());
  }
  return J;
}

Eigen::Matrix<double, 10, 10> FeasibleProblem::factor_curvature(const Params10& lambda) {
  // ∂²(U Uᵀ)/∂U_e∂U_f = E_e E_fᵀ + E_f E_eᵀ.
  Eigen::Matrix<double, 10, 10> H;
  for (int e = 0; e < 10; ++e) {
    for (int f = 0; f <= e; ++f) {
      Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
      if (kFactorEntries[e].second == kFactorEntries[f].second) {
        M(kFactorEntries[e].first, kFactorEntries[f].first) = 1.0;
      }
      H(e, f) = H(f, e) = -lambda.dot(standard_from_pseudo_inertia(M + M.transpose()));
    }
  }
  return H;
}

}  // namespace detail

namespace {

using detail::FeasibleProblem;
using spatial::Params10;

double top_eigenvalue(const Params10& x) {
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(pseudo_inertia(x), Eigen::EigenvaluesOnly)
      .eigenvalues()[3];
}

// θ as standard parameters near π: π + G⁺(θ − G π).
Vec completed(const StandardMap& map, const Vec& pi, const Vec& theta) {
  const Eigen::CompleteOrthogonalDecomposition<Mat> cod(map.G);
  return pi + cod.solve(theta - map.G * pi);
}

// U upper triangular with a positive diagonal and U Uᵀ = J (J ≻ 0): the Cholesky factor of
// the reversed matrix, reversed.
Eigen::Matrix4d upper_cholesky(const Eigen::Matrix4d& J) {
  const Eigen::LLT<Eigen::Matrix4d> llt(J.reverse());
  if (llt.info() != Eigen::Success) {
    throw std::runtime_error("feasible fit: a start body is not positive definite");
  }
  const Eigen::Matrix4d L = llt.matrixL();
  return L.reverse();
}

// The start: bodies whose pseudo-inertia has an eigenvalue below max(2 μ_b, `clip` times its
// largest one, or the nominal body's) clipped there, armatures ≥ 0, friction ≥ 0 (the first
// `bounded` tail unknowns), the offsets as they are; the factors of J_b − μ_b 1.
Vec start(const Vec& pi_ls, const Vec& f_ls, Eigen::Index bounded, const StandardMap& map,
          const Vec& margin, double clip) {
  const int n = map.chain->num_joints();
  const auto nf = f_ls.size();
  Vec w(21 * n + nf);
  for (int b = 0; b < n; ++b) {
    Params10 body = pi_ls.segment<10>(10 * b);
    double scale = top_eigenvalue(body);
    if (!(scale > 0.0)) scale = top_eigenvalue(map.nominal.segment<10>(10 * b));
    if (!(scale > 0.0)) scale = 1e-6;
    const double floor = std::max(2.0 * margin[b], clip * scale);
    if (!(min_pseudo_inertia_eigenvalue(body) >= floor)) body = clip_pseudo_inertia(body, floor);
    w.segment<10>(10 * b) = body;
    const Eigen::Matrix4d U =
        upper_cholesky(pseudo_inertia(body) - margin[b] * Eigen::Matrix4d::Identity());
    for (int k = 0; k < 10; ++k) {
      w[11 * n + nf + 10 * b + k] =
          U(detail::kFactorEntries[k].first, detail::kFactorEntries[k].second);
    }
  }
  w.segment(10 * n, n) = pi_ls.tail(n).cwiseMax(0.0);
  w.segment(11 * n, nf) = f_ls;
  w.segment(11 * n, bounded) = f_ls.head(bounded).cwiseMax(0.0);
  return w;
}

// μ_b = margin × the largest eigenvalue of the configured body's J (of the least-squares body
// if the configured one has none, 1e-6 kg m² if neither has).
Vec margins(const StandardMap& map, const Vec& pi_ls, double margin) {
  const int n = map.chain->num_joints();
  Vec mu(n);
  for (int b = 0; b < n; ++b) {
    double scale = top_eigenvalue(map.nominal.segment<10>(10 * b));
    if (!(scale > 0.0)) scale = top_eigenvalue(pi_ls.segment<10>(10 * b));
    if (!(scale > 0.0)) scale = 1.0;
    mu[b] = margin * scale;
  }
  return mu;
}

void fill_friction(FeasibleResult& r, const IdentificationResult& ls) {
  const int n = ls.joints, p = ls.base_parameters;
  r.theta = r.x.head(p);
  if (ls.asymmetric_coulomb) {
    r.fc_pos = r.x.segment(p, n);
    r.fc_neg = r.x.segment(p + n, n);
    r.fc = 0.5 * (r.fc_pos + r.fc_neg);
    r.fv = r.x.segment(p + 2 * n, n);
  } else {
    r.fc = r.x.segment(p, n);
    r.fv = r.x.segment(p + n, n);
  }
  if (ls.tau_offset.size() > 0) r.tau_offset = r.x.tail(n);
}

Vec min_eigenvalues(const Vec& pi, int n) {
  Vec e(n);
  for (int b = 0; b < n; ++b) e[b] = min_pseudo_inertia_eigenvalue(pi.segment<10>(10 * b));
  return e;
}

Vec residual_rms(const IdentificationResult& ls, const Vec& x) {
  Vec rms(ls.joints);
  for (int i = 0; i < ls.joints; ++i) {
    const Mat& F = ls.joint_factors[static_cast<std::size_t>(i)];
    const Eigen::Index P = F.cols() - 1;
    const double ssr =
        (F.topLeftCorner(P, P) * x - F.col(P).head(P)).squaredNorm() + F(P, P) * F(P, P);
    rms[i] = std::sqrt(ssr / static_cast<double>(ls.samples));
  }
  return rms;
}

void check(const IdentificationResult& ls, const StandardMap& map) {
  const int n = ls.joints;
  if (!map.chain || map.chain->num_joints() != n || map.G.rows() != ls.base_parameters ||
      map.G.cols() != map.chain->num_parameters() || map.nominal.size() != map.G.cols()) {
    throw std::invalid_argument(
        fmt::format("feasible fit: a standard map of {} x {} for {} base parameters of {} joints",
                    map.G.rows(), map.G.cols(), ls.base_parameters, n));
  }
  if (ls.joint_factors.size() != static_cast<std::size_t>(n) || ls.samples <= 0) {
    throw std::invalid_argument("feasible fit: the least-squares result has no stacked factors");
  }
}

}  // namespace

FeasibleResult feasible_fit(const IdentificationResult& ls, const StandardMap& map,
                            const FeasibleOptions& o) {
  check(ls, map);
  const int n = ls.joints, p = ls.base_parameters;
  const auto P = ls.x.size();
  FeasibleResult r;
  for (int b = 0; b < n; ++b) r.bodies.push_back(map.chain->body(b).link);
  const Vec f_ls = ls.x.tail(P - p);
  r.ls_residual_rms = residual_rms(ls, ls.x);
  // The same weights as identify()'s second step.
  const double floor = std::max(1e-12 * ls.joint_sigma.maxCoeff(), 1e-300);
  const Mat Rw = detail::combine(ls.joint_factors, ls.joint_sigma.cwiseMax(floor).cwiseInverse());
  FeasibleProblem pr;
  pr.G = &map.G;
  pr.R = Rw.topLeftCorner(P, P);
  pr.x_ls = ls.x;
  pr.n = n;
  pr.p = p;
  pr.nf = static_cast<int>(P - p);
  pr.bounded = pr.nf - (ls.tau_offset.size() > 0 ? n : 0);
  pr.g0 = pr.R.transpose() * (pr.R * ls.x - Rw.col(P).head(P));
  const Vec pi_start = completed(map, map.nominal, ls.x.head(p));
  pr.margin = margins(map, pi_start, o.margin);
  pr.eps = o.regularization;
  pr.null_weight = o.null_weight;
  Vec w = start(pi_start, f_ls, pr.bounded, map, pr.margin, o.clip);
  pr.s0 = w.head(11 * n);
  pr.prepare();
  const detail::SolveOutcome out = detail::solve_feasible(pr, w, o);
  r.evaluations = out.evaluations;
  r.iterations = out.iterations;
  r.stop_reason = out.stop_reason;
  r.converged = out.converged;
  r.margin = pr.margin;
  r.relative_margin = o.margin;
  // The bodies the factors give (feasible by construction; the constraint's last residual,
  // below Ipopt's tolerance, goes).
  w.head(11 * n) = pr.standard_of_factors(w.data());
  // Ipopt relaxes its bounds by 1e-8 (bound_relax_factor): the armatures and friction clipped
  // back at 0.
  w.segment(10 * n, n) = w.segment(10 * n, n).cwiseMax(0.0);
  w.segment(11 * n, pr.bounded) = w.segment(11 * n, pr.bounded).cwiseMax(0.0);
  r.standard = w.head(11 * n);
  r.x = pr.unknowns(w.data());
  r.chi2_increase = pr.data_cost(r.x, nullptr);
  r.min_eigenvalue = min_eigenvalues(r.standard, n);
  r.residual_rms = residual_rms(ls, r.x);
  fill_friction(r, ls);
  // The least-squares θ̂ realized by the standard parameters nearest the feasible ones.
  r.ls_standard = completed(map, r.standard, ls.x.head(p));
  r.ls_min_eigenvalue = min_eigenvalues(r.ls_standard, n);
  for (int b = 0; b < n; ++b) {
    if (!(r.ls_min_eigenvalue[b] > 0.0)) {
      r.ls_violations.push_back(fmt::format("body {}: min eigenvalue {:.3g} kg m^2", r.bodies[b],
                                            r.ls_min_eigenvalue[b]));
    }
    if (r.ls_standard[10 * n + b] < -1e-12) {
      r.ls_violations.push_back(fmt::format("armature of {} = {:.3g} < 0", map.chain->joint(b).name,
                                            r.ls_standard[10 * n + b]));
    }
  }
  for (Eigen::Index j = p; j < p + pr.bounded; ++j) {  // friction (not the offsets) ≥ 0
    if (ls.x[j] < 0.0) {
      r.ls_violations.push_back(
          fmt::format("{} = {:.3g} < 0", ls.parameters[static_cast<std::size_t>(j)].name, ls.x[j]));
    }
  }
  r.ls_feasible = r.ls_violations.empty();
  if (!r.ls_feasible && r.chi2_increase <= o.realizable_chi2) {
    // The feasible fit reached θ̂ (to far below a standard deviation): θ̂ is realizable, by π_f.
    r.ls_feasible = true;
    r.ls_violations.clear();
    r.ls_standard = r.standard;
    r.ls_min_eigenvalue = r.min_eigenvalue;
  }
  return r;
}

}  // namespace cadapt
