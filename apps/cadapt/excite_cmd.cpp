// `cadapt excite`: the amplitudes and phases of the configured trajectory's multisine that
// minimize the condition number of the identification regressor within the joint limits
// (docs/identification.md, "Exciting trajectories").

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <memory>

#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "cadapt/ident/excite.hpp"
#include "cadapt/io/checked_write.hpp"
#include "cadapt/io/figures.hpp"
#include "cadapt/io/output_dir.hpp"
#include "cli.hpp"

namespace fs = std::filesystem;

namespace cadapt::app {
namespace {

struct ExciteArgs {
  std::string config, out;
  std::vector<std::string> sets;
  std::vector<double> max_acceleration;
  double margin = 0.1, speed_fraction = 0.8, sample_time = 0.01;
  int evaluations = 2000;
  bool force = false, no_plots = false, quiet = false;
};

// The configured trajectory in the multisine form (q_d(0) = q(0), as the run's trajectory).
SmoothMultisineParameters configured(const Config& cfg) {
  return as_multisine(trajectory_parameters(cfg.trajectory, cfg.plant.initial_q));
}

ExcitationLimits limits_of(const Config& cfg, const ExciteArgs& a, const TrajectoryBounds& b) {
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
    throw UsageError(
        fmt::format("--max-acceleration: {} values for {} joints", a.max_acceleration.size(), n));
  }
  return l;
}

std::string list(const Vec& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + fmt::format("{}", v[i]);
  return s + "]";
}

std::string fragment(const ExciteResult& r) {
  const Mat& A = r.optimized.harmonic_amplitude;
  const Mat& F = r.optimized.harmonic_phase;
  return fmt::format(
      "# cadapt excite: condition number {:.6g} (the configured trajectory: {:.6g}).\n"
      "# Use: cadapt simulate CONFIG excitation.yaml\n"
      "trajectory:\n  type: multisine\n  c: {}\n  c3: {}\n  c5: {}\n  phase1: {}\n"
      "  phase3: {}\n  phase5: {}\n",
      r.condition_optimized, r.condition_initial, list(A.col(0)), list(A.col(1)), list(A.col(2)),
      list(F.col(0)), list(F.col(1)), list(F.col(2)));
}

std::string report(const ExciteResult& r, const ExcitationLimits& l, const ExciteArgs& a) {
  std::string s = fmt::format(
      "# Exciting trajectory\n\nCondition number of the column-scaled stacked regressor "
      "[Y(q_d, dq_d, ddq_d) | tanh(k dq_d) | dq_d] (samples every {:g} s): **{:.6g}** for the "
      "configured trajectory, **{:.6g}** optimized ({} evaluations, NLopt subplex: {}).\n\n"
      "{}The optimized trajectory's bounds over all t (the ones `cadapt simulate` validates) "
      "are kept within the limits; the extremes at the samples are shown beside them.\n\n"
      "| joint | q range [rad] | bound | limits | max abs dq [rad/s] | bound | limit | "
      "max abs ddq [rad/s²] | bound | limit |\n|---|---|---|---|---|---|---|---|---|---|\n",
      a.sample_time, r.condition_initial, r.condition_optimized, r.evaluations, r.stop_reason,
      r.initial_within_limits ? ""
                              : "The configured trajectory's bounds in the multisine form "
                                "(sum over the harmonics of |A_h| h^j) leave these limits: the "
                                "search started from it scaled into them.\n\n");
  const TrajectoryExtremes& e = r.extremes_optimized;
  const TrajectoryBounds& b = r.bounds_optimized;
  for (Eigen::Index i = 0; i < e.q_min.size(); ++i) {
    s += fmt::format(
        "| {} | [{:.4g}, {:.4g}] | [{:.4g}, {:.4g}] | [{:.4g}, {:.4g}] | {:.4g} | {:.4g} | "
        "{:.4g} | {:.4g} | {:.4g} | {:.4g} |\n",
        i + 1, e.q_min[i], e.q_max[i], b.q_min[i], b.q_max[i], l.q_min[i], l.q_max[i], e.dq_max[i],
        b.dq_max[i], l.dq_max[i], e.ddq_max[i], b.ddq_max[i], l.ddq_max[i]);
  }
  return s + "\nFiles: excitation.yaml (trajectory.*), motion.csv, figures/.\n";
}

// t, q_i, dq_i, ddq_i of the configured (0) and optimized (1) trajectory.
std::string motion_csv(const ExciteResult& r, double duration, double dt) {
  const SmoothMultisineTrajectory t0(r.initial), t1(r.optimized);
  const int n = t0.num_joints();
  TrajectoryPoint x0(n), x1(n);
  std::string s = "t";
  for (const char* k : {"q", "dq", "ddq"}) {
    for (int v = 0; v < 2; ++v) {
      for (int i = 1; i <= n; ++i) s += fmt::format(",{}{}_{}", k, i, v);
    }
  }
  s += '\n';
  for (long k = 0; static_cast<double>(k) * dt <= duration + 1e-9; ++k) {
    const double t = static_cast<double>(k) * dt;
    t0.evaluate(t, x0);
    t1.evaluate(t, x1);
    s += fmt::format("{}", t);
    for (const Vec* v : {&x0.q, &x1.q, &x0.dq, &x1.dq, &x0.ddq, &x1.ddq}) {
      for (int i = 0; i < n; ++i) s += fmt::format(",{}", (*v)[i]);
    }
    s += '\n';
  }
  return s;
}

FiguresResult motion_figures(const fs::path& dir, int n) {
  const fs::path fig = dir / "figures";
  create_folder(fig);
  std::string gp =
      "set datafile separator ','\nset grid lc rgb '#dddddd'\nset encoding utf8\n"
      "set key top right box opaque\nset xlabel 't [s]'\n";
  for (const char* ext : {"png", "svg"}) {
    gp += std::string(ext) == "png"
              ? "set terminal pngcairo size 1000,520 enhanced font 'DejaVu Sans,11'\n"
              : "set terminal svg size 1000,520 enhanced dynamic font 'DejaVu Sans,11'\n";
    for (int i = 1; i <= n; ++i) {
      gp += fmt::format(
          "set output 'motion_q{0}.{1}'\nset title 'Joint {0}: desired position'\n"
          "set ylabel 'q_{{d{0}}} [rad]'\nplot '../motion.csv' using 't':'q{0}_0' "
          "with lines lw 1 lc rgb '#7f7f7f' title 'configured', '' using 't':"
          "'q{0}_1' with lines lw 1.5 lc rgb '#1f77b4' title 'optimized'\n",
          i, ext);
    }
  }
  write_text_file(fig / "figures.gp", gp);
  return run_gnuplot(fig, "figures.gp");
}

int cmd_excite(const ExciteArgs& a) {
  if (!(a.sample_time > 0.0) || !(a.margin >= 0.0) || a.evaluations < 1 ||
      !(a.speed_fraction > 0.0 && a.speed_fraction <= 1.0)) {
    throw UsageError(
        "--sample-time must be > 0, --margin >= 0, --speed-fraction in (0, 1] and --evaluations "
        ">= 1");
  }
  const Config cfg = load_config(a.config, a.sets);
  const Robot robot = make_robot(cfg);
  ExciteOptions o;
  o.duration = cfg.simulation.duration;
  o.sample_time = a.sample_time;
  o.tanh_slope = cfg.controller.tanh_slope;
  o.max_evaluations = a.evaluations;
  const SmoothMultisineParameters start = configured(cfg);
  const ExcitationLimits l = limits_of(cfg, a, trajectory_bounds(start));
  const ExciteResult r = excite(*robot.controller, start, l, o);
  OutputDir dir(a.out, "excite", a.force, print_notice);
  const FiguresResult f = dir.writing([&] {
    write_text_file(dir.staging() / "excitation.yaml", fragment(r));
    write_text_file(dir.staging() / "report.md", report(r, l, a));
    write_text_file(dir.staging() / "motion.csv", motion_csv(r, o.duration, 0.02));
    return a.no_plots ? FiguresResult{}
                      : motion_figures(dir.staging(), robot.controller->num_joints());
  });
  dir.commit();
  if (!a.quiet) {
    fmt::print(
        "cadapt excite: condition number {:.4g} -> {:.4g} ({} evaluations: {})\n"
        "  results: {}\n",
        r.condition_initial, r.condition_optimized, r.evaluations, r.stop_reason,
        dir.final_path().string());
  }
  if (!r.initial_within_limits && !a.quiet) {
    // Often so for (51): its multisine-form bounds (Σ_h |A_h| h^j) exceed its own sharper ones.
    fmt::print(
        "  note: the configured trajectory's bounds in the multisine form leave the limits: the "
        "search started from it scaled into them (report.md)\n");
  }
  if (!f.ok) fmt::print(stderr, "warning: {}\n", f.message);
  return kExitOk;
}

}  // namespace

