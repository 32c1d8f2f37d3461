#pragma once
/// @file report.hpp
/// What `cadapt identify` writes (docs/identification.md, "Outputs"): identified.json, the
/// configuration fragment identified.yaml, report.md, the measured and predicted filtered torque
/// as CSV, and figures rendered by gnuplot.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cadapt/ident/feasible.hpp"
#include "cadapt/ident/identify.hpp"
#include "cadapt/io/figures.hpp"

namespace cadapt {

/// Everything one identification reports.
struct IdentificationReport {
  std::string log_file;  ///< The identified log, as given.
  std::string signals;   ///< Which of its columns were read, e.g. "qm, dqm, tau".
  std::string model;     ///< The model's name.
  IdentifyOptions options;
  TimeBase time_base;           ///< How the log's rows were put on the grid.
  long segments = 1;            ///< Contiguous segments of the fitted and held-out parts.
  LowpassChoice lowpass;        ///< The velocity's zero-phase low-pass.
  bool lowpass_torque = false;  ///< The torque low-passed too.
  IdentificationResult result;
  TorquePrediction fit;         ///< The identified log's filtered torque and its prediction.
  std::string validation_file;  ///< --validate log (empty: none).
  std::optional<TorquePrediction> validation;  ///< Its filtered torque and prediction.
  /// The log's last online estimates (empty when the log has none).
  Vec theta_online, fc_online, fv_online;
  /// The physically consistent fit (--feasible; empty: not asked). When present, identified.yaml
  /// carries its values and identified.json has it under "feasible".
  std::optional<FeasibleResult> feasible;
};

/// identified.json: `names`, `theta`, `theta_std`, `fc`, `fc_std`, `fv`, `fv_std`,
/// `condition_number`, `rank`, `residual_rms`, `samples` (and `validation_rms` with a
/// validation log), plus `fc_pos`, `fc_neg` and their std (asymmetric Coulomb), `rel_std`,
/// `excited`, `unexcited`, `warnings`, the options and the log; with a feasible fit, the object
/// `feasible` (its `estimates`, `theta`, `fc`, `fv`, `residual_rms`, `min_eigenvalue` per body,
/// the least-squares fit's `ls_residual_rms`, `ls_min_eigenvalue`, `ls_feasible`, …). Non-finite
/// numbers as null.
std::string identification_json(const IdentificationReport& r);

/// identified.yaml: `controller.initial.theta`, `.fc`, `.fv` with the estimates (the feasible
/// fit's when there is one), as
/// `cadapt simulate CONFIG identified.yaml` reads it; the header comments say where they come
/// from and repeat the warnings. Numbers in shortest round-trip form.
std::string identification_yaml(const IdentificationReport& r);

/// report.md: the method's settings, the table of estimates with standard deviations (and the
/// online estimates when the log has them), the condition number, the rank, the warnings, the
/// residual and validation RMS.
std::string identification_markdown(const IdentificationReport& r);

/// The short label of unknown j for tables and figures: "k<j+1>" for a base parameter when any
/// base parameter's name is longer than 12 characters (a URDF arm's names are expressions of up
/// to ~200 characters: "panda_link2.Izz - panda_link2.Ixx + …"), else its name (the twin's
/// theta1…theta4, the friction's fc1, fv2, …). estimates.csv, report.md and report.html give the
/// expression beside the label.
std::string parameter_label(const IdentificationResult& x, std::size_t j);

/// The table of estimates for a terminal (label, value, std, relative std, online estimate).
std::string estimates_table(const IdentificationReport& r);

/// Writes identified.json, identified.yaml, report.md, fit.csv (t, y_i, ŷ_i; at most
/// `max_rows` rows, evenly thinned), validation.csv with a validation log, and, when `figures`,
/// figures/ (gnuplot script and its PNG and SVG: torque per joint, residuals, the estimates
/// with ±2σ next to the online ones, the validation torque) into `dir`. Throws OutputError if a
/// file cannot be written; a missing or failing gnuplot is the FiguresResult.
/// `figures_progress` is told the fraction of the figures rendered while gnuplot runs.
inline constexpr long kFitCsvRows = 20000;  ///< write_identification's default `max_rows`.
FiguresResult write_identification(const std::filesystem::path& dir, const IdentificationReport& r,
                                   bool figures, long max_rows = kFitCsvRows,
                                   const std::function<void(double)>& figures_progress = {});

}  // namespace cadapt
