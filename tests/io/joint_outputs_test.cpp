// The outputs of a run on an arm of any size, on a real closed loop on the Panda (7 joints, its
// base parameters): the log's columns and rows, metrics.json's n- and r-vectors and names, the
// figures for any arm (gnuplot runs on them without an error and writes every file), the
// terminal summary; names from a URDF cannot break the JSON or reach gnuplot unsanitised.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>

#include "cadapt/io/checked_write.hpp"
#include "cadapt/io/csv_log.hpp"
#include "cadapt/io/figures.hpp"
#include "cadapt/io/metrics_json.hpp"
#include "cadapt/io/process.hpp"
#include "cadapt/io/run_report.hpp"
#include "cadapt/io/summary.hpp"
#include "chain_scenario.hpp"
#include "io_support.hpp"

namespace cadapt {
namespace {

using test::contains;
using test::read_text;
namespace fs = std::filesystem;

std::vector<std::string> numbered(const char* base, int count) {
  std::vector<std::string> v;
  for (int i = 1; i <= count; ++i) v.push_back(fmt::format("{}{}", base, i));
  return v;
}

// One 1.5 s run on the Panda, shared by the tests (its log in memory).
struct PandaRun {
  std::shared_ptr<const ChainArm> arm = test::chain_arm("models/panda.urdf");
  MemoryLog log;
  Metrics metrics;
  PandaRun() {
    Scenario sc = test::chain_scenario(arm, 1.5);
    metrics = simulate(sc, &log);
  }
};

const PandaRun& panda() {
  static const PandaRun run;
  return run;
}

TEST(JointOutputs, TheLogHasOneColumnPerJointAndPerBaseParameter) {
  const PandaRun& r = panda();
  const int n = 7, p = r.arm->num_parameters();
  ASSERT_GT(p, 20);  // the Panda's base parameters, not the twin's four
  std::vector<std::string> want{"t"};
  for (const char* b : {"q", "qd", "dq", "dqd", "qm", "dqm", "tau"}) {
    for (const auto& c : numbered(b, n)) want.push_back(c);
  }
  for (const auto& c : numbered("theta", p)) want.push_back(c);
  for (const char* b : {"fc", "fv", "s", "e"}) {
    for (const auto& c : numbered(b, n)) want.push_back(c);
  }
  want.push_back("V");
  for (const auto& c : numbered("fc_true", n)) want.push_back(c);
  for (const auto& c : numbered("fv_true", n)) want.push_back(c);
  want.push_back("theta_err_norm");
  want.push_back("pe_min_eig");
  EXPECT_EQ(r.log.columns(), want);
  ASSERT_EQ(r.log.rows().size(), 1501u);  // t = 0, 1 ms, …, 1.5 s
  for (const auto& row : r.log.rows()) ASSERT_EQ(row.size(), want.size());
  // The rows are the run's: θ̂(0) = 0.8 θ*, q_d(0) = 0, the truth's friction per joint.
  const auto& first = r.log.rows().front();
  const Vec theta_true = r.arm->parameters();
  for (int k = 0; k < p; ++k) {
    EXPECT_DOUBLE_EQ(first[r.log.column(fmt::format("theta{}", k + 1))], 0.8 * theta_true[k]);
  }
  for (int i = 1; i <= n; ++i) {
    EXPECT_EQ(first[r.log.column(fmt::format("qd{}", i))], 0.0);
    EXPECT_EQ(r.log.rows().back()[r.log.column(fmt::format("fc_true{}", i))], 0.5);
  }
  EXPECT_EQ(r.metrics.status, "completed");
}

TEST(JointOutputs, MetricsJsonHasNVectorsRVectorsAndTheirNames) {
  const PandaRun& r = panda();
  const int p = r.arm->num_parameters();
  const YAML::Node m = YAML::Load(to_json(r.metrics));
  EXPECT_EQ(m["joints"].as<int>(), 7);
  EXPECT_EQ(m["parameters"].as<int>(), p);
  for (const char* key :
       {"rms_error", "max_abs_error", "rms_error_tail", "max_abs_error_tail", "rms_tau",
        "max_abs_tau", "saturation_time", "energy", "settle_time_1mrad", "fc_final", "fv_final",
        "fc_true", "fv_true", "fc_rel_error", "fv_rel_error", "joint_names"}) {
    ASSERT_TRUE(m[key].IsSequence()) << key;
    EXPECT_EQ(m[key].size(), 7u) << key;
  }
  for (const char* key : {"theta_final", "theta_true", "theta_rel_error", "parameter_names"}) {
    ASSERT_TRUE(m[key].IsSequence()) << key;
    EXPECT_EQ(static_cast<int>(m[key].size()), p) << key;
  }
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(m["joint_names"][i].as<std::string>(), fmt::format("panda_joint{}", i + 1));
  }
  const auto names = r.arm->parameter_names();
  for (int k = 0; k < p; ++k) {
    EXPECT_EQ(m["parameter_names"][k].as<std::string>(), names[static_cast<std::size_t>(k)]);
  }
}

TEST(JointOutputs, NamesAreEscapedInTheJson) {
  Metrics m;
  m.joint_names = {"a\"b", "back\\slash", std::string("tab\tnl\n\x01")};
  const YAML::Node j = YAML::Load(to_json(m));
  ASSERT_EQ(j["joint_names"].size(), 3u);
  EXPECT_EQ(j["joint_names"][0].as<std::string>(), "a\"b");
  EXPECT_EQ(j["joint_names"][1].as<std::string>(), "back\\slash");
  EXPECT_EQ(j["joint_names"][2].as<std::string>(), std::string("tab\tnl\n\x01"));
  EXPECT_TRUE(contains(to_json(m), "\"parameter_names\": [],\n"));
  // Bytes that are not UTF-8 (a stray continuation, a cut-off sequence, an overlong '/', a
  // surrogate) become U+FFFD; well-formed characters pass.
  m.joint_names = {"é\xff€\xc3", "\xc0\xaf", "\xed\xa0\x80𝛉"};
  const std::string json = to_json(m);
  EXPECT_TRUE(contains(json,
                       "[\"é\\ufffd€\\ufffd\", \"\\ufffd\\ufffd\", "
                       "\"\\ufffd\\ufffd\\ufffd𝛉\"]"))
      << json;
  EXPECT_EQ(YAML::Load(json)["joint_names"][0].as<std::string>(), "é\uFFFD€\uFFFD");
}

class JointFigures : public test::TempDirTest {};

TEST_F(JointFigures, GnuplotDrawsEveryFigureOfTheSevenJointRun) {
  if (find_program("gnuplot").empty()) GTEST_SKIP() << "gnuplot not installed";
  const PandaRun& r = panda();
  {
    CsvLogWriter csv((dir_ / "log.csv").string());
    csv.begin(r.log.columns());
    for (const auto& row : r.log.rows()) csv.row(row.data(), row.size());
    csv.end();
  }
  const FiguresResult f = render_run_figures(dir_, r.metrics, FigureLayout::kJoints);
  ASSERT_TRUE(f.ok) << f.message;
  const fs::path fig = dir_ / "figures";
  for (const char* name : {"positions", "errors", "torques", "friction_coulomb", "friction_viscous",
                           "theta_rel_error", "pe_min_eig"}) {
    for (const char* ext : {"png", "svg"}) {
      const fs::path file = fig / fmt::format("{}.{}", name, ext);
      ASSERT_TRUE(fs::exists(file)) << file;
      EXPECT_GT(fs::file_size(file), 5000u) << file;
    }
  }
  EXPECT_FALSE(fs::exists(fig / "gnuplot.log"));
  // The thinned series: one file per joint, every row of this short run (fewer than 3000).
  for (int i = 1; i <= 7; ++i) {
    const std::string text = read_text(fig / "data" / fmt::format("joint{}.csv", i));
    EXPECT_EQ(text.substr(0, text.find('\n')), "t,q,qd,tau,fc,fc_true,fv,fv_true");
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1 + 1501);
  }
  // The script names each panel by its joint, draws 7 panels per grid, never the paper's files.
  const std::string gp = read_text(fig / "figures.gp");
  EXPECT_TRUE(contains(gp, "set title \"7 panda_joint7\""));
  EXPECT_TRUE(contains(gp, "set multiplot layout 2,4"));
  EXPECT_FALSE(contains(gp, "fig04"));
  EXPECT_FALSE(contains(gp, "../log.csv"));
}

