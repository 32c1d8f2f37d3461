// excite(): the multisine's amplitudes and phases by NLopt's subplex (derivative-free, bounds),
// each point scaled into the joint limits (closed form) and the torque and damping limits
// (bisection) before it is scored, or a clear error when cadapt was built without NLopt.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "cadapt/ident/excite.hpp"

#ifdef CADAPT_HAS_NLOPT
#include <nlopt.h>
#endif

namespace cadapt {
namespace {

void check_limits(const ExcitationLimits& l, Eigen::Index n) {
  for (const Vec* v : {&l.q_min, &l.q_max, &l.dq_max, &l.ddq_max}) {
    if (v->size() != n || !v->allFinite()) {
      throw std::invalid_argument(
          fmt::format("excite: every limit needs {} finite values (one per joint)", n));
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(l.q_min[i] < l.q_max[i]) || !(l.dq_max[i] > 0.0) || !(l.ddq_max[i] > 0.0)) {
      throw std::invalid_argument(fmt::format(
          "excite: joint {}: positions [{}, {}] rad, |dq| <= {} rad/s, |ddq| <= {} rad/s^2: "
          "an empty range",
          i + 1, l.q_min[i], l.q_max[i], l.dq_max[i], l.ddq_max[i]));
    }
  }
}

}  // namespace

// The bounds of docs/theory.md §7.1 are affine in a joint's amplitude scale s ≥ 0 (Σ_h |s A_ih|
// h^j = s Σ_h |A_ih| h^j), but for the position's min/max with the start q0, which does not
// depend on s: q_d ∈ [min(q0, b − s a0), max(q0, b + s a0)], a0 = Σ_h |A_ih|.
Vec largest_amplitude_scales(const SmoothMultisineParameters& p, const ExcitationLimits& l) {
  SmoothMultisineParameters still = p;
  still.harmonic_amplitude.setZero();
  const TrajectoryBounds b1 = trajectory_bounds(p), b0 = trajectory_bounds(still);
  const auto n = p.b.size();
  check_limits(l, n);
  Vec s = Vec::Ones(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double q0 = p.start.size() > 0 ? p.start[i] : 0.0;
    const double a0 = p.harmonic_amplitude.row(i).cwiseAbs().sum();
    const char* broken = nullptr;
    // u + s v ≤ c with u ≤ c (else nothing fits): s ≤ (c − u) / v for v > 0.
    auto upper = [&](double u, double v, double c, const char* what) {
      if (!(u <= c)) broken = what;
      if (v > 0.0) s[i] = std::min(s[i], (c - u) / v);
    };
    upper(std::max(q0, p.b[i]), 0.0, l.q_max[i], "upper position");
    upper(-std::min(q0, p.b[i]), 0.0, -l.q_min[i], "lower position");
    upper(p.b[i], a0, l.q_max[i], "upper position");
    upper(-p.b[i], a0, -l.q_min[i], "lower position");
    upper(b0.dq_max[i], b1.dq_max[i] - b0.dq_max[i], l.dq_max[i], "velocity");
    upper(b0.ddq_max[i], b1.ddq_max[i] - b0.ddq_max[i], l.ddq_max[i], "acceleration");
    if (broken) {
      throw std::invalid_argument(fmt::format(
          "excite: joint {}: the trajectory's offset b, start q0 and smooth start d alone reach "
          "beyond its {} limit, whatever the amplitudes",
          i + 1, broken));
    }
  }
  // 1e-9 below the exact factor: the bounds recomputed from the scaled amplitudes round, and
  // validation compares them with the limits strictly.
  return (s * (1.0 - 1e-9)).cwiseMax(0.0);
}

namespace {

#ifdef CADAPT_HAS_NLOPT
// x = (A column-major n × 3, φ column-major n × 3); every x is evaluated at its feasible scale.
struct Problem {
  const RobotModel& model;
  SmoothMultisineParameters base;
  const ExcitationLimits& limits;
  ExciteOptions options;
  nlopt_opt opt = nullptr;
  int evaluations = 0;

