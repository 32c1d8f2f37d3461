// What the offline commands report about their results at the level of the process: signals that
// would end cadapt without a word (SIGXFSZ under a file-size limit, SIGPIPE on a closed pipe),
// figures gnuplot left empty while it said nothing, a Ctrl-C while the figures render, `--out ""`,
// SIGINT/SIGTERM during `identify` and `excite`, and the staging folders a SIGKILL leaves there.
// A stand-in gnuplot on PATH plays the full disk and the signals deterministically.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "cadapt/io/output_dir.hpp"
#include "cli_runner.hpp"

namespace cadapt {
namespace {

using test::CliOptions;
using test::CliResult;
using test::has;
using test::read_text;
namespace fs = std::filesystem;

class CliResults : public test::CliTest {
 protected:
  // PATH for a child whose gnuplot is the stand-in running `body` (sh).
  std::string gnuplot_path(const std::string& body) {
    return test::fake_gnuplot(dir_ / "bin", body).string();
  }
  // The one entry of `folder` whose name starts with `prefix` (empty if none or several).
  static fs::path only_entry(const fs::path& folder, const std::string& prefix) {
    fs::path found;
    int count = 0;
    for (const auto& e : fs::directory_iterator(folder)) {
      if (e.path().filename().string().starts_with(prefix)) {
        found = e.path();
        ++count;
      }
    }
    return count == 1 ? found : fs::path();
  }
  // A log of `seconds` of the twin (with its config.yaml beside), for identify; made once.
  fs::path make_log(const std::string& name, double seconds) {
    if (fs::exists(dir_ / name / "log.csv")) return dir_ / name / "log.csv";
    const CliResult r = run({"simulate", "--no-plots", "-q", "--out", name, "--set",
                             fmt::format("simulation.duration={}", seconds)});
    EXPECT_EQ(r.status, 0) << r.err;
    return dir_ / name / "log.csv";
  }
};

// ---------------------------------------------------------------------------------------------
// Signals that would end the process silently: the failed write is reported instead.
// ---------------------------------------------------------------------------------------------

// `ulimit -f` leaves SIGXFSZ at its default, which kills a process at its first write past the
// limit (status 153 from a shell, no message, the results hidden in the staging folder).
TEST_F(CliResults, AFileSizeLimitIsStatus4NotSIGXFSZ) {
  CliOptions limited;
  limited.file_size_limit = 64 * 1024;
  limited.sigxfsz_default = true;
  const CliResult r = run(
      {"simulate", "--no-plots", "-q", "--out", "R", "--set", "simulation.duration=1"}, limited);
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_TRUE(has(r.err, "log.csv: write failed: File too large")) << r.err;
  const fs::path kept = only_entry(dir_, "R.incomplete-");
  ASSERT_FALSE(kept.empty()) << r.err;
  EXPECT_TRUE(has(r.err, "kept in " + kept.string())) << r.err;
  EXPECT_TRUE(fs::is_regular_file(kept / "metrics.json"));
}

// `cadapt config | true`: the reader is gone before cadapt writes (status 141 by SIGPIPE before).
TEST_F(CliResults, AClosedPipeOnStdoutIsStatus4NotSIGPIPE) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  ::close(fds[0]);
  CliOptions o;
  o.stdout_fd = fds[1];
  const CliResult r = run({"config"}, o);
  ::close(fds[1]);
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_TRUE(has(r.err, "writing the standard output failed: Broken pipe")) << r.err;
}

// ---------------------------------------------------------------------------------------------
// `--out ""` is not the default folder.
// ---------------------------------------------------------------------------------------------

TEST_F(CliResults, AnEmptyOutIsBadInputNamingOut) {
  const std::vector<std::vector<std::string>> commands{{"simulate", "--no-plots", "--out", ""},
                                                       {"simulate", "--no-plots", "--out="},
                                                       {"compare", "--no-plots", "-o", ""},
                                                       {"identify", "log.csv", "--out", ""},
                                                       {"excite", "--no-plots", "--out", ""}};
  for (const auto& args : commands) {
    const CliResult r = run(args);
    EXPECT_EQ(r.status, 2) << args[0] << ": " << r.err;
    // `--out=` CLI11 itself refuses ("--out: 1 required TEXT missing").
    EXPECT_TRUE(has(r.err, args.back() == "--out=" ? "--out: " : "--out: an empty folder name"))
        << r.err;
    EXPECT_EQ(test::folder_names(dir_, io_), std::vector<std::string>{}) << "nothing written";
  }
}

// ---------------------------------------------------------------------------------------------
// Figures: gnuplot exits 0 when its writes fail; a Ctrl-C stops it.
// ---------------------------------------------------------------------------------------------

// A full disk while gnuplot writes: every figure 0 bytes, gnuplot's status 0.
TEST_F(CliResults, FiguresGnuplotLeftEmptyAreStatus4) {
  CliOptions o;
  o.path = gnuplot_path(test::for_each_figure(": > \"$f\""));
  const CliResult r = run({"simulate", "-q", "--out", "R", "--set", "simulation.duration=0.3"}, o);
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_TRUE(has(r.err, "24 of the figures missing or incomplete: fig04_position_q1.png"))
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "R")) << "not committed";
  const fs::path kept = only_entry(dir_, "R.incomplete-");
  ASSERT_FALSE(kept.empty()) << r.err;
  EXPECT_TRUE(has(r.err, "kept in " + kept.string())) << r.err;
  EXPECT_TRUE(has(r.err, (kept / "figures").string())) << r.err;
  EXPECT_FALSE(has(r.out, "with figures/")) << r.out;

  // The same for identify, excite and compare's overlays.
  const fs::path log = make_log("L", 1.0);
  const CliResult i = run({"identify", log.string(), "-q", "--out", "I"}, o);
  EXPECT_EQ(i.status, 4) << i.err;
  EXPECT_TRUE(has(i.err, "of the figures missing or incomplete: torque_joint1.png")) << i.err;
  EXPECT_FALSE(only_entry(dir_, "I.incomplete-").empty());
  const CliResult c = run({"compare", "-q", "--controllers", "composite_friction,pd_gravity",
                           "--out", "C", "--set", "simulation.duration=0.3"},
                          o);
  EXPECT_EQ(c.status, 4) << c.err;
  EXPECT_TRUE(has(c.err, "of the figures missing or incomplete: paper_error_q1.png")) << c.err;
}

