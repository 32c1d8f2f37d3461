// `cadapt identify` end to end: a simulated run's folder identified, its outputs read back, the
// fragment accepted by `cadapt simulate CONFIG identified.yaml`, validation numbers, and bad input
// refused with exit status 2 and nothing written.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "cadapt/ident/feasible.hpp"
#include "cadapt/model/urdf.hpp"
#include "cli_runner.hpp"

namespace cadapt {
namespace {

using test::has;
using test::read_text;
namespace fs = std::filesystem;

class IdentifyCli : public test::CliTest {
 protected:
  // A 12 s run of the twin in `name`/ (log.csv, config.yaml next to it).
  void simulate(const std::string& name, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {
        "simulate", "--out", name, "--no-plots", "--quiet", "--set", "simulation.duration=12"};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = run(args);
    ASSERT_EQ(r.status, 0) << r.err;
  }
};

// A JSON array of numbers after "key": in `json`.
std::vector<double> json_array(const std::string& json, const std::string& key) {
  const std::regex re("\"" + key + "\": \\[([^\\]]*)\\]");
  std::smatch m;
  std::vector<double> v;
  if (!std::regex_search(json, m, re)) return v;
  std::string s = m[1].str();
  std::size_t pos = 0;
  while (pos < s.size()) {
    std::size_t end = s.find(',', pos);
    if (end == std::string::npos) end = s.size();
    v.push_back(std::stod(s.substr(pos, end - pos)));
    pos = end + 1;
  }
  return v;
}

TEST_F(IdentifyCli, IdentifiesARunAndTheFragmentStartsASecondRun) {
  simulate("run");
  simulate("other", {"--set", "trajectory.omega=[1.1, 0.7]"});
  const auto r = run({"identify", "run/log.csv", "--out", "id", "--validate", "other/log.csv",
                      "--no-plots", "--asymmetric"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.err, "run/config.yaml (the log's)")) << r.err;
  EXPECT_TRUE(has(r.out, "condition number")) << r.out;
  EXPECT_TRUE(has(r.out, "validation RMS")) << r.out;
  for (const char* f : {"identified.json", "identified.yaml", "report.md", "fit.csv",
                        "estimates.csv", "validation.csv"}) {
    EXPECT_TRUE(fs::is_regular_file(dir_ / "id" / f)) << f;
  }
  const std::string json = read_text(dir_ / "id" / "identified.json");
  const std::vector<double> theta = json_array(json, "theta");
  const std::vector<double> truth = {0.852507, 0.18, 0.0358, 2.379};
  ASSERT_EQ(theta.size(), 4u);
  for (std::size_t j = 0; j < 4; ++j) EXPECT_NEAR(theta[j], truth[j], 0.05 * truth[j]) << j;
  for (const char* key :
       {"theta_std", "fc", "fc_std", "fv", "fv_std", "residual_rms", "validation_rms"}) {
    EXPECT_FALSE(json_array(json, key).empty()) << key;
  }
  const std::vector<double> val = json_array(json, "validation_rms");
  ASSERT_EQ(val.size(), 2u);
  EXPECT_LT(val[0], 2.0);  // N m; the filtered torque of joint 1 reaches tens of N m
  EXPECT_TRUE(has(json, "\"condition_number\": ") && has(json, "\"rank\": 10"));
  const auto s = run({"simulate", "run/config.yaml", "id/identified.yaml", "--out", "second",
                      "--no-plots", "--quiet", "--set", "simulation.duration=1"});
  ASSERT_EQ(s.status, 0) << s.err;
  const std::string used = read_text(dir_ / "second" / "config.yaml");
  EXPECT_TRUE(has(used, fmt::format("{}", theta[0]))) << "theta1 not the initial estimate";
}

// --feasible on a run too short to determine the twin (0.2 s: the least-squares θ4 is far off and
// not realizable): both fits printed, the fragment carries the feasible values, identified.json
// both; without Ipopt it is exit status 1 and nothing written.
TEST_F(IdentifyCli, FeasibleFitIsReportedAndWrittenToTheFragment) {
  ASSERT_EQ(run({"simulate", "--out", "short", "--no-plots", "--quiet", "--set",
                 "simulation.duration=0.2"})
                .status,
            0);
  const auto r = run({"identify", "short/log.csv", "--out", "id", "--no-plots", "--feasible"});
  if (!cadapt::feasible_available()) {
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_TRUE(has(r.err, "Ipopt")) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "id"));
    return;
  }
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.out, "feasible fit: residual RMS")) << r.out;
  EXPECT_TRUE(has(r.out, "(NOT feasible)")) << r.out;
  const std::string json = read_text(dir_ / "id" / "identified.json");
  EXPECT_TRUE(has(json, "\"ls_feasible\": false")) << json;
  const std::vector<double> ls = json_array(json, "estimates");
  const std::size_t at = json.find("\"feasible\": {");
  ASSERT_NE(at, std::string::npos);
  const std::vector<double> feas = json_array(json.substr(at), "estimates");
  const std::vector<double> eig = json_array(json.substr(at), "min_eigenvalue");
  ASSERT_EQ(feas.size(), ls.size());
  ASSERT_EQ(eig.size(), 2u);
  for (double e : eig) EXPECT_GT(e, 0.0);
  EXPECT_GT(std::abs(feas[3] - ls[3]), 1.0);  // θ4 moved back towards a real arm
  const std::string yaml = read_text(dir_ / "id" / "identified.yaml");
  EXPECT_TRUE(has(yaml, fmt::format("theta: [{}, ", feas[0]))) << yaml;
  EXPECT_TRUE(has(read_text(dir_ / "id" / "report.md"), "Physically consistent fit"));
}