  SmoothMultisineParameters at(const double* x) const {
    SmoothMultisineParameters p = base;
    const auto n = p.b.size();
    p.harmonic_amplitude = Eigen::Map<const Mat>(x, n, 3);
    p.harmonic_phase = Eigen::Map<const Mat>(x + 3 * n, n, 3);
    return p;
  }
  // at(x) with each joint's amplitudes scaled into the limits, then all of them into the torque
  // and damping limits (scaling down keeps the other bounds: they grow with the amplitudes). No
  // exception here, inside NLopt's C code: the one case that throws, the motion at s = 0, is the
  // same for every candidate and was checked before the search.
  SmoothMultisineParameters feasible_at(const double* x, double* torque_scale = nullptr) const {
    SmoothMultisineParameters p = at(x);
    p.harmonic_amplitude = largest_amplitude_scales(p, limits).asDiagonal() * p.harmonic_amplitude;
    const double s = largest_dynamics_scale(p, limits, options);
    p.harmonic_amplitude *= s;
    if (torque_scale) *torque_scale = s;
    return p;
  }
};

double objective(unsigned, const double* x, double*, void* data) {
  auto& pr = *static_cast<Problem*>(data);
  if (stop_requested(pr.options.stop_request)) {  // no exception through NLopt's C code
    nlopt_force_stop(pr.opt);
    return 1e3;
  }
  ++pr.evaluations;
  if (pr.options.progress) {
    pr.options.progress(std::min(
        1.0, static_cast<double>(pr.evaluations) / std::max(1, pr.options.max_evaluations)));
  }
  const ExcitationScores e =
      excitation_scores(pr.model, SmoothMultisineTrajectory(pr.feasible_at(x)), pr.options);
  // Minimized: log cond ≥ 0, or −logdet; 1e3 (worse than any finite value met) when singular.
  if (pr.options.criterion == ExciteCriterion::kLogDet) {
    return std::isfinite(e.logdet) ? -e.logdet : 1e3;
  }
  return std::isfinite(e.condition) ? std::log(e.condition) : 1e3;
}

const char* reason(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS:
      return "success";
    case NLOPT_STOPVAL_REACHED:
      return "stop value reached";
    case NLOPT_FTOL_REACHED:
      return "relative change of the objective below tolerance";
    case NLOPT_XTOL_REACHED:
      return "relative change of the amplitudes and phases below tolerance";
    case NLOPT_MAXEVAL_REACHED:
      return "evaluation budget used";
    case NLOPT_MAXTIME_REACHED:
      return "time budget used";
    case NLOPT_ROUNDOFF_LIMITED:
      return "roundoff limited";
    default:
      return "failed";
  }
}
#endif

}  // namespace

