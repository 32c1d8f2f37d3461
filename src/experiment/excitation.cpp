// `cadapt excite` on a configuration: the configured trajectory as a multisine, the limits from
// the safety keys, the optimization, and the files (docs/identification.md, "Exciting
// trajectories"), for the command line and the Python module alike.

#include "cadapt/experiment/excitation.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "cadapt/io/checked_write.hpp"
#include "cadapt/io/json.hpp"
#include "cadapt/io/metrics_json.hpp"
#include "cadapt/stop.hpp"

namespace fs = std::filesystem;

namespace cadapt {
namespace {

constexpr double kPi = 3.14159265358979323846;

ExcitationLimits limits_of(const Config& cfg, const ExciteSettings& a, const TrajectoryBounds& b) {
  const auto n = cfg.trajectory.b.size();
  ExcitationLimits l;
  l.q_min = cfg.safety.position_min.array() + a.margin;
  l.q_max = cfg.safety.position_max.array() - a.margin;
  l.dq_max = a.speed_fraction * cfg.safety.velocity_max;
  if (a.max_acceleration.empty()) {
    l.ddq_max = b.ddq_max;  // no more violent than the configured trajectory may be
  } else if (static_cast<Eigen::Index>(a.max_acceleration.size()) == n) {
    l.ddq_max = Eigen::Map<const Vec>(a.max_acceleration.data(), n);
  } else {
    throw std::invalid_argument(
        fmt::format("max-acceleration: {} values for {} joints", a.max_acceleration.size(), n));
  }
  return l;
}

std::string list(const Vec& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + fmt::format("{}", v[i]);
  return s + "]";
}

double max_of(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, x);
  return m;
}

// t, q_i, dq_i, ddq_i of the configured (0) and optimized (1) trajectory, and tau_i, the nominal
// dynamics' torque along each, when the excitation had the nominal model (a torque limit).
std::string motion_csv(const Excitation& e, double dt) {
  const ExciteResult& r = e.result;
  const double duration = e.options.duration;
  const SmoothMultisineTrajectory t0(r.initial), t1(r.optimized);
  const int n = t0.num_joints();
  const bool torque = e.options.nominal.model != nullptr;
  TrajectoryPoint x0(n), x1(n);
  std::string s = "t";
  for (const char* k : {"q", "dq", "ddq", "tau"}) {
    if (std::string(k) == "tau" && !torque) continue;
    for (int v = 0; v < 2; ++v) {
      for (int i = 1; i <= n; ++i) s += fmt::format(",{}{}_{}", k, i, v);
    }
  }
  s += '\n';
  Vec tau0, tau1;
  for (long k = 0; static_cast<double>(k) * dt <= duration + 1e-9; ++k) {
    const double t = static_cast<double>(k) * dt;
    t0.evaluate(t, x0);
    t1.evaluate(t, x1);
    s += fmt::format("{}", t);
    for (const Vec* v : {&x0.q, &x1.q, &x0.dq, &x1.dq, &x0.ddq, &x1.ddq}) {
      for (int i = 0; i < n; ++i) s += fmt::format(",{}", (*v)[i]);
    }
    if (torque) {
      tau0 = nominal_torque(e.options.nominal, x0, e.options.tanh_slope);
      tau1 = nominal_torque(e.options.nominal, x1, e.options.tanh_slope);
      for (const Vec* v : {&tau0, &tau1}) {
        for (int i = 0; i < n; ++i) s += fmt::format(",{}", (*v)[i]);
      }
    }
    s += '\n';
  }
  return s;
}

// One figure per joint, four panels sharing the time axis: position, velocity, acceleration and
// (with the nominal model) torque, the configured motion in grey, the optimized one in blue, each
// limit the excitation kept as a red dashed line — the motion and its margins, before it runs.
FiguresResult motion_figures(const fs::path& dir, const Excitation& e,
                             const std::atomic<bool>* stop_request,
                             const std::function<void(double)>& progress) {
  const fs::path fig = dir / "figures";
  create_folder(fig);
  const ExcitationLimits& l = e.limits;
  const int n = static_cast<int>(l.q_min.size());
  const bool torque = e.options.nominal.model != nullptr;
  const int panels = torque ? 4 : 3;
  const auto at = [](const Vec& v, int i) {
    return i < v.size() && std::isfinite(v[i]) ? v[i] : std::nan("");
  };
  // A horizontal limit line at ±v (both when `both`), none where the limit is not finite.
  const auto limit_lines = [](double lo, double hi) {
    std::string s;
    if (std::isfinite(lo))
      s += fmt::format(", {} with lines lw 1.5 dt 2 lc rgb '#d62728' title 'limit'", lo);
    if (std::isfinite(hi)) {
      s += fmt::format(", {} with lines lw 1.5 dt 2 lc rgb '#d62728' {}", hi,
                       std::isfinite(lo) ? "notitle" : "title 'limit'");
    }
    return s;
  };
  std::string gp =
      "# The excitation's motion per joint (docs/identification.md). Re-render with: cd figures "
      "&& gnuplot figures.gp\n"
      "set datafile separator ','\nset grid lc rgb '#dddddd'\nset encoding utf8\n";
  for (const char* ext : {"png", "svg"}) {
    const int height = 200 * panels + 80;
    gp +=
        std::string(ext) == "png"
            ? fmt::format("set terminal pngcairo size 1000,{} enhanced font 'DejaVu Sans,10'\n",
                          height)
            : fmt::format("set terminal svg size 1000,{} enhanced dynamic font 'DejaVu Sans,10'\n",
                          height);
    for (int i = 1; i <= n; ++i) {
      const int j = i - 1;
      struct Panel {
        const char* column;
        std::string ylabel;
        double lo, hi;
      };
      std::vector<Panel> ps = {
          {"q", fmt::format("q_{{d{}}} [rad]", i), at(l.q_min, j), at(l.q_max, j)},
          {"dq", fmt::format("q̇_{{d{}}} [rad/s]", i), -at(l.dq_max, j), at(l.dq_max, j)},
          {"ddq", fmt::format("q̈_{{d{}}} [rad/s²]", i), -at(l.ddq_max, j), at(l.ddq_max, j)}};
      if (torque) {
        ps.push_back(
            {"tau", fmt::format("τ_{{{}}} nominal [N·m]", i), -at(l.tau_max, j), at(l.tau_max, j)});
      }
      gp += fmt::format(
          "set output 'motion_q{0}.{1}'\nset multiplot layout {2},1 title 'Joint {0}: the "
          "configured and the optimized motion, with the limits the excitation kept' font ',12'\n"
          "set key top right box opaque font ',9'\nset lmargin 12\n",
          i, ext, panels);
      for (std::size_t p = 0; p < ps.size(); ++p) {
        gp += fmt::format(
            "set ylabel \"{0}\"\n{1}\nplot '../motion.csv' using 't':'{2}{3}_0' with lines lw 1 lc "
            "rgb '#9a9a9a' title 'configured', '' using 't':'{2}{3}_1' with lines lw 1.5 lc rgb "
            "'#1f77b4' title 'optimized'{4}\n",
            ps[p].ylabel, p + 1 == ps.size() ? "set xlabel 't [s]'" : "unset xlabel", ps[p].column,
            i, limit_lines(ps[p].lo, ps[p].hi));
        if (p == 0) gp += "unset key\n";
      }
      gp += "unset multiplot\nunset lmargin\n";
    }
  }
  write_text_file(fig / "figures.gp", gp);
  return run_gnuplot(fig, "figures.gp", stop_request, progress);
}

// The samples the condition number stacks must see the motion it scores: at least 4 per period
// of the fastest harmonic 5 ω_i (else it scores an alias of the trajectory: 100 s at ω = 1.5
// rad/s is one sample, a condition number of inf). Too few samples for the unknowns leave the
// condition number infinite, which excite() refuses.
void resolves_the_motion(const Config& cfg, double sample_time) {
  const Vec& omega = cfg.trajectory.omega;
  const double fastest = omega.size() ? 5.0 * omega.cwiseAbs().maxCoeff() : 0.0;
  const double bound = fastest > 0.0 ? 2.0 * kPi / fastest / 4.0 : cfg.simulation.duration;
  if (!(sample_time <= bound)) {
    throw std::invalid_argument(fmt::format(
        "excite: sample time {:g} s: expected at most {:.4g} s (4 samples per period of the "
        "fastest harmonic, 5 x trajectory.omega = {:g} rad/s)",
        sample_time, bound, fastest));
  }
}

}  // namespace