// Joint names come from URDF files; gnuplot runs backticks in its command lines.
TEST_F(JointFigures, HostileJointNamesReachTheScriptAsHarmlessCharactersOnly) {
  if (find_program("gnuplot").empty()) GTEST_SKIP() << "gnuplot not installed";
  const PandaRun& r = panda();
  {
    CsvLogWriter csv((dir_ / "log.csv").string());
    csv.begin(r.log.columns());
    for (const auto& row : r.log.rows()) csv.row(row.data(), row.size());
    csv.end();
  }
  Metrics m = r.metrics;
  m.theta_final.clear();  // fewer figures: this test is about the names
  m.joint_names = {"`touch pwned`",      "a\"; system('touch pwned2') #", "é\\'@", "", "j5", "j6",
                   std::string(100, 'x')};
  const FiguresResult f = render_run_figures(dir_, m, FigureLayout::kJoints);
  ASSERT_TRUE(f.ok) << f.message;
  const std::string gp = read_text(dir_ / "figures" / "figures.gp");
  EXPECT_FALSE(contains(gp, "`"));
  EXPECT_FALSE(contains(gp, "system("));
  EXPECT_TRUE(contains(gp, "set title \"1 _touch pwned_\""));
  EXPECT_TRUE(contains(gp, "set title \"2 a__ system__touch pwned2__ _\""));
  EXPECT_TRUE(contains(gp, "set title \"3 _____\""));
  EXPECT_TRUE(contains(gp, "set title \"7 " + std::string(40, 'x') + "\""));
  EXPECT_FALSE(fs::exists(dir_ / "figures" / "pwned"));
  EXPECT_FALSE(fs::exists(dir_ / "figures" / "pwned2"));
  EXPECT_TRUE(fs::exists(dir_ / "figures" / "errors.png"));
}

