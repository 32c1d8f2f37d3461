// What `cadapt` writes, under hostile conditions: folder names a shell would act on, writes that
// fail (a file-size limit everywhere, a full tmpfs where the machine allows mounting one), every
// form of --out folder, and the debris of killed runs. Each test checks the exit status, the
// message and what is on disk afterwards.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/statvfs.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <regex>

#include "cadapt/config/config.hpp"
#include "cadapt/io/output_dir.hpp"
#include "cli_runner.hpp"

namespace cadapt {
namespace {

using test::CliOptions;
using test::CliResult;
using test::has;
using test::read_text;
namespace fs = std::filesystem;

class CliOutput : public test::CliTest {};

bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

// The one entry of `folder` whose name starts with `prefix` (empty if none or several).
fs::path only_entry(const fs::path& folder, const std::string& prefix) {
  fs::path found;
  int count = 0;
  for (const auto& e : fs::directory_iterator(folder)) {
    if (e.path().filename().string().rfind(prefix, 0) == 0) {
      found = e.path();
      ++count;
    }
  }
  return count == 1 ? found : fs::path();
}

// A pid that no process has (a child that has exited and been reaped).
long dead_pid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  ::waitpid(pid, nullptr, 0);
  return pid;
}

// `cadapt plant-server --port 0` in the background; `port` from its first line.
struct PlantServer {
  pid_t pid = -1;
  int port = 0;
  explicit PlantServer(const fs::path& io) {
    CliOptions o;
    o.cwd = io;
    pid = test::start_cli({"plant-server", "--port", "0", "--idle", "5", "--quiet"}, o,
                          io / "server.out", io / "server.err");
    std::string line;  // outlives the match, which points into it
    std::smatch m;
    test::eventually([&] {
      line = read_text(io / "server.out");
      return std::regex_search(line, m, std::regex(R"(127\.0\.0\.1:([0-9]+))"));
    });
    if (!m.empty()) port = std::stoi(m[1].str());
  }
  ~PlantServer() {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
  }
};

// ---------------------------------------------------------------------------------------------
// Folder names are names: nothing in them is ever run, and every legal one gets its figures.
// ---------------------------------------------------------------------------------------------

TEST_F(CliOutput, HostileFolderNamesGetTheirFiguresAndRunNothing) {
  const bool figures = have_gnuplot();
  const std::vector<std::string> hostile{"x';touch INJECTED;'", "it's",         "a b",   "\"dq\"",
                                         "$(touch DOLLAR)",     "`touch TICK`", "-lead", "semi;&|"};
  for (const auto& name : hostile) {
    const fs::path out = dir_ / name / name;
    const CliResult r =
        run({"simulate", "-q", "--out", out.string(), "--set", "simulation.duration=0.3"});
    ASSERT_EQ(r.status, 0) << name << ": " << r.err;
    EXPECT_TRUE(fs::is_regular_file(out / "metrics.json")) << name;
    if (figures) {
      for (const char* f : {"fig04_position_q1.png", "fig15_viscous.svg", "figures.gp"}) {
        EXPECT_TRUE(fs::is_regular_file(out / "figures" / f)) << name << ": " << f;
      }
      EXPECT_FALSE(fs::exists(out / "figures" / "gnuplot.log")) << name;
      EXPECT_FALSE(has(r.err, "warning")) << name << ": " << r.err;
    }
  }
  // A folder named with a leading '-' right in the working folder.
  const CliResult dash = run({"simulate", "-q", "--out=-dash", "--set", "simulation.duration=0.3"});
  ASSERT_EQ(dash.status, 0) << dash.err;
  if (figures) {
    EXPECT_TRUE(fs::is_regular_file(dir_ / "-dash" / "figures" / "fig06_error_q1.png"));
  }
  // compare's overlays under such a folder.
  const fs::path cmp = dir_ / "it's $(touch CMP)" / "cmp";
  const CliResult c = run({"compare", "-q", "--controllers", "composite_friction,pd_gravity",
                           "--out", cmp.string(), "--set", "simulation.duration=0.3"});
  ASSERT_EQ(c.status, 0) << c.err;
  if (figures) {
    EXPECT_TRUE(fs::is_regular_file(cmp / "figures" / "paper_error_q1.png"));
  }
  for (const auto& e : fs::recursive_directory_iterator(dir_)) {
    const std::string n = e.path().filename().string();
    EXPECT_TRUE(n != "INJECTED" && n != "DOLLAR" && n != "TICK" && n != "CMP")
        << "a folder name was run as a command: " << e.path();
  }
}

// ---------------------------------------------------------------------------------------------
// A write that fails is exit status 4, nothing is committed, and what was written is kept (in a
// visible folder the message names). A file-size limit makes every write past 64 KiB fail as a
// full disk would, on any machine.
// ---------------------------------------------------------------------------------------------

constexpr long kLimit = 64 * 1024;

void expect_kept(const CliResult& r, const fs::path& folder, const std::string& name,
                 const char* failed_file) {
  EXPECT_EQ(r.status, 4) << r.err;
  EXPECT_TRUE(has(r.err, std::string(failed_file) + ": write failed: File too large")) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  EXPECT_FALSE(fs::exists(folder / name)) << "a failed run must not be committed";
  const fs::path kept = only_entry(folder, name + ".incomplete-");
  ASSERT_FALSE(kept.empty()) << "no " << name << ".incomplete-<pid> folder";
  EXPECT_TRUE(has(r.err, "kept in " + kept.string())) << r.err;
  for (const auto& e : fs::directory_iterator(folder)) {
    EXPECT_NE(e.path().filename().string().rfind(".cadapt", 0), 0u)
        << "staging folder left: " << e.path();
  }
}

TEST_F(CliOutput, FailedWritesAreStatus4AndKeepWhatWasWritten) {
  CliOptions limited;
  limited.file_size_limit = kLimit;
  // simulate: log.csv (~400 KB) fails; config.yaml and metrics.json are complete.
  const CliResult s = run(
      {"simulate", "--no-plots", "-q", "--out", "R", "--set", "simulation.duration=1"}, limited);
  expect_kept(s, dir_, "R", "log.csv");
  const fs::path kept = only_entry(dir_, "R.incomplete-");
  ASSERT_FALSE(kept.empty());
  EXPECT_NO_THROW(load_config((kept / "config.yaml").string()));
  EXPECT_EQ(YAML::LoadFile((kept / "metrics.json").string())["status"].as<std::string>(),
            "completed");
  const std::string log = read_text(kept / "log.csv");
  EXPECT_EQ(log.rfind("t,q1,q2,", 0), 0u) << "the log streamed so far is kept";
  EXPECT_LE(static_cast<long>(log.size()), kLimit);
  EXPECT_GT(log.size(), 1000u);

  // compare: the runs' logs fail; the table is kept beside them.
  const CliResult c =
      run({"compare", "--no-plots", "-q", "--controllers", "composite_friction,pd_gravity", "--out",
           "C", "--set", "simulation.duration=1"},
          limited);
  expect_kept(c, dir_, "C", "log.csv");
  const fs::path ckept = only_entry(dir_, "C.incomplete-");
  ASSERT_FALSE(ckept.empty());
  EXPECT_TRUE(fs::is_regular_file(ckept / "summary.csv"));
  EXPECT_TRUE(fs::is_regular_file(ckept / "runs" / "paper" / "pd_gravity" / "metrics.json"));

  // run, against the twin served over UDP (not limited).
  PlantServer server(io_);
  ASSERT_GT(server.port, 0) << read_text(io_ / "server.err");
  const CliResult h = run({"run", "--hardware", "udp", "--port", std::to_string(server.port),
                           "--duration", "1", "-q", "--out", "H", "--set",
                           "hardware.udp.max_missed=1000", "--set", "hardware.udp.timeout=0.0009"},
                          limited);
  expect_kept(h, dir_, "H", "log.csv");
  const fs::path hkept = only_entry(dir_, "H.incomplete-");
  ASSERT_FALSE(hkept.empty());
  for (const char* f : {"config.yaml", "metrics.json", "timing.json"}) {
    EXPECT_GT(fs::file_size(hkept / f), 0u) << f;
  }

  // Standard output: `cadapt config > /dev/full`.
  CliOptions full;
  full.stdout_path = "/dev/full";
  const CliResult o = run({"config"}, full);
  EXPECT_EQ(o.status, 4) << o.err;
  EXPECT_TRUE(has(o.err, "standard output")) << o.err;
}

// The same on a real full disk: a 200 KiB tmpfs with 16 KiB left (where the machine lets this
// test mount one; skipped otherwise, the test above covers the class).
TEST_F(CliOutput, FullDiskIsStatus4Everywhere) {
  const fs::path mnt = dir_ / "tiny";
  fs::create_directories(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=200k") != 0) {
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << ")";
  }
  struct Unmount {
    fs::path p;
    ~Unmount() { ::umount2(p.c_str(), MNT_DETACH); }
  } unmount{mnt};
  auto fill = [&] {
    for (const auto& e : fs::directory_iterator(mnt)) fs::remove_all(e.path());
    struct statvfs st {};
    ASSERT_EQ(::statvfs(mnt.c_str(), &st), 0);
    const auto free_bytes = static_cast<long>(st.f_bavail * st.f_frsize);
    std::ofstream(mnt / "filler") << std::string(static_cast<std::size_t>(free_bytes - 65536), 'x');
  };
  fill();
  const CliResult s = run({"simulate", "--no-plots", "-q", "--out", (mnt / "R").string()});
  EXPECT_EQ(s.status, 4) << s.err;
  EXPECT_TRUE(has(s.err, "No space left on device")) << s.err;
  EXPECT_FALSE(fs::exists(mnt / "R"));
  const fs::path kept = only_entry(mnt, "R.incomplete-");
  ASSERT_FALSE(kept.empty()) << s.err;
  EXPECT_TRUE(has(s.err, "kept in " + kept.string())) << s.err;
  EXPECT_EQ(read_text(kept / "log.csv").rfind("t,q1,q2,", 0), 0u) << "the log so far is kept";

  fill();
  const CliResult c = run({"compare", "--no-plots", "-q", "--controllers", "pd_gravity", "--out",
                           (mnt / "C").string()});
  EXPECT_EQ(c.status, 4) << c.err;
  EXPECT_TRUE(has(c.err, "No space left on device")) << c.err;
  EXPECT_FALSE(fs::exists(mnt / "C"));
  EXPECT_FALSE(only_entry(mnt, "C.incomplete-").empty());

  fill();
  PlantServer server(io_);
  ASSERT_GT(server.port, 0);
  const CliResult h = run({"run", "--hardware", "udp", "--port", std::to_string(server.port),
                           "--duration", "1", "-q", "--out", (mnt / "H").string(), "--set",
                           "hardware.udp.max_missed=1000", "--set", "hardware.udp.timeout=0.0009"});
  EXPECT_EQ(h.status, 4) << h.err;
  EXPECT_TRUE(has(h.err, "No space left on device")) << h.err;
  EXPECT_FALSE(fs::exists(mnt / "H"));
  EXPECT_FALSE(only_entry(mnt, "H.incomplete-").empty());
}

// ---------------------------------------------------------------------------------------------
// Every form of --out is decided before the run: it either works or is refused up front.
// ---------------------------------------------------------------------------------------------

TEST_F(CliOutput, EveryFormOfOutFolderWorksOrIsRefusedUpFront) {
  const std::vector<std::string> quick{"--no-plots", "-q", "--set", "simulation.duration=0.3"};
  auto simulate = [&](const std::string& out, const fs::path& cwd) {
    std::vector<std::string> a{"simulate", "--out", out};
    a.insert(a.end(), quick.begin(), quick.end());
    CliOptions o;
    o.cwd = cwd;
    return run(a, o);
  };
  const std::vector<std::string> results{"config.yaml", "log.csv", "metrics.json", "report.html"};

  const CliResult slash = simulate("newdir/", dir_);
  ASSERT_EQ(slash.status, 0) << slash.err;
  EXPECT_EQ(names(dir_ / "newdir"), results);
  EXPECT_EQ(names(dir_), std::vector<std::string>{"newdir"});

  const fs::path empty = dir_ / "empty";
  fs::create_directories(empty);
  const CliResult dot = simulate(".", empty);
  ASSERT_EQ(dot.status, 0) << dot.err;
  EXPECT_EQ(names(empty), results) << "--out . fills the working folder in place";

  const fs::path target = dir_ / "target", link = dir_ / "link";
  fs::create_directories(target);
  fs::create_directory_symlink(target, link);
  const CliResult linked = simulate(link.string(), dir_);
  ASSERT_EQ(linked.status, 0) << linked.err;
  EXPECT_TRUE(fs::is_symlink(link)) << "the link stays a link";
  EXPECT_EQ(names(target), results);

  fs::create_directory_symlink(dir_ / "nowhere", dir_ / "dangling");
  const CliResult dangling = simulate((dir_ / "dangling").string(), dir_);
  EXPECT_EQ(dangling.status, 2);
  EXPECT_TRUE(has(dangling.err, "symbolic link to a missing folder")) << dangling.err;

  // A folder another run is writing (new, or filled in place) is refused at once.
  for (const bool in_place : {false, true}) {
    const fs::path busy = dir_ / (in_place ? "busy_existing" : "busy_new");
    if (in_place) fs::create_directories(busy);
    CliOptions o;
    o.cwd = dir_;
    const pid_t first = test::start_cli({"simulate", "--no-plots", "-q", "--out", busy.string(),
                                         "--set", "simulation.duration=600"},
                                        o, io_ / "first.out", io_ / "first.err");
    const fs::path staging = in_place ? busy / fmt::format(".cadapt.tmp-{}", first)
                                      : dir_ / staging_folder_name(busy.filename().string(), first);
    ASSERT_TRUE(test::eventually([&] { return fs::exists(staging); })) << staging;
    const CliResult second = simulate(busy.string(), dir_);
    EXPECT_EQ(second.status, 2) << second.err;
    EXPECT_TRUE(has(second.err, fmt::format("another cadapt run (pid {})", first))) << second.err;
    ::kill(first, SIGINT);
    EXPECT_EQ(test::wait_status(first), 3) << read_text(io_ / "first.err");
    EXPECT_TRUE(fs::is_regular_file(busy / "metrics.json")) << "the first run keeps its folder";
    EXPECT_FALSE(fs::exists(staging));
  }
}

// ---------------------------------------------------------------------------------------------
// Staging folders of killed runs are removed by the next run into the same place, and named;
// nothing else is touched.
// ---------------------------------------------------------------------------------------------

TEST_F(CliOutput, DebrisOfKilledRunsIsRemovedAndNamed) {
  auto make = [&](const std::string& name, const char* file) {
    fs::create_directories(dir_ / name);
    std::ofstream(dir_ / name / file) << "x";
    return dir_ / name;
  };
  const fs::path debris = make(staging_folder_name("res", dead_pid()), "log.csv");
  const fs::path foreign = make(staging_folder_name("res", dead_pid()), "notes.txt");
  const fs::path alive = make(staging_folder_name("res", ::getpid()), "log.csv");
  const fs::path other = make(staging_folder_name("other", dead_pid()), "log.csv");
  const CliResult r =
      run({"simulate", "--no-plots", "-q", "--out", "res", "--set", "simulation.duration=0.3"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(fs::exists(debris));
  EXPECT_TRUE(has(r.err, "removed 1 staging folder(s)")) << r.err;
  EXPECT_TRUE(has(r.err, debris.filename().string())) << r.err;
  EXPECT_TRUE(fs::exists(foreign / "notes.txt")) << "a folder holding files cadapt never writes";
  EXPECT_TRUE(fs::exists(alive)) << "a live process's folder";
  EXPECT_TRUE(fs::exists(other)) << "another destination's folder";
  EXPECT_TRUE(fs::is_regular_file(dir_ / "res" / "metrics.json"));

  // A real SIGKILL, then the next run.
  CliOptions o;
  o.cwd = dir_;
  const pid_t killed = test::start_cli(
      {"simulate", "--no-plots", "-q", "--out", "res2", "--set", "simulation.duration=600"}, o,
      io_ / "k.out", io_ / "k.err");
  const fs::path staging = dir_ / staging_folder_name("res2", killed);
  ASSERT_TRUE(test::eventually([&] { return fs::exists(staging / "log.csv"); }));
  ::kill(killed, SIGKILL);
  test::wait_status(killed);
  ASSERT_TRUE(fs::exists(staging)) << "SIGKILL leaves the staging folder";
  const CliResult next =
      run({"simulate", "--no-plots", "-q", "--out", "res2", "--set", "simulation.duration=0.3"});
  ASSERT_EQ(next.status, 0) << next.err;
  EXPECT_FALSE(fs::exists(staging));
  EXPECT_TRUE(has(next.err, staging.filename().string())) << next.err;
}

}  // namespace
}  // namespace cadapt
