#pragma once
/// @file summary.hpp
/// The report of a comparison of runs (`cadapt compare`, docs/baselines.md): how each run ended,
/// the summary table as CSV and Markdown, the overlay figures of every controller.

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "cadapt/io/figures.hpp"
#include "cadapt/sim/metrics.hpp"

namespace cadapt {

/// How a run ended.
enum class RunOutcome {
  kCompleted,  ///< Ran to `simulation.duration`.
  kStopped,    ///< Ended early (supervisor, divergence, stop request); results up to the stop.
  kFailed,     ///< Threw before it could finish (the error says why); no results.
  kNotRun,     ///< Never started: the comparison was stopped first.
};

/// Stable snake_case name: "completed", "stopped", "failed", "not_run".
std::string_view to_string(RunOutcome outcome);

/// The outcome `metrics` report: kCompleted if `metrics.status` is "completed", else kStopped.
RunOutcome outcome_of(const Metrics& metrics);

/// One run of a comparison: one row of the table.
struct ComparedRun {
  std::string friction;    ///< Its plant.friction.model (the table it belongs to).
  std::string controller;  ///< Its controller.type (the row).
  RunOutcome outcome = RunOutcome::kNotRun;  ///< How it ended.
  Metrics metrics;                           ///< What it measured (kCompleted, kStopped).
  std::string error;                         ///< Why it failed (kFailed; empty otherwise).
  std::filesystem::path folder;  ///< Its config.yaml, log.csv, metrics.json (and figures/).
};

/// The summary table in both forms.
struct SummaryTables {
  std::string csv;       ///< summary.csv: a header, then one row per run.
  std::string markdown;  ///< summary.md: one table per friction truth, a caption above each.
};

/// The summary table of `runs`, grouped by friction truth in `frictions` order (the runs' order
/// within a group), for an arm of `joints` joints: per joint tail RMS and max error, RMS torque,
/// time to the 1 mrad band; the final parameter error; the final friction errors for the
/// controllers that estimate friction. One Markdown table per entry of `frictions`, captioned
/// with `duration` [s] and the tail window (its last third). With FigureLayout::kJoints (any arm
/// but the twin) the Markdown tables keep the tail RMS error per joint and summarise the rest
/// over the joints (worst tail max error, largest RMS torque, joints in the 1 mrad band, median
/// friction errors); summary.csv has every per-joint column whatever the layout.
SummaryTables summary_tables(const std::vector<ComparedRun>& runs,
                             const std::vector<std::string>& frictions, int joints, double duration,
                             FigureLayout layout = FigureLayout::kPaper);

/// Writes `<root>/figures/compare.gp` and renders it with gnuplot: for each friction truth and
/// joint, the tracking error and the applied torque of every run that has results (kCompleted,
/// kStopped), read from its log.csv: one figure per joint and quantity with kPaper, one grid of
/// a panel per joint per quantity with kJoints (`<friction>_errors.png`, `_torques.png`, from
/// thinned copies of the logs in figures/data/). `frictions` and the runs' names must be plain
/// names (the validated choices of the configuration): they are written into the script. Throws
/// OutputError if the script cannot be written; a missing or failing gnuplot is the result.
FiguresResult render_overlay_figures(const std::filesystem::path& root,
                                     const std::vector<ComparedRun>& runs,
                                     const std::vector<std::string>& frictions, int joints,
                                     FigureLayout layout = FigureLayout::kPaper,
                                     const std::atomic<bool>* stop_request = nullptr,
                                     const std::function<void(double)>& progress = {});

}  // namespace cadapt
