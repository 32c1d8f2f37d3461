#pragma once
/// @file run_folder.hpp
/// One simulation written into a results folder, as `cadapt simulate` does it: config.yaml,
/// log.csv, metrics.json and figures/ (docs/cli.md, "What a run writes").

#include <atomic>
#include <filesystem>
#include <string>

#include "cadapt/config/config.hpp"
#include "cadapt/io/output_dir.hpp"
#include "cadapt/io/summary.hpp"
#include "cadapt/sim/closed_loop.hpp"

namespace cadapt {

/// Whether a run's outputs take the paper's layout — Figures 4–15 and the two-column terminal
/// summary — rather than the layout for any arm (one panel and one row per joint, the
/// parameters summarised; docs/figures/README.md): true for `robot.model: two_link`.
bool uses_paper_layout(const Config& config);

/// Where a run goes and how.
struct RunOptions {
  /// Results folder. Empty: a new out/<scenario.name>/<date-time>/ (relative to the working
  /// folder) with a `latest` link beside it; otherwise a missing or an empty folder, or a
  /// non-empty one with `force` (its contents are replaced).
  std::string out;
  bool force = false;           ///< Replace the contents of a non-empty `out`.
  bool figures = true;          ///< Render figures/ with gnuplot (the paper's Figures 4–15).
  ProgressFn progress;          ///< Told the fraction of the run done, now and then (may be empty).
  ProgressFn figures_progress;  ///< Told the fraction of the figures rendered (may be empty).
  /// The run stops at its next period, keeping its results (status "stopped"), once this is
  /// true (e.g. set from a signal handler); null: never.
  const std::atomic<bool>* stop_request = nullptr;
  NoticeFn notice;  ///< Told of staging folders of killed runs removed (may be empty).
};

/// What a run produced.
struct RunResult {
  RunOutcome outcome = RunOutcome::kCompleted;  ///< kCompleted or kStopped (metrics.status).
  Metrics metrics;               ///< The run's metrics (also written as metrics.json).
  std::filesystem::path folder;  ///< Where the results are.
  bool figures_ok = true;        ///< False if the figures were asked for and not rendered.
  std::string figures_message;   ///< Why not, and how to render them later (empty otherwise).
  /// Empty, or what report.html lacks and why (e.g. libjs-dygraphs not installed): one line.
  std::string report_notice;
};

/// Runs `config` and writes `dir`/config.yaml, log.csv, metrics.json, report.html and, with
/// `figures`, figures/. `dir` must exist; nothing makes it atomic (run_to_folder does). The run
/// ends early (results kept) when `*stop_request` becomes true. Throws ConfigError /
/// std::invalid_argument on bad settings, and OutputError if a file could not be written (after
/// writing what it could: metrics.json even when log.csv failed).
/// `figures_progress` is told the fraction of the figures rendered while gnuplot runs.
RunResult run_into(const Config& config, const std::filesystem::path& dir, bool figures,
                   const ProgressFn& progress = {}, const std::atomic<bool>* stop_request = nullptr,
                   const ProgressFn& figures_progress = {});

/// The same on a scenario already built from `config` (build_scenario; a front end may have
/// replaced its trajectory, as Python's simulate(trajectory=...) does), the log also going to
/// `also_log` when it is not null (Python keeps the log in memory): every front end writes its
/// folder through this one function, figures in the layout the robot calls for included.
RunResult run_into(const Config& config, Scenario& scenario, const std::filesystem::path& dir,
                   bool figures, LogSink* also_log, const ProgressFn& progress = {},
                   const std::atomic<bool>* stop_request = nullptr,
                   const ProgressFn& figures_progress = {});

/// `cadapt simulate`: runs `config` into the results folder `options.out` (OutputDir: written
/// under a hidden name, moved into place at the end, never overwriting results but with
/// `force`). Throws OutputFolderError before the run if the folder cannot be used, ConfigError /
/// std::invalid_argument on bad settings, OutputError if the results could not be written (what
/// was written is kept; the message says where). A stopped run is a result (kStopped), not an
/// exception.
RunResult run_to_folder(const Config& config, const RunOptions& options = {});

}  // namespace cadapt
