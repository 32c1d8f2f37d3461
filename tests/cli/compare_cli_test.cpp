// `cadapt compare` end to end: the table's rows and columns (CSV and Markdown), each run's own
// outputs, the overlay figures, the rows agreeing with a plain `simulate` of the same settings,
// and bad input.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {

struct Result {
  int status = -1;
  std::string out, err;
};

using cadapt::test::read_text;

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::stringstream ss(s);
  while (std::getline(ss, item, sep)) out.push_back(item);
  return out;
}

class compare_cli : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/cadapt_compare_test_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  Result run(const std::string& args) {
    const std::string cmd = "cd '" + dir_.string() + "' && '" + CADAPT_CLI + "' " + args +
                            " > .stdout 2> .stderr < /dev/null";
    const int raw = std::system(cmd.c_str());
    Result r;
    r.status = (raw != -1 && WIFEXITED(raw)) ? WEXITSTATUS(raw) : -1;
    r.out = read_text(dir_ / ".stdout");
    r.err = read_text(dir_ / ".stderr");
    return r;
  }
  fs::path dir_;
};

TEST_F(compare_cli, WritesTheTableRunsAndFigures) {
  const Result r =
      run("compare --controllers composite_friction,slotine_li,pd_gravity "
          "--friction none,paper --set simulation.duration=3 --out cmp -j 2");
  ASSERT_EQ(r.status, 0) << r.err;
  const fs::path out = dir_ / "cmp";
  // CSV: a header and one row per (friction, controller), in order.
  const auto lines = split(read_text(out / "summary.csv"), '\n');
  ASSERT_EQ(lines.size(), 7u);
  const auto head = split(lines[0], ',');
  for (const char* col :
       {"friction", "controller", "status", "tail_rms_err1_mrad", "tail_rms_err2_mrad",
        "tail_max_err1_mrad", "rms_tau1_Nm", "settle1_1mrad_s", "theta_rel_err_pct",
        "fc1_rel_err_pct", "fv2_rel_err_pct"}) {
    EXPECT_NE(std::find(head.begin(), head.end(), col), head.end()) << col;
  }
  const char* order[][2] = {{"none", "composite_friction"}, {"none", "slotine_li"},
                            {"none", "pd_gravity"},         {"paper", "composite_friction"},
                            {"paper", "slotine_li"},        {"paper", "pd_gravity"}};
  for (int i = 0; i < 6; ++i) {
    const auto row = split(lines[static_cast<std::size_t>(i + 1)], ',');
    ASSERT_GE(row.size(), 3u);
    EXPECT_EQ(row[0], order[i][0]);
    EXPECT_EQ(row[1], order[i][1]);
    EXPECT_EQ(row[2], "completed");
    // Each run's own simulate outputs.
    const fs::path run_dir = out / "runs" / order[i][0] / order[i][1];
    for (const char* f : {"config.yaml", "log.csv", "metrics.json"}) {
      EXPECT_TRUE(fs::exists(run_dir / f)) << run_dir / f;
    }
  }
  // The friction columns are blank where they do not apply (pd_gravity estimates nothing).
  const auto pd = split(lines[3], ',');
  const auto idx = static_cast<std::size_t>(
      std::find(head.begin(), head.end(), "theta_rel_err_pct") - head.begin());
  ASSERT_LT(idx, head.size());
  EXPECT_TRUE(pd.size() <= idx || pd[idx].empty());
  // Markdown: one table per friction truth, printed too.
  const std::string md = read_text(out / "summary.md");
  EXPECT_NE(md.find("Friction truth `none`"), std::string::npos);
  EXPECT_NE(md.find("Friction truth `paper`"), std::string::npos);
  EXPECT_NE(md.find("| composite_friction | completed |"), std::string::npos);
  EXPECT_NE(r.out.find("| pd_gravity | completed |"), std::string::npos) << r.out;
  // Overlay figures (when gnuplot is installed).
  EXPECT_TRUE(fs::exists(out / "figures" / "compare.gp"));
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    for (const char* f : {"none_error_q1.png", "paper_error_q2.png", "paper_torque_tau1.png"}) {
      EXPECT_TRUE(fs::exists(out / "figures" / f)) << f;
    }
  }
}