// The same with the real gnuplot under a file-size limit (where gnuplot is installed).
TEST_F(CliResults, FiguresPastAFileSizeLimitAreStatus4) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) GTEST_SKIP() << "no gnuplot";
  CliOptions limited;
  limited.file_size_limit = 16 * 1024;  // the log of 0.02 s fits, a 1000 × 520 figure does not
  limited.sigxfsz_default = true;
  const CliResult r =
      run({"simulate", "-q", "--out", "R", "--set", "simulation.duration=0.02"}, limited);
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_TRUE(has(r.err, "of the figures missing or incomplete")) << r.err;
  EXPECT_FALSE(only_entry(dir_, "R.incomplete-").empty()) << r.err;
}

// Ctrl-C while gnuplot runs: gnuplot gets it too and exits 1; the run itself had completed.
TEST_F(CliResults, ASignalWhileTheFiguresRenderIsStatus3) {
  CliOptions o;
  o.path = gnuplot_path("kill -INT $PPID; exit 1");
  const CliResult r = run({"simulate", "-q", "--out", "R", "--set", "simulation.duration=0.3"}, o);
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_TRUE(has(r.err, "stopped by a signal while the results were written")) << r.err;
  EXPECT_TRUE(has(r.err, "24 of the figures missing or incomplete")) << r.err;
  EXPECT_TRUE(fs::is_regular_file(dir_ / "R" / "metrics.json")) << "the complete results stay";
  EXPECT_TRUE(fs::is_regular_file(dir_ / "R" / "figures" / "figures.gp"));
}

// SIGTERM to cadapt alone (not its process group, as a terminal's Ctrl-C) while gnuplot runs:
// cadapt ends gnuplot and says so.
TEST_F(CliResults, ASignalToCadaptAloneEndsGnuplot) {
  CliOptions o;
  o.cwd = dir_;
  o.path = gnuplot_path(": > started; exec /bin/sleep 120");
  const pid_t pid =
      test::start_cli({"simulate", "-q", "--out", "R", "--set", "simulation.duration=0.3"}, o,
                      io_ / "s.out", io_ / "s.err");
  const fs::path started = dir_ / staging_folder_name("R", pid) / "figures" / "started";
  ASSERT_TRUE(test::eventually([&] { return fs::exists(started); })) << read_text(io_ / "s.err");
  ::kill(pid, SIGTERM);
  EXPECT_EQ(test::wait_status(pid), 3) << read_text(io_ / "s.err");
  const std::string err = read_text(io_ / "s.err");
  EXPECT_TRUE(has(err, "gnuplot was killed by signal 15")) << err;
  EXPECT_TRUE(has(err, "stopped by a signal while the results were written")) << err;
  EXPECT_TRUE(fs::is_regular_file(dir_ / "R" / "metrics.json"));
}

