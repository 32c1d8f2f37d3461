// Hostile input to `cadapt`: configurations too big to hold (long lists, alias bombs, deep
// nesting), settings whose derived quantities are absurd (step counts, buffers, substeps),
// unbounded input files and unusable output folders, and the names a stopped run reports. Each is
// exit status 2 with a one-line message naming the key or file, and nothing written.

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <yaml-cpp/yaml.h>

#include "cadapt/io/output_dir.hpp"
#include "cadapt/safety/supervisor.hpp"
#include "cadapt/sim/mujoco_plant.hpp"
#include "cli_runner.hpp"

namespace cadapt {
namespace {

using test::CliOptions;
using test::CliResult;
using test::has;
using test::read_text;
namespace fs = std::filesystem;

class CliInput : public test::CliTest {
 protected:
  // Bad input: status 2, the fragments in one line, nothing written.
  void expect_bad(const CliResult& r, const std::vector<std::string>& fragments,
                  const std::string& what) {
    EXPECT_EQ(r.status, 2) << what << ": " << r.err;
    for (const auto& f : fragments) EXPECT_TRUE(has(r.err, f)) << what << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << what << ": " << r.err;
    EXPECT_FALSE(has(r.err, "internal error")) << what;
    EXPECT_EQ(names(dir_).size(), files_before_) << what << ": something was written";
  }
  void write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    files_before_ = names(dir_).size();
  }
  std::size_t files_before_ = 0;
};

std::string list_of(std::size_t count, const std::string& item) {
  std::string s = "[";
  for (std::size_t i = 0; i < count; ++i) s += (i ? "," : "") + item;
  return s + "]";
}

// ---------------------------------------------------------------------------------------------
// Sizes are checked before anything is allocated for them.
// ---------------------------------------------------------------------------------------------

TEST_F(CliInput, OversizedConfigurationsAreRejectedBeforeAllocating) {
  // A 100 000-entry diagonal (once a double free); a bound of 640 values per list.
  write("big.yaml", "controller:\n  gains:\n    Lambda: " + list_of(100000, "1") + "\n");
  expect_bad(run({"config", "big.yaml"}),
             {"big.yaml:3:13: controller.gains.Lambda", "at most 640", "found 100000"}, "big");
  expect_bad(run({"simulate", "--set", "controller.gains.Lambda=" + list_of(20000, "1")}),
             {"--set controller.gains.Lambda", "at most 640"}, "--set");
  expect_bad(run({"config", "--set", "faults=" + list_of(1001, "{type: nan, at: 1}")}),
             {"--set faults", "at most 1000 faults"}, "faults");
  // A 20001 x 2000 matrix built from one aliased row (once 25 s and 632 MB before the error).
  write("alias.yaml", "controller:\n  gains:\n    Lambda: [&r " + list_of(2000, "1") + ", " +
                          list_of(20000, "*r").substr(1) + "\n");
  expect_bad(run({"config", "alias.yaml"}), {"alias.yaml", "YAML aliases are expanded"}, "alias");
  // Billion laughs in a few hundred bytes, and an alias to itself.
  std::string laughs = "controller:\n  gains:\n    Lambda: [&a0 [1,1,1,1,1,1,1,1,1,1]";
  for (int i = 1; i < 9; ++i) {
    laughs += fmt::format(", &a{} [", i);
    for (int k = 0; k < 10; ++k) laughs += fmt::format("{}*a{}", k ? "," : "", i - 1);
    laughs += "]";
  }
  write("laughs.yaml", laughs + "]\n");
  expect_bad(run({"config", "laughs.yaml"}), {"laughs.yaml", "aliases"}, "laughs");
  write("self.yaml", "controller: {gains: {Lambda: &a [1, *a]}}\n");
  expect_bad(run({"config", "self.yaml"}), {"self.yaml", "nested deeper than 64"}, "self");
  write("deep.yaml", "x: " + std::string(3000, '[') + std::string(3000, ']') + "\n");
  expect_bad(run({"config", "deep.yaml"}), {"deep.yaml", "nested deeper"}, "deep");
}

// All the configuration input of one command is bounded, not only each file (1000 valid files on
// one `simulate` once took 4 GB and ended in bad_alloc); a second YAML document is not dropped.
TEST_F(CliInput, TheWholeConfigurationInputIsBoundedAndOneDocument) {
  write("ok.yaml", "simulation:\n  duration: 0.3\n");
  std::vector<std::string> many{"simulate", "--no-plots"};
  many.insert(many.end(), 65, "ok.yaml");
  expect_bad(run(many), {"65 configuration files; at most 64 together"}, "65 files");
  write("comments.yaml", "# " + std::string(250000, 'x') + "\n");
  std::vector<std::string> big{"simulate", "--no-plots"};
  big.insert(big.end(), 5, "comments.yaml");
  expect_bad(run(big),
             {"comments.yaml: the configuration files and --set values given together",
              "at most 1048576 bytes (1 MiB) in all"},
             "5 x 250 KB");
  write("two.yaml", "simulation:\n  duration: 0.3\n---\nsimulation:\n  duration: 60\n");
  expect_bad(run({"simulate", "--no-plots", "two.yaml"}),
             {"two.yaml:3: a second YAML document (after '---')"}, "two documents");
  expect_bad(run({"config", "--set", "scenario.name=a\n---\nb"}),
             {"--set scenario.name: the value has a second YAML document"}, "--set");
}

// ---------------------------------------------------------------------------------------------
// What a setting implies is checked against documented bounds.
// ---------------------------------------------------------------------------------------------

TEST_F(CliInput, AbsurdDerivedQuantitiesAreBadInputNamingTheKey) {
  struct Case {
    std::vector<std::string> sets;
    std::string key, fragment;
  };
  const std::vector<Case> cases{
      {{"simulation.duration=1e16"}, "simulation.duration", "at most 1e+09"},
      {{"simulation.duration=1e308"}, "simulation.duration", "control periods"},
      {{"simulation.sample_time=1e-300"}, "simulation.sample_time", "at least 1e-06 s"},
      {{"simulation.substeps=1000000000"}, "simulation.substeps", "[1, 10000]"},
      {{"simulation.duration=1e5", "simulation.pe_window=1e5"}, "simulation.pe_window", "MiB"},
      {{"realtime.log_ring=16777216"}, "realtime.log_ring", "at most 256 MiB"},
      {{"scenario.name=../../x"}, "scenario.name", "without '/'"},
      {{"scenario.name=/etc"}, "scenario.name", "without '/'"},
      {{"scenario.name=.."}, "scenario.name", "a folder name"},
      {{"scenario.name=\"a\\tb\""}, "scenario.name", "control characters"},
      {{"scenario.name=" + std::string(129, 'n')}, "scenario.name", "at most 128"},
  };
  files_before_ = names(dir_).size();
  for (const auto& c : cases) {
    std::vector<std::string> args{"simulate", "--no-plots"};
    for (const auto& s : c.sets) {
      args.push_back("--set");
      args.push_back(s);
    }
    expect_bad(run(args), {"--set " + c.key, c.fragment}, c.sets.back());
  }
  const CliResult bench = run({"bench", "--quick", "--set", "simulation.sample_time=1e-300"});
  expect_bad(bench, {"simulation.sample_time"}, "bench");
  EXPECT_EQ(bench.out, "");

  // A window longer than the run costs only what the run has.
  const CliResult window = run({"simulate", "--no-plots", "-q", "--out", "w", "--set",
                                "simulation.pe_window=1e5", "--set", "simulation.duration=0.3"});
  EXPECT_EQ(window.status, 0) << window.err;

  // At the most substeps allowed a signal still ends the run at its next period.
  CliOptions o;
  o.cwd = dir_;
  const pid_t pid =
      test::start_cli({"simulate", "--no-plots", "-q", "--out", "sig", "--set",
                       "simulation.substeps=10000", "--set", "simulation.duration=600"},
                      o, io_ / "sig.out", io_ / "sig.err");
  ASSERT_TRUE(test::eventually(
      [&] { return fs::exists(dir_ / staging_folder_name("sig", pid) / "log.csv"); }));
  ::kill(pid, SIGINT);
  EXPECT_EQ(test::wait_status(pid), 3) << read_text(io_ / "sig.err");
  const YAML::Node m = YAML::LoadFile((dir_ / "sig" / "metrics.json").string());
  EXPECT_EQ(m["stop_reason"].as<std::string>(), "interrupted");
}

// ---------------------------------------------------------------------------------------------
// Input files are bounded regular files; output folders that cannot be used are bad input.
// ---------------------------------------------------------------------------------------------

TEST_F(CliInput, UnboundedInputAndUnusableFoldersAreBadInput) {
  files_before_ = names(dir_).size();
  expect_bad(run({"config", "/dev/zero"}),
             {"/dev/zero: a character device, not a regular file", "262144 bytes"}, "/dev/zero");
  ASSERT_EQ(::mkfifo((dir_ / "fifo").c_str(), 0644), 0);
  files_before_ = names(dir_).size();
  expect_bad(run({"simulate", "fifo"}), {"fifo: a FIFO, not a regular file"}, "fifo");
  write("huge.yaml", "# " + std::string(300 * 1024, 'x') + "\n");
  expect_bad(run({"config", "huge.yaml"}), {"huge.yaml", "at most 262144 bytes"}, "huge");

  const std::vector<std::string> quick{"--no-plots", "--set", "simulation.duration=0.3"};
  auto simulate = [&](const std::string& out) {
    std::vector<std::string> a{"simulate", "--out", out};
    a.insert(a.end(), quick.begin(), quick.end());
    return run(a);
  };
  write("a_file", "x");
  expect_bad(simulate((dir_ / "a_file" / "x").string()), {"--out", "Not a directory"}, "ENOTDIR");
  expect_bad(simulate((dir_ / std::string(300, 'a')).string()), {"--out", "File name too long"},
             "overlong");
  expect_bad(simulate("/proc/cadapt-test"), {"--out /proc/cadapt-test", "cannot create"}, "/proc");
  if (::geteuid() != 0) {  // root writes everywhere
    fs::create_directories(dir_ / "ro");
    fs::permissions(dir_ / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    files_before_ = names(dir_).size();
    expect_bad(simulate((dir_ / "ro" / "x").string()), {"Permission denied"}, "read-only");
    expect_bad(simulate((dir_ / "ro").string()), {"Permission denied"}, "read-only in place");
  }
  // Also through `run` and `compare`, which share the output folder.
  expect_bad(run({"compare", "--out", (dir_ / "a_file" / "x").string()}), {"Not a directory"},
             "compare");
  expect_bad(run({"run", "--out", (dir_ / "a_file" / "x").string(), "--duration", "0.3"}),
             {"Not a directory"}, "run");
}

// Every file a command reads (configuration, URDF, MJCF, CSV log) is opened the same way: a FIFO,
// a device or a file over its bound is bad input naming it, refused at once (a command that
// blocked would be killed by the runner's deadline and fail).
TEST_F(CliInput, EveryInputFileIsABoundedRegularFileAndNoneBlocks) {
  ASSERT_EQ(::mkfifo((dir_ / "in.fifo").c_str(), 0644), 0);
  write("big", "x");
  fs::resize_file(dir_ / "big", (std::uintmax_t{2} << 30) + 1);  // sparse: over every bound
  ASSERT_EQ(run({"simulate", "--no-plots", "-q", "--out", "run", "--set", "simulation.duration=2"})
                .status,
            0);
  write("ok.yaml", "simulation:\n  duration: 0.3\n");
  struct Special {
    std::string name, found;
  };
  const std::vector<Special> specials{{"in.fifo", "a FIFO, not a regular file"},
                                      {"/dev/zero", "a character device, not a regular file"},
                                      {"big", "2147483649 bytes; "}};
  for (const auto& [f, found] : specials) {
    const std::string abs = f[0] == '/' ? f : (dir_ / f).string();
    std::vector<std::vector<std::string>> commands{
        {"config", f},
        {"simulate", "--no-plots", f},
        {"simulate", "--no-plots", "ok.yaml", f},
        {"compare", f},
        {"excite", f},
        {"run", f},
        {"bench", f},
        {"plant-server", f},
        {"identify", f, "ok.yaml"},
        {"identify", "run/log.csv", "run/config.yaml", "--validate", f},
        {"model", "--urdf", f, "--summary"},
        {"config", "--set", "robot.model=urdf", "--set", "robot.urdf=" + f},
        {"simulate", "--no-plots", "--set", "robot.model=urdf", "--set", "robot.urdf=" + f},
    };
    if (mujoco_available()) {
      // (The MJCF is read when the run is built, after the results folder's parents are made:
      // --out is out of the folder checked for what was written.)
      commands.push_back({"simulate", "--no-plots", "--out", (io_ / "mjcf").string(), "--set",
                          "plant.backend=mujoco", "--set", "plant.model_file=" + abs});
    }
    for (const auto& c : commands) {
      const std::string what = fmt::format("{}", fmt::join(c, " "));
      const CliResult r = run(c);
      expect_bad(r, {found}, what);
      EXPECT_TRUE(has(r.err, f)) << what << ": " << r.err;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Stop reasons are a documented set of snake_case names; joints count from 1.
// ---------------------------------------------------------------------------------------------

TEST_F(CliInput, StopReasonsAreDocumentedAndJointsCountFromOne) {
  const std::string safety_md = read_text(fs::path(CADAPT_SOURCE_DIR) / "docs" / "safety.md");
  std::vector<std::string> reasons{"interrupted", "non_finite_plant_state"};
  for (int r = static_cast<int>(SafetyReason::kNonFiniteMeasurement);
       r <= static_cast<int>(SafetyReason::kExternal); ++r) {
    reasons.emplace_back(to_string(static_cast<SafetyReason>(r)));
  }
  for (const auto& r : reasons) {
    EXPECT_TRUE(has(safety_md, "`" + r + "`")) << r << " is not documented in docs/safety.md";
  }
  // The loop diverging with the supervisor off (it once said "non-finite parameter estimate").
  const CliResult off = run({"simulate", "--no-plots", "-q", "--out", "off", "--set",
                             "controller.update=euler", "--set", "safety.enabled=false"});
  ASSERT_EQ(off.status, 3) << off.err;
  const YAML::Node m = YAML::LoadFile((dir_ / "off" / "metrics.json").string());
  const std::string reason = m["stop_reason"].as<std::string>();
  EXPECT_EQ(reason, "estimate_non_finite");
  EXPECT_TRUE(has(safety_md, "`" + reason + "`"));
  // A fault that is no joint's (an estimate): no "joint 0" anywhere.
  // (Every other check out of the way, so that the estimates grow until they are not finite.)
  std::vector<std::string> args{"simulate",
                                "--no-plots",
                                "-q",
                                "--out",
                                "est",
                                "--set",
                                "controller.update=euler",
                                "--set",
                                "safety.max_saturation_time=0"};
  for (const char* s :
       {"safety.theta_min=[-1e308, -1e308, -1e308, -1e308]",
        "safety.theta_max=[1e308, 1e308, 1e308, 1e308]", "safety.fc_min=[-1e308, -1e308]",
        "safety.fc_max=[1e308, 1e308]", "safety.fv_min=[-1e308, -1e308]",
        "safety.fv_max=[1e308, 1e308]", "safety.max_tracking_error=[1e9, 1e9]",
        "safety.velocity_max=[1e9, 1e9]", "safety.position_min=[-1e9, -1e9]",
        "safety.position_max=[1e9, 1e9]", "safety.max_position_step=[1e9, 1e9]"}) {
    args.push_back("--set");
    args.push_back(s);
  }
  const CliResult est = run(args);
  ASSERT_EQ(est.status, 3) << est.err;
  const YAML::Node e = YAML::LoadFile((dir_ / "est" / "metrics.json").string());
  EXPECT_EQ(e["safety_event"]["reason"].as<std::string>(), "estimate_non_finite");
  EXPECT_TRUE(e["safety_event"]["joint"].IsNull()) << "not a joint's fault";
  EXPECT_FALSE(has(est.err, "joint 0")) << est.err;
}

}  // namespace
}  // namespace cadapt