TEST_F(IdentifyCli, BadLogsAreExitTwoNamingTheProblemAndWriteNothing) {
  simulate("run");
  const std::string log = read_text(dir_ / "run" / "log.csv");
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  };
  std::string no_tau2 = log;
  no_tau2.replace(no_tau2.find(",tau2,"), 6, ",tauX,");
  write("missing.csv", no_tau2);
  write("header_only.csv", log.substr(0, log.find('\n') + 1));
  const struct {
    std::string file, message;
  } cases[] = {{"missing.csv", "'tau2' is missing"},
               {"header_only.csv", "at least 3"},
               {"nope.csv", "cannot open"},
               {"run", "is a folder"}};
  for (const auto& c : cases) {
    const auto r = run({"identify", c.file, "run/config.yaml", "--out", "id", "--no-plots"});
    EXPECT_EQ(r.status, 2) << c.file << ": " << r.err;
    EXPECT_TRUE(has(r.err, c.message)) << c.file << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "id")) << c.file;
  }
  const auto other = run({"identify", "run/log.csv", "--signals", "maybe", "--out", "id"});
  EXPECT_EQ(other.status, 2);
  EXPECT_TRUE(has(other.err, "--signals 'maybe'")) << other.err;
}

// A value within the CSV's range but beyond what the fit represents, options and settings the
// computation cannot hold: each exit status 2 naming the row, option or key, nothing written
// (before: a NaN fit blamed on excitation, identified.yaml of zeros, or std::bad_alloc).
TEST_F(IdentifyCli, HugeOrUnrepresentableNumbersAreExitTwoNamingThemAndWriteNothing) {
  simulate("run");
  std::string log = read_text(dir_ / "run" / "log.csv");
  // tau1 of data row 100 (line 101) replaced by 1e308.
  const std::string header = log.substr(0, log.find('\n'));
  int column = 0;
  for (std::size_t at = 0; header.compare(at, 5, "tau1,") != 0; at = header.find(',', at) + 1) {
    ++column;
  }
  std::size_t line = 0;
  for (int k = 0; k < 100; ++k) line = log.find('\n', line) + 1;
  std::size_t cell = line;
  for (int c = 0; c < column; ++c) cell = log.find(',', cell) + 1;
  log.replace(cell, log.find(',', cell) - cell, "1e308");
  std::ofstream(dir_ / "huge.csv") << log;
  const struct {
    std::vector<std::string> args;
    std::vector<std::string> message;
  } cases[] = {
      {{"huge.csv", "run/config.yaml"}, {"data row 100 (line 101), column 'tau1'", "1e+308"}},
      {{"run/log.csv", "--set", "controller.gains.lambda_f=1e300"},
       {"controller.gains.lambda_f", "expected a bandwidth in [0.001, 3.6e+04] rad/s"}},
      {{"run/log.csv", "--set", "controller.gains.lambda_f=1e-300"},
       {"controller.gains.lambda_f", "found 1e-300"}},
      {{"run/log.csv", "--settle", "1e300"}, {"settles", "--settle = 1e+300 s"}},
      {{"run/log.csv", "--settle", "-1"}, {"--settle -1: expected a finite time >= 0"}},
      {{"run/log.csv", "--settle", "nan"}, {"--settle nan: expected a finite time >= 0"}},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args = {"identify"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    args.insert(args.end(), {"--out", "id", "--no-plots"});
    const auto r = run(args);
    EXPECT_EQ(r.status, 2) << c.args[0] << " " << c.args.back() << ": " << r.err;
    for (const auto& m : c.message) EXPECT_TRUE(has(r.err, m)) << m << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "id")) << c.args.back();
  }
  // excite at a sample time that cannot see the motion (one sample in 100 s: condition inf).
  const auto e = run({"excite", "--out", "ex", "--no-plots", "--sample-time", "100"});
  EXPECT_EQ(e.status, 2) << e.err;
  EXPECT_TRUE(has(e.err, "sample time 100 s: expected at most 0.2094 s")) << e.err;
  EXPECT_FALSE(fs::exists(dir_ / "ex"));
}

