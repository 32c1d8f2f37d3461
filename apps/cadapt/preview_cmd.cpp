// `cadapt preview`: a configuration's desired motion in a results folder's report.html (3-D
// replay, positions, velocities and accelerations against the limits), without running a
// controller: see a motion before running it on the robot (docs/report.md).

#include <fmt/format.h>

#include <cmath>
#include <memory>

#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "cadapt/experiment/html_reports.hpp"
#include "cadapt/io/checked_write.hpp"
#include "cadapt/io/output_dir.hpp"
#include "cli.hpp"
#include "signals.hpp"

namespace cadapt::app {
namespace {

struct PreviewArgs {
  std::vector<std::string> config_paths;
  std::string out;
  std::vector<std::string> sets;
  double sample_time = 0.01;
  bool force = false, quiet = false;
};

int cmd_preview(const PreviewArgs& a) {
  if (!(a.sample_time > 0.0) || !std::isfinite(a.sample_time)) {
    throw UsageError(
        fmt::format("--sample-time {}: expected a finite time > 0 [s]", a.sample_time));
  }
  const Config cfg = load_config(a.config_paths, a.sets);
  // The samples are held in memory for the page: bounded before anything is sized by them.
  if (cfg.simulation.duration / a.sample_time > 1e6) {
    throw UsageError(fmt::format(
        "--sample-time {}: {} s of motion would be more than 10^6 samples; at least {:g} s",
        a.sample_time, cfg.simulation.duration, cfg.simulation.duration / 1e6));
  }
  for (const std::string& w : robot_warnings(cfg)) fmt::print(stderr, "warning: {}\n", w);
  OutputDir dir(a.out, cfg.scenario.name + "-preview", a.force, print_notice);
  const HtmlReportResult r = dir.writing([&] {
    write_text_file(dir.staging() / "config.yaml", to_yaml(cfg));
    return write_preview_report(cfg, dir.staging(), a.sample_time);
  });
  dir.commit();
  if (!r.notice.empty()) print_notice(r.notice);
  if (!a.quiet) {
    fmt::print("cadapt preview: scenario '{}', {:g} s of desired motion (no controller run)\n",
               cfg.scenario.name, cfg.simulation.duration);
    fmt::print("  results: {} (open report.html in a browser)\n", dir.final_path().string());
  }
  return status_after_writing(dir.final_path());
}

}  // namespace

Subcommand add_preview(CLI::App& app) {
  auto a = std::make_shared<PreviewArgs>();
  auto* c = app.add_subcommand(
      "preview",
      "Draw a configuration's desired motion in 3-D and against the joint limits, without "
      "running a controller; write report.html and config.yaml");
  c->add_option("config", a->config_paths,
                "YAML configuration(s), read in order as simulate reads them (default: built-in)")
      ->check(CLI::ExistingFile);
  c->add_option("--out,-o", a->out,
                "Output folder (default: a new out/<scenario>-preview/<date-time>/)");
  c->add_option("--set,-s", a->sets, "Override one configuration key (repeatable)")
      ->allow_extra_args(false);
  c->add_option("--sample-time", a->sample_time, "Spacing of the samples drawn [s] (default 0.01)");
  c->add_flag("--force", a->force, "Replace the --out folder if it exists and is not empty");
  c->add_flag("--quiet,-q", a->quiet, "Print nothing but warnings and errors");
  return {c, [a] { return cmd_preview(*a); }};
}

}  // namespace cadapt::app
