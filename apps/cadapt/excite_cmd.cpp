// `cadapt excite`: the amplitudes and phases of the configured trajectory's multisine that
// minimize the condition number of the identification regressor within the joint limits
// (docs/identification.md, "Exciting trajectories").

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <memory>

#include "cadapt/experiment/excitation.hpp"
#include "cadapt/io/output_dir.hpp"
#include "cli.hpp"
#include "signals.hpp"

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

int cmd_excite(const ExciteArgs& a) {
  if (!(a.sample_time > 0.0) || !(a.margin >= 0.0) || a.evaluations < 1 ||
      !(a.speed_fraction > 0.0 && a.speed_fraction <= 1.0)) {
    throw UsageError(
        "--sample-time must be > 0, --margin >= 0, --speed-fraction in (0, 1] and --evaluations "
        ">= 1");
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
  s.stop_request = StopOnSignals::flag();
  const Excitation e = excite_configured(cfg, robot, s);
  const ExciteResult& r = e.result;
  OutputDir dir(a.out, "excite", a.force, print_notice);
  const FiguresResult f =
      dir.writing([&] { return write_excitation(dir.staging(), e, !a.no_plots); });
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
  return status_after_writing(dir.final_path());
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