// `cadapt compare` for an arm of any size: the Markdown keeps the tail RMS error per joint and
// summarises the rest, summary.csv keeps every per-joint column; the overlays are grids.
TEST_F(JointFigures, TheComparisonOfTwoRunsOnSevenJoints) {
  const PandaRun& r = panda();
  std::vector<ComparedRun> runs;
  for (const char* controller : {"composite_friction", "composite"}) {
    ComparedRun c;
    c.friction = "paper";
    c.controller = controller;
    c.outcome = RunOutcome::kCompleted;
    c.metrics = r.metrics;
    c.folder = dir_ / "runs" / "paper" / controller;
    fs::create_directories(c.folder);
    CsvLogWriter csv((c.folder / "log.csv").string());
    csv.begin(r.log.columns());
    for (const auto& row : r.log.rows()) csv.row(row.data(), row.size());
    csv.end();
    runs.push_back(c);
  }
  const SummaryTables t = summary_tables(runs, {"paper"}, 7, 1.5, FigureLayout::kJoints);
  const std::string header = t.markdown.substr(t.markdown.find("\n|") + 1);
  EXPECT_TRUE(contains(header,
                       "| controller | status | q̃1 | q̃2 | q̃3 | q̃4 | q̃5 | q̃6 | q̃7 | "
                       "worst tail max q̃ [mrad] | largest RMS τ [N·m] | joints in the 1 "
                       "mrad band | ‖θ̃‖/‖θ*‖ [%] | θ̃_C median [%] | θ̃_v median [%] |"))
      << t.markdown;
  EXPECT_TRUE(contains(t.markdown, "| composite_friction | completed | "));
  // The composite law without friction estimators has no friction errors.
  EXPECT_TRUE(contains(t.markdown, " |  |  |\n")) << t.markdown;
  EXPECT_TRUE(contains(t.csv, "tail_rms_err7_mrad,"));
  EXPECT_TRUE(contains(t.csv, "fv7_rel_err_pct\n"));
  EXPECT_EQ(std::count(t.csv.begin(), t.csv.end(), '\n'), 3);
  if (find_program("gnuplot").empty()) GTEST_SKIP() << "gnuplot not installed";
  const FiguresResult f = render_overlay_figures(dir_, runs, {"paper"}, 7, FigureLayout::kJoints);
  ASSERT_TRUE(f.ok) << f.message;
  for (const char* name : {"paper_errors.png", "paper_torques.png"}) {
    ASSERT_TRUE(fs::exists(dir_ / "figures" / name)) << name;
    EXPECT_GT(fs::file_size(dir_ / "figures" / name), 5000u) << name;
  }
  EXPECT_FALSE(fs::exists(dir_ / "figures" / "paper_error_q1.png"));
  EXPECT_TRUE(fs::exists(dir_ / "figures" / "data" / "paper" / "composite" / "joint7.csv"));
}

