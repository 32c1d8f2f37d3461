#pragma once
// `cadapt model --urdf FILE ...`: the n-DOF model of a URDF at one state as JSON, or a summary
// of its joints, masses and base parameters (docs/cli.md).

#include <CLI/CLI.hpp>
#include <string>

namespace cadapt::app {

/// The URDF options of `cadapt model` (the 2-DOF form runs when `urdf` is empty).
struct UrdfModelOptions {
  std::string urdf;                      ///< --urdf FILE.
  std::string base_link;                 ///< --base-link.
  std::string tip_link;                  ///< --tip-link.
  bool summary = false;                  ///< --summary.
  std::string inertia_check = "repair";  ///< --inertia-check strict | repair.
};

/// Adds --urdf, --base-link, --tip-link, --summary and --inertia-check to the `model` subcommand.
void add_urdf_model_options(CLI::App& model, UrdfModelOptions& options);

/// UsageError if --base-link, --tip-link, --summary or --inertia-check came without --urdf.
void reject_urdf_only_options(const UrdfModelOptions& options);

/// Runs `cadapt model --urdf`: prints the JSON object (or the summary) to stdout in one piece
/// after everything succeeded; what loading repaired is listed in the summary (with --summary) or
/// printed as warnings on stderr. Throws UsageError (exit 2) for bad input, a bad URDF included.
int cmd_model_urdf(const UrdfModelOptions& options, const std::string& q_text,
                   const std::string& dq_text, const std::string& v_text,
                   const std::string& a_text);

}  // namespace cadapt::app