SmoothMultisineParameters configured_multisine(const Config& cfg) {
  // q_d(0) = q(0), as the run's trajectory
  return as_multisine(trajectory_parameters(cfg.trajectory, cfg.plant.initial_q));
}

Excitation excite_configured(const Config& cfg, const Robot& robot, const ExciteSettings& s) {
  if (!(s.sample_time > 0.0) || !std::isfinite(s.sample_time) || !(s.margin >= 0.0) ||
      !std::isfinite(s.margin) || s.max_evaluations < 1 ||
      !(s.speed_fraction > 0.0 && s.speed_fraction <= 1.0) ||
      !(s.torque_fraction >= 0.0 && s.torque_fraction <= 1.0) ||
      !(s.damping_fraction >= 0.0 && std::isfinite(s.damping_fraction))) {
    throw std::invalid_argument(fmt::format(
        "excite: sample time {} must be > 0, margin {} >= 0, speed fraction {} in "
        "(0, 1], torque fraction {} in [0, 1] and evaluations {} >= 1",
        s.sample_time, s.margin, s.speed_fraction, s.torque_fraction, s.max_evaluations));
  }
  resolves_the_motion(cfg, s.sample_time);
  Excitation e;
  e.options.duration = cfg.simulation.duration;
  e.options.sample_time = s.sample_time;
  e.options.tanh_slope = cfg.controller.tanh_slope;
  e.options.max_evaluations = s.max_evaluations;
  e.options.stop_request = s.stop_request;
  e.options.progress = s.progress;
  e.options.criterion = s.criterion;
  const SmoothMultisineParameters start = configured_multisine(cfg);
  e.limits = limits_of(cfg, s, trajectory_bounds(start));
  e.torque_fraction = s.torque_fraction;
  using Type = Config::Controller::Type;
  const Type type = cfg.controller.type;
  const Mat& damping =
      type == Type::kPdGravity ? cfg.controller.gains.Kv : cfg.controller.gains.K_D;
  const bool damped = s.damping_fraction > 0.0 && type != Type::kComputedTorque;
  if (s.torque_fraction > 0.0 || damped) {
    // The nominal arm: the truth's rigid body (the URDF's inertias, the twin's θ*) and the
    // friction truth's equivalent Coulomb and viscous coefficients at t = 0.
    const Scenario sc = build_scenario(cfg);
    const auto n = cfg.trajectory.b.size();
    e.options.nominal.model = robot.truth;
    e.options.nominal.fc = Vec::Zero(n);
    e.options.nominal.fv = Vec::Zero(n);
    sc.friction->equivalent_coefficients(0.0, e.options.nominal.fc, e.options.nominal.fv);
  }
  if (s.torque_fraction > 0.0) {
    e.limits.tau_max = s.torque_fraction * cfg.robot.torque_limits;
  }
  if (damped) {
    // The gains were tuned on the configured trajectory: the excited motion keeps a share of the
    // slowest damping rate it has there.
    e.damping_fraction = s.damping_fraction;
    e.limits.damping = damping;
    e.limits.min_damping_rate =
        s.damping_fraction * excitation_damping_rate(e.options.nominal, damping,
                                                     SmoothMultisineTrajectory(start), e.options);
  }
  e.result = excite(*robot.controller, start, e.limits, e.options);
  e.limits_hold = within(e.result.bounds_optimized, e.limits);
  if (s.check) {
    std::vector<std::string> sets = s.overrides;
    for (std::string& o : excitation_overrides(e.result.optimized)) sets.push_back(std::move(o));
    e.check = check_trackability(load_config(s.config_paths, sets), s.stop_request);
  }
  return e;
}

