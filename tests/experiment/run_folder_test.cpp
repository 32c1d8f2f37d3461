// A configuration run into a results folder (what `cadapt simulate` and Python's simulate do):
// the files it writes, numbers equal to the run in memory, a stop as a result, a failed write as
// an error that keeps what was written.

#include "cadapt/experiment/run_folder.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <vector>

#include "cadapt/config/factory.hpp"
#include "cadapt/io/metrics_json.hpp"
#include "io_support.hpp"

namespace cadapt {
namespace {

using test::contains;
using test::read_text;
namespace fs = std::filesystem;

class RunFolder : public test::TempDirTest {
 protected:
  std::vector<std::string> names(const fs::path& folder) const {
    return test::folder_names(folder);
  }
  RunOptions options(const std::string& name) const {
    RunOptions o;
    o.out = (dir_ / name).string();
    o.figures = false;
    return o;
  }
  const Config cfg_ = load_config("", {"simulation.duration=0.2"});
};

TEST_F(RunFolder, WritesConfigLogAndMetricsWithTheNumbersOfTheRunInMemory) {
  const RunResult r = run_to_folder(cfg_, options("run"));
  EXPECT_EQ(r.outcome, RunOutcome::kCompleted);
  EXPECT_EQ(r.folder, dir_ / "run");
  EXPECT_TRUE(r.figures_ok);
  EXPECT_EQ(names(dir_ / "run"),
            (std::vector<std::string>{"config.yaml", "log.csv", "metrics.json", "report.html"}));
  // Writing the run changes none of its numbers.
  EXPECT_EQ(to_json(r.metrics), to_json(simulate(cfg_)));
  EXPECT_EQ(read_text(dir_ / "run" / "metrics.json"), to_json(r.metrics));
  // config.yaml is the configuration that ran (it reads back to the same).
  EXPECT_EQ(to_yaml(parse_config(read_text(dir_ / "run" / "config.yaml"))), to_yaml(cfg_));
  // log.csv: a header and one row per period, t = 0 included.
  const std::string log = read_text(dir_ / "run" / "log.csv");
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), r.metrics.steps + 2);
}

TEST_F(RunFolder, AStopRequestEndsTheRunAsAResultWithItsFilesCommitted) {
  const std::atomic<bool> stop{true};
  RunOptions o = options("run");
  o.stop_request = &stop;
  const RunResult r = run_to_folder(cfg_, o);
  EXPECT_EQ(r.outcome, RunOutcome::kStopped);
  EXPECT_EQ(r.metrics.status, "stopped");
  EXPECT_EQ(r.metrics.stop_reason, "interrupted");
  EXPECT_EQ(read_text(dir_ / "run" / "metrics.json"), to_json(r.metrics));
}

TEST_F(RunFolder, AFolderThatCannotBeUsedIsRefusedBeforeTheRun) {
  fs::create_directory(dir_ / "run");
  test::write_text(dir_ / "run" / "thesis.tex", "mine");
  EXPECT_THROW(run_to_folder(cfg_, options("run")), OutputFolderError);
  EXPECT_EQ(names(dir_ / "run"), std::vector<std::string>{"thesis.tex"});
}

// log.csv fails (a file-size limit, as a full disk): the error names it and where the rest is
// kept, and metrics.json is written all the same.
TEST_F(RunFolder, AFailedLogKeepsTheMetricsAndSaysWhere) {
  const Config cfg = load_config("", {"simulation.duration=1"});
  const fs::path kept = dir_ / ("run.incomplete-" + std::to_string(::getpid()));
  try {
    const test::FileSizeLimit limit(64 * 1024);  // config.yaml and metrics.json fit, log.csv not
    run_to_folder(cfg, options("run"));
    FAIL() << "no OutputError";
  } catch (const OutputError& e) {
    EXPECT_EQ(std::string(e.what()), (kept / "log.csv").string() +
                                         ": write failed: File too large; what was written is "
                                         "kept in " +
                                         kept.string());
  }
  EXPECT_FALSE(fs::exists(dir_ / "run"));
  EXPECT_EQ(read_text(kept / "metrics.json"), to_json(simulate(cfg)));
  EXPECT_TRUE(fs::exists(kept / "config.yaml"));
}

TEST_F(RunFolder, MissingGnuplotIsAResultNotAFailure) {
  const test::ScopedPath path((dir_ / "empty").string());
  RunOptions o = options("run");
  o.figures = true;
  const RunResult r = run_to_folder(cfg_, o);
  EXPECT_EQ(r.outcome, RunOutcome::kCompleted);
  EXPECT_FALSE(r.figures_ok);
  EXPECT_TRUE(contains(r.figures_message, "gnuplot not found")) << r.figures_message;
  EXPECT_TRUE(fs::exists(dir_ / "run" / "figures" / "figures.gp"));
}

TEST_F(RunFolder, ProgressRunsToOneAndNoticesAreTold) {
  const fs::path debris = dir_ / staging_folder_name("run", test::dead_pid());
  fs::create_directory(debris);
  test::write_text(debris / "config.yaml", "");
  std::vector<double> progress;
  std::vector<std::string> notices;
  RunOptions o = options("run");
  o.progress = [&](double f) { progress.push_back(f); };
  o.notice = [&](const std::string& n) { notices.push_back(n); };
  run_to_folder(cfg_, o);
  ASSERT_FALSE(progress.empty());
  EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end()));
  EXPECT_EQ(progress.back(), 1.0);
  ASSERT_EQ(notices.size(), 1u);
  EXPECT_TRUE(contains(notices[0], debris.string())) << notices[0];
  EXPECT_FALSE(fs::exists(debris));
}

// run_into writes into a folder as it is (the building block of compare).
TEST_F(RunFolder, RunIntoWritesIntoAnExistingFolder) {
  fs::create_directory(dir_ / "plain");
  const RunResult r = run_into(cfg_, dir_ / "plain", false);
  EXPECT_EQ(r.folder, dir_ / "plain");
  EXPECT_EQ(names(dir_ / "plain"),
            (std::vector<std::string>{"config.yaml", "log.csv", "metrics.json", "report.html"}));
  EXPECT_THROW(run_into(cfg_, dir_ / "missing", false), OutputError);
}

}  // namespace
}  // namespace cadapt
