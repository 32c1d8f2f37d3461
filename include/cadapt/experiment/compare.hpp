#pragma once
/// @file compare.hpp
/// `cadapt compare`: every selected controller on the same scenario (same twin, trajectory and
/// friction truth), one table per friction truth model, runs in parallel (docs/baselines.md).

#include <atomic>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "cadapt/io/output_dir.hpp"
#include "cadapt/io/summary.hpp"

namespace cadapt {

/// What to compare and where the results go.
struct CompareOptions {
  std::string config_path;             ///< YAML configuration (empty: the built-in defaults).
  std::vector<std::string> overrides;  ///< key=value overrides (as --set), for every run.
  /// controller.type of each row, or `type+law`: that type with controller.adaptation `law`
  /// (e.g. composite_friction+least_squares); empty: default_compare_controllers().
  std::vector<std::string> controllers;
  std::vector<std::string> frictions;  ///< plant.friction.model of each table (empty: the
                                       ///< configuration's).
  /// Results folder (empty: a new out/<scenario.name>-compare/<date-time>/); as RunOptions::out.
  std::string out;
  bool force = false;        ///< Replace the contents of a non-empty `out`.
  bool figures = true;       ///< Render the overlay figures.
  bool run_figures = false;  ///< Also render each run's own Figures 4–15.
  int jobs = 0;              ///< Worker threads (0: the number of cores).
  /// Once true, the runs in progress stop at their next period (results kept) and those not
  /// started are skipped (kNotRun); the table and figures are made from what ran. Null: never.
  const std::atomic<bool>* stop_request = nullptr;
  NoticeFn notice;  ///< Told of staging folders of killed runs removed.
  /// Told (runs finished, runs in all) after each run, from the worker threads one call at a
  /// time (may be empty).
  std::function<void(std::size_t done, std::size_t total)> progress;
  /// Told the fraction of the overlay figures rendered while gnuplot runs (may be empty).
  std::function<void(double fraction)> figures_progress;
};

/// What a comparison produced.
struct CompareResult {
  std::string scenario;                  ///< scenario.name of the configuration.
  std::vector<std::string> controllers;  ///< The rows, duplicates removed.
  std::vector<std::string> frictions;    ///< The tables, duplicates removed.
  /// Every run, friction-major (the table's order); folder: `folder`/runs/<friction>/<controller>.
  std::vector<ComparedRun> runs;
  std::size_t workers = 0;       ///< Worker threads used.
  SummaryTables summary;         ///< As written to summary.csv and summary.md.
  std::filesystem::path folder;  ///< Where the results are.
  bool figures_ok = true;        ///< False if the overlays were asked for and not rendered.
  std::string figures_message;   ///< Why not (empty otherwise).
  /// Empty, or what report.html lacks and why (a JavaScript library not installed): one line.
  std::string report_notice;
  bool interrupted = false;  ///< `*stop_request` was set by the end.
};

/// The controllers compared by default, in table order: the paper's scheme first, then its
/// least_squares and memory adaptation laws (composite_friction+least_squares, +memory), then
/// the other types.
std::vector<std::string> default_compare_controllers();

/// Runs the comparison into `options.out`: runs/<friction>/<controller>/ for each run (as
/// run_into writes it), summary.csv, summary.md, figures/ with the overlays. Every configuration
/// is read first, so a bad name fails before anything runs. Throws ConfigError on bad input,
/// OutputFolderError if the folder cannot be used, OutputError if the results could not be
/// written (what was, is kept where the message says). A run that fails or stops is a result
/// (ComparedRun::outcome), not an exception.
CompareResult compare(const CompareOptions& options);

}  // namespace cadapt
