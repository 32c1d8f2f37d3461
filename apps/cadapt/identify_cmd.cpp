// `cadapt identify`: the base parameters and the friction of a log by least squares through the
// controller's swapping filter, into a results folder (docs/identification.md).

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>

#include "cadapt/experiment/html_reports.hpp"
#include "cadapt/experiment/identification.hpp"
#include "cadapt/ident/urdf_out.hpp"
#include "cadapt/io/output_dir.hpp"
#include "cadapt/model/urdf.hpp"
#include "cli.hpp"
#include "progress.hpp"
#include "signals.hpp"

namespace fs = std::filesystem;

namespace cadapt::app {
namespace {

struct IdentifyArgs {
  std::string log, config, out, validate, signals = "measured", velocity = "central";
  double velocity_cutoff = 100.0, holdout = 0.0;
  std::string lowpass = "auto", columns, urdf_out;
  int max_fill = 4;
  bool lowpass_torque = false, torque_offsets = false;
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
      "  feasible fit: residual RMS [N m] {}  (weighted cost change {:.3g}; Ipopt: {}, {} "
      "iterations)\n",
      rms, f.chi2_increase, f.stop_reason, f.iterations);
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
  if (r.validation) {
    std::string tau;
    for (int i = 0; i < x.joints; ++i) {
      tau += fmt::format("{}{:.4g}", i ? "  " : "", r.validation->torque_rms[i]);
    }
    fmt::print("  validation RMS [N m]  {}   ({})\n", val, r.validation_file);
    fmt::print("  validation RMS of the torque itself (not filtered) [N m]  {}\n", tau);
  }
  fmt::print("  results: {}{}\n", folder.string(),
             no_plots ? " (figures skipped: --no-plots)" : (f.ok ? " (with figures/)" : ""));
}

// How the log was read: its time base and the velocity's low-pass (stderr, as notices).
void print_log_notes(const LogData& log) {
  const TimeBase& tb = log.time_base;
  if (!tb.regular) {
    print_notice(fmt::format(
        "{}: {} rows on a {:.6g} s grid{} (stamps: median spacing {:.6g} s, jitter {:.3g} s RMS, "
        "{:.3g} s at most; {} of the rows placed by dq/dt): {} stale rows dropped; stale "
        "groups repaired: q {}, dq {}, tau {}; {} missing samples interpolated (gaps of up to "
        "{}), {} longer gaps split the log into {} segments (longest stamp spacing {:.4g} s)",
        log.source, tb.rows, tb.period,
        tb.snapped ? fmt::format(" (the control period; the stamps give {:.7g} s)", tb.stamp_period)
                   : std::string(),
        tb.stamp_median, tb.jitter_rms, tb.jitter_max, tb.slots_from_motion, tb.stale_rows,
        tb.stale_q, tb.stale_dq, tb.stale_tau, tb.filled, tb.max_fill, tb.gaps, tb.gaps + 1,
        tb.longest_gap));
  }
  print_notice(fmt::format("{}: velocity low-pass {}", log.source, log.lowpass.rule));
}

int cmd_identify(const IdentifyArgs& a) {
  // Ctrl-C ends the identification (StopRequested: nothing written, exit 3) or, once the
  // files are being written, the figures (results kept, exit 3).
  const StopOnSignals stop_on_signals;
  IdentifySettings settings;
  settings.stop_request = StopOnSignals::flag();
  // The feasible fit's progress, its clock started at the fit's first iteration (not with the
  // command: the least squares before it is no part of its time left).
  settings.feasible_progress = [quiet = a.quiet,
                                bar = std::make_shared<std::function<void(double)>>()](double f) {
    if (!*bar) *bar = command_progress("identify: feasible fit", quiet);
    if (*bar) (*bar)(f);
  };
  settings.signals = parse_signals(a.signals);
  if (a.velocity != "central" && a.velocity != "log") {
    throw UsageError(fmt::format("--velocity '{}': expected central or log", a.velocity));
  }
  if (!(a.velocity_cutoff >= 0.0) || !std::isfinite(a.velocity_cutoff)) {
    throw UsageError(
        fmt::format("--velocity-cutoff {}: expected a finite number >= 0 [Hz]", a.velocity_cutoff));
  }
  settings.central_velocity = a.velocity == "central";
  if (a.lowpass == "auto") {
    settings.lowpass = -1.0;
  } else if (a.lowpass == "none") {
    settings.lowpass = 0.0;
  } else {
    std::size_t used = 0;
    double hz = -1.0;
    try {
      hz = std::stod(a.lowpass, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != a.lowpass.size() || !(hz > 0.0) || !std::isfinite(hz)) {
      throw UsageError(
          fmt::format("--lowpass '{}': expected auto, none or a cutoff > 0 [Hz]", a.lowpass));
    }
    settings.lowpass = hz;
  }
  settings.lowpass_torque = a.lowpass_torque;
  settings.torque_offsets = a.torque_offsets;
  if (!(a.holdout >= 0.0 && a.holdout < 1.0)) {
    throw UsageError(fmt::format("--holdout {}: expected a fraction in [0, 1)", a.holdout));
  }
  if (a.holdout > 0.0 && !a.validate.empty()) {
    throw UsageError("--holdout and --validate: give one of them");
  }
  settings.holdout = a.holdout;
  if (a.max_fill < 0 || a.max_fill > 1000) {
    throw UsageError(fmt::format("--max-fill {}: expected 0 to 1000 samples", a.max_fill));
  }
  settings.grid.max_fill = a.max_fill;
  if (!a.columns.empty()) {
    try {
      settings.columns = parse_column_map(a.columns);
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
  }
  settings.velocity_cutoff = a.velocity_cutoff;
  settings.asymmetric = a.asymmetric;
  settings.feasible = a.feasible;
  if (a.settle && (!(*a.settle >= 0.0) || !std::isfinite(*a.settle))) {
    throw UsageError(fmt::format(
        "--settle {}: expected a finite time >= 0 [s] (at most the log's duration)", *a.settle));
  }
  settings.settle = a.settle.value_or(-1.0);
  const Config cfg = identification_config(a);
  if (!a.urdf_out.empty()) {
    check_urdf_out(a.urdf_out, cfg.robot.model == Config::Robot::Model::kUrdf, cfg.robot.urdf);
  }
  settings.feasible = a.feasible || !a.urdf_out.empty();
  const Robot robot = make_robot(cfg);
  const double lambda_f = cfg.controller.gains.lambda_f;
  settings.control_period = cfg.simulation.sample_time;
  const LogData log = identification_log(a.log, *robot.controller, settings, lambda_f);
  std::optional<LogData> second;
  if (!a.validate.empty()) {
    second = identification_log(a.validate, *robot.controller, validation_settings(settings, log),
                                lambda_f);
  }

  const IdentificationReport r = identify_configured(
      cfg, robot, log, a.log, second ? &*second : nullptr, a.validate, settings);
  // The identified URDF, made before anything is written (a URDF the chain's names are not in:
  // exit 2, nothing written).
  const std::string urdf_text = a.urdf_out.empty()
                                    ? std::string()
                                    : identified_urdf(read_urdf_file(cfg.robot.urdf),
                                                      standard_map(*robot.truth), *r.feasible);
  // Said once everything was read and computed (bad input: the error alone on stderr).
  if (!a.quiet) {
    print_log_notes(log);
    if (second) print_log_notes(*second);
  }
  // Everything read and computed: only now is a folder made (bad input writes nothing).
  OutputDir dir(a.out, "identify", a.force, print_notice);
  std::string report_notice;
  const FiguresResult f = dir.writing([&] {
    const FiguresResult figures = write_identification(
        dir.staging(), r, !a.no_plots, kFitCsvRows, command_progress("rendering figures", a.quiet));
    report_notice = write_identification_report(dir.staging(), r).notice;
    return figures;
  });
  dir.commit();
  if (!a.urdf_out.empty()) write_file_atomically(a.urdf_out, urdf_text);
  if (!report_notice.empty()) print_notice(report_notice);
  if (!a.quiet) print_result(r, dir.final_path(), f, a.no_plots);
  std::fflush(stdout);  // the table first, also when both streams go to one terminal
  // After the table: the poorly excited unknowns in one line (report.md lists each with its
  // value and std), every other warning in full.
  std::vector<std::string> poorly;
  for (std::size_t j = 0; j < r.result.parameters.size(); ++j) {
    const ParameterEstimate& p = r.result.parameters[j];
    if (r.result.warnings.empty()) break;
    for (const auto& w : r.result.warnings) {
      if (w.rfind("poorly excited: " + p.name + " = ", 0) == 0) {
        poorly.push_back(parameter_label(r.result, j));
        break;
      }
    }
  }
  for (const auto& w : r.result.warnings) {
    if (w.rfind("poorly excited: ", 0) != 0) fmt::print(stderr, "warning: {}\n", w);
  }
  if (!poorly.empty()) {
    std::string list;
    for (std::size_t i = 0; i < poorly.size(); ++i) list += (i ? ", " : "") + poorly[i];
    fmt::print(stderr,
               "warning: {} of {} unknowns poorly excited by this log (relative std above {:g} %): "
               "{} (each with its value and std in {})\n",
               poorly.size(), r.result.parameters.size(), 100.0 * r.options.poorly_excited, list,
               (dir.final_path() / "report.md").string());
  }
  if (!f.ok) fmt::print(stderr, "warning: {}\n", f.message);
  const int status = status_after_writing(dir.final_path());
  // A feasible fit that did not converge (its budget, …) is written, said, and exit status 3.
  if (status == 0 && r.feasible && !r.feasible->converged) return 3;
  return status;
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
  c->add_option("--lowpass", a->lowpass,
                "Zero-phase low-pass of the velocity (measured or differentiated): auto (the "
                "cutoff from the log's spectrum; the default), none, or a cutoff [Hz]");
  c->add_flag("--torque-offsets", a->torque_offsets,
              "Fit a constant torque offset per joint (a torque sensor's bias) as n more unknowns");
  c->add_flag("--lowpass-torque", a->lowpass_torque,
              "Low-pass the torques with the same filter as the velocity");
  c->add_option("--holdout", a->holdout,
                "Fit the log's first (1 - F) in time and predict the rest (a fraction in [0, 1); "
                "instead of --validate)");
  c->add_option("--columns", a->columns,
                "The log's column names and units: comma-separated t=NAME, q=PATTERN, dq=PATTERN, "
                "tau=PATTERN ({i}: joint 1, 2, ..; {i0}: 0, 1, ..), q_scale=, dq_scale=, "
                "tau_scale=, t_scale= (a number or deg)");
  c->add_option("--max-fill", a->max_fill,
                "Irregular logs: gaps of up to this many missing samples are interpolated, longer "
                "ones split the log (default 4)");
  c->add_option("--settle", a->settle,
                "Seconds at the start that run the filter but are not fitted: a finite time >= 0, "
                "shorter than the log (default 5/lambda_f)");
  c->add_flag("--asymmetric", a->asymmetric,
              "Separate Coulomb levels for positive and negative velocity (fc_pos, fc_neg)");
  c->add_flag("--feasible", a->feasible,
              "Also fit physically consistent values (realizable bodies, friction >= 0; Ipopt) "
              "and write them to identified.yaml");
  c->add_option("--urdf-out", a->urdf_out,
                "Write the configured URDF with the feasible fit's inertials and friction to "
                "this file (implies --feasible; a URDF arm only; not the input URDF)");
  c->add_option("--set,-s", a->sets, "Override one configuration key (repeatable)")
      ->allow_extra_args(false);
  c->add_flag("--force", a->force, "Replace the --out folder if it exists and is not empty");
  c->add_flag("--no-plots", a->no_plots, "Do not render the figures");
  c->add_flag("--quiet,-q", a->quiet, "Print nothing but warnings and errors");
  return {c, [a] { return cmd_identify(*a); }};
}

}  // namespace cadapt::app
