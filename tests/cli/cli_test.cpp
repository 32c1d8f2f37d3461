// The `cadapt` executable end to end: output files of `simulate`, output-folder rules, `model`
// numerics, `config`, exit statuses and help. Each test runs in a fresh folder under /tmp.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cadapt/config/config.hpp"
#include "cli_runner.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace cadapt {
namespace {

using test::max_abs_diff;

struct Result {
  int status = -1;  ///< exit status (WEXITSTATUS), or -1 if the process did not exit normally
  std::string out, err;
};

using cadapt::test::read_text;

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::stringstream ss(s);
  while (std::getline(ss, item, sep)) out.push_back(item);
  return out;
}

bool contains(const std::string& hay, const std::string& needle) {
  return hay.find(needle) != std::string::npos;
}

Mat to_mat(const YAML::Node& n) {
  EXPECT_TRUE(n.IsSequence());
  const auto rows = static_cast<Eigen::Index>(n.size());
  const auto cols = rows ? static_cast<Eigen::Index>(n[0].size()) : 0;
  Mat m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const YAML::Node row = n[static_cast<std::size_t>(i)];
    EXPECT_EQ(static_cast<Eigen::Index>(row.size()), cols);
    for (Eigen::Index j = 0; j < cols; ++j) m(i, j) = row[static_cast<std::size_t>(j)].as<double>();
  }
  return m;
}

Vec to_vec(const YAML::Node& n) {
  EXPECT_TRUE(n.IsSequence());
  Vec v(static_cast<Eigen::Index>(n.size()));
  for (std::size_t i = 0; i < n.size(); ++i) v[static_cast<Eigen::Index>(i)] = n[i].as<double>();
  return v;
}

class cli : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/cadapt_cli_test_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr) << "mkdtemp failed";
    dir_ = tmpl;
    io_ = dir_ / ".io";
    fs::create_directories(io_);
    ASSERT_TRUE(fs::exists(CADAPT_CLI)) << CADAPT_CLI << " not built";
  }
  void TearDown() override {
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }

  /// Runs `cadapt <args>` in `cwd` (default: the temp folder); captures stdout and stderr.
  Result run(const std::string& args, const fs::path& cwd = {}) {
    const fs::path where = cwd.empty() ? dir_ : cwd;
    const fs::path out = io_ / "stdout", err = io_ / "stderr";
    const std::string cmd = "cd " + quote(where.string()) + " && " + quote(CADAPT_CLI) + " " +
                            args + " > " + quote(out.string()) + " 2> " + quote(err.string()) +
                            " < /dev/null";
    const int raw = std::system(cmd.c_str());
    Result r;
    r.status = (raw != -1 && WIFEXITED(raw)) ? WEXITSTATUS(raw) : -1;
    r.out = read_text(out);
    r.err = read_text(err);
    return r;
  }

  fs::path dir_, io_;
};

// ---------------------------------------------------------------------------------------------
// simulate: the files of a run
// ---------------------------------------------------------------------------------------------

