#pragma once
// What the subcommands of `cadapt` share: exit statuses, the bad-input error, and the shape of a
// subcommand (its options registered on the command line, and what runs it).

#include <CLI/CLI.hpp>
#include <functional>
#include <stdexcept>
#include <string>

namespace cadapt::app {

// Exit statuses (docs/cli.md).
constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitStopped = 3;  // the run ended early: supervisor, divergence, SIGINT/SIGTERM
constexpr int kExitOutput = 4;   // the results could not be written (OutputError)

/// Bad command-line input (exit status 2).
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A subcommand: its CLI11 node (true once selected) and what runs it after parsing; the
/// options it parses into live in the closure. `run` returns the exit status and throws what
/// the library throws (run_cli turns that into a message and a status).
struct Subcommand {
  CLI::App* command = nullptr;
  std::function<int()> run;
};

Subcommand add_simulate(CLI::App& app);
Subcommand add_model(CLI::App& app);
Subcommand add_config(CLI::App& app);
Subcommand add_bench(CLI::App& app);
Subcommand add_run(CLI::App& app);
Subcommand add_plant_server(CLI::App& app);
Subcommand add_compare(CLI::App& app);
Subcommand add_identify(CLI::App& app);
Subcommand add_excite(CLI::App& app);
Subcommand add_preview(CLI::App& app);
Subcommand add_sweep(CLI::App& app);

/// Prints what the library did unasked (a NoticeFn): "cadapt: <notice>" on stderr.
void print_notice(const std::string& notice);

}  // namespace cadapt::app
