// `cadapt excite`: the amplitudes and phases of the configured trajectory's multisine that
// minimize the condition number (or maximize the log determinant) of the identification
// regressor within the joint, torque and damping limits, then the trackability check
// (docs/identification.md, "Exciting trajectories").

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <memory>

#include "cadapt/experiment/excitation.hpp"
#include "cadapt/experiment/html_reports.hpp"
#include "cadapt/io/output_dir.hpp"
#include "cli.hpp"
#include "progress.hpp"
#include "signals.hpp"

namespace fs = std::filesystem;

namespace cadapt::app {
namespace {

struct ExciteArgs {
  std::string config, out;
  std::vector<std::string> sets;
  std::vector<double> max_acceleration;
  double margin = 0.1, speed_fraction = 0.8, sample_time = 0.01, torque_fraction = 0.8,
         damping_fraction = 0.5;
  std::string criterion = "cond";
  int evaluations = 2000;
  bool force = false, no_plots = false, quiet = false, no_check = false;
};

int cmd_excite(const ExciteArgs& a) {
  if (!(a.sample_time > 0.0) || !(a.margin >= 0.0) || a.evaluations < 1 ||
      !(a.speed_fraction > 0.0 && a.speed_fraction <= 1.0)) {
    throw UsageError(
        "--sample-time must be > 0, --margin >= 0, --speed-fraction in (0, 1] and --evaluations "
        ">= 1");
  }
  if (!(a.damping_fraction >= 0.0 && std::isfinite(a.damping_fraction))) {
    throw UsageError(
        fmt::format("--damping-fraction {}: expected a finite number >= 0 (0: no damping limit)",
                    a.damping_fraction));
  }
  if (!(a.torque_fraction >= 0.0 && a.torque_fraction <= 1.0)) {
    throw UsageError(
        fmt::format("--torque-fraction {}: expected a number in [0, 1] (0: no torque limit)",
                    a.torque_fraction));
  }
  const Config cfg = load_config(a.config, a.sets);
  // Ctrl-C ends the optimization (StopRequested: nothing written, exit 3) or, once the files
  // are being written, the figures (results kept, exit 3).
  const StopOnSignals stop_on_signals;
  const Robot robot = make_robot(cfg);
  if (!a.max_acceleration.empty() &&
      static_cast<Eigen::Index>(a.max_acceleration.size()) != cfg.trajectory.b.size()) {
    throw UsageError(fmt::format("--max-acceleration: {} values for {} joints",
                                 a.max_acceleration.size(), cfg.trajectory.b.size()));
  }
  ExciteSettings s;
  s.max_acceleration = a.max_acceleration;
  s.margin = a.margin;
  s.speed_fraction = a.speed_fraction;
  s.sample_time = a.sample_time;
  s.max_evaluations = a.evaluations;
  s.torque_fraction = a.torque_fraction;
  s.damping_fraction = a.damping_fraction;
  s.criterion = a.criterion == "logdet" ? ExciteCriterion::kLogDet : ExciteCriterion::kCondition;
  s.check = !a.no_check;
  if (!a.config.empty()) s.config_paths = {a.config};
  s.overrides = a.sets;
  s.stop_request = StopOnSignals::flag();
  s.progress = command_progress("excite: optimizing", a.quiet);
  const Excitation e = excite_configured(cfg, robot, s);
  const ExciteResult& r = e.result;
  OutputDir dir(a.out, "excite", a.force, print_notice);
  std::string report_notice;
  const FiguresResult f = dir.writing([&] {
    const FiguresResult figures = write_excitation(dir.staging(), e, !a.no_plots,
                                                   command_progress("rendering figures", a.quiet));
    report_notice = write_excitation_report(dir.staging(), e, cfg).notice;
    return figures;
  });
  dir.commit();
  if (!report_notice.empty()) print_notice(report_notice);
  if (!a.quiet) {
    fmt::print(
        "cadapt excite: optimized {}: condition number {:.4g} -> {:.4g}, log det {:.4g} -> {:.4g} "
        "({} evaluations: {})\n",
        to_string(r.criterion), r.condition_initial, r.condition_optimized, r.logdet_initial,
        r.logdet_optimized, r.evaluations, r.stop_reason);
    if (r.torque_peaks_optimized.size() > 0) {
      std::string peaks;
      for (Eigen::Index i = 0; i < r.torque_peaks_optimized.size(); ++i) {
        peaks += fmt::format(" {:.4g}/{:.4g}", r.torque_peaks_optimized[i], e.limits.tau_max[i]);
      }
      fmt::print("  nominal peak |tau| / limit [N m]:{}\n", peaks);
    }
    if (e.limits.damping.size() > 0) {
      fmt::print(
          "  slowest damping rate of M^-1 K_D: {:.4g}/s (configured trajectory {:.4g}/s, kept >= "
          "{:.4g}/s)\n",
          r.damping_rate_optimized, r.damping_rate_initial, e.limits.min_damping_rate);
    }
    if (r.torque_scale < 1.0) {
      fmt::print("  amplitudes x {:.4g} for the torque and damping limits\n", r.torque_scale);
    }
    if (e.check.run) {
      const Metrics& m = e.check.metrics;
      std::string rms, sat;
      for (std::size_t i = 0; i < m.rms_error_tail.size(); ++i) {
        rms += fmt::format(" {:.4g}", 1e3 * m.rms_error_tail[i]);
        sat += fmt::format(" {:.4g}", m.saturation_time[i]);
      }
      fmt::print("  check: {}\n    tail RMS [mrad]:{}\n    saturated [s]:{}\n", e.check.verdict,
                 rms, sat);
    }
    fmt::print("  results: {}\n", dir.final_path().string());
  }
  if (!r.initial_within_limits && !a.quiet) {
    // Often so for (51): its multisine-form bounds (Σ_h |A_h| h^j) exceed its own sharper ones.
    fmt::print(
        "  note: the configured trajectory's bounds in the multisine form leave the limits: the "
        "search started from it scaled into them (report.md)\n");
  }
  if (!f.ok) fmt::print(stderr, "warning: {}\n", f.message);
  if (e.check.run && !e.check.trackable) fmt::print(stderr, "warning: {}\n", e.check.verdict);
  const int status = status_after_writing(dir.final_path());
  // The check's run stopped (supervisor, divergence): exit 3, as `cadapt simulate` would.
  if (status == 0 && e.check.run && e.check.metrics.status != "completed") return 3;
  return status;
}

}  // namespace

Subcommand add_excite(CLI::App& app) {
  auto a = std::make_shared<ExciteArgs>();
  auto* c = app.add_subcommand(
      "excite",
      "Optimize the amplitudes and phases of the trajectory's multisine for "
      "identification (lowest condition number or largest log det within the "
      "joint, torque and damping limits), then simulate the configured controller on it; "
      "write excitation.yaml, excitation.json, report.md and figures/");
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
  c->add_option("--criterion", a->criterion,
                "cond: minimize the condition number of the column-scaled regressor; logdet: "
                "maximize the log det of the information matrix (D-optimal) (default cond)")
      ->check(CLI::IsMember({"cond", "logdet"}));
  c->add_option("--torque-fraction", a->torque_fraction,
                "Fraction of robot.torque_limits the nominal inverse dynamics may need at every "
                "sample; 0: no torque limit (default 0.8)");
  c->add_option("--damping-fraction", a->damping_fraction,
                "Slowest damping rate lambda_min(M(q)^-1 K_D) the motion may reach, as a fraction "
                "of the configured trajectory's; 0: no damping limit (default 0.5)");
  c->add_flag("--no-check", a->no_check,
              "Do not simulate the configured controller on the result (the trackability check)");
  c->add_option("--set,-s", a->sets, "Override one configuration key (repeatable)")
      ->allow_extra_args(false);
  c->add_flag("--force", a->force, "Replace the --out folder if it exists and is not empty");
  c->add_flag("--no-plots", a->no_plots, "Do not render the figures");
  c->add_flag("--quiet,-q", a->quiet, "Print nothing but warnings and errors");
  return {c, [a] { return cmd_excite(*a); }};
}

}  // namespace cadapt::app
