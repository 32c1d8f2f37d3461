#pragma once
/// @file figures.hpp
/// A run's figures, rendered by gnuplot from its log.csv: the paper's Figures 4–15 for the twin,
/// small multiples (one panel per joint) for any other arm (docs/figures/README.md).

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>

#include "cadapt/sim/metrics.hpp"

namespace cadapt {

/// What became of rendering figures: they are optional, so a missing or failing gnuplot is a
/// result (with what to do about it), not an exception; a figure gnuplot did not finish
/// although it reported success is a failed write (OutputError, see run_gnuplot).
struct FiguresResult {
  bool ok = true;       ///< False if gnuplot is missing or failed (also: was interrupted).
  std::string message;  ///< Why, and how to render them later (empty if ok).
};

/// Which figures a run gets.
enum class FigureLayout {
  kPaper,   ///< Figures 4–15 of the paper, one quantity per figure (the 2-DOF twin).
  kJoints,  ///< Any arm: positions, errors, torques and friction estimates as a grid of one
            ///< panel per joint, the relative error of every parameter in one figure.
};

/// Writes `<dir>/figures/figures.gp` (a gnuplot script reading `<dir>/log.csv`) and runs gnuplot
/// on it, producing PNG and SVG files of the figures of `layout` (and the persistent-excitation
/// report when `metrics.pe_min_eig` is finite). kJoints first writes thinned copies of the log's
/// series into `<dir>/figures/data/` (the script reads those). When gnuplot is missing or fails
/// the script is still written, so that the figures can be made later. Throws OutputError if the
/// script (or data) cannot be written, if gnuplot left a figure missing or cut short without
/// an error (run_gnuplot) or, with kJoints, the log cannot be read.
/// A stop asked for through `stop_request` while gnuplot runs ends it (run_gnuplot).
FiguresResult render_run_figures(const std::filesystem::path& dir, const Metrics& metrics,
                                 FigureLayout layout = FigureLayout::kPaper,
                                 const std::atomic<bool>* stop_request = nullptr,
                                 const std::function<void(double)>& progress = {});

/// Runs `gnuplot <script>` in `fig_dir` (no shell: any folder name works), then checks every
/// file the script's `set output '<name>'` lines ask for: present, not empty, and complete (a
/// PNG ends with its IEND chunk, an SVG with </svg>). If gnuplot is missing or fails (a script
/// error, a signal such as Ctrl-C), says so and names the figures missing; its output is then
/// left in `fig_dir`/gnuplot.log. If gnuplot ended without an error but a figure is missing or
/// cut short (gnuplot exits 0 when its writes fail, e.g. on a full disk), throws OutputError
/// naming them. If `*stop_request` becomes true while gnuplot runs, gnuplot is ended (SIGTERM,
/// run_program) and the figures it did not make are named as for a failing gnuplot.
/// `progress`, when not empty, is told the fraction of the figures done while gnuplot runs.
FiguresResult run_gnuplot(const std::filesystem::path& fig_dir, const std::string& script,
                          const std::atomic<bool>* stop_request = nullptr,
                          const std::function<void(double)>& progress = {});

}  // namespace cadapt
