// `cadapt sweep`: a study over grids, random draws, seeds and controllers (docs/sweep.md), on
// local worker threads, or through a Dask scheduler (--scheduler: `python3 -m cadapt sweep`).

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>

#include "cadapt/config/config.hpp"
#include "cadapt/experiment/sweep.hpp"
#include "cadapt/io/input_file.hpp"
#include "cli.hpp"
#include "progress.hpp"
#include "signals.hpp"

namespace fs = std::filesystem;

namespace cadapt::app {
namespace {

struct SweepArgs {
  std::vector<std::string> config_paths, sets, grids, randoms;
  std::string controllers, out, scheduler, seed_key = "controller.initial.nominal_seed";
  int samples = 0, seeds = 0, workers = 0;
  std::uint64_t random_seed = 1;
  bool resume = false, keep_runs = false, force = false, no_plots = false, quiet = false;
  bool random_seed_given = false, seed_key_given = false;  // set on the command line
};

std::vector<std::string> split_names(const std::string& text) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (!text.empty()) {
    const std::size_t comma = text.find(',', pos);
    out.push_back(text.substr(pos, comma == std::string::npos ? comma : comma - pos));
    if (out.back().empty()) throw UsageError("--controllers: an empty name in '" + text + "'");
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return out;
}

SweepDefinition definition_of(const SweepArgs& a) {
  SweepDefinition d;
  for (const auto& p : a.config_paths) d.config_paths.push_back(fs::absolute(p).string());
  d.overrides = a.sets;
  for (const auto& g : a.grids) d.grids.push_back(parse_sweep_grid(g));
  for (const auto& r : a.randoms) d.randoms.push_back(parse_sweep_random(r));
  d.samples = a.samples;
  d.random_seed = a.random_seed;
  d.seeds = a.seeds;
  d.seed_key = a.seed_key;
  d.controllers = split_names(a.controllers);
  d.keep_runs = a.keep_runs;
  return d;
}

// --resume: the study is sweep.json's; options that would define another are refused.
SweepDefinition resumed_definition(const SweepArgs& a) {
  if (a.out.empty()) throw UsageError("--resume: name the study's folder with --out");
  if (!a.config_paths.empty() || !a.sets.empty() || !a.grids.empty() || !a.randoms.empty() ||
      a.samples || a.seeds || !a.controllers.empty() || a.keep_runs || a.random_seed_given ||
      a.seed_key_given || a.force) {
    throw UsageError("--resume: the study is the one in " + a.out +
                     "/sweep.json (its --random-seed, --seed-key and --force too); give only "
                     "--out, --workers, --no-plots and --quiet");
  }
  const fs::path json = fs::path(a.out) / "sweep.json";
  std::error_code ec;
  if (!fs::exists(json, ec)) throw UsageError("--resume: " + json.string() + " not found");
  // Checked as a new study is (the draws kept): a damaged or edited sweep.json is refused
  // before anything runs.
  return read_sweep_json(read_input_file(json, "sweep.json", std::uintmax_t{64} << 20), true,
                         StopOnSignals::flag());
}

// The same options for `python3 -m cadapt sweep` (python/cadapt/__main__.py).
std::vector<std::string> python_arguments(const SweepArgs& a) {
  std::vector<std::string> v = a.config_paths;
  const auto each = [&v](const char* name, const std::vector<std::string>& values) {
    for (const auto& x : values) v.insert(v.end(), {name, x});
  };
  each("--grid", a.grids);
  each("--random", a.randoms);
  each("--set", a.sets);
  v.insert(v.end(), {"--samples", std::to_string(a.samples), "--seeds", std::to_string(a.seeds),
                     "--scheduler", a.scheduler});
  // Only if given: with --resume they are refused.
  if (a.random_seed_given) v.insert(v.end(), {"--random-seed", std::to_string(a.random_seed)});
  if (a.seed_key_given) v.insert(v.end(), {"--seed-key", a.seed_key});
  if (!a.controllers.empty()) v.insert(v.end(), {"--controllers", a.controllers});
  if (!a.out.empty()) v.insert(v.end(), {"--out", a.out});
  if (a.workers) v.insert(v.end(), {"--workers", std::to_string(a.workers)});
  for (const auto& [flag, on] : {std::pair{"--resume", a.resume},
                                 {"--keep-runs", a.keep_runs},
                                 {"--force", a.force},
                                 {"--no-plots", a.no_plots},
                                 {"--quiet", a.quiet}}) {
    if (on) v.emplace_back(flag);
  }
  return v;
}

int cmd_sweep(const SweepArgs& a) {
  if (!a.scheduler.empty()) {  // the Dask front end, with the same arguments
    std::string python = "python3";
#ifdef CADAPT_PYTHON
    python = CADAPT_PYTHON;
    std::error_code ec;
    if (fs::exists(fs::path(CADAPT_PYTHON_DIR) / "cadapt", ec)) {
      const char* old = std::getenv("PYTHONPATH");
      const std::string path =
          std::string(CADAPT_PYTHON_DIR) + (old && *old ? ":" + std::string(old) : "");
      ::setenv("PYTHONPATH", path.c_str(), 1);
    }
#endif
    std::vector<char*> argv;
    std::vector<std::string> args = python_arguments(a);
    args.insert(args.begin(), {python, "-m", "cadapt", "sweep"});
    for (auto& s : args) argv.push_back(s.data());
    argv.push_back(nullptr);
    std::fflush(stdout);
    ::execvp(python.c_str(), argv.data());
    throw UsageError("--scheduler: cannot start " + python + " -m cadapt: " + std::strerror(errno));
  }
  const StopOnSignals stop_on_signals;
  SweepOptions o;
  o.definition = a.resume ? resumed_definition(a) : definition_of(a);
  if (!a.resume) prepare_sweep(o.definition, a.force, StopOnSignals::flag());
  if (StopOnSignals::flag()->load()) {
    fmt::print(stderr, "cadapt sweep: interrupted while the points were checked; nothing run\n");
    return kExitStopped;
  }
  o.out = a.out;
  o.resume = a.resume;
  o.workers = a.workers;
  o.figures = !a.no_plots;
  o.stop_request = StopOnSignals::flag();
  if (auto bar = command_progress("sweep: points", a.quiet)) {
    // The fraction of the points this run has to run (a resume's finished points are not
    // counted: the time left is estimated from the rate of this run).
    o.progress = [bar](std::size_t done, std::size_t total, std::size_t already) {
      bar(static_cast<double>(done - already) / static_cast<double>(total - already));
    };
  }
  const SweepResult r = run_sweep(o);
  if (!a.quiet) {
    fmt::print("cadapt sweep: {} point(s), {} run now on {} worker thread(s){}; {} stopped early\n",
               r.points, r.ran, r.workers,
               r.already ? fmt::format(", {} found done", r.already) : "", r.stopped);
    fmt::print("results: {} (sweep.csv, sweep.json{}{}{})\n", r.folder.string(),
               o.definition.keep_runs ? ", runs/" : "",
               r.interrupted || a.no_plots ? "" : (r.figures_ok ? ", figures/" : ""),
               r.interrupted ? "" : ", report.html");
  }
  if (!r.figures_ok) fmt::print(stderr, "warning: {}\n", r.figures_message);
  if (!r.report_notice.empty()) print_notice(r.report_notice);
  if (r.interrupted) {
    fmt::print(stderr,
               "cadapt sweep: interrupted; {} of {} points done (in sweep.csv); continue with: "
               "cadapt sweep --resume --out {}\n",
               r.already + r.ran, r.points, r.folder.string());
    return kExitStopped;
  }
  return status_after_writing(r.folder);  // 3 if a signal came while the figures rendered
}

}  // namespace

Subcommand add_sweep(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  auto* cmd = app.add_subcommand(
      "sweep",
      "Run a study: the Cartesian product of --grid values, --random draws, --seeds and "
      "--controllers, each point a `cadapt simulate` run; one row per point in sweep.csv "
      "(docs/sweep.md)");
  cmd->add_option("config", a->config_paths, "YAML configuration(s), as for simulate")
      ->check(CLI::ExistingFile);
  cmd->add_option("--grid,-g", a->grids,
                  "KEY=V1,V2,...: the values of a configuration key (repeatable; the product "
                  "of the grids is run)");
  cmd->add_option("--random,-r", a->randoms,
                  "KEY=uniform(a,b) | normal(mean,stddev) | log_uniform(a,b): drawn --samples "
                  "times (repeatable)");
  cmd->add_option("--samples,-n", a->samples, "Draws of the --random keys");
  cmd->add_option("--random-seed", a->random_seed, "Seed of the draws (default 1)");
  cmd->add_option("--seeds", a->seeds, "Run each point with seeds 1..N of --seed-key");
  cmd->add_option("--seed-key", a->seed_key,
                  "The key the seeds set (default controller.initial.nominal_seed)");
  cmd->add_option("--controllers,-c", a->controllers,
                  "Comma-separated controller.type values (or type+law, as compare)");
  cmd->add_option("--set,-s", a->sets, "Override one key for every point (repeatable)")
      ->allow_extra_args(false);
  cmd->add_option("--workers,-j", a->workers, "Worker threads (default: the number of cores)");
  cmd->add_option("--out,-o", a->out, "The study's folder (default: out/<scenario>-sweep/<date>)");
  cmd->add_flag("--resume", a->resume, "Continue the study in --out, skipping finished points");
  cmd->add_flag("--keep-runs", a->keep_runs, "Keep each point's run folder in runs/<point>/");
  cmd->add_flag("--force", a->force, "Run a study of more than 10^6 points");
  cmd->add_flag("--no-plots", a->no_plots, "Do not render the summary figures");
  cmd->add_flag("--quiet,-q", a->quiet, "Print nothing but warnings and errors");
  cmd->add_option("--scheduler", a->scheduler,
                  "tcp://HOST:PORT of a Dask scheduler: run the points on its workers "
                  "(python3 -m cadapt sweep)");
  cmd->allow_extras(false);
  return {cmd, [a, cmd] {
            a->random_seed_given = cmd->count("--random-seed") > 0;
            a->seed_key_given = cmd->count("--seed-key") > 0;
            return cmd_sweep(*a);
          }};
}

}  // namespace cadapt::app
