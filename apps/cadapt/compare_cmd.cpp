// `cadapt compare`: its options, the comparison (compare()), the table on the terminal and the
// exit status from how the runs ended.

#include <fmt/format.h>

#include <algorithm>
#include <memory>

#include "cadapt/experiment/compare.hpp"
#include "cli.hpp"
#include "progress.hpp"
#include "signals.hpp"

namespace cadapt::app {
namespace {

struct CompareArgs {
  CompareOptions options;
  std::string controllers, frictions;  // comma-separated
  bool no_plots = false, quiet = false;
};

// "a,b" -> {"a", "b"}; "" -> {}; UsageError for an empty item.
std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (!text.empty() && pos <= text.size()) {
    const std::size_t comma = text.find(',', pos);
    std::string item =
        text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    if (item.empty()) throw UsageError("empty item in '" + text + "'");
    out.push_back(item);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return out;
}

// Exit status of the comparison (0, 1 if a run failed, 3 if one stopped or was not run), with a
// line on stderr for each run that failed and for the first that stopped (when none failed
// before it).
int compare_status(const CompareResult& res) {
  int status = kExitOk;
  for (const auto& r : res.runs) {
    if (r.outcome == RunOutcome::kNotRun) {
      if (status == kExitOk) status = kExitStopped;
    } else if (r.outcome == RunOutcome::kFailed) {
      fmt::print(stderr, "cadapt: error: {} / {}: {}\n", r.friction, r.controller, r.error);
      status = kExitInternal;
    } else if (r.outcome == RunOutcome::kStopped && status == kExitOk) {
      fmt::print(stderr, "cadapt: warning: {} / {} stopped at t = {:.3f} s: {}\n", r.friction,
                 r.controller, r.metrics.stop_time, r.metrics.stop_reason);
      status = kExitStopped;
    }
  }
  return status;
}

int cmd_compare(CompareArgs& a) {
  CompareOptions& o = a.options;
  o.controllers = split(a.controllers);
  o.frictions = split(a.frictions);
  o.figures = !a.no_plots;
  o.notice = print_notice;
  // SIGINT/SIGTERM stop the runs in progress at their next period and skip those not started;
  // the table and figures are then made from what ran (exit status 3).
  const StopOnSignals stop_on_signals;
  o.stop_request = StopOnSignals::flag();
  if (auto bar = command_progress("compare: runs", a.quiet)) {
    o.progress = [bar](std::size_t done, std::size_t total) {
      bar(static_cast<double>(done) / static_cast<double>(total));
    };
  }
  o.figures_progress = command_progress("compare: figures", a.quiet);
  const CompareResult res = compare(o);

  int status = compare_status(res);
  if (!a.quiet) {
    fmt::print(
        "cadapt compare: scenario '{}', {} controller(s) x {} friction truth(s), {} "
        "thread(s)\n\n{}",
        res.scenario, res.controllers.size(), res.frictions.size(), res.workers,
        res.summary.markdown);
    fmt::print("results: {} (summary.csv, summary.md, runs/{})\n", res.folder.string(),
               a.no_plots ? ", figures skipped: --no-plots" : (res.figures_ok ? ", figures/" : ""));
  }
  if (!res.figures_ok) fmt::print(stderr, "warning: {}\n", res.figures_message);
  if (!res.report_notice.empty()) print_notice(res.report_notice);
  if (res.interrupted) {
    fmt::print(stderr,
               "cadapt compare: interrupted; the runs in progress stopped, {} not run "
               "(results up to the stop are kept in {})\n",
               std::count_if(res.runs.begin(), res.runs.end(),
                             [](const ComparedRun& r) { return r.outcome == RunOutcome::kNotRun; }),
               res.folder.string());
    if (status == kExitOk) status = kExitStopped;
  }
  return status;
}

}  // namespace

Subcommand add_compare(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  CompareOptions& o = a->options;
  auto* cmp = app.add_subcommand(
      "compare",
      "Run several controllers on the same scenario (in parallel) and write "
      "summary.csv, summary.md, overlay figures and each run's outputs in runs/");
  cmp->add_option("config", o.config_path, "YAML configuration (default: built-in)")
      ->check(CLI::ExistingFile);
  cmp->add_option("--controllers,-c", a->controllers,
                  "Comma-separated controller.type values (default: all, the paper's scheme "
                  "first)");
  cmp->add_option("--friction,-f", a->frictions,
                  "Comma-separated friction truth models, one table each (default: the "
                  "configuration's plant.friction.model)");
  cmp->add_option("--out,-o", o.out,
                  "Output folder (default: a new out/<scenario>-compare/<date-time>/)");
  cmp->add_option("--set,-s", o.overrides,
                  "Override one configuration key for every run "
                  "(repeatable)")
      ->allow_extra_args(false);
  cmp->add_option("--jobs,-j", o.jobs, "Worker threads (default: the number of cores)");
  cmp->add_flag("--force", o.force, "Replace the --out folder if it exists and is not empty");
  cmp->add_flag("--no-plots", a->no_plots, "Do not render the overlay figures");
  cmp->add_flag("--run-figures", o.run_figures, "Also render each run's Figures 4-15");
  cmp->add_flag("--quiet,-q", a->quiet, "Print nothing but warnings and errors");
  return {cmp, [a] { return cmd_compare(*a); }};
}

}  // namespace cadapt::app
