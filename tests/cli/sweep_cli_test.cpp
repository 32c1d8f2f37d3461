// `cadapt sweep` end to end: its rows equal the runs made one by one with `cadapt simulate`
// (metrics.json and log.csv byte for byte, and the numbers of the row), the draws and seeds,
// stopped points as rows, bad input refused before anything runs, and Ctrl-C then --resume:
// no point run twice or lost.

#include <gtest/gtest.h>
#include <signal.h>
#include <yaml-cpp/yaml.h>

#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cadapt/sim/mujoco_plant.hpp"
#include "cli_runner.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using cadapt::test::CliTest;
using cadapt::test::has;
using cadapt::test::read_text;

namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string l; std::getline(ss, l);) out.push_back(l);
  return out;
}

// The cells of a CSV line (a quoted cell kept with its quotes).
std::vector<std::string> cells_of(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (const char c : line) {
    if (c == '"') quoted = !quoted;
    if (c == ',' && !quoted) {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

std::size_t column(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return i;
  }
  ADD_FAILURE() << "no column " << name;
  return 0;
}

// sweep.csv without its wall_time column (the only one that is not a result of the run).
std::string without_wall_time(const std::string& csv) {
  const auto lines = lines_of(csv);
  const std::size_t w = column(cells_of(lines.at(0)), "wall_time");
  std::string out;
  for (const auto& l : lines) {
    auto c = cells_of(l);
    c.erase(c.begin() + static_cast<long>(w));
    for (std::size_t i = 0; i < c.size(); ++i) out += (i ? "," : "") + c[i];
    out += "\n";
  }
  return out;
}

class sweep_cli : public CliTest {
 protected:
  const std::vector<std::string> short_run{"--set", "simulation.duration=0.3", "--no-plots",
                                           "--quiet"};
  std::vector<std::string> with(std::vector<std::string> a) const {
    a.insert(a.end(), short_run.begin(), short_run.end());
    return a;
  }
};

TEST_F(sweep_cli, RowsEqualTheRunsMadeOneByOne) {
  const auto r =
      run(with({"sweep", "--grid", "plant.friction.model=paper,lugre", "--grid",
                "controller.gains.lambda_f=20,40", "--controllers", "composite_friction,pd_gravity",
                "--keep-runs", "--out", "s", "-j", "2"}));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = lines_of(read_text(dir_ / "s/sweep.csv"));
  ASSERT_EQ(lines.size(), 9u);  // 2 x 2 x 2 points, in point order
  const auto header = cells_of(lines[0]);
  // The last point: lugre, lambda_f 40, pd_gravity; the second: paper, 20, pd_gravity.
  const std::vector<std::pair<int, std::vector<std::string>>> points = {
      {1,
       {"plant.friction.model=paper", "controller.gains.lambda_f=20",
        "controller.type=pd_gravity"}},
      {6,
       {"plant.friction.model=lugre", "controller.gains.lambda_f=40",
        "controller.type=composite_friction"}}};
  for (const auto& [i, sets] : points) {
    std::vector<std::string> args{"simulate", "--out", "one" + std::to_string(i), "--no-plots",
                                  "--quiet",  "--set", "simulation.duration=0.3"};
    for (const auto& s : sets) {
      args.push_back("--set");
      args.push_back(s);
    }
    ASSERT_EQ(run(args).status, 0);
    const fs::path one = dir_ / ("one" + std::to_string(i));
    const fs::path kept = dir_ / "s/runs" / std::to_string(i);
    EXPECT_EQ(read_text(kept / "metrics.json"), read_text(one / "metrics.json")) << i;
    EXPECT_EQ(read_text(kept / "log.csv"), read_text(one / "log.csv")) << i;
    // The row's numbers are metrics.json's, to the last bit.
    const YAML::Node m = YAML::LoadFile((one / "metrics.json").string());
    const auto row = cells_of(lines[static_cast<std::size_t>(i) + 1]);
    ASSERT_EQ(row.size(), header.size());
    EXPECT_EQ(row[0], std::to_string(i));
    EXPECT_EQ(row[column(header, "status")], "completed");
    for (int j = 0; j < 2; ++j) {
      for (const char* key : {"rms_error_tail", "max_abs_tau", "rms_error"}) {
        const std::string cell =
            row[column(header, std::string(key) + "_" + std::to_string(j + 1))];
        EXPECT_EQ(std::stod(cell), m[key][j].as<double>()) << key << " point " << i;
      }
    }
  }
  // The same study without --keep-runs (nothing written but the table): the same rows.
  ASSERT_EQ(run(with({"sweep", "--grid", "plant.friction.model=paper,lugre", "--grid",
                      "controller.gains.lambda_f=20,40", "--controllers",
                      "composite_friction,pd_gravity", "--out", "t", "-j", "1"}))
                .status,
            0);
  EXPECT_EQ(without_wall_time(read_text(dir_ / "t/sweep.csv")),
            without_wall_time(read_text(dir_ / "s/sweep.csv")));
  EXPECT_FALSE(fs::exists(dir_ / "t/runs"));
  // The study's page: the table per controller, linked to the table.
  const std::string page = read_text(dir_ / "s/report.html");
  EXPECT_TRUE(has(page, "Per controller") && has(page, "pd_gravity") && has(page, "sweep.csv"));
}

TEST_F(sweep_cli, DrawsAndSeedsAreSeededAndInBounds) {
  for (const char* out : {"a", "b"}) {
    ASSERT_EQ(
        run(with({"sweep", "--random", "plant.payload.mass=uniform(0.5,2)", "--random",
                  "controller.gains.lambda_f=log_uniform(10,100)", "--samples", "3", "--seeds", "2",
                  "--set", "controller.initial.theta_from=nominal", "--out", out}))
            .status,
        0);
  }
  EXPECT_EQ(read_text(dir_ / "a/sweep.json"), read_text(dir_ / "b/sweep.json"));
  const auto lines = lines_of(read_text(dir_ / "a/sweep.csv"));
  ASSERT_EQ(lines.size(), 7u);
  const auto header = cells_of(lines[0]);
  std::set<std::string> masses;
  for (std::size_t l = 1; l < lines.size(); ++l) {
    const auto row = cells_of(lines[l]);
    const double mass = std::stod(row[column(header, "plant.payload.mass")]);
    const double lf = std::stod(row[column(header, "controller.gains.lambda_f")]);
    EXPECT_TRUE(mass > 0.5 && mass < 2.0) << mass;
    EXPECT_TRUE(lf > 10.0 && lf < 100.0) << lf;
    masses.insert(row[column(header, "plant.payload.mass")]);
    EXPECT_EQ(row[column(header, "seed")], std::to_string((l - 1) % 2 + 1));
    EXPECT_EQ(row[column(header, "sample")], std::to_string((l - 1) / 2));
  }
  EXPECT_EQ(masses.size(), 3u);  // one draw per sample, shared by its seeds
  // The seed is a key of the run: seeds 1 and 2 of a sample give other initial estimates.
  const auto r1 = cells_of(lines[1]), r2 = cells_of(lines[2]);
  EXPECT_NE(r1[column(header, "theta_error_norm_final")],
            r2[column(header, "theta_error_norm_final")]);
}

TEST_F(sweep_cli, AStoppedPointIsARow) {
  const auto r =
      run(with({"sweep", "--grid", "safety.max_tracking_error=[1e-5,1e-5],[1,1]", "--out", "s"}));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = lines_of(read_text(dir_ / "s/sweep.csv"));
  ASSERT_EQ(lines.size(), 3u);
  const auto header = cells_of(lines[0]);
  const auto stopped = cells_of(lines[1]), completed = cells_of(lines[2]);
  EXPECT_EQ(stopped[column(header, "status")], "stopped");
  EXPECT_EQ(stopped[column(header, "stop_reason")], "tracking_error");
  EXPECT_EQ(completed[column(header, "status")], "completed");
  EXPECT_EQ(stopped[column(header, "safety.max_tracking_error")], "\"[1e-5,1e-5]\"");
}

TEST_F(sweep_cli, BadInputIsRefusedBeforeAnythingRuns) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--grid", "controller.gains.no_such_key=1,2"}, "no_such_key"},
      {{"--grid", "plant.payload.mass="}, "plant.payload.mass: an empty list"},
      {{"--grid", "plant.payload.mass=1,,2"}, "an empty item"},
      {{"--grid", "plant.payload.mass=1,-2"}, "plant.payload.mass"},
      {{"--random", "plant.payload.mass=uniform(2,1)", "--samples", "2"}, "a < b"},
      {{"--random", "plant.payload.mass=normal(1,0)", "--samples", "2"}, "standard deviation"},
      {{"--random", "plant.payload.mass=log_uniform(0,1)", "--samples", "2"}, "> 0"},
      {{"--random", "plant.payload.mass=beta(1,2)", "--samples", "2"}, "unknown distribution"},
      {{"--random", "plant.payload.mass=uniform(0,1)"}, "--samples"},
      {{"--grid", "plant.payload.mass=0,1", "--seeds", "500001"}, "1000002 points"},
      {{"--grid", "plant.payload.mass=0,1", "--grid", "plant.payload.mass=2"}, "swept twice"},
      {{"--controllers", "composite_friction,nope"}, "controller.type"},
      // load_config accepts it, building the run does not (a payload needs the analytic plant;
      // a build without MuJoCo stops at the backend itself).
      {{"--grid", "plant.backend=analytic,mujoco", "--set", "plant.payload.mass=0.5"},
       cadapt::mujoco_available()
           ? "point 1 (--set plant.backend=mujoco): plant.payload.mass"
           : "point 1 (--set plant.backend=mujoco): plant.backend: mujoco: this "
             "build of cadapt has no MuJoCo"},
  };
  for (const auto& [args, message] : cases) {
    std::vector<std::string> a{"sweep", "--out", "never"};
    a.insert(a.end(), args.begin(), args.end());
    const auto r = run(with(a));
    EXPECT_EQ(r.status, 2) << message << ": " << r.err;
    EXPECT_TRUE(has(r.err, message)) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "never")) << message;
  }
  // A non-empty folder is not a new study's.
  fs::create_directories(dir_ / "full");
  std::ofstream(dir_ / "full/x") << "x";
  const auto r = run(with({"sweep", "--out", "full"}));
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "--resume")) << r.err;
}

