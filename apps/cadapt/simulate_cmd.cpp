// `cadapt simulate`: the closed loop on the twin, into a results folder (run_to_folder), and its
// summary on the terminal.

#include <fmt/format.h>

#include <cmath>
#include <memory>

#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "cadapt/experiment/run_folder.hpp"
#include "cadapt/io/run_report.hpp"
#include "cli.hpp"
#include "progress.hpp"
#include "signals.hpp"

namespace cadapt::app {
namespace {

struct SimulateArgs {
  std::vector<std::string> config_paths;  // in order; later files override earlier ones
  std::string out;
  std::vector<std::string> sets;
  bool force = false, no_plots = false, quiet = false;
};

std::string fmt_vec(const std::vector<double>& v, double scale, const char* spec) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    s += (i ? "  " : "") + fmt::format(fmt::runtime(spec), v[i] * scale);
  }
  return s;
}

// The window the tail metrics cover: the last third of the configured duration; of a stopped run,
// the part of it that ran (none when the run stopped before it).
bool has_tail(const Metrics& m) { return m.status == "completed" || m.stop_time >= m.tail_start; }
std::string tail_window(const Metrics& m) {
  if (m.status == "completed") return fmt::format("t >= {:.4g} s", m.tail_start);
  if (!has_tail(m)) {
    return fmt::format("t >= {:.4g} s: none, the run stopped before it", m.tail_start);
  }
  return fmt::format("{:.4g} s <= t <= {:.4g} s, up to the stop", m.tail_start, m.stop_time);
}

void print_results_line(const RunResult& run, bool no_plots) {
  fmt::print(
      "  results: {}{}\n", run.folder.string(),
      no_plots ? " (figures skipped: --no-plots)" : (run.figures_ok ? " (with figures/)" : ""));
}

// The run's summary on stdout: the setup, the errors, the torques, the estimates.
void print_summary(const Config& cfg, const RunResult& run, bool no_plots) {
  const Metrics& m = run.metrics;
  const auto& c = cfg.controller;
  fmt::print(
      "cadapt simulate: scenario '{}', controller {} (update {}, regressor {}, adaptation {}), "
      "friction truth '{}'\n",
      cfg.scenario.name, to_string(c.type), to_string(c.update), to_string(c.regressor),
      to_string(c.adaptation), to_string(cfg.plant.friction.model));
  const bool stopped = m.status != "completed";
  const std::string ran =
      stopped ? fmt::format("ran {:.4g} s of {:.4g} s (stopped: {}{})", m.stop_time,
                            cfg.simulation.duration, m.stop_reason,
                            m.safety_joint > 0 ? fmt::format(", joint {}", m.safety_joint) : "")
              : fmt::format("{:.4g} s", cfg.simulation.duration);
  fmt::print("  {} at {:.0f} Hz, plant {} at {:.0f} Hz\n", ran, 1.0 / cfg.simulation.sample_time,
             cfg.plant.backend == Config::Plant::Backend::kMujoco ? "MuJoCo RK4" : "RK4",
             cfg.simulation.substeps / cfg.simulation.sample_time);
  if (!uses_paper_layout(cfg)) {  // any other arm: a row per joint, the estimates summarised
    fmt::print("  tail: {}\n{}{}", tail_window(m), joint_table(m), parameter_digest(m));
    print_results_line(run, no_plots);
    return;
  }
  fmt::print("  tracking error RMS      [mrad]  {}   (tail, {}{})\n",
             fmt_vec(m.rms_error, 1e3, "{:8.3f}"), tail_window(m),
             has_tail(m) ? ": " + fmt_vec(m.rms_error_tail, 1e3, "{:.3f}") : "");
  if (has_tail(m)) {
    fmt::print("  tracking error max |.|  [mrad]  {}   (tail: {})\n",
               fmt_vec(m.max_abs_error, 1e3, "{:8.3f}"),
               fmt_vec(m.max_abs_error_tail, 1e3, "{:.3f}"));
  } else {
    fmt::print("  tracking error max |.|  [mrad]  {}\n", fmt_vec(m.max_abs_error, 1e3, "{:8.3f}"));
  }
  fmt::print("  torque RMS / max        [N m]   {}   / {}\n", fmt_vec(m.rms_tau, 1, "{:8.2f}"),
             fmt_vec(m.max_abs_tau, 1, "{:.2f}"));
  if (!m.theta_final.empty()) {
    fmt::print("  theta  estimate  {}\n         truth     {}\n",
               fmt_vec(m.theta_final, 1, "{:10.5g}"), fmt_vec(m.theta_true, 1, "{:10.5g}"));
    // Measured learning (metrics.json theta_learn_time_10pct, _5pct).
    const auto since = [](double t) {
      return std::isfinite(t) ? fmt::format("from t = {:.2f} s", t) : std::string("never");
    };
    fmt::print("         learned   |est - truth| / |truth| below 10 % {}, below 5 % {}\n",
               since(m.theta_learn_time_10), since(m.theta_learn_time_5));
  }
  if (!m.fc_final.empty()) {
    fmt::print("  Coulomb  estimate {}   truth (mean F_C+/-) {}  [N m]\n",
               fmt_vec(m.fc_final, 1, "{:8.4g}"), fmt_vec(m.fc_true, 1, "{:.3f}"));
    fmt::print("  viscous  estimate {}   truth {}  [N m s/rad]\n",
               fmt_vec(m.fv_final, 1, "{:8.4g}"), fmt_vec(m.fv_true, 1, "{:.3f}"));
  }
  print_results_line(run, no_plots);
}