TEST_F(compare_cli, RowsEqualAPlainSimulate) {
  ASSERT_EQ(run("compare -c slotine_li --set simulation.duration=2 --out cmp --no-plots -q").status,
            0);
  ASSERT_EQ(run("simulate --set controller.type=slotine_li --set simulation.duration=2 --out sim "
                "--no-plots -q")
                .status,
            0);
  EXPECT_EQ(read_text(dir_ / "cmp/runs/paper/slotine_li/metrics.json"),
            read_text(dir_ / "sim/metrics.json"));
}

TEST_F(compare_cli, BadInput) {
  Result r = run("compare --controllers composite_friction,nonsense --out cmp");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("controller.type"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "cmp"));
  r = run("compare --friction paper,,none --out cmp");
  EXPECT_EQ(r.status, 2);
  ASSERT_EQ(run("compare -c pd_gravity --set simulation.duration=1 --out cmp --no-plots -q").status,
            0);
  r = run("compare -c pd_gravity --set simulation.duration=1 --out cmp --no-plots -q");
  EXPECT_EQ(r.status, 2) << "an existing non-empty --out is refused without --force";
}

// A fault 0.2 s before the end: the 0.5 s hold cannot finish, yet the trip stops the run — the
// compare row says "stopped" (not "completed") and both commands exit with status 3.
TEST_F(compare_cli, ATripNearTheEndStopsTheRun) {
  const char* late =
      " --set simulation.duration=1 --set 'faults=[{type: nan, joint: 1, at: 0.8}]' --no-plots -q";
  const Result sim = run(std::string("simulate --out sim").append(late));
  EXPECT_EQ(sim.status, 3) << sim.err;
  const std::string m = read_text(dir_ / "sim" / "metrics.json");
  EXPECT_NE(m.find("\"status\": \"stopped\""), std::string::npos) << m;
  EXPECT_NE(m.find("\"stop_reason\": \"non_finite_measurement\""), std::string::npos) << m;
  const Result cmp = run(std::string("compare -c slotine_li,pd_gravity --out cmp").append(late));
  EXPECT_EQ(cmp.status, 3) << cmp.err;
  const auto lines = split(read_text(dir_ / "cmp" / "summary.csv"), '\n');
  ASSERT_EQ(lines.size(), 3u);
  for (std::size_t r = 1; r < lines.size(); ++r) {
    const auto cells = split(lines[r], ',');
    ASSERT_GE(cells.size(), 3u);
    EXPECT_EQ(cells[2], "stopped") << lines[r];
  }
}

// SIGTERM in the middle: the runs in progress stop at their next period, those not started are
// skipped, and the table, each stopped run's outputs and exit status 3 remain (nothing
// half-written).
TEST_F(compare_cli, SigtermStopsTheRunsAndKeepsTheTable) {
  // The signal goes once cadapt has its handler (not after a fixed sleep: on a busy machine it
  // came before it); 600 s of simulated time per run cannot end before it. Whether a run had
  // started by then does not matter: stopped or not run, the table is there.
  cadapt::test::CliOptions o;
  o.cwd = dir_;
  const pid_t pid = cadapt::test::start_cli({"compare", "--no-plots", "-q", "--jobs", "2", "--out",
                                             "cmp", "--set", "simulation.duration=600"},
                                            o, dir_ / ".stdout", dir_ / ".stderr");
  const int status = cadapt::test::signal_when_caught(pid, SIGTERM);
  EXPECT_EQ(status, 3) << read_text(dir_ / ".stderr");
  ASSERT_TRUE(fs::is_regular_file(dir_ / "cmp" / "summary.csv")) << read_text(dir_ / ".stderr");
  const auto lines = split(read_text(dir_ / "cmp" / "summary.csv"), '\n');
  ASSERT_EQ(lines.size(), 9u);  // header + 8 rows (6 types, 2 more adaptation laws)
  int stopped = 0, not_run = 0;
  for (std::size_t r = 1; r < lines.size(); ++r) {
    const auto cells = split(lines[r], ',');
    ASSERT_GE(cells.size(), 3u);
    if (cells[2] == "stopped") {
      ++stopped;
      const std::string m = read_text(dir_ / "cmp" / "runs" / cells[0] / cells[1] / "metrics.json");
      EXPECT_NE(m.find("\"stop_reason\": \"interrupted\""), std::string::npos) << cells[1];
    }
    not_run += cells[2] == "not run";
  }
  EXPECT_EQ(stopped + not_run, 8) << read_text(dir_ / "cmp" / "summary.csv");
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_EQ(e.path().filename().string().find(".cmp.tmp"), std::string::npos) << e.path();
  }
}

}  // namespace