TEST_F(cli, SimulateWritesLogMetricsAndConfig) {
  const fs::path out = dir_ / "run";
  const Result r =
      run("simulate --out " + quote(out.string()) + " --no-plots --set simulation.duration=2");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"log.csv", "metrics.json", "config.yaml"}) {
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f << " missing";
  }
  EXPECT_FALSE(fs::exists(out / "figures")) << "--no-plots must not write figures/";
  EXPECT_TRUE(contains(r.out, out.string())) << "summary should name the results folder:\n"
                                             << r.out;

  // --- log.csv ---
  const auto lines = split(read_text(out / "log.csv"), '\n');
  ASSERT_FALSE(lines.empty());
  const auto header = split(lines[0], ',');
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) {
    EXPECT_TRUE(col.emplace(header[i], i).second) << "duplicate column " << header[i];
  }
  for (const char* c :
       {"t",      "q1",     "q2",  "qd1", "qd2", "dq1", "dq2", "tau1", "tau2", "theta1", "theta2",
        "theta3", "theta4", "fc1", "fc2", "fv1", "fv2", "s1",  "s2",   "e1",   "e2",     "V"}) {
    EXPECT_TRUE(col.count(c)) << "log.csv lacks column " << c << "; header: " << lines[0];
  }
  ASSERT_TRUE(col.count("t"));
  EXPECT_EQ(header[0], "t");
  const std::size_t rows = lines.size() - 1;
  EXPECT_EQ(rows, 2001u) << "duration / T_s + 1 rows expected";
  double t_prev = -1.0;
  for (std::size_t k = 1; k < lines.size(); ++k) {
    const auto cells = split(lines[k], ',');
    ASSERT_EQ(cells.size(), header.size()) << "row " << k;
    for (std::size_t j = 0; j < cells.size(); ++j) {
      char* end = nullptr;
      const double v = std::strtod(cells[j].c_str(), &end);
      ASSERT_TRUE(end != cells[j].c_str() && *end == '\0' && std::isfinite(v))
          << "row " << k << " column " << header[j] << ": '" << cells[j] << "'";
    }
    const double t = std::strtod(cells[0].c_str(), nullptr);
    EXPECT_NEAR(t, static_cast<double>(k - 1) * 1e-3, 1e-9) << "row " << k;
    EXPECT_GT(t, t_prev);
    t_prev = t;
  }
  EXPECT_NEAR(t_prev, 2.0, 1e-9);
  // At t = 0 the arm rests at q(0) = q_d(0) = 0 and the estimates are 0 (docs/theory.md §2.4).
  const auto first = split(lines[1], ',');
  for (const char* c : {"q1", "q2", "qd1", "qd2", "theta1", "fc1", "fv2"}) {
    EXPECT_EQ(std::strtod(first[col.at(c)].c_str(), nullptr), 0.0) << c;
  }

  // --- metrics.json ---
  YAML::Node m;
  ASSERT_NO_THROW(m = YAML::LoadFile((out / "metrics.json").string()));
  ASSERT_TRUE(m.IsMap());
  const std::map<std::string, std::size_t> sizes{
      {"rms_error", 2},          {"max_abs_error", 2}, {"rms_error_tail", 2},
      {"max_abs_error_tail", 2}, {"rms_tau", 2},       {"max_abs_tau", 2},
      {"theta_final", 4},        {"theta_true", 4},    {"theta_rel_error", 4},
      {"fc_final", 2},           {"fv_final", 2}};
  for (const auto& [key, n] : sizes) {
    ASSERT_TRUE(m[key].IsDefined()) << "metrics.json lacks " << key;
    ASSERT_TRUE(m[key].IsSequence()) << key;
    EXPECT_EQ(m[key].size(), n) << key;
    for (std::size_t i = 0; i < m[key].size(); ++i) {
      EXPECT_TRUE(std::isfinite(m[key][i].as<double>())) << key << "[" << i << "]";
    }
  }
  EXPECT_EQ(m["duration"].as<double>(), 2.0);
  // θ* of docs/theory.md §2.3, and the metrics' internal consistency.
  const Vec theta_true = to_vec(m["theta_true"]);
  const Vec theta_spec = (Vec(4) << 0.852507, 0.18, 0.0358, 2.379).finished();
  EXPECT_LE(max_abs_diff(theta_true, theta_spec), 1e-12);
  const Vec theta_final = to_vec(m["theta_final"]);
  const Vec rel = to_vec(m["theta_rel_error"]);
  for (Eigen::Index i = 0; i < 4; ++i) {
    EXPECT_NEAR(rel[i], (theta_final[i] - theta_true[i]) / theta_true[i], 1e-12);
  }
  for (std::size_t j = 0; j < 2; ++j) {
    EXPECT_LE(m["rms_error"][j].as<double>(), m["max_abs_error"][j].as<double>());
    EXPECT_LE(m["rms_error_tail"][j].as<double>(), m["max_abs_error_tail"][j].as<double>());
    EXPECT_LE(m["max_abs_error_tail"][j].as<double>(), m["max_abs_error"][j].as<double>());
    EXPECT_LE(m["rms_tau"][j].as<double>(), m["max_abs_tau"][j].as<double>());
    EXPECT_GT(m["max_abs_tau"][j].as<double>(), 0.0);
  }

  // --- config.yaml ---
  Config c;
  ASSERT_NO_THROW(c = load_config((out / "config.yaml").string()));
  EXPECT_EQ(c.simulation.duration, 2.0);
  EXPECT_EQ(to_yaml(c), to_yaml(load_config("", {"simulation.duration=2"})));
}