std::vector<std::string> excitation_overrides(const SmoothMultisineParameters& p) {
  const Mat& A = p.harmonic_amplitude;
  const Mat& F = p.harmonic_phase;
  return {"trajectory.type=multisine",           "trajectory.c=" + list(A.col(0)),
          "trajectory.c3=" + list(A.col(1)),     "trajectory.c5=" + list(A.col(2)),
          "trajectory.phase1=" + list(F.col(0)), "trajectory.phase3=" + list(F.col(1)),
          "trajectory.phase5=" + list(F.col(2))};
}

TrackabilityCheck check_trackability(const Config& cfg, const std::atomic<bool>* stop_request) {
  TrackabilityCheck c;
  c.run = true;
  c.metrics = simulate(cfg, nullptr, {}, stop_request);
  throw_if_stop_requested(stop_request, "the trackability check");
  const Metrics& m = c.metrics;
  const double saturated = max_of(m.saturation_time);
  c.trackable = m.status == "completed" && saturated == 0.0;
  if (m.status != "completed") {
    c.verdict = fmt::format(
        "NOT trackable by the configured controller: the run stopped at {:.4g} s ({}){}",
        m.stop_time, m.stop_reason,
        saturated > 0.0 ? fmt::format(", a joint saturated for {:.4g} s", saturated) : "");
  } else if (saturated > 0.0) {
    c.verdict = fmt::format(
        "NOT trackable within the torque limits: the run completed, but a joint spent {:.4g} s at "
        "its limit",
        saturated);
  } else {
    c.verdict = fmt::format(
        "trackable: the configured controller completed {:g} s without saturating (tail RMS up to "
        "{:.4g} mrad)",
        m.duration, 1e3 * max_of(m.rms_error_tail));
  }
  return c;
}