TEST(JointReport, OneRowPerJointAndTheParametersSummarised) {
  const PandaRun& r = panda();
  const std::string table = joint_table(r.metrics);
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 2 + 7);
  for (int i = 1; i <= 7; ++i) {
    EXPECT_TRUE(contains(table, fmt::format("\n  {} panda_joint{} ", i, i))) << table;
  }
  EXPECT_TRUE(contains(table, "fc est"));
  const std::string digest = parameter_digest(r.metrics, 3);
  EXPECT_TRUE(contains(digest, fmt::format("theta: {} parameters", r.arm->num_parameters())));
  EXPECT_TRUE(contains(digest, "median"));
  EXPECT_EQ(std::count(digest.begin(), digest.end(), '\n'), 1 + 1 + 1 + 3) << digest;
  EXPECT_TRUE(contains(digest, "theta learned: below 10 % "));
}

TEST(JointReport, TheDigestRanksByRelativeErrorAndLeavesOutNearZeroTruths) {
  Metrics m;
  m.theta_true = {1.0, 2.0, 0.0, 4.0, 3.9e-4, 4.1e-4};
  // +10 %, −50 %, (truth 0), 0 %, (truth below 1e-4 of the largest: +1000 % left out), +10 %
  m.theta_final = {1.1, 1.0, 0.3, 4.0, 4.29e-3, 4.51e-4};
  m.parameter_names = {"a", "b", "c", "d", "e", "f"};
  EXPECT_FALSE(relative_error_applies(m, 2));
  EXPECT_FALSE(relative_error_applies(m, 4));
  EXPECT_TRUE(relative_error_applies(m, 5));
  EXPECT_FALSE(relative_error_applies(m, 6));  // no such component
  const std::string d = parameter_digest(m, 2);
  EXPECT_TRUE(contains(
      d, "median 10.0 %, max 50.0 % (2 with |truth| below 0.0001 of the largest left out)"))
      << d;
  const auto b = d.find("theta2"), a = d.find("theta1");
  ASSERT_NE(b, std::string::npos);
  ASSERT_NE(a, std::string::npos);
  EXPECT_LT(b, a);  // the worst first
  EXPECT_TRUE(contains(d, "-50.0 %"));
  EXPECT_FALSE(contains(d, "theta4"));  // only the two worst
  EXPECT_EQ(parameter_digest(Metrics{}), "");
}

}  // namespace
}  // namespace cadapt