TEST_F(cli, SimulateFromConfigFileWithOverride) {
  const fs::path cfg = dir_ / "short.yaml";
  std::ofstream(cfg) << "simulation:\n  duration: 5\nlog:\n  decimation: 10\n";
  const fs::path out = dir_ / "run";
  const Result r = run("simulate " + quote(cfg.string()) + " --out " + quote(out.string()) +
                       " --no-plots --quiet --set simulation.duration=0.5");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "") << "--quiet prints nothing";
  const auto lines = split(read_text(out / "log.csv"), '\n');
  EXPECT_EQ(lines.size(), 1u + 51u) << "0.5 s at 1 ms, every 10th period: 51 rows";
  const Config c = load_config((out / "config.yaml").string());
  EXPECT_EQ(c.simulation.duration, 0.5);
  EXPECT_EQ(c.log.decimation, 10);
}

TEST_F(cli, SimulateRendersFigures) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "gnuplot not installed";
  }
  const fs::path out = dir_ / "run";
  const Result r = run("simulate --out " + quote(out.string()) + " --set simulation.duration=3");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(contains(r.err, "warning")) << r.err;
  const fs::path figs = out / "figures";
  ASSERT_TRUE(fs::is_directory(figs));
  std::map<std::string, int> per_ext;
  std::map<int, std::set<std::string>> per_number;
  for (const auto& e : fs::directory_iterator(figs)) {
    const std::string name = e.path().filename().string();
    const std::string ext = e.path().extension().string();
    if (ext != ".png" && ext != ".svg") continue;
    ASSERT_EQ(name.rfind("fig", 0), 0u) << name;
    const int number = std::stoi(name.substr(3, 2));
    EXPECT_TRUE(per_number[number].insert(ext).second) << "two " << ext << " for fig" << number;
    ++per_ext[ext];
    EXPECT_GT(fs::file_size(e.path()), 1000u) << name << " is (almost) empty";
    const std::string head = read_text(e.path()).substr(0, 400);
    if (ext == ".png") {
      EXPECT_EQ(head.substr(1, 3), "PNG") << name << " is not a PNG";
    } else {
      EXPECT_TRUE(contains(head, "<svg")) << name << " is not an SVG";
    }
  }
  EXPECT_EQ(per_ext[".png"], 12);
  EXPECT_EQ(per_ext[".svg"], 12);
  for (int n = 4; n <= 15; ++n) {
    EXPECT_EQ(per_number[n], (std::set<std::string>{".png", ".svg"})) << "fig" << n;
  }
  EXPECT_FALSE(fs::exists(figs / "gnuplot.log")) << "gnuplot reported problems";
}

// ---------------------------------------------------------------------------------------------
// Output folder rules
// ---------------------------------------------------------------------------------------------

TEST_F(cli, RefusesNonEmptyOutUnlessForced) {
  const fs::path out = dir_ / "results";
  fs::create_directories(out);
  const fs::path precious = out / "precious.txt";
  std::ofstream(precious) << "do not delete";

  const std::string args =
      "simulate --out " + quote(out.string()) + " --no-plots --set simulation.duration=1";
  const Result refused = run(args);
  EXPECT_EQ(refused.status, 2) << refused.err;
  EXPECT_TRUE(contains(refused.err, "--force")) << refused.err;
  EXPECT_EQ(read_text(precious), "do not delete");
  EXPECT_FALSE(fs::exists(out / "log.csv"));
  // Nothing left behind beside it either (no staging folder).
  for (const auto& e : fs::directory_iterator(dir_)) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "results" || name == ".io") << "left behind: " << name;
  }

  const Result forced = run(args + " --force");
  ASSERT_EQ(forced.status, 0) << forced.err;
  EXPECT_FALSE(fs::exists(precious)) << "--force replaces the folder";
  EXPECT_TRUE(fs::is_regular_file(out / "log.csv"));
  EXPECT_TRUE(fs::is_regular_file(out / "metrics.json"));
  for (const auto& e : fs::directory_iterator(dir_)) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "results" || name == ".io") << "left behind: " << name;
  }
}