std::string excitation_yaml(const ExciteResult& r) {
  const Mat& A = r.optimized.harmonic_amplitude;
  const Mat& F = r.optimized.harmonic_phase;
  return fmt::format(
      "# cadapt excite: condition number {:.6g} (the configured trajectory: {:.6g}), log det "
      "{:.6g} ({:.6g}).\n"
      "# Use: cadapt simulate CONFIG excitation.yaml\n"
      "trajectory:\n  type: multisine\n  c: {}\n  c3: {}\n  c5: {}\n  phase1: {}\n"
      "  phase3: {}\n  phase5: {}\n",
      r.condition_optimized, r.condition_initial, r.logdet_optimized, r.logdet_initial,
      list(A.col(0)), list(A.col(1)), list(A.col(2)), list(F.col(0)), list(F.col(1)),
      list(F.col(2)));
}

std::string excitation_markdown(const Excitation& x) {
  const ExciteResult& r = x.result;
  const ExcitationLimits& l = x.limits;
  const bool torque = l.tau_max.size() > 0;
  std::string s = fmt::format(
      "# Exciting trajectory\n\nOptimized: **{}** ({} evaluations, NLopt subplex: {}). Of the "
      "stacked regressor [Y(q_d, dq_d, ddq_d) | tanh(k dq_d) | dq_d] (samples every {:g} s):\n\n"
      "| criterion | configured | optimized |\n|---|---|---|\n"
      "| condition number (column-scaled) | {:.6g} | {:.6g} |\n"
      "| log det (1/P log det of the information matrix per sample) | {:.6g} | {:.6g} |\n\n"
      "{}The optimized trajectory's bounds over all t (the ones `cadapt simulate` validates) "
      "are kept within the limits{}; the extremes at the samples are shown beside them.\n\n"
      "| joint | q range [rad] | bound | limits | max abs dq [rad/s] | bound | limit | "
      "max abs ddq [rad/s²] | bound | limit |{}\n|---|---|---|---|---|---|---|---|---|---|{}\n",
      to_string(r.criterion), r.evaluations, r.stop_reason, x.options.sample_time,
      r.condition_initial, r.condition_optimized, r.logdet_initial, r.logdet_optimized,
      r.initial_within_limits
          ? ""
          : "The configured trajectory leaves these limits (its bounds in the "
            "multisine form, sum over the harmonics of |A_h| h^j, or its "
            "nominal torque or damping rate): the search started from it scaled into them.\n\n",
      torque ? fmt::format(", and so is the nominal torque at every sample ({:g} x "
                           "robot.torque_limits; all amplitudes scaled by {:.4g} for the torque "
                           "and damping limits)",
                           x.torque_fraction, r.torque_scale)
             : "",
      torque ? " max abs tau [N m] | limit |" : "", torque ? "---|---|" : "");
  const TrajectoryExtremes& e = r.extremes_optimized;
  const TrajectoryBounds& b = r.bounds_optimized;
  if (l.damping.size() > 0) {
    s = s.substr(0, s.rfind("| joint |")) +
        fmt::format(
            "Damping: the slowest rate lambda_min(M(q_d)^-1 K_D) at the samples is {:.4g}/s "
            "(configured trajectory: {:.4g}/s), kept at least {:.4g}/s ({:g} x the configured "
            "trajectory's).\n\n",
            r.damping_rate_optimized, r.damping_rate_initial, l.min_damping_rate,
            x.damping_fraction) +
        s.substr(s.rfind("| joint |"));
  }
  for (Eigen::Index i = 0; i < e.q_min.size(); ++i) {
    s += fmt::format(
        "| {} | [{:.4g}, {:.4g}] | [{:.4g}, {:.4g}] | [{:.4g}, {:.4g}] | {:.4g} | {:.4g} | "
        "{:.4g} | {:.4g} | {:.4g} | {:.4g} |{}\n",
        i + 1, e.q_min[i], e.q_max[i], b.q_min[i], b.q_max[i], l.q_min[i], l.q_max[i], e.dq_max[i],
        b.dq_max[i], l.dq_max[i], e.ddq_max[i], b.ddq_max[i], l.ddq_max[i],
        torque ? fmt::format(" {:.4g} | {:.4g} |", r.torque_peaks_optimized[i], l.tau_max[i]) : "");
  }
  const TrackabilityCheck& c = x.check;
  if (c.run) {
    const Metrics& m = c.metrics;
    s += fmt::format(
        "\n## Trackability check\n\nThe configured controller on this trajectory "
        "(`cadapt simulate CONFIG excitation.yaml`): **{}**.\n\nStatus {}{}; per joint:\n\n"
        "| joint | tail RMS [mrad] | max abs tau [N m] | saturated [s] |\n|---|---|---|---|\n",
        c.verdict, m.status,
        m.status == "completed" ? "" : fmt::format(" at {:.4g} s: {}", m.stop_time, m.stop_reason));
    for (std::size_t i = 0; i < m.rms_error_tail.size(); ++i) {
      s += fmt::format("| {} | {:.4g} | {:.4g} | {:.4g} |\n", i + 1, 1e3 * m.rms_error_tail[i],
                       m.max_abs_tau[i], m.saturation_time[i]);
    }
  } else {
    s += "\nTrackability check: not run (--no-check).\n";
  }
  return s + "\nFiles: excitation.yaml (trajectory.*), excitation.json, motion.csv, figures/.\n";
}