// --resume checks sweep.json as a new study's options are checked, and refuses a study whose
// configuration files now say something else (the rows would mix two studies).
TEST_F(sweep_cli, ResumeChecksTheDefinitionAndItsConfiguration) {
  fs::copy_file(fs::path(CADAPT_SOURCE_DIR) / "configs/paper.yaml", dir_ / "c.yaml");
  ASSERT_EQ(
      run(with({"sweep", "c.yaml", "--grid", "plant.payload.mass=0,0.5", "--out", "s"})).status, 0);
  EXPECT_EQ(run({"sweep", "--resume", "--out", "s", "--quiet", "--no-plots"}).status, 0);
  // The configuration edited after the study was made.
  std::string yaml = read_text(dir_ / "c.yaml");
  const auto at = yaml.find("torque_limits: [200, 30]");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, 24, "torque_limits: [90, 30]");
  std::ofstream(dir_ / "c.yaml") << yaml;
  auto r = run({"sweep", "--resume", "--out", "s", "--quiet", "--no-plots"});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "no longer") && has(r.err, "torque_limits")) << r.err;
  // A sweep.json whose numbers do not hold together: random keys without samples.
  fs::copy_file(fs::path(CADAPT_SOURCE_DIR) / "configs/paper.yaml", dir_ / "c.yaml",
                fs::copy_options::overwrite_existing);
  ASSERT_EQ(run(with({"sweep", "c.yaml", "--random", "plant.payload.mass=uniform(0,1)", "--samples",
                      "1", "--out", "u"}))
                .status,
            0);
  std::string u = read_text(dir_ / "u/sweep.json");
  u.replace(u.find("\"samples\": 1"), 12, "\"samples\": 0");
  const auto d = u.find("\"draws\": [");
  u.replace(d, u.find("\n", d) - d, "\"draws\": [],");
  std::ofstream(dir_ / "u/sweep.json") << u;
  r = run({"sweep", "--resume", "--out", "u", "--quiet", "--no-plots"});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "--samples")) << r.err;
  // Options of another study are refused, not ignored (even given at their defaults).
  for (const std::vector<std::string>& extra :
       {std::vector<std::string>{"--random-seed", "1"}, {"--seed-key", "x"}, {"--force"}}) {
    auto a = std::vector<std::string>{"sweep", "--resume", "--out", "s", "--quiet"};
    a.insert(a.end(), extra.begin(), extra.end());
    r = run(a);
    EXPECT_EQ(r.status, 2) << extra[0] << ": " << r.err;
    EXPECT_TRUE(has(r.err, "--resume")) << r.err;
  }
}