ExciteResult excite(const RobotModel& model, const SmoothMultisineParameters& initial,
                    const ExcitationLimits& limits, const ExciteOptions& options) {
  ExciteResult r;
  r.initial = as_multisine(initial);
  const auto n = r.initial.b.size();
  if (n != model.num_joints()) {
    throw std::invalid_argument(
        fmt::format("excite: a trajectory of {} joints for the {}-joint "
                    "model {}",
                    n, model.num_joints(), model.name()));
  }
  check_limits(limits, n);
  r.criterion = options.criterion;
  const bool torque_limited = limits.tau_max.size() > 0;
  const SmoothMultisineTrajectory start(r.initial);
  const ExcitationScores s0 = excitation_scores(model, start, options);
  r.condition_initial = s0.condition;
  r.logdet_initial = s0.logdet;
  r.extremes_initial = trajectory_extremes(start, options);
  r.bounds_initial = trajectory_bounds(r.initial);
  r.initial_within_limits = within(r.bounds_initial, limits);
  // Throws here, not inside the optimizer's callbacks, when no amplitude fits (the offset, the
  // start and the smooth start, which every candidate shares, cross a limit).
  static_cast<void>(largest_amplitude_scales(r.initial, limits));
  if (torque_limited) {
    r.torque_peaks_initial = excitation_torque_peaks(options.nominal, start, options);
    r.initial_within_limits =
        r.initial_within_limits && (r.torque_peaks_initial.array() <= limits.tau_max.array()).all();
  }
  const bool damping_limited = limits.damping.size() > 0;
  if (damping_limited) {
    r.damping_rate_initial =
        excitation_damping_rate(options.nominal, limits.damping, start, options);
    r.initial_within_limits =
        r.initial_within_limits && r.damping_rate_initial >= limits.min_damping_rate;
  }
  if (torque_limited || damping_limited) {
    SmoothMultisineParameters still = r.initial;
    still.harmonic_amplitude.setZero();
    static_cast<void>(largest_dynamics_scale(still, limits, options));  // throws if s = 0 fails
  }
#ifndef CADAPT_HAS_NLOPT
  throw std::runtime_error(
      "cadapt excite needs NLopt, and this cadapt was built without it: install libnlopt-dev "
      "(scripts/install-deps.sh) and rebuild");
#else
  Problem pr{model, r.initial, limits, options, nullptr, 0};
  const auto dim = static_cast<unsigned>(6 * n);
  std::vector<double> x(dim), lo(dim), hi(dim), step(dim, 0.1);
  Eigen::Map<Mat>(x.data(), n, 3) = r.initial.harmonic_amplitude;
  Eigen::Map<Mat>(x.data() + 3 * n, n, 3) = r.initial.harmonic_phase;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double a = 0.5 * (limits.q_max[i] - limits.q_min[i]);
    for (int h = 0; h < 3; ++h) {
      const auto ja = static_cast<std::size_t>(h * n + i),
                 jp = ja + static_cast<std::size_t>(3 * n);
      lo[ja] = -a;
      hi[ja] = a;
      lo[jp] = -4.0 * M_PI;
      hi[jp] = 4.0 * M_PI;
      x[ja] = std::clamp(x[ja], lo[ja], hi[ja]);
      x[jp] = std::clamp(x[jp], lo[jp], hi[jp]);
      // First steps: a tenth of each amplitude (at least 0.01 rad), 0.1 rad of phase.
      step[ja] = std::max(0.1 * std::abs(x[ja]), 0.01);
    }
  }
  // Every point is scaled into the limits before it is scored, so only the bounds remain: a
  // derivative-free method for bound constraints (Rowan's subplex) searches amplitudes and phases.
  nlopt_opt opt = nlopt_create(NLOPT_LN_SBPLX, dim);
  if (!opt) throw std::runtime_error("excite: NLopt could not create the optimizer");
  pr.opt = opt;
  nlopt_set_lower_bounds(opt, lo.data());
  nlopt_set_upper_bounds(opt, hi.data());
  nlopt_set_min_objective(opt, objective, &pr);
  nlopt_set_initial_step(opt, step.data());
  nlopt_set_maxeval(opt, options.max_evaluations);
  nlopt_set_xtol_rel(opt, 1e-6);
  double f = 0.0;
  const nlopt_result res = nlopt_optimize(opt, x.data(), &f);
  nlopt_destroy(opt);
  throw_if_stop_requested(options.stop_request, "the excitation's optimization");
  r.evaluations = pr.evaluations;
  r.stop_reason = reason(res);
  r.optimized = pr.feasible_at(x.data(), &r.torque_scale);
  // Phases in (−π, π] (the same trajectory, up to rounding).
  r.optimized.harmonic_phase =
      r.optimized.harmonic_phase.unaryExpr([](double p) { return std::remainder(p, 2.0 * M_PI); });
  const SmoothMultisineTrajectory best(r.optimized);
  const ExcitationScores s1 = excitation_scores(model, best, options);
  r.condition_optimized = s1.condition;
  r.logdet_optimized = s1.logdet;
  r.extremes_optimized = trajectory_extremes(best, options);
  r.bounds_optimized = trajectory_bounds(r.optimized);
  if (torque_limited) {
    r.torque_peaks_optimized = excitation_torque_peaks(options.nominal, best, options);
  }
  if (damping_limited) {
    r.damping_rate_optimized =
        excitation_damping_rate(options.nominal, limits.damping, best, options);
  }
  if (!within(r.bounds_optimized, limits) ||
      (torque_limited &&
       !(r.torque_peaks_optimized.array() <= limits.tau_max.array() * (1.0 + 1e-9)).all()) ||
      (damping_limited && !(r.damping_rate_optimized >=
                            limits.min_damping_rate - 1e-9 * std::abs(limits.min_damping_rate)))) {
    // not expected: the scales are exact, the common scale is one that was checked
    throw std::runtime_error("excite: the optimized trajectory leaves the limits (internal error)");
  }
  const bool better = options.criterion == ExciteCriterion::kLogDet
                          ? r.logdet_optimized > r.logdet_initial
                          : r.condition_optimized < r.condition_initial;
  if (r.initial_within_limits && !better) {
    r.stop_reason += "; not better than the configured trajectory: it is kept";
    r.optimized = r.initial;
    r.condition_optimized = r.condition_initial;
    r.logdet_optimized = r.logdet_initial;
    r.extremes_optimized = r.extremes_initial;
    r.bounds_optimized = r.bounds_initial;
    r.torque_peaks_optimized = r.torque_peaks_initial;
    r.damping_rate_optimized = r.damping_rate_initial;
    r.torque_scale = 1.0;
  }
  if (!std::isfinite(r.condition_optimized)) {
    // Every trajectory tried leaves a combination of the unknowns unseen: no result to write.
    throw std::invalid_argument(fmt::format(
        "excite: the condition number is {} for every trajectory tried ({} evaluations): the "
        "stacked regressor is rank deficient (too few samples at the sample time {:g} s over "
        "{:g} s, or a joint that cannot move within its limits)",
        r.condition_optimized, r.evaluations, options.sample_time, options.duration));
  }
  return r;
#endif
}

}  // namespace cadapt