// --validate with a log at another spacing than the identified one: said (the fit still runs).
TEST_F(IdentifyCli, AValidationLogAtAnotherSpacingIsWarnedAbout) {
  simulate("run");
  simulate("coarse", {"--set", "log.decimation=2"});
  const auto r = run({"identify", "run/log.csv", "--out", "id", "--validate", "coarse/log.csv",
                      "--no-plots", "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(
      has(r.err, "the validation log's spacing 0.002 s is not the identified log's 0.001 s"))
      << r.err;
  EXPECT_TRUE(has(read_text(dir_ / "id" / "identified.json"), "the validation log's spacing"));
}

TEST_F(IdentifyCli, ExciteWritesABetterConditionedTrajectoryARunAccepts) {
  const auto r = run({"excite", "--out", "ex", "--no-plots", "--evaluations", "300", "--set",
                      "simulation.duration=20"});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::regex re("condition number ([0-9.e+-]+) -> ([0-9.e+-]+)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, re)) << r.out;
  EXPECT_LT(std::stod(m[2].str()), std::stod(m[1].str()));
  const std::string yaml = read_text(dir_ / "ex" / "excitation.yaml");
  EXPECT_TRUE(has(yaml, "type: multisine") && has(yaml, "phase5: [")) << yaml;
  EXPECT_TRUE(has(read_text(dir_ / "ex" / "report.md"), "| 1 |"));
  const auto s = run({"simulate", "ex/excitation.yaml", "--out", "run", "--no-plots", "--quiet",
                      "--set", "simulation.duration=2"});
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_TRUE(has(read_text(dir_ / "run" / "config.yaml"), "type: multisine"));
  const auto bad = run({"excite", "--out", "ex2", "--max-acceleration", "1,2,3"});
  EXPECT_EQ(bad.status, 2);
  EXPECT_TRUE(has(bad.err, "--max-acceleration: 3 values for 2 joints")) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "ex2"));
}

// The trackability check: a run the supervisor stops is exit status 3 with the files written and
// said NOT trackable; --no-check skips it (status 0, "check": null); bad options are status 2.
TEST_F(IdentifyCli, ExciteSaysWhenTheControllerCannotTrackTheMotion) {
  const std::vector<std::string> common = {
      "excite",        "--no-plots",
      "--evaluations", "20",
      "--set",         "simulation.duration=5",
      "--set",         "safety.max_tracking_error=[1e-4, 1e-4]"};
  auto with = [&](std::vector<std::string> more) {
    std::vector<std::string> a = common;
    a.insert(a.end(), more.begin(), more.end());
    return a;
  };
  const auto r = run(with({"--out", "ex"}));
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_TRUE(has(r.err, "NOT trackable by the configured controller")) << r.err;
  EXPECT_TRUE(has(r.out, "check: NOT trackable")) << r.out;
  const std::string json = read_text(dir_ / "ex" / "excitation.json");
  EXPECT_TRUE(has(json, "\"trackable\": false") && has(json, "\"status\": \"stopped\"")) << json;
  EXPECT_TRUE(has(read_text(dir_ / "ex" / "report.md"), "## Trackability check"));
  const auto skipped = run(with({"--out", "ex2", "--no-check", "--criterion", "logdet"}));
  EXPECT_EQ(skipped.status, 0) << skipped.err;
  const std::string json2 = read_text(dir_ / "ex2" / "excitation.json");
  EXPECT_TRUE(has(json2, "\"check\": null") && has(json2, "\"criterion\": \"logdet\"")) << json2;
  for (const auto& bad : std::vector<std::vector<std::string>>{
           {"--criterion", "aopt"}, {"--damping-fraction", "-1"}, {"--torque-fraction", "1.5"}}) {
    const auto b = run(with({"--out", "ex3", bad[0], bad[1]}));
    EXPECT_EQ(b.status, 2) << bad[0] << ": " << b.err;
    EXPECT_TRUE(has(b.err, bad[0])) << b.err;
    EXPECT_FALSE(fs::exists(dir_ / "ex3"));
  }
}

