// cadapt — command-line front end of the library: simulate the paper's experiment, inspect the
// model, print the configuration, time the hot paths (bench), run on hardware, compare
// controllers. This file parses the command line and turns the library's errors into messages
// and exit statuses: 0 success, 1 internal error, 2 bad input, 3 run stopped before its end, 4
// results could not be written (docs/cli.md). Each subcommand lives in its *_cmd.cpp.

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <vector>

#include "cadapt/config/config.hpp"
#include "cadapt/io/output_dir.hpp"
#include "cadapt/sim/mujoco_plant.hpp"
#include "cadapt/stop.hpp"
#include "cli.hpp"

using namespace cadapt;
using namespace cadapt::app;

namespace cadapt::app {

void print_notice(const std::string& notice) { fmt::print(stderr, "cadapt: {}\n", notice); }

}  // namespace cadapt::app

namespace {

void describe(CLI::App& app) {
  app.description(
      "cadapt — composite adaptive control of robot manipulators with online friction "
      "estimation.\nSimulates the digital twin of the experiment of Gamez-Herrera et al., "
      "Actuators 2025, 14(5), 237, or any serial arm from URDF (robot.model: urdf, e.g. "
      "configs/panda.yaml).\nExit status: 0 success, 1 internal error, 2 bad input, "
      "3 run stopped before its end (safety supervisor, divergence, or a signal), 4 results "
      "could not be written (disk full, I/O error).");
  app.footer(
      "Main job: cadapt simulate [CONFIG]... [--out DIR] [--set key=value]... [--no-plots] "
      "[--force]\n(see cadapt simulate --help; configuration keys: cadapt config --keys; docs in "
      "docs/)");
  app.set_version_flag("--version", std::string("cadapt ") + CADAPT_VERSION);
  app.require_subcommand(1);
}

// `--out ""` (or `--out=`) is a slip, not a request for the default folder (which is what an
// empty folder name means to the library): every subcommand with --out refuses it.
void check_out_given_empty(const CLI::App& command) {
  const CLI::Option* out = command.get_option_no_throw("--out");
  if (out == nullptr || out->count() == 0) return;
  for (const auto& value : out->results()) {
    if (value.empty()) {
      throw UsageError(
          "--out: an empty folder name; name a folder, or leave --out out for a new folder in "
          "out/");
    }
  }
}

// Runs the selected subcommand; the library's errors become a message and an exit status.
int dispatch(const std::vector<Subcommand>& commands) {
  try {
    for (const auto& c : commands) {
      if (!*c.command) continue;
      check_out_given_empty(*c.command);
      return c.run();
    }
  } catch (const OutputError& e) {
    fmt::print(stderr, "cadapt: error: {}\n", e.what());
    return kExitOutput;
  } catch (const StopRequested& e) {  // a signal during identify's or excite's computation
    fmt::print(stderr, "cadapt: {} (SIGINT/SIGTERM); nothing was written\n", e.what());
    return kExitStopped;
  } catch (const ConfigError& e) {
    fmt::print(stderr, "cadapt: error: {}\n", e.what());
    return kExitBadInput;
  } catch (const UsageError& e) {
    fmt::print(stderr, "cadapt: error: {}\n", e.what());
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {  // OutputFolderError among them
    fmt::print(stderr, "cadapt: error: {}\n", e.what());
    return kExitBadInput;
  } catch (const BackendUnavailable& e) {
    fmt::print(stderr, "cadapt: error: {}\n", e.what());
    return kExitInternal;
  } catch (const std::exception& e) {
    if (std::ferror(stdout)) return kExitOutput;  // a failed print to stdout: said below
    fmt::print(stderr, "cadapt: internal error: {}\n", e.what());
    return kExitInternal;
  }
  return kExitInternal;
}

int run_cli(int argc, char** argv) {
  CLI::App app{"", "cadapt"};
  describe(app);
  // In the order `cadapt --help` lists them.
  const std::vector<Subcommand> commands = {
      add_simulate(app), add_model(app),        add_config(app),  add_bench(app),
      add_run(app),      add_plant_server(app), add_compare(app), add_identify(app),
      add_excite(app),   add_preview(app),      add_sweep(app)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }
  return dispatch(commands);
}

}  // namespace

// A write that fails is reported by the write (checked_write.hpp, the check of stdout below),
// with exit status 4: not by the signals that would end the process first, without a word —
// SIGPIPE (stdout into a pipe whose reader has gone, `cadapt config | true`) and SIGXFSZ (a
// file-size limit, `ulimit -f`). Ignored, the write fails with EPIPE or EFBIG instead. Programs
// this one starts (gnuplot) inherit SIGXFSZ ignored, so that they too see EFBIG and leave a
// short file (the figures' check names it) instead of dying; SIGPIPE is set back for them
// (process.cpp).
void report_failed_writes_instead_of_dying() {
  std::signal(SIGPIPE, SIG_IGN);
  std::signal(SIGXFSZ, SIG_IGN);
}

int main(int argc, char** argv) {
  report_failed_writes_instead_of_dying();
  const int status = run_cli(argc, argv);
  // What went to stdout (model, config, bench, summaries) was written too: a full disk behind
  // `>` is an output failure, not a silent success.
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    fmt::print(stderr, "cadapt: error: writing the standard output failed: {}\n",
               std::strerror(errno));
    return status == kExitOk ? kExitOutput : status;  // a stop (3) or bad input (2) says more
  }
  return status;
}
