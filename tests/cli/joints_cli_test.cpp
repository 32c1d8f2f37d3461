// The command line on an arm of any size, end to end on the Panda (configs/panda.yaml, 7 joints,
// 48 base parameters), briefly: `simulate` writes metrics.json with 7- and 48-vectors and their
// names, the terminal table of one row per joint and the grid figures; `compare` runs all eight
// controllers and writes the summarised table and the grid overlays.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "cadapt/io/process.hpp"
#include "cli_runner.hpp"

namespace cadapt {
namespace {

using test::has;
using test::read_text;
namespace fs = std::filesystem;

const std::string kPanda = std::string(CADAPT_SOURCE_DIR) + "/configs/panda.yaml";

class JointsCli : public test::CliTest {};

TEST_F(JointsCli, SimulateOnThePandaWritesNVectorsNamesATableAndGridFigures) {
  const bool plots = !find_program("gnuplot").empty();
  std::vector<std::string> args{"simulate", kPanda,  "--out",
                                "run",      "--set", "simulation.duration=0.3"};
  if (!plots) args.push_back("--no-plots");
  const auto r = run(args);
  ASSERT_EQ(r.status, 0) << r.err;
  for (int i = 1; i <= 7; ++i) {
    EXPECT_TRUE(has(r.out, fmt::format("\n  {} panda_joint{} ", i, i))) << r.out;
  }
  EXPECT_TRUE(has(r.out, "  theta: 48 parameters, ")) << r.out;
  const YAML::Node m = YAML::LoadFile((dir_ / "run" / "metrics.json").string());
  EXPECT_EQ(m["joints"].as<int>(), 7);
  EXPECT_EQ(m["parameters"].as<int>(), 48);
  EXPECT_EQ(m["joint_names"].size(), 7u);
  EXPECT_EQ(m["joint_names"][6].as<std::string>(), "panda_joint7");
  EXPECT_EQ(m["parameter_names"].size(), 48u);
  EXPECT_EQ(m["rms_error_tail"].size(), 7u);
  EXPECT_EQ(m["theta_final"].size(), 48u);
  const std::string header = read_text(dir_ / "run" / "log.csv").substr(0, 4000);
  EXPECT_TRUE(has(header, ",tau7,theta1,")) << header.substr(0, 200);
  EXPECT_TRUE(has(header, ",theta48,fc1,"));
  if (!plots) GTEST_SKIP() << "gnuplot not installed: figures not checked";
  for (const char* f : {"positions.png", "errors.png", "torques.png", "friction_coulomb.png",
                        "friction_viscous.png", "theta_rel_error.png"}) {
    EXPECT_TRUE(fs::exists(dir_ / "run" / "figures" / f)) << f;
  }
  EXPECT_FALSE(fs::exists(dir_ / "run" / "figures" / "fig04_position_q1.png"));
}

TEST_F(JointsCli, CompareOnThePandaRunsAllControllersAndLaws) {
  const bool plots = !find_program("gnuplot").empty();
  std::vector<std::string> args{"compare", kPanda, "--out", "cmp",
                                "-j",      "2",    "--set", "simulation.duration=0.3"};
  if (!plots) args.push_back("--no-plots");
  const auto r = run(args);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string md = read_text(dir_ / "cmp" / "summary.md");
  EXPECT_TRUE(has(md, "| controller | status | q̃1 | q̃2 | q̃3 | q̃4 | q̃5 | q̃6 | q̃7 |")) << md;
  for (const char* c :
       {"composite_friction", "composite_friction+least_squares", "composite_friction+memory",
        "composite_friction_lumped", "composite", "slotine_li", "computed_torque", "pd_gravity"}) {
    EXPECT_TRUE(has(md, fmt::format("\n| {} | completed |", c))) << c << "\n" << md;
    EXPECT_TRUE(fs::exists(dir_ / "cmp" / "runs" / "sigmoid" / c / "metrics.json")) << c;
  }
  const std::string csv = read_text(dir_ / "cmp" / "summary.csv");
  EXPECT_TRUE(has(csv, ",tail_rms_err7_mrad,"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 9);
  if (!plots) return;
  EXPECT_TRUE(fs::exists(dir_ / "cmp" / "figures" / "sigmoid_errors.png"));
  EXPECT_TRUE(fs::exists(dir_ / "cmp" / "figures" / "sigmoid_torques.png"));
}

}  // namespace
}  // namespace cadapt