// ---------------------------------------------------------------------------------------------
// identify and excite stop on SIGINT/SIGTERM; a SIGKILL's debris is cleaned like simulate's.
// ---------------------------------------------------------------------------------------------

TEST_F(CliResults, ExciteStopsOnSigintAndSigterm) {
  for (const int sig : {SIGINT, SIGTERM}) {
    CliOptions o;
    o.cwd = dir_;
    // A budget and a trajectory long enough that only the signal ends it.
    const pid_t pid = test::start_cli({"excite", "--no-plots", "--out", "E", "--evaluations",
                                       "1000000", "--set", "simulation.duration=600"},
                                      o, io_ / "e.out", io_ / "e.err");
    EXPECT_EQ(test::signal_when_caught(pid, sig), 3) << read_text(io_ / "e.err");
    const std::string err = read_text(io_ / "e.err");
    EXPECT_TRUE(has(err, "the excitation's optimization stopped before it finished")) << err;
    EXPECT_TRUE(has(err, "nothing was written")) << err;
    EXPECT_EQ(test::folder_names(dir_, io_), std::vector<std::string>{}) << err;
  }
}

TEST_F(CliResults, IdentifyStopsOnSigintAndSigterm) {
  for (const int sig : {SIGINT, SIGTERM}) {
    // The signal goes as soon as identify has its handler; if the identification still beat it
    // (a machine that is fast just then), once more with a log ten times as long.
    int status = 0;
    std::string err;
    for (double seconds = 10.0; seconds <= 100.0 && status == 0; seconds *= 10.0) {
      const fs::path log = make_log(fmt::format("L{}", seconds), seconds);
      CliOptions o;
      o.cwd = dir_;
      const pid_t pid = test::start_cli({"identify", log.string(), "--no-plots", "--out", "I"}, o,
                                        io_ / "i.out", io_ / "i.err");
      status = test::signal_when_caught(pid, sig);
      err = read_text(io_ / "i.err");
      if (status == 0) fs::remove_all(dir_ / "I");
    }
    EXPECT_EQ(status, 3) << err;
    EXPECT_TRUE(has(err,
                    "identification stopped before it finished (SIGINT/SIGTERM); nothing "
                    "was written"))
        << err;
    EXPECT_FALSE(fs::exists(dir_ / "I"));
  }
}

// SIGKILL while identify and excite write their files (the stand-in gnuplot kills cadapt): the
// next run into the same place removes the staging folder and names it.
TEST_F(CliResults, TheDebrisOfKilledIdentifyAndExciteRunsIsRemoved) {
  const fs::path log = make_log("L", 1.0);
  CliOptions killing;
  killing.path = gnuplot_path("kill -KILL $PPID; exit 0");
  CliOptions drawing;
  drawing.path = gnuplot_path(test::for_each_figure(test::kDrawFigure));
  const std::vector<std::vector<std::string>> commands{
      {"identify", log.string(), "-q", "--out", "I"},
      {"excite", "-q", "--out", "E", "--evaluations", "5", "--set", "simulation.duration=2"}};
  for (const auto& args : commands) {
    const std::string out = args[args[0] == "identify" ? 4 : 3];
    killing.path = gnuplot_path("kill -KILL $PPID; exit 0");
    EXPECT_EQ(run(args, killing).status, -1) << "killed";
    const fs::path staging = only_entry(dir_, ".cadapt-");
    ASSERT_FALSE(staging.empty()) << args[0] << ": SIGKILL leaves the staging folder";
    EXPECT_EQ(staging.filename().string().rfind(staging_folder_name(out, 0).substr(0, 25), 0), 0u);
    drawing.path = gnuplot_path(test::for_each_figure(test::kDrawFigure));
    const CliResult next = run(args, drawing);
    EXPECT_EQ(next.status, 0) << next.err;
    EXPECT_TRUE(has(next.err, "removed 1 staging folder(s)")) << next.err;
    EXPECT_TRUE(has(next.err, staging.string())) << next.err;
    EXPECT_FALSE(fs::exists(staging));
    EXPECT_TRUE(fs::is_directory(dir_ / out));
  }
}

}  // namespace
}  // namespace cadapt