TEST_F(cli, EmptyExistingOutIsAccepted) {
  const fs::path out = dir_ / "empty";
  fs::create_directories(out);
  const Result r =
      run("simulate --out " + quote(out.string()) + " --no-plots --set simulation.duration=1");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(out / "log.csv"));
}

TEST_F(cli, OutMayBeNestedButNotAFile) {
  const fs::path nested = dir_ / "a" / "b" / "c";
  const Result r =
      run("simulate --out " + quote(nested.string()) + " --no-plots --set simulation.duration=1");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(nested / "log.csv"));

  const fs::path file = dir_ / "a_file";
  std::ofstream(file) << "x";
  const Result f =
      run("simulate --out " + quote(file.string()) + " --no-plots --set simulation.duration=1");
  EXPECT_EQ(f.status, 2);
  EXPECT_TRUE(contains(f.err, "not a folder")) << f.err;
  EXPECT_EQ(read_text(file), "x");
}

TEST_F(cli, DefaultOutputFolderIsNewPerRunWithLatestLink) {
  const fs::path cwd = dir_ / "work";
  fs::create_directories(cwd);
  const fs::path base = cwd / "out" / "paper";
  auto runs = [&] {
    std::set<std::string> names;
    if (!fs::exists(base)) return names;
    for (const auto& e : fs::directory_iterator(base)) {
      const std::string name = e.path().filename().string();
      if (name != "latest") names.insert(name);
    }
    return names;
  };
  const std::string args = "simulate --no-plots --set simulation.duration=1";

  const Result first = run(args, cwd);
  ASSERT_EQ(first.status, 0) << first.err;
  const auto after_first = runs();
  ASSERT_EQ(after_first.size(), 1u);

  const Result second = run(args, cwd);
  ASSERT_EQ(second.status, 0) << second.err;
  const auto after_second = runs();
  ASSERT_EQ(after_second.size(), 2u) << "the second run must not reuse the first folder";
  std::string newest;
  for (const auto& n : after_second) {
    if (!after_first.count(n)) newest = n;
  }
  ASSERT_FALSE(newest.empty());
  for (const auto& n : after_second) {
    EXPECT_NE(n[0], '.') << "staging folder left behind: " << n;
    EXPECT_TRUE(fs::is_regular_file(base / n / "log.csv")) << n;
    EXPECT_TRUE(fs::is_regular_file(base / n / "metrics.json")) << n;
    EXPECT_TRUE(fs::is_regular_file(base / n / "config.yaml")) << n;
  }

  const fs::path latest = base / "latest";
  ASSERT_TRUE(fs::exists(latest)) << "out/paper/latest missing";
  EXPECT_TRUE(fs::is_directory(latest));
  EXPECT_TRUE(fs::is_regular_file(latest / "log.csv"));
  EXPECT_EQ(fs::canonical(latest), fs::canonical(base / newest)) << "latest must be the newest run";
}

// A run the supervisor stops: the summary says how long it ran of how long, why, and that it has
// no tail statistics (it stopped before the tail began); exit 3.
TEST_F(cli, AStoppedRunSaysHowLongItRanAndWhatItsTailCovers) {
  const Result r = run("simulate --out " + quote((dir_ / "stopped").string()) +
                       " --no-plots --set simulation.duration=10 --set "
                       "safety.max_tracking_error=[0.002,0.002]");
  ASSERT_EQ(r.status, 3) << r.err;
  EXPECT_TRUE(contains(r.out, "of 10 s (stopped: tracking_error, joint ")) << r.out;
  EXPECT_TRUE(contains(r.out, "t >= 6.667 s: none, the run stopped before it")) << r.out;
  EXPECT_FALSE(contains(r.out, "nan")) << r.out;
  EXPECT_FALSE(contains(r.out, "10 s at 1000 Hz")) << r.out;
}