// On a 7-joint arm the trajectory excite writes is one that configuration validation (the
// bounds over all t against the URDF's limits) accepts.
TEST_F(IdentifyCli, ExciteOnThePandaWritesATrajectoryItsRunAccepts) {
  const std::string panda = std::string(CADAPT_SOURCE_DIR) + "/configs/panda.yaml";
  const auto r = run({"excite", panda, "--out", "ex", "--no-plots", "--evaluations", "60", "--set",
                      "simulation.duration=5"});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::regex re("condition number ([0-9.e+-]+) -> ([0-9.e+-]+)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, re)) << r.out;
  EXPECT_LT(std::stod(m[2].str()), std::stod(m[1].str()));
  const auto s = run({"simulate", panda, "ex/excitation.yaml", "--out", "run", "--no-plots",
                      "--quiet", "--set", "simulation.duration=0.5"});
  EXPECT_EQ(s.status, 0) << s.err;
}

// On a URDF arm the terminal table names the base parameters k1…kr (their expressions, up to
// ~200 characters, are in estimates.csv and report.md), and the poorly excited unknowns are one
// warning after the table, not one line each before it.
TEST_F(IdentifyCli, AUrdfArmsTableUsesShortLabelsAndSummarisesTheWarnings) {
  const std::string panda = std::string(CADAPT_SOURCE_DIR) + "/configs/panda.yaml";
  ASSERT_EQ(run({"simulate", panda, "--out", "run", "--no-plots", "--quiet", "--set",
                 "simulation.duration=3"})
                .status,
            0);
  const auto r = run({"identify", "run/log.csv", panda, "--out", "id", "--no-plots"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\n  k1 "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("k1…k48: the base parameters"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("panda_link2.Izz - "), std::string::npos) << r.out;
  EXPECT_EQ(r.err.find("warning: poorly excited: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" of 62 unknowns poorly excited by this log"), std::string::npos) << r.err;
  // estimates.csv keeps the expressions and gains the labels.
  std::ifstream csv(dir_ / "id" / "estimates.csv");
  std::string header, first;
  std::getline(csv, header);
  std::getline(csv, first);
  EXPECT_EQ(header, "index,name,ratio,two_sigma,online,label");
  EXPECT_EQ(first.rfind("1,panda_link1.Izz", 0), 0u) << first;
  EXPECT_TRUE(first.ends_with(",k1")) << first;
  // --urdf-out: the input URDF refused (exit 2, nothing written); another file gets the
  // feasible fit, and cadapt's loader reads it back (the θ and feasibility oracle is
  // feasible_test's).
  const std::string urdf = std::string(CADAPT_SOURCE_DIR) + "/models/panda.urdf";
  const auto same = run({"identify", "run/log.csv", panda, "--out", "same", "--no-plots", "--quiet",
                         "--urdf-out", urdf});
  EXPECT_EQ(same.status, 2) << same.err;
  EXPECT_TRUE(has(same.err, "--urdf-out") && has(same.err, "input URDF")) << same.err;
  EXPECT_FALSE(fs::exists(dir_ / "same"));
  const auto w = run({"identify", "run/log.csv", panda, "--out", "fit", "--no-plots", "--quiet",
                      "--urdf-out", "fit.urdf"});
  ASSERT_EQ(w.status, 0) << w.err;
  ASSERT_TRUE(fs::exists(dir_ / "fit.urdf"));
  const ChainModel back = load_urdf_file((dir_ / "fit.urdf").string());
  EXPECT_EQ(back.num_joints(), 7);
  std::ifstream in(dir_ / "fit.urdf");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(has(text, "<dynamics damping=")) << text.substr(0, 400);
  EXPECT_TRUE(has(text, "keeps this URDF's values")) << text.substr(0, 400);
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  }
}

// --urdf-out needs a URDF arm: the twin is exit status 2 naming the option, nothing written.
TEST_F(IdentifyCli, UrdfOutOnTheTwinIsExitTwo) {
  ASSERT_EQ(run({"simulate", "--out", "short", "--no-plots", "--quiet", "--set",
                 "simulation.duration=0.2"})
                .status,
            0);
  const auto r =
      run({"identify", "short/log.csv", "--out", "id", "--no-plots", "--urdf-out", "twin.urdf"});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "--urdf-out") && has(r.err, "URDF arm")) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "id"));
  EXPECT_FALSE(fs::exists(dir_ / "twin.urdf"));
}

}  // namespace
}  // namespace cadapt