// The stopped points are counted from the status column, whatever the other cells hold.
TEST_F(sweep_cli, StoppedPointsAreCountedByTheirStatus) {
  const auto r = run({"sweep", "--grid", "scenario.name=\"a,completed,b\"", "--grid",
                      "safety.max_tracking_error=[1e-5,1e-5]", "--out", "s", "--no-plots", "--set",
                      "simulation.duration=0.3"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.out, "1 stopped early")) << r.out;
}

TEST_F(sweep_cli, InterruptedThenResumedRunsEveryPointOnce) {
  const std::vector<std::string> study{"sweep",
                                       "--grid",
                                       "plant.payload.mass=0,0.5,1,1.5",
                                       "--seeds",
                                       "9",
                                       "--set",
                                       "simulation.duration=8",
                                       "--set",
                                       "controller.initial.theta_from=nominal",
                                       "--no-plots",
                                       "-j",
                                       "1"};
  auto first = study;
  first.insert(first.end(), {"--out", "s", "--quiet"});
  cadapt::test::CliOptions o;
  o.cwd = dir_;
  const pid_t pid = cadapt::test::start_cli(first, o, io_ / "out1", io_ / "err1");
  // The stop comes after the first row (not after a sleep): some points are done, some not.
  const fs::path csv = dir_ / "s/sweep.csv";
  ASSERT_TRUE(cadapt::test::eventually([&] { return lines_of(read_text(csv)).size() >= 2; }));
  ASSERT_EQ(cadapt::test::signal_when_caught(pid, SIGINT), 3) << read_text(io_ / "err1");
  EXPECT_TRUE(has(read_text(io_ / "err1"), "--resume")) << read_text(io_ / "err1");
  EXPECT_FALSE(fs::exists(dir_ / "s/report.html"));  // the page is the finished study's
  const auto before = lines_of(read_text(csv));
  const std::size_t done = before.size() - 1;
  ASSERT_GE(done, 1u);
  std::printf("%zu of 36 points done at the signal\n", done);
  ASSERT_LT(done, 36u) << "the study ended before the signal: make it longer";
  // Resume: only the missing points run; the finished rows stay as they were (their wall
  // times too: they were not run again).
  const auto r = run({"sweep", "--resume", "--out", "s"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.out, std::to_string(36 - done) + " run now")) << r.out;
  EXPECT_TRUE(has(r.out, std::to_string(done) + " found done")) << r.out;
  const auto after = lines_of(read_text(csv));
  ASSERT_EQ(after.size(), 37u);
  std::set<std::string> points;
  for (std::size_t l = 1; l < after.size(); ++l) {
    EXPECT_EQ(cells_of(after[l])[0], std::to_string(l - 1));  // each once, in order
    points.insert(cells_of(after[l])[0]);
  }
  EXPECT_EQ(points.size(), 36u);
  for (std::size_t l = 1; l < before.size(); ++l) {
    EXPECT_NE(std::find(after.begin(), after.end(), before[l]), after.end()) << before[l];
  }
  // And the table is the uninterrupted study's.
  auto whole = study;
  whole.insert(whole.end(), {"--out", "w", "--quiet"});
  ASSERT_EQ(run(whole).status, 0);
  EXPECT_EQ(without_wall_time(read_text(csv)), without_wall_time(read_text(dir_ / "w/sweep.csv")));
  // A resume of a finished study runs nothing.
  const auto again = run({"sweep", "--resume", "--out", "s"});
  EXPECT_EQ(again.status, 0);
  EXPECT_TRUE(has(again.out, "0 run now")) << again.out;
}

}  // namespace