// SIGINT in the middle of `simulate`: the run stops at its next period and keeps everything up to
// there (log, metrics with status "stopped" and stop_reason "interrupted"), exit status 3. The
// signal goes once cadapt has its handler (not after a fixed sleep); 600 s of simulated time
// cannot end before it on any machine.
TEST_F(cli, SigintStopsSimulateAndKeepsTheResults) {
  test::CliOptions o;
  o.cwd = dir_;
  const pid_t pid = test::start_cli(
      {"simulate", "--no-plots", "-q", "--out", "run", "--set", "simulation.duration=600"}, o,
      dir_ / ".out", dir_ / ".err");
  EXPECT_EQ(test::signal_when_caught(pid, SIGINT), 3) << read_text(dir_ / ".err");
  const YAML::Node m = YAML::LoadFile((dir_ / "run" / "metrics.json").string());
  EXPECT_EQ(m["status"].as<std::string>(), "stopped");
  EXPECT_EQ(m["stop_reason"].as<std::string>(), "interrupted");
  // 0 when the signal came before the first period (a busy machine): still the stopped run.
  const double t = m["stop_time"].as<double>();
  EXPECT_GE(t, 0.0);
  EXPECT_LT(t, 600.0);
  // One log row per period up to the stop (the stop's own row included).
  const auto rows = split(read_text(dir_ / "run" / "log.csv"), '\n');
  EXPECT_EQ(static_cast<long>(rows.size()) - 1, std::lround(t / 1e-3) + 1);
}

// Runs started in the same second that end in a different order: each keeps its own folder
// (a commit once replaced the folder a concurrent run had just moved into place).
TEST_F(cli, ConcurrentDefaultRunsKeepEveryResult) {
  const fs::path cwd = dir_ / "work";
  fs::create_directories(cwd);
  std::string cmd = "cd " + quote(cwd.string()) + " && (";
  for (int d : {3, 1, 2}) {
    cmd += quote(CADAPT_CLI) +
           " simulate --no-plots -q --set simulation.duration=" + std::to_string(d) +
           " > /dev/null 2>&1 & ";
  }
  cmd += "wait)";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::multiset<double> durations;
  for (const auto& e : fs::directory_iterator(cwd / "out" / "paper")) {
    const std::string name = e.path().filename().string();
    if (name == "latest") continue;
    EXPECT_NE(name[0], '.') << "staging folder left behind: " << name;
    ASSERT_TRUE(fs::is_regular_file(e.path() / "metrics.json")) << name;
    durations.insert(YAML::LoadFile((e.path() / "metrics.json").string())["duration"].as<double>());
  }
  EXPECT_EQ(durations, (std::multiset<double>{1.0, 2.0, 3.0}));
}

// ---------------------------------------------------------------------------------------------
// model
// ---------------------------------------------------------------------------------------------

