// `cadapt identify`: the base parameters and the friction of a log by least squares through the
// controller's swapping filter, into a results folder (docs/identification.md).

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>

#include "cadapt/experiment/html_reports.hpp"
#include "cadapt/experiment/identification.hpp"
#include "cadapt/io/output_dir.hpp"
#include "cli.hpp"
#include "signals.hpp"

namespace fs = std::filesystem;

namespace cadapt::app {
namespace {

struct IdentifyArgs {
  std::string log, config, out, validate, signals = "measured", velocity = "central";
  double velocity_cutoff = 100.0;
  std::vector<std::string> sets;
  bool asymmetric = false, feasible = false, force = false, no_plots = false, quiet = false;
  std::optional<double> settle;  // unset: 5/lambda_f
};

// CONFIG, else the config.yaml next to the log (as simulate and run write it), else the defaults.
Config identification_config(const IdentifyArgs& a) {
  if (!a.config.empty()) return load_config(a.config, a.sets);
  const fs::path beside = log_configuration(a.log);
  if (!beside.empty()) {
    print_notice(fmt::format("configuration: {} (the log's)", beside.string()));
    return load_config(beside.string(), a.sets);
  }
  print_notice("configuration: the built-in defaults (no config.yaml next to the log)");
  return load_config("", a.sets);
}

LogSignals parse_signals(const std::string& s) {
  if (s == "measured") return LogSignals::kMeasured;
  if (s == "true") return LogSignals::kTrue;
  throw UsageError(fmt::format("--signals '{}': expected measured or true", s));
}

void print_feasible(const FeasibleResult& f) {
  std::string rms, ls_eig, eig;
  for (Eigen::Index i = 0; i < f.residual_rms.size(); ++i) {
    rms += fmt::format("{}{:.4g}", i ? "  " : "", f.residual_rms[i]);
  }
  for (Eigen::Index b = 0; b < f.min_eigenvalue.size(); ++b) {
    ls_eig += fmt::format("{}{:.3g}", b ? "  " : "", f.ls_min_eigenvalue[b]);
    eig += fmt::format("{}{:.3g}", b ? "  " : "", f.min_eigenvalue[b]);
  }
  fmt::print(
      "  feasible fit: residual RMS [N m] {}  (weighted cost change {:.3g}; {} evaluations)\n", rms,
      f.chi2_increase, f.evaluations);
  fmt::print("  min eigenvalue of each body's pseudo-inertia [kg m^2]\n");
  fmt::print("    least squares: {}  ({})\n", ls_eig, f.ls_feasible ? "feasible" : "NOT feasible");
  fmt::print("    feasible fit:  {}\n", eig);
  for (const auto& v : f.ls_violations) fmt::print("    least squares infeasible: {}\n", v);
}

void print_result(const IdentificationReport& r, const fs::path& folder, const FiguresResult& f,
                  bool no_plots) {
  const IdentificationResult& x = r.result;
  fmt::print("cadapt identify: {} ({}), model {}, {} samples at {:g} s\n", r.log_file, r.signals,
             r.model, x.samples, x.sample_time);
  fmt::print("{}", estimates_table(r));
  fmt::print("  condition number {:.4g}, rank {} of {}\n", x.condition_number, x.rank,
             x.parameters.size());
  std::string rms, val;
  for (int i = 0; i < x.joints; ++i) {
    rms += fmt::format("{}{:.4g}", i ? "  " : "", x.residual_rms[i]);
    if (r.validation) val += fmt::format("{}{:.4g}", i ? "  " : "", r.validation->rms[i]);
  }
  fmt::print("  residual RMS [N m]    {}\n", rms);
  if (r.feasible) print_feasible(*r.feasible);
  if (r.validation) fmt::print("  validation RMS [N m]  {}   ({})\n", val, r.validation_file);
  fmt::print("  results: {}{}\n", folder.string(),
             no_plots ? " (figures skipped: --no-plots)" : (f.ok ? " (with figures/)" : ""));
}

int cmd_identify(const IdentifyArgs& a) {
  // Ctrl-C ends the identification (StopRequested: nothing written, exit 3) or, once the
  // files are being written, the figures (results kept, exit 3).
  const StopOnSignals stop_on_signals;
  IdentifySettings settings;
  settings.stop_request = StopOnSignals::flag();
  settings.signals = parse_signals(a.signals);
  if (a.velocity != "central" && a.velocity != "log") {
    throw UsageError(fmt::format("--velocity '{}': expected central or log", a.velocity));
  }
  if (!(a.velocity_cutoff >= 0.0) || !std::isfinite(a.velocity_cutoff)) {
    throw UsageError(
        fmt::format("--velocity-cutoff {}: expected a finite number >= 0 [Hz]", a.velocity_cutoff));
  }
  settings.central_velocity = a.velocity == "central";
  settings.velocity_cutoff = a.velocity_cutoff;
  settings.asymmetric = a.asymmetric;
  settings.feasible = a.feasible;
  if (a.settle && (!(*a.settle >= 0.0) || !std::isfinite(*a.settle))) {
    throw UsageError(fmt::format(
        "--settle {}: expected a finite time >= 0 [s] (at most the log's duration)", *a.settle));
  }
  settings.settle = a.settle.value_or(-1.0);
  const Config cfg = identification_config(a);
  const Robot robot = make_robot(cfg);
  const LogData log = identification_log(a.log, *robot.controller, settings);
  std::optional<LogData> second;
  if (!a.validate.empty()) second = identification_log(a.validate, *robot.controller, settings);
  const IdentificationReport r = identify_configured(
      cfg, robot, log, a.log, second ? &*second : nullptr, a.validate, settings);
  // Everything read and computed: only now is a folder made (bad input writes nothing).
  OutputDir dir(a.out, "identify", a.force, print_notice);
  std::string report_notice;
  const FiguresResult f = dir.writing([&] {
    const FiguresResult figures = write_identification(dir.staging(), r, !a.no_plots);
    report_notice = write_identification_report(dir.staging(), r).notice;
    return figures;
  });
  dir.commit();
  if (!report_notice.empty()) print_notice(report_notice);
  for (const auto& w : r.result.warnings) fmt::print(stderr, "warning: {}\n", w);
  if (!a.quiet) print_result(r, dir.final_path(), f, a.no_plots);
  if (!f.ok) fmt::print(stderr, "warning: {}\n", f.message);
  return status_after_writing(dir.final_path());
}

}  // namespace

Subcommand add_identify(CLI::App& app) {
  auto a = std::make_shared<IdentifyArgs>();
  auto* c = app.add_subcommand(
      "identify",
      "Identify the base parameters and the friction from a log by least squares "
      "through the controller's swapping filter; write identified.json, "
      "identified.yaml (initial estimates for a run), report.md and figures/");
  c->add_option("log", a->log,
                "CSV log with columns t, q1.., dq1.., tau1.. (a log.csv of "
                "simulate or run)")
      ->required();
  c->add_option("config", a->config,
                "YAML configuration: the robot and the filter (default: the config.yaml next to "
                "the log, else the built-in one)");
  c->add_option("--out,-o", a->out,
                "Output folder (default: a new out/identify/<date-time>/, linked as "
                "out/identify/latest)");
  c->add_option("--validate", a->validate,
                "A second log: predict its filtered torque with the identified values and report "
                "the RMS error per joint");
  c->add_option("--signals", a->signals,
                "measured: qm/dqm when the log has them, else q/dq (default); true: q/dq (a "
                "simulation's true state)");
  c->add_option("--velocity", a->velocity,
                "central: the positions' central difference, low-passed forward and backward "
                "(zero phase; the default); log: the log's velocity columns");
  c->add_option("--velocity-cutoff", a->velocity_cutoff,
                "Cut-off of the zero-phase low-pass of --velocity central [Hz] (0: none; "
                "default 100)");
  c->add_option("--settle", a->settle,
                "Seconds at the start that run the filter but are not fitted: a finite time >= 0, "
                "shorter than the log (default 5/lambda_f)");
  c->add_flag("--asymmetric", a->asymmetric,
              "Separate Coulomb levels for positive and negative velocity (fc_pos, fc_neg)");
  c->add_flag("--feasible", a->feasible,
              "Also fit physically consistent values (realizable bodies, friction >= 0; NLopt) "
              "and write them to identified.yaml");
  c->add_option("--set,-s", a->sets, "Override one configuration key (repeatable)")
      ->allow_extra_args(false);
  c->add_flag("--force", a->force, "Replace the --out folder if it exists and is not empty");
  c->add_flag("--no-plots", a->no_plots, "Do not render the figures");
  c->add_flag("--quiet,-q", a->quiet, "Print nothing but warnings and errors");
  return {c, [a] { return cmd_identify(*a); }};
}

}  // namespace cadapt::app