Subcommand add_excite(CLI::App& app) {
  auto a = std::make_shared<ExciteArgs>();
  auto* c =
      app.add_subcommand("excite",
                         "Optimize the amplitudes and phases of the trajectory's multisine for "
                         "identification (lowest condition number within the joint limits); write "
                         "excitation.yaml, report.md and figures/");
  c->add_option("config", a->config, "YAML configuration (default: built-in)")
      ->check(CLI::ExistingFile);
  c->add_option("--out,-o", a->out, "Output folder (default: a new out/excite/<date-time>/)");
  c->add_option("--max-acceleration", a->max_acceleration,
                "Limit of |ddq| per joint [rad/s^2] (default: the configured trajectory's bound)")
      ->delimiter(',');
  c->add_option("--margin", a->margin,
                "Distance kept from safety.position_min/max [rad] (default 0.1)");
  c->add_option("--speed-fraction", a->speed_fraction,
                "Fraction of safety.velocity_max the speed bound may reach (default 0.8)");
  c->add_option("--sample-time", a->sample_time,
                "Spacing of the samples the condition number stacks [s] (default 0.01)");
  c->add_option("--evaluations", a->evaluations, "Budget of the optimizer (default 2000)");
  c->add_option("--set,-s", a->sets, "Override one configuration key (repeatable)")
      ->allow_extra_args(false);
  c->add_flag("--force", a->force, "Replace the --out folder if it exists and is not empty");
  c->add_flag("--no-plots", a->no_plots, "Do not render the figures");
  c->add_flag("--quiet,-q", a->quiet, "Print nothing but warnings and errors");
  return {c, [a] { return cmd_excite(*a); }};
}

}  // namespace cadapt::app