TEST_F(cli, ModelJsonIsConsistent) {
  const Result r = run("model --q 0.3,-0.7 --dq 1.1,0.4");
  ASSERT_EQ(r.status, 0) << r.err;
  YAML::Node j;
  ASSERT_NO_THROW(j = YAML::Load(r.out)) << r.out;
  for (const char* k : {"M", "C", "g", "theta", "Y_p", "Y_h", "Y_SL"}) {
    ASSERT_TRUE(j[k].IsDefined()) << "missing " << k << " in\n" << r.out;
  }
  const Mat M = to_mat(j["M"]), C = to_mat(j["C"]), Yp = to_mat(j["Y_p"]), Yh = to_mat(j["Y_h"]),
            Y = to_mat(j["Y_SL"]);
  const Vec g = to_vec(j["g"]), theta = to_vec(j["theta"]);
  ASSERT_EQ(M.rows(), 2);
  ASSERT_EQ(M.cols(), 2);
  ASSERT_EQ(C.rows(), 2);
  ASSERT_EQ(C.cols(), 2);
  ASSERT_EQ(g.size(), 2);
  ASSERT_EQ(theta.size(), 4);
  for (const Mat* y : {&Yp, &Yh, &Y}) {
    ASSERT_EQ(y->rows(), 2);
    ASSERT_EQ(y->cols(), 4);
  }
  const Vec q = (Vec(2) << 0.3, -0.7).finished();
  const Vec dq = (Vec(2) << 1.1, 0.4).finished();
  const Vec v = dq, a = Vec::Zero(2);

  // θ* of docs/theory.md §2.3 and the model of §2.2 written out independently.
  EXPECT_LE(max_abs_diff(theta, (Vec(4) << 0.852507, 0.18, 0.0358, 2.379).finished()), 1e-12);
  const double l1 = 0.313, grav = 9.81;
  Mat M_ref(2, 2);
  M_ref << theta[0] + 2 * l1 * theta[1] * std::cos(q[1]), theta[2] + l1 * theta[1] * std::cos(q[1]),
      theta[2] + l1 * theta[1] * std::cos(q[1]), theta[2];
  const double h = l1 * theta[1] * std::sin(q[1]);
  Mat C_ref(2, 2);
  C_ref << -h * dq[1], -h * (dq[0] + dq[1]), h * dq[0], 0.0;
  const Vec g_ref =
      (Vec(2) << theta[3] * grav * std::sin(q[0]) + theta[1] * grav * std::sin(q[0] + q[1]),
       theta[1] * grav * std::sin(q[0] + q[1]))
          .finished();
  EXPECT_LE(max_abs_diff(M, M_ref), 1e-12) << M;
  EXPECT_LE(max_abs_diff(C, C_ref), 1e-12) << C;
  EXPECT_LE(max_abs_diff(g, g_ref), 1e-12) << g;

  EXPECT_LE(max_abs_diff(Y * theta, M * a + C * v + g), 1e-12);
  EXPECT_LE(max_abs_diff(Yp * theta, M * dq), 1e-12);
  EXPECT_LE(max_abs_diff(Yh * theta, g - C.transpose() * dq), 1e-12);
}

TEST_F(cli, ModelUsesVAndA) {
  const Result r = run("model --q -1.2,2.5 --dq 0.7,-1.9 --v 0.2,0.3 --a 1.5,-4");
  ASSERT_EQ(r.status, 0) << r.err;
  const YAML::Node j = YAML::Load(r.out);
  const Mat M = to_mat(j["M"]), C = to_mat(j["C"]), Y = to_mat(j["Y_SL"]);
  const Vec g = to_vec(j["g"]), theta = to_vec(j["theta"]);
  const Vec v = (Vec(2) << 0.2, 0.3).finished(), a = (Vec(2) << 1.5, -4.0).finished();
  EXPECT_LE(max_abs_diff(to_vec(j["v"]), v), 0.0);
  EXPECT_LE(max_abs_diff(to_vec(j["a"]), a), 0.0);
  EXPECT_LE(max_abs_diff(Y * theta, M * a + C * v + g), 1e-12);
}

TEST_F(cli, ModelRejectsBadVectors) {
  const Result one = run("model --q 0.3 --dq 1.1,0.4");
  EXPECT_EQ(one.status, 2);
  EXPECT_TRUE(contains(one.err, "--q")) << one.err;
  const Result junk = run("model --q 0.3,x --dq 1.1,0.4");
  EXPECT_EQ(junk.status, 2);
  EXPECT_TRUE(contains(junk.err, "--q")) << junk.err;
  const Result missing = run("model --q 0.3,0.1");
  EXPECT_EQ(missing.status, 2) << "--dq is required";
}

// ---------------------------------------------------------------------------------------------
// config
// ---------------------------------------------------------------------------------------------

TEST_F(cli, ConfigPrintsTheDefaults) {
  const Result r = run("config");
  ASSERT_EQ(r.status, 0) << r.err;
  Config c;
  ASSERT_NO_THROW(c = parse_config(r.out, {}, "<cadapt config>"));
  EXPECT_EQ(to_yaml(c), to_yaml(resolved(Config{})));
  EXPECT_EQ(r.out, to_yaml(resolved(Config{})));

  const Result s = run("config --set simulation.duration=5 --set controller.update=euler");
  ASSERT_EQ(s.status, 0) << s.err;
  const Config o = parse_config(s.out);
  EXPECT_EQ(o.simulation.duration, 5.0);
  EXPECT_EQ(o.controller.update, Config::Controller::Update::kEuler);
}

