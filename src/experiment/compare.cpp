#include "cadapt/experiment/compare.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>

#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "cadapt/experiment/html_reports.hpp"
#include "cadapt/experiment/run_folder.hpp"
#include "cadapt/io/checked_write.hpp"

namespace fs = std::filesystem;

namespace cadapt {

std::vector<std::string> default_compare_controllers() {
  return {"composite_friction",
          "composite_friction+least_squares",
          "composite_friction+memory",
          "composite_friction_lumped",
          "composite",
          "slotine_li",
          "computed_torque",
          "pd_gravity"};
}

namespace {

struct Job {
  ComparedRun run;
  Config config;
  bool write_failed = false;  // run.error is an OutputError: the results could not be written
};

std::vector<std::string> unique(std::vector<std::string> v) {
  std::vector<std::string> out;
  for (auto& s : v) {
    if (std::find(out.begin(), out.end(), s) == out.end()) out.push_back(std::move(s));
  }
  return out;
}

// Every run's configuration, friction-major: the base overrides, then its friction and
// controller.
std::vector<Job> make_jobs(const CompareOptions& opt, const std::vector<std::string>& frictions,
                           const std::vector<std::string>& controllers) {
  std::vector<Job> jobs;
  for (const auto& f : frictions) {
    for (const auto& c : controllers) {
      std::vector<std::string> sets = opt.overrides;
      sets.push_back("plant.friction.model=" + f);
      // A row `type+law` is controller.type `type` with controller.adaptation `law`.
      const auto plus = c.find('+');
      sets.push_back("controller.type=" + c.substr(0, plus));
      if (plus != std::string::npos) sets.push_back("controller.adaptation=" + c.substr(plus + 1));
      Job j;
      j.run.friction = f;
      j.run.controller = c;
      j.config = load_config(opt.config_path, sets);
      jobs.push_back(std::move(j));
    }
  }
  return jobs;
}

// Runs one job into its folder (which exists); its outcome says how it went.
void run_job(Job& j, bool run_figures, const std::atomic<bool>* stop) {
  ComparedRun& r = j.run;
  if (stop->load()) {
    r.outcome = RunOutcome::kNotRun;
    std::error_code ec;
    fs::remove(r.folder, ec);
    return;
  }
  try {
    const RunResult result = run_into(j.config, r.folder, run_figures, {}, stop);
    r.metrics = result.metrics;
    r.outcome = result.outcome;
  } catch (const OutputError& e) {
    r.outcome = RunOutcome::kFailed;
    r.error = e.what();
    j.write_failed = true;
  } catch (const std::exception& e) {
    r.outcome = RunOutcome::kFailed;
    r.error = e.what();
  }
}

// Runs every job, in parallel (one Scenario per run: build_scenario makes independent objects).
// Returns the number of worker threads.
std::size_t run_jobs(std::vector<Job>& jobs, bool run_figures, const std::atomic<bool>* stop,
                     int requested, const std::function<void(std::size_t, std::size_t)>& progress) {
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const auto workers = std::min<std::size_t>(
      requested > 0 ? static_cast<std::size_t>(requested) : cores, jobs.size());
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex told;
  auto work = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < jobs.size();) {
      run_job(jobs[i], run_figures, stop);
      if (progress) {
        const std::lock_guard<std::mutex> lock(told);
        progress(++done, jobs.size());
      }
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  return workers;
}

}  // namespace

CompareResult compare(const CompareOptions& opt) {
  CompareResult res;
  res.controllers =
      unique(opt.controllers.empty() ? default_compare_controllers() : opt.controllers);
  const Config base = load_config(opt.config_path, opt.overrides);
  res.scenario = base.scenario.name;
  res.frictions =
      unique(opt.frictions.empty()
                 ? std::vector<std::string>{std::string(to_string(base.plant.friction.model))}
                 : opt.frictions);
  // Every configuration first, so that a bad name fails before anything runs.
  std::vector<Job> jobs = make_jobs(opt, res.frictions, res.controllers);
  const int joints = make_robot(base).truth->num_joints();
  const FigureLayout layout =
      uses_paper_layout(base) ? FigureLayout::kPaper : FigureLayout::kJoints;
  OutputDir dir(opt.out, base.scenario.name + "-compare", opt.force, opt.notice);
  const fs::path stage = dir.staging();
  const std::atomic<bool> never{false};
  const std::atomic<bool>* stop = opt.stop_request ? opt.stop_request : &never;
  dir.writing([&] {
    for (auto& j : jobs) {
      j.run.folder = stage / "runs" / j.run.friction / j.run.controller;
      create_folder(j.run.folder);
    }
    res.workers = run_jobs(jobs, opt.run_figures, stop, opt.jobs, opt.progress);
    for (auto& j : jobs) res.runs.push_back(j.run);
    res.summary = summary_tables(res.runs, res.frictions, joints, base.simulation.duration, layout);
    write_text_file(stage / "summary.csv", res.summary.csv);
    write_text_file(stage / "summary.md", res.summary.markdown);
    // A run whose results could not be written fails the comparison as a whole.
    for (const auto& j : jobs) {
      if (j.write_failed) {
        throw OutputError(j.run.friction + " / " + j.run.controller + ": " + j.run.error);
      }
    }
    if (opt.figures) {
      const FiguresResult f = render_overlay_figures(stage, res.runs, res.frictions, joints, layout,
                                                     stop, opt.figures_progress);
      res.figures_ok = f.ok;
      res.figures_message = f.message;
    }
    // The page is a view of the results: its failure (but a failed write) is a notice, the
    // comparison stands (as in run_into).
    try {
      res.report_notice = write_compare_report(base, stage, res.runs, res.frictions).notice;
    } catch (const OutputError&) {
      throw;
    } catch (const std::exception& e) {
      res.report_notice = std::string("report.html not written: ") + e.what();
    }
  });
  dir.commit();
  res.folder = dir.final_path();
  for (auto& r : res.runs) r.folder = res.folder / fs::relative(r.folder, stage);
  res.interrupted = stop->load();
  return res;
}

}  // namespace cadapt
