#pragma once
/// @file sweep.hpp
/// `cadapt sweep` (docs/sweep.md): a study of many runs of one configuration — the Cartesian
/// product of grids over configuration keys, random draws of others, seeds and controllers —
/// each point an ordinary run of `cadapt simulate`'s pipeline, one row of sweep.csv.
///
/// The study is a SweepDefinition (sweep.json holds it); a point is an index into it, its
/// configuration `load_config(config_paths, overrides + point_overrides(index))`, exactly what
/// `cadapt simulate CONFIG --set …` reads. run_sweep runs the points on local worker threads;
/// run_sweep_point runs one (what a Dask task calls, python/cadapt/_sweep.py).

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "cadapt/io/figures.hpp"
#include "cadapt/io/html_report.hpp"
#include "cadapt/io/output_dir.hpp"

namespace cadapt {

/// One grid: `key` takes each of `values` (YAML values, as after `--set key=`).
struct SweepGrid {
  std::string key;
  std::vector<std::string> values;
};

/// One random key: `samples` draws of `distribution` (uniform(a, b), normal(a = mean, b =
/// standard deviation), log_uniform(a, b), a > 0), every random key drawn once per sample.
struct SweepRandom {
  std::string key;
  std::string distribution;  ///< uniform | normal | log_uniform.
  double a = 0.0, b = 0.0;
};

/// A study: what `cadapt sweep` was asked, and the draws made for it (so that a resumed or a
/// distributed study runs exactly the same points whatever the machine's random library).
struct SweepDefinition {
  std::vector<std::string> config_paths;  ///< Absolute; empty: the built-in configuration.
  std::vector<std::string> overrides;     ///< --set key=value, for every point.
  std::vector<SweepGrid> grids;
  std::vector<SweepRandom> randoms;
  int samples = 0;                ///< Draws of the random keys (0 when there are none).
  std::uint64_t random_seed = 1;  ///< Seed of the draws.
  /// draws[s][r]: sample s of randoms[r], in shortest round-trip form.
  std::vector<std::vector<std::string>> draws;
  int seeds = 0;         ///< Values 1 … seeds of `seed_key` (0: the key is not swept).
  std::string seed_key;  ///< The configuration key the seed sets.
  /// controller.type of each point, or `type+law` (as compare's rows); empty: the
  /// configuration's controller, no controller column swept.
  std::vector<std::string> controllers;
  bool keep_runs = false;  ///< Each point's run folder kept in runs/<point>/.
  bool force = false;      ///< Asked with --force (more than kSweepMaxPoints): a resume keeps it.
  /// The study's configuration (config_paths, then overrides) as `cadapt config` writes it
  /// (to_yaml), recorded by prepare_sweep; a resume whose files now say something else is
  /// refused. Empty: not recorded yet (or a sweep.json from before it was).
  std::string config_text;
};

/// The file of a study's folder that run_sweep (and Python's Dask path) holds an exclusive flock
/// on while it writes there: a second process on the same study is refused.
constexpr const char* kSweepLockName = ".sweep.lock";

/// The bound on a study's points without `force` (kSweepMaxPoints).
constexpr std::size_t kSweepMaxPoints = 1000000;

/// "KEY=LIST" (`--grid`): LIST is a comma-separated list of YAML values; commas inside [ ] or
/// quotes belong to the value (`--grid plant.initial_q=[0,0],[0.1,0]`). Throws ConfigError
/// naming the key for an empty list or item.
SweepGrid parse_sweep_grid(const std::string& text);
/// "KEY=DIST(a,b)" (`--random`): uniform(a,b) with a < b, normal(mean,stddev) with stddev > 0,
/// log_uniform(a,b) with 0 < a < b, finite numbers. Throws ConfigError naming the key.
SweepRandom parse_sweep_random(const std::string& text);

/// Completes and checks a definition: draws the samples (random_seed; a portable generator and
/// transforms), checks the counts (samples ≥ 1 with random keys, seeds ≥ 0, a key swept
/// twice), the number of points against kSweepMaxPoints unless `force` (or def.force, which
/// records it), and builds every point's run (load_config and build_scenario: an unknown key, a
/// bad value or a combination the run refuses is a ConfigError naming the point's overrides) —
/// before anything runs. Draws already made (a definition read back from sweep.json) are kept.
/// The configuration the points start from (config_paths, then overrides) is recorded in
/// def.config_text, or compared with it if set: a ConfigError (key "sweep.json") if the files
/// now give another. With `every_point` false only the definition itself is checked (counts,
/// draws, bound), not the configurations: what a worker running one point of a checked study
/// needs. Throws ConfigError.
void prepare_sweep(SweepDefinition& def, bool force, const std::atomic<bool>* stop = nullptr,
                   bool every_point = true);

/// Number of points: the product of the grid sizes, samples, seeds and controllers (each at
/// least 1).
std::size_t sweep_points(const SweepDefinition& def);
/// The overrides of point `index` (after def.overrides): grid keys (first grid slowest), the
/// sample's random keys, the seed, the controller (fastest).
std::vector<std::string> point_overrides(const SweepDefinition& def, std::size_t index);

/// sweep.json: the definition.
std::string sweep_json(const SweepDefinition& def);
/// The definition sweep.json holds, as written: parse_sweep_json alone does not check it (use
/// read_sweep_json). Throws ConfigError (key "sweep.json") if it is malformed.
SweepDefinition parse_sweep_json(const std::string& text);
/// parse_sweep_json, then prepare_sweep(def, def.force, stop, every_point) (its draws kept):
/// the definition of a resumed or distributed study checked as a new one is. Throws
/// ConfigError.
SweepDefinition read_sweep_json(const std::string& text, bool every_point = true,
                                const std::atomic<bool>* stop = nullptr);

/// sweep.csv's header line (no newline): point, the swept keys, sample, seed, controller,
/// status, stop_reason, stop_time, wall_time, then the metrics (per joint j = 1 … n:
/// rms_error_tail_j, max_abs_error_tail_j, rms_error_j, max_abs_error_j, rms_tau_j,
/// max_abs_tau_j, settle_time_j, saturation_time_j; then theta_error_norm_final,
/// theta_rel_error_final, theta_learn_time_10pct, theta_learn_time_5pct, pe_min_eig,
/// safety_reason, safety_joint, safety_time). `joints` is n.
std::string sweep_csv_header(const SweepDefinition& def, int joints);
/// A new study's default folder: out/<scenario.name>-sweep/<YYYYmmdd-HHMMSS> (local time), with
/// -2, -3, … appended while that exists (`cadapt sweep` and `python3 -m cadapt sweep` alike).
std::filesystem::path default_sweep_folder(const SweepDefinition& def);
/// The number of joints of the study's arm.
int sweep_joints(const SweepDefinition& def);

/// Runs point `index` (its configuration as prepare_sweep loaded it) and returns its row of
/// sweep.csv (no newline). With `run_dir` not empty, the run is written there as run_into does
/// (config.yaml, log.csv, metrics.json, report.html; no figures); otherwise nothing is written.
/// A run that stops (supervisor, divergence) is a row with its status; one that throws is a row
/// with status "failed" and the message as stop_reason. `interrupted` (may be null) is set
/// true when the run was ended by `stop` (its row is then not a result).
std::string run_sweep_point(const SweepDefinition& def, std::size_t index,
                            const std::filesystem::path& run_dir = {},
                            const std::atomic<bool>* stop = nullptr, bool* interrupted = nullptr);

/// How run_sweep runs a study.
struct SweepOptions {
  SweepDefinition definition;  ///< Prepared (prepare_sweep), or read back with `resume`.
  std::filesystem::path out;   ///< The study's folder (empty: out/<scenario>-sweep/<date-time>).
  bool resume = false;         ///< `out` holds a study stopped before its end: run what is missing.
  int workers = 0;      ///< Worker threads, one point each at a time (0: the number of cores).
  bool figures = true;  ///< Render the summary figures at the end.
  /// Once true, the points in progress are abandoned (not written: a resume runs them again)
  /// and no other starts. Null: never.
  const std::atomic<bool>* stop_request = nullptr;
  /// Told (points finished, points in all, points found finished by a resume) after each
  /// point, one call at a time.
  std::function<void(std::size_t done, std::size_t total, std::size_t already)> progress;
};

/// What run_sweep did.
struct SweepResult {
  std::filesystem::path folder;
  std::size_t points = 0;       ///< In the study.
  std::size_t already = 0;      ///< Found finished in sweep.csv (resume).
  std::size_t ran = 0;          ///< Run now.
  std::size_t stopped = 0;      ///< Rows whose status cell is not "completed".
  std::size_t workers = 0;      ///< Threads used.
  bool interrupted = false;     ///< Stopped before every point was run.
  bool figures_ok = true;       ///< False if figures were asked for and not rendered.
  std::string figures_message;  ///< Why not.
  /// Empty, or what report.html lacks or why it was not written: one line.
  std::string report_notice;
};

/// Runs a study into `options.out`: sweep.json first, then a row of sweep.csv as each point
/// finishes (appended, flushed), at the end sweep.csv sorted by point and the summary figures.
/// A new study refuses a non-empty folder (OutputFolderError); `resume` reads sweep.json and
/// sweep.csv there (a torn last line dropped) and runs only the points without a row. The
/// folder is locked (kSweepLockName) for the run: a second process on it is an
/// OutputFolderError. Throws OutputError if a row cannot be written (no row is written after).
SweepResult run_sweep(const SweepOptions& options);

/// The rows of a sweep.csv `text` whose header is `header`, by point: `rows[i]` is point i's
/// line or empty. A line cut short (no newline) is dropped; a row of a point outside the study,
/// a point twice, or a row whose cells are not the header's in number is a ConfigError (key
/// "sweep.csv").
std::vector<std::string> sweep_rows(const std::string& text, const std::string& header,
                                    std::size_t points);

/// Writes `folder`/sweep.csv from `rows` (every point's row, point order): written beside and
/// renamed over the streamed file.
void write_sorted_sweep_csv(const std::filesystem::path& folder, const std::string& header,
                            const std::vector<std::string>& rows);

/// The summary figures of a finished study in `folder` (figures/: a heatmap of the first
/// metric over the first two grid keys, box plots over the seeds per controller, the metric
/// against the first grid key), rendered with gnuplot.
FiguresResult render_sweep_figures(const std::filesystem::path& folder, const SweepDefinition& def,
                                   int joints);

/// `folder`/report.html of a finished study (docs/report.md): per controller the points, the
/// completed ones and the median, min and max of the worst joint's tail RMS error; every
/// completed point's on a chart against its number; the figures; sweep.json. Throws OutputError
/// if the page cannot be written.
HtmlReportResult write_sweep_report(const std::filesystem::path& folder, const SweepDefinition& def,
                                    int joints);

}  // namespace cadapt
