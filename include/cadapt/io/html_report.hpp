#pragma once
/// @file html_report.hpp
/// `report.html`: one self-contained page per results folder (docs/report.md) — the summary
/// tables, interactive time series (zoom, pan, linked time axes, per-joint selection), a 3-D
/// replay of the arm, the configuration. The charting and 3-D libraries (Debian's libjs-dygraphs
/// and libjs-three) are inlined from their installed files when the page is written, the data as
/// JSON: the page opens offline, from a mail attachment. Without the libraries the page holds
/// the tables and the configuration only (HtmlReportResult says so).

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace cadapt {

/// One curve of a chart: its own time stamps and values, already thinned (thin_minmax).
struct ReportSeries {
  std::string name;     ///< Legend label (any text: escaped when written).
  int joint = 0;        ///< Joint it belongs to (1 … n) for the joint selector; 0: none.
  int parameter = 0;    ///< Parameter it belongs to (1 … p) for the parameter selector; 0: none.
  std::string run;      ///< Run it belongs to (compare) for the run selector; empty: none.
  bool dashed = false;  ///< Drawn dashed (desired values, truths).
  std::vector<double> t;  ///< Time stamps [s], increasing.
  std::vector<double> y;  ///< Values, as many as `t` (NaN: a gap).
};

/// One interactive chart; every chart of a page shares its time axis with the others.
struct ReportChart {
  std::string title;                 ///< Heading.
  std::string ylabel;                ///< Vertical axis label with unit.
  std::vector<ReportSeries> series;  ///< Curves.
  bool log_y = false;                ///< Logarithmic vertical axis.
  std::string xlabel = "t [s]";      ///< Horizontal axis label.
  bool linked = true;   ///< Follows the other charts' time range (false: its own axis).
  bool points = false;  ///< Points only, no lines (a horizontal axis that is not time).
};

/// A table of text cells.
struct ReportTable {
  std::string title;                           ///< Heading.
  std::vector<std::string> header;             ///< Column names.
  std::vector<std::vector<std::string>> rows;  ///< Cells, row by row.
  bool collapsed = false;  ///< Shown folded (a long table: the heading opens it).
};

/// The arm's replay: joint-frame origins over time, drawn as cylinders between them.
struct ReportScene {
  int joints = 0;                        ///< n.
  std::vector<std::string> joint_names;  ///< n names.
  /// Position limits per joint [rad or m] (n each; NaN: none): joints are coloured near them.
  std::vector<double> lower, upper;
  std::vector<double> t;  ///< Frame times [s].
  /// Points per frame, m = n + 2 (base, n joint origins, tip), x y z each [m]: frames × m × 3.
  std::vector<double> actual;
  std::vector<double> desired;  ///< The same for the desired motion (empty: none).
  std::vector<double> q;        ///< Joint positions per frame (frames × n), for the colours.
  std::vector<double> qd;       ///< Desired joint positions per frame (frames × n; may be empty).
};

/// Everything a page shows.
struct HtmlReport {
  std::string title;                     ///< Page title (e.g. "cadapt simulate: paper").
  std::vector<std::string> notes;        ///< Lines under the title (status, where the files are).
  std::vector<ReportTable> tables;       ///< Summary tables.
  std::vector<ReportChart> charts;       ///< Time series.
  std::vector<std::string> joint_names;  ///< Joint selector (n names; empty: no selector).
  std::vector<std::string> parameter_names;  ///< Parameter selector (one shown at a time).
  std::vector<std::string> run_names;        ///< Run selector (compare).
  std::optional<ReportScene> scene;          ///< 3-D replay.
  std::string configuration;                 ///< The configuration, as YAML text.
  std::string configuration_title = "Configuration (config.yaml)";  ///< Its heading.
  std::vector<std::string> images;  ///< Figures linked by relative path (shown without JS).
  /// Links under the summary: text and relative path (e.g. a compared run's own report).
  std::vector<std::pair<std::string, std::string>> links;
};

/// Indices of the samples kept when `y` (sampled at `t`, increasing) is drawn `columns` pixel
/// columns wide: the first and the last sample, and in every column (an equal share of
/// [t.front(), t.back()]) the samples with the smallest and the largest value, in time order —
/// every spike stays visible, unlike decimation. NaN values are kept (they are gaps). Interior
/// samples of a run of equal values are dropped (a constant is two points).
std::vector<std::size_t> thin_minmax(const std::vector<double>& t, const std::vector<double>& y,
                                     std::size_t columns);

/// A series from full-rate samples, thinned for `columns` pixel columns (thin_minmax).
ReportSeries thinned_series(std::string name, const std::vector<double>& t,
                            const std::vector<double>& y, std::size_t columns = 1200);

/// The JavaScript libraries a page inlines.
struct ReportLibraries {
  std::string dygraphs_js, dygraphs_css;        ///< libjs-dygraphs (empty: not found).
  std::string three_js;                         ///< libjs-three (empty: not found).
  std::vector<std::filesystem::path> searched;  ///< Where they were looked for.
};

/// Looks for dygraph.min.js / dygraph.min.css and three.min.js in <dir>/dygraphs/ and
/// <dir>/three/ of $CADAPT_JAVASCRIPT_DIR when it is set (only there), else of
/// /usr/share/javascript, then /usr/local/share/javascript; reads them once per process and value
/// of $CADAPT_JAVASCRIPT_DIR (thread-safe).
const ReportLibraries& report_libraries();

/// The page, with `libs` inlined (libraries with empty text are left out, and so is what needs
/// them). Every string of `report` is escaped for where it goes: HTML text, or JSON inside a
/// <script> element (no "</script>" can end it early).
std::string render_html_report(const HtmlReport& report, const ReportLibraries& libs);

/// What write_html_report did.
struct HtmlReportResult {
  bool interactive = true;  ///< Plots inlined (libjs-dygraphs found).
  bool replay = true;       ///< 3-D replay inlined (libjs-three found, and the report has one).
  /// Empty, or one line for the terminal saying what is missing and what to install.
  std::string notice;
};

/// Writes `report` to `file` with report_libraries() (checked write: throws OutputError).
HtmlReportResult write_html_report(const std::filesystem::path& file, const HtmlReport& report);

}  // namespace cadapt