TEST_F(cli, ConfigKeysListsEveryKey) {
  const Result r = run("config --keys");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* k : {"simulation.duration", "controller.gains.K_D", "plant.friction.model",
                        "sensors.quantize", "sensors.velocity"}) {
    EXPECT_TRUE(contains(r.out, std::string("`") + k + "`")) << k << " not listed:\n" << r.out;
  }
  for (const auto& k : config_keys()) {
    EXPECT_TRUE(contains(r.out, "`" + k.path + "`")) << k.path << " not listed";
  }
}

// ---------------------------------------------------------------------------------------------
// Exit statuses and help
// ---------------------------------------------------------------------------------------------

TEST_F(cli, UnknownSetKeyIsBadInput) {
  const fs::path out = dir_ / "run";
  const Result r =
      run("simulate --out " + quote(out.string()) + " --no-plots --set simulation.duraton=2");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(contains(r.err, "simulation.duraton")) << r.err;
  EXPECT_TRUE(contains(r.err, "simulation.duration")) << "suggestion expected: " << r.err;
  EXPECT_FALSE(fs::exists(out / "log.csv"));

  const Result c = run("config --set no.such.key=1");
  EXPECT_EQ(c.status, 2);
  EXPECT_TRUE(contains(c.err, "no.such.key")) << c.err;
  EXPECT_EQ(c.out, "");
}

// One bad value per class of range and consistency checks, through the command line: exit status 2,
// the key path and what was expected in the one-line message, and nothing written.
TEST_F(cli, EveryRejectedInputClassIsBadInputNamingTheKey) {
  struct Case {
    std::string set, key, fragment;
  };
  const std::vector<Case> cases{
      {"simulation.duration=0", "simulation.duration", "> 0"},
      {"simulation.sample_time=-1e-3", "simulation.sample_time", "> 0"},
      {"simulation.substeps=0", "simulation.substeps", ">= 1"},
      {"simulation.duration=.inf", "simulation.duration", "finite"},
      {"sensors.encoder_counts=[0, 1000]", "sensors.encoder_counts[0]", "> 0"},
      {"robot.torque_limits=[200, 0]", "robot.torque_limits[1]", "> 0"},
      {"controller.gains.K_D=[[1, 2], [2, 1]]", "controller.gains.K_D", "positive definite"},
      {"controller.gains.Gamma1=[1, 1]", "controller.gains.Gamma1", "4x4"},
      {"controller.update=rk4", "controller.update", "implicit"},
      {"controller.dead_zone=-1", "controller.dead_zone", ">= 0"},
      {"controller.adaptation=rls", "controller.adaptation", "least_squares"},
      {"controller.least_squares.forgetting=-1", "controller.least_squares.forgetting", ">= 0"},
      {"controller.least_squares.gain_bound=0", "controller.least_squares.gain_bound", "> 0"},
      {"controller.least_squares.initial_gain=1e13", "controller.least_squares.initial_gain",
       "<= 1e+12"},
      {"controller.least_squares.prediction_weight=.nan",
       "controller.least_squares.prediction_weight", "finite"},
      {"controller.memory.forgetting=0", "controller.memory.forgetting", "> 0"},
      {"controller.memory.weight=.nan", "controller.memory.weight", "finite"},
      {"controller.memory.weight=-1", "controller.memory.weight", ">= 0"},
      {"safety.position_max=[-4, 4]", "safety.position_max[0]", "lower bound"},
      {"faults=[{joint: 1, at: 1}]", "faults[0].type", "missing (expected nan | glitch"},
      {"faults=[{type: nan, joint: 3, at: 1}]", "faults[0].joint", "1..2, found 3"},
      {"faults=[{type: melt, joint: 1, at: 1}]", "faults[0].type", "found 'melt'"},
      {"plant.model_file=arm.xml", "plant.model_file", "plant.backend: mujoco"},
      {"faults=[{type: nan, joint: 1}]", "faults[0].at", "missing (expected the start time"},
  };
  for (const auto& c : cases) {
    const fs::path out = dir_ / "run";
    const Result r =
        run("simulate --no-plots --out " + quote(out.string()) + " --set " + quote(c.set));
    EXPECT_EQ(r.status, 2) << c.set << ": " << r.err;
    EXPECT_TRUE(contains(r.err, c.key)) << c.set << ": " << r.err;
    EXPECT_TRUE(contains(r.err, c.fragment)) << c.set << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.set;
  }
  // An unreadable file (not testable as root, who reads everything).
  if (::geteuid() != 0) {
    const fs::path locked = dir_ / "locked.yaml";
    std::ofstream(locked) << "simulation:\n  duration: 1\n";
    fs::permissions(locked, fs::perms::none);
    const Result r = run("simulate --no-plots " + quote(locked.string()));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_TRUE(contains(r.err, "cannot open")) << r.err;
  }
}