std::string excitation_json(const Excitation& x) {
  const ExciteResult& r = x.result;
  const ExcitationLimits& l = x.limits;
  std::string s = fmt::format(
      "{{\n  \"criterion\": \"{}\",\n  \"condition_initial\": {},\n  "
      "\"condition_optimized\": {},\n  \"logdet_initial\": {},\n  \"logdet_optimized\": {},\n"
      "  \"evaluations\": {},\n  \"initial_within_limits\": {},\n  \"limits_hold\": {},\n"
      "  \"torque_fraction\": {},\n  \"torque_scale\": {},\n  \"tau_max\": {},\n"
      "  \"torque_peaks_initial\": {},\n  \"torque_peaks\": {},\n  \"ddq_max\": {},\n"
      "  \"damping_fraction\": {},\n  \"min_damping_rate\": {},\n  \"damping_rate_initial\": {},\n"
      "  \"damping_rate\": {},\n",
      to_string(r.criterion), json_number(r.condition_initial), json_number(r.condition_optimized),
      json_number(r.logdet_initial), json_number(r.logdet_optimized), r.evaluations,
      r.initial_within_limits, x.limits_hold, json_number(x.torque_fraction),
      json_number(r.torque_scale), json_array(l.tau_max), json_array(r.torque_peaks_initial),
      json_array(r.torque_peaks_optimized), json_array(l.ddq_max), json_number(x.damping_fraction),
      json_number(l.damping.size() > 0 ? l.min_damping_rate : NAN),
      json_number(r.damping_rate_initial), json_number(r.damping_rate_optimized));
  const TrackabilityCheck& c = x.check;
  if (!c.run) return s + "  \"check\": null\n}\n";
  const Metrics& m = c.metrics;
  return s + fmt::format(
                 "  \"check\": {{\n    \"trackable\": {},\n    \"verdict\": {},\n"
                 "    \"status\": {},\n    \"stop_time\": {},\n    \"rms_error_tail\": {},\n"
                 "    \"saturation_time\": {},\n    \"max_abs_tau\": {},\n    \"metrics\": {}\n"
                 "  }}\n}}\n",
                 c.trackable, json_string(c.verdict), json_string(m.status),
                 json_number(m.stop_time), json_array(m.rms_error_tail),
                 json_array(m.saturation_time), json_array(m.max_abs_tau), to_json(m));
}

FiguresResult write_excitation(const fs::path& dir, const Excitation& e, bool figures,
                               const std::function<void(double)>& figures_progress) {
  write_text_file(dir / "excitation.yaml", excitation_yaml(e.result));
  write_text_file(dir / "excitation.json", excitation_json(e));
  write_text_file(dir / "report.md", excitation_markdown(e));
  write_text_file(dir / "motion.csv", motion_csv(e, 0.02));
  return figures ? motion_figures(dir, e, e.options.stop_request, figures_progress)
                 : FiguresResult{};
}

}  // namespace cadapt