int cmd_simulate(const SimulateArgs& a) {
  const Config cfg = load_config(a.config_paths, a.sets);
  for (const std::string& w : robot_warnings(cfg)) fmt::print(stderr, "warning: {}\n", w);
  const StopOnSignals stop_on_signals;  // Ctrl-C ends the run early, results kept (exit 3)
  RunOptions o;
  o.out = a.out;
  o.force = a.force;
  o.figures = !a.no_plots;
  o.progress = command_progress("simulating", a.quiet);
  o.figures_progress = command_progress("rendering figures", a.quiet);
  o.stop_request = StopOnSignals::flag();
  o.notice = print_notice;
  const RunResult run = run_to_folder(cfg, o);
  if (!a.quiet) print_summary(cfg, run, a.no_plots);
  if (!run.figures_ok) fmt::print(stderr, "warning: {}\n", run.figures_message);
  if (!run.report_notice.empty()) print_notice(run.report_notice);
  if (run.outcome != RunOutcome::kCompleted) {
    fmt::print(stderr,
               "cadapt: run stopped at t = {:.3f} s: {} (results up to the stop are kept)\n",
               run.metrics.stop_time, run.metrics.stop_reason);
    return kExitStopped;  // every trip of the supervisor ends here, whatever time was left
  }
  return status_after_writing(run.folder);
}

}  // namespace

Subcommand add_simulate(CLI::App& app) {
  auto a = std::make_shared<SimulateArgs>();
  auto* sim = app.add_subcommand(
      "simulate",
      "Run the closed loop on the simulated twin or a URDF arm; write log.csv, "
      "metrics.json, config.yaml and figures/ (the twin: the paper's Figures 4-15)");
  sim->add_option("config", a->config_paths,
                  "YAML configuration (default: the built-in paper experiment, as "
                  "configs/paper.yaml); several files are read in order, each key of a later "
                  "one overriding the earlier ones (e.g. CONFIG identified.yaml)")
      ->check(CLI::ExistingFile);
  sim->add_option("--out,-o", a->out,
                  "Output folder (default: a new out/<scenario>/<date-time>/, linked as "
                  "out/<scenario>/latest)");
  sim->add_option("--set,-s", a->sets,
                  "Override one configuration key, e.g. --set simulation.duration=10 "
                  "(repeatable; the value is YAML)")
      ->allow_extra_args(false);
  sim->add_flag("--force", a->force, "Replace the --out folder if it exists and is not empty");
  sim->add_flag("--no-plots", a->no_plots, "Do not render the figures");
  sim->add_flag("--quiet,-q", a->quiet, "Print nothing but warnings and errors");
  return {sim, [a] { return cmd_simulate(*a); }};
}

}  // namespace cadapt::app