TEST_F(cli, MalformedConfigFileIsBadInput) {
  const fs::path bad = dir_ / "bad.yaml";
  std::ofstream(bad) << "simulation:\n  duration: [1, 2\nrobot: {\n";
  const fs::path out = dir_ / "run";
  const Result r =
      run("simulate " + quote(bad.string()) + " --out " + quote(out.string()) + " --no-plots");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(contains(r.err, "bad.yaml")) << r.err;
  EXPECT_FALSE(fs::exists(out / "log.csv"));

  const Result c = run("config " + quote(bad.string()));
  EXPECT_EQ(c.status, 2);
  EXPECT_TRUE(contains(c.err, "bad.yaml")) << c.err;

  const fs::path invalid = dir_ / "invalid.yaml";
  std::ofstream(invalid) << "simulation:\n  substeps: 0\n";
  const Result v = run("config " + quote(invalid.string()));
  EXPECT_EQ(v.status, 2);
  EXPECT_TRUE(contains(v.err, "simulation.substeps")) << v.err;
}

TEST_F(cli, MissingConfigFileIsBadInput) {
  const Result r = run("simulate " + quote((dir_ / "nope.yaml").string()) + " --no-plots");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(contains(r.err, "nope.yaml")) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out")) << "no output folder for a failed start";
}

TEST_F(cli, UsageErrorsAreBadInput) {
  EXPECT_EQ(run("").status, 2) << "a subcommand is required";
  EXPECT_EQ(run("frobnicate").status, 2);
  EXPECT_EQ(run("simulate --no-such-option").status, 2);
}

// plant-server and run act on neither faults nor the payload change: they say so.
TEST_F(cli, PlantServerSaysFaultsAndPayloadAreIgnored) {
  const Result r =
      run("plant-server --port 0 --idle 0.1 --set 'faults=[{type: nan, joint: 1, "
          "at: 1}]' --set plant.payload.mass=1");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(contains(r.err, "warning: plant-server: faults:")) << r.err;
  EXPECT_TRUE(contains(r.err, "1 configured fault(s) are ignored")) << r.err;
  EXPECT_TRUE(contains(r.err, "warning: plant-server: plant.payload:")) << r.err;
  const Result plain = run("plant-server --port 0 --idle 0.1");
  EXPECT_FALSE(contains(plain.err, "ignored")) << plain.err;
}

TEST_F(cli, HelpExitsZero) {
  const Result top = run("--help");
  EXPECT_EQ(top.status, 0) << top.err;
  for (const char* s : {"simulate", "model", "config", "Exit status"}) {
    EXPECT_TRUE(contains(top.out, s)) << s << " not in top-level help:\n" << top.out;
  }
  const Result sim = run("simulate --help");
  EXPECT_EQ(sim.status, 0) << sim.err;
  for (const char* s : {"--set", "--out", "--no-plots", "--force"}) {
    EXPECT_TRUE(contains(sim.out, s)) << s << " not in simulate help:\n" << sim.out;
  }
}

// The brief asks that `cadapt --help` itself mention --set, --out and --no-plots. CLI11's
// top-level help lists only the subcommands, so this fails until main.cpp adds, e.g., a footer
// with the common options (see the test report). Enable once decided.
TEST_F(cli, TopLevelHelpMentionsSimulateOptions) {
  const Result top = run("--help");
  EXPECT_EQ(top.status, 0);
  for (const char* s : {"--set", "--out", "--no-plots"}) {
    EXPECT_TRUE(contains(top.out, s)) << s << " not in top-level help:\n" << top.out;
  }
}

}  // namespace
}  // namespace cadapt
