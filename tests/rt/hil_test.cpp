// Hardware in the loop, as two processes on loopback: `cadapt plant-server` serves the analytic
// twin over UDP and `cadapt run --hardware udp` closes the 1 kHz loop on it. The verdicts are
// about behaviour, never about the machine keeping up: a busy machine (other processes beside
// `ctest -j2`) makes the server miss replies and the loop overrun, so each test sizes
// `max_missed` for its purpose and waits for progress it can see (the rows the run has flushed to
// its staging log.csv) instead of sleeping for a time.
//  - a 3 s run completes (max_missed beyond its periods: no stall stops it), writes timing.json
//    with the statistics and every period in log.csv; when no reply was missed its RMS tracking
//    error per joint equals the offline simulation's bit for bit (up to three runs are made for
//    one without a missed reply; plant_server_test.cpp checks the same equality in process with a
//    patient client, whatever the load);
//  - killing the plant server mid-run: the supervisor stops exactly max_missed + 1 periods after
//    the last reply, the log up to the stop is kept, exit status 3, metrics.json has the
//    safety_event;
//  - SIGINT and SIGTERM: exit status 3, stop_reason "interrupted", the message names the signal,
//    the log flushed; also with the plant server frozen (SIGSTOP) in a run of an hour;
//  - SIGKILL: the staging folder's log.csv holds the rows up to shortly before the kill;
//  - a full disk: every file that failed is named;
//  - bad hardware settings and plant-server options: exit status 2 naming them.

#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cadapt/config/factory.hpp"
#include "cadapt/io/csv_log.hpp"
#include "cadapt/io/metrics_json.hpp"
#include "cadapt/io/output_dir.hpp"
#include "cadapt/rt/hardware.hpp"
#include "cli_runner.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace cadapt {
namespace {

using cadapt::test::read_text;

// A JSON number or array of numbers after "key": (enough for our own files).
std::vector<double> json_numbers(const std::string& text, const std::string& key) {
  const auto at = text.find("\"" + key + "\":");
  if (at == std::string::npos) return {};
  std::string rest = text.substr(at + key.size() + 3);
  rest =
      rest.substr(0, rest.find_first_of(rest[rest.find_first_not_of(' ')] == '[' ? "]" : ",\n}"));
  std::vector<double> v;
  std::regex num(R"([-+]?[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?)");
  for (auto it = std::sregex_iterator(rest.begin(), rest.end(), num); it != std::sregex_iterator();
       ++it) {
    v.push_back(std::stod(it->str()));
  }
  return v;
}

// SCHED_FIFO where allowed (fewer missed replies on a loaded machine); a warning otherwise.
constexpr const char* kPriority = "realtime.priority=20";

// `cadapt plant-server --port 0` in the background; learns the port from its first line.
struct PlantServer {
  pid_t pid = -1;
  int port = 0;
  // `err`: a file for its stderr (empty: the test's).
  explicit PlantServer(double idle = 8.0, const fs::path& err = {}) {
    int fds[2];
    if (pipe(fds) != 0) return;
    pid = fork();
    if (pid == 0) {
      dup2(fds[1], STDOUT_FILENO);
      if (!err.empty()) {
        const int fd = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(fd, STDERR_FILENO);
      }
      close(fds[0]);
      const std::string idle_s = std::to_string(idle);
      execl(CADAPT_CLI, CADAPT_CLI, "plant-server", "--port", "0", "--idle", idle_s.c_str(),
            "--quiet", "--set", kPriority, static_cast<char*>(nullptr));
      _exit(127);
    }
    close(fds[1]);
    std::string line;
    pollfd p{fds[0], POLLIN, 0};
    char c;
    while (line.find('\n') == std::string::npos && poll(&p, 1, 10000) > 0 &&
           read(fds[0], &c, 1) == 1) {
      line += c;
    }
    close(fds[0]);
    std::smatch m;
    if (std::regex_search(line, m, std::regex(R"(127\.0\.0\.1:([0-9]+))"))) {
      port = std::stoi(m[1]);
    }
  }
  void kill_now() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
      pid = -1;
    }
  }
  int wait_exit() {
    int st = 0;
    if (pid > 0) waitpid(pid, &st, 0);
    pid = -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }
  ~PlantServer() { kill_now(); }
};

// `cadapt run --hardware udp` in the background (stderr to `err` if given), with `extra`
// arguments after the test's own. The supervisor's own checks are off (safety.enabled=false): a
// busy machine's missed replies hold a stale measurement and then jump, which can trip the speed
// or tracking limits before the stop a test is about (a lost connection, a signal, an end); those
// stops do not depend on the checks, and with no trip the loop's numbers are the same.
pid_t start_run(int port, double duration, const fs::path& out, int max_missed,
                const std::vector<std::string>& extra = {}, const fs::path& err = {}) {
  std::vector<std::string> args{
      CADAPT_CLI,   "run",
      "--hardware", "udp",
      "--port",     std::to_string(port),
      "--duration", std::to_string(duration),
      "--out",      out.string(),
      "--set",      "hardware.udp.max_missed=" + std::to_string(max_missed),
      "--set",      kPriority,
      "--set",      "hardware.udp.timeout=0.0009",
      "--set",      "safety.enabled=false"};
  args.insert(args.end(), extra.begin(), extra.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, STDOUT_FILENO);
    if (!err.empty()) {
      const int fd = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, STDERR_FILENO);
    }
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

int wait_status(pid_t pid) { return test::wait_status(pid, 300.0); }

// Whether `pid` (a child) has ended; its exit status in `status` then.
bool ended(pid_t pid, int& status) {
  int st = 0;
  if (waitpid(pid, &st, WNOHANG) != pid) return false;
  status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return true;
}

// The staging folder of the run `pid` writing to a new folder `out` (beside it, named by the
// output layer's own rule).
fs::path staging_of(const fs::path& out, pid_t pid) {
  return out.parent_path() / staging_folder_name(out.filename().string(), pid);
}

// The complete data rows the run `pid` writing to `out` has flushed so far to its staging log.csv.
long staged_rows(const fs::path& out, pid_t pid) {
  const fs::path log = staging_of(out, pid) / "log.csv";
  const std::string text = read_text(log);
  const auto lines = static_cast<long>(std::count(text.begin(), text.end(), '\n'));
  return std::max(lines - 1, 0L);
}

// Waits until the run has flushed `rows` rows (true), or has ended, or a minute has passed
// (a guard against a hang, not a timing check).
bool wait_rows(const fs::path& out, pid_t run, long rows, int& status) {
  for (int i = 0; i < 6000; ++i) {
    if (staged_rows(out, run) >= rows) return true;
    if (ended(run, status)) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

long log_lines(const fs::path& file) {
  std::ifstream log(file);
  long lines = 0;
  for (std::string l; std::getline(log, l);) ++lines;
  return lines;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("cadapt_hil_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  return d;
}

TEST(HardwareInTheLoop, TwoProcessesAtOneKilohertzTrackLikeTheOfflineSimulation) {
  // max_missed beyond the run's 3001 periods: however long a busy machine stalls the server, the
  // run completes (what this test is about); each missed reply is counted in timing.json.
  constexpr int kNeverTrips = 4000;
  fs::path out;
  int status = -1;
  std::string timing;
  // Up to three attempts, each in its own folder: the first run without a missed reply is taken
  // (the usual case on an idle machine); otherwise the last one that completed.
  for (int attempt = 0; attempt < 3; ++attempt) {
    PlantServer server;
    ASSERT_GT(server.port, 0) << "plant-server did not report its port";
    const fs::path dir = fresh_dir("track" + std::to_string(attempt));
    const int st = wait_status(start_run(server.port, 3.0, dir, kNeverTrips));
    const std::string t = read_text(dir / "timing.json");
    if (st == 0) {
      EXPECT_EQ(server.wait_exit(), 0);  // the kStop at the end ends its session
    }
    if (st == 0 || status != 0) {
      status = st;
      timing = t;
      out = dir;
    }
    const auto missed = json_numbers(t, "missed_replies");
    if (st == 0 && !missed.empty() && missed[0] == 0) break;
    std::fprintf(stderr, "attempt %d: status %d, %g missed replies\n", attempt + 1, st,
                 missed.empty() ? -1.0 : missed[0]);
  }
  SCOPED_TRACE("timing.json:\n" + timing);  // on failure: the statistics and the stop reason
  ASSERT_EQ(status, 0);

  for (const char* k : {"\"period\"", "\"jitter\"", "\"latency\"", "\"compute\"", "\"overruns\"",
                        "\"p99\"", "\"protocol\""}) {
    EXPECT_NE(timing.find(k), std::string::npos) << k << " missing in timing.json";
  }
  EXPECT_EQ(json_numbers(timing, "periods").at(0), 3001);
  const std::string metrics = read_text(out / "metrics.json");
  EXPECT_NE(metrics.find("\"status\": \"completed\""), std::string::npos);
  EXPECT_EQ(log_lines(out / "log.csv"), 3002);  // header + every period

  // Without a missed reply the loop is the offline one exactly. A missed reply holds a stale
  // measurement for a period, by how much that moves the result depends on when the machine
  // stalled: then only reported (the in-process test has the equality whatever the load).
  const double missed = json_numbers(timing, "missed_replies").at(0);
  if (missed == 0) {
    Config cfg;
    cfg.simulation.duration = 3.0;
    const Metrics offline = simulate(cfg);
    const auto rms = json_numbers(metrics, "rms_error");
    ASSERT_EQ(rms.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
      EXPECT_NEAR(rms[i], offline.rms_error[i], 1e-9 * offline.rms_error[i]) << "joint " << i + 1;
    }
  } else {
    std::fprintf(stderr, "every attempt missed replies (%g in the last): a busy machine\n", missed);
  }
  for (int attempt = 0; attempt < 3; ++attempt) {
    fs::remove_all(fresh_dir("track" + std::to_string(attempt)));
  }
}

TEST(HardwareInTheLoop, KillingThePlantServerStopsTheRunWithinMaxMissedPlusOnePeriods) {
  // Room for the stalls of a busy machine before the kill (half a second of missed replies in a
  // row); after it, the stop comes exactly max_missed + 1 periods after the last reply, counted
  // in periods, whatever the load. Should a stall outlast that anyway the run ends before the
  // kill; it is tried again (at most three times).
  constexpr int kMaxMissed = 500;
  const fs::path out = fresh_dir("kill");
  int status = -1;
  bool killed = false;
  for (int attempt = 0; attempt < 3 && !killed; ++attempt) {
    fs::remove_all(out);
    PlantServer server;
    ASSERT_GT(server.port, 0);
    const pid_t run = start_run(server.port, 60.0, out, kMaxMissed);
    if (wait_rows(out, run, 500, status)) {  // it has run 500 periods
      server.kill_now();
      killed = true;
      status = wait_status(run);
    } else {
      if (!ended(run, status)) status = wait_status(run);
      std::fprintf(stderr, "attempt %d: the run ended (status %d) before the kill:\n%s\n",
                   attempt + 1, status, read_text(out / "timing.json").c_str());
    }
  }
  ASSERT_TRUE(killed);
  EXPECT_EQ(status, 3);

  const std::string timing = read_text(out / "timing.json");
  SCOPED_TRACE("timing.json:\n" + timing);
  const double stop = json_numbers(timing, "stop_period").at(0);
  const double last = json_numbers(timing, "last_fresh_period").at(0);
  EXPECT_GE(stop, 499);  // it ran 500 periods before the kill
  EXPECT_GT(last, 0);
  EXPECT_EQ(stop - last, kMaxMissed + 1) << "the supervisor stops max_missed + 1 periods after "
                                            "the last reply";
  EXPECT_NE(timing.find("\"stop_reason\": \"external_stop\""), std::string::npos);
  const std::string metrics = read_text(out / "metrics.json");
  EXPECT_NE(metrics.find("\"status\": \"stopped\""), std::string::npos);
  EXPECT_NE(metrics.find("\"stop_reason\": \"external_stop\""), std::string::npos) << metrics;
  EXPECT_NE(metrics.find("\"safety_event\": {\"reason\": \"external_stop\""), std::string::npos)
      << metrics;
  // The log is kept up to and including the stop period.
  EXPECT_EQ(log_lines(out / "log.csv"), static_cast<long>(stop) + 2);
  fs::remove_all(out);
}

TEST(HardwareInTheLoop, CtrlCAndSigtermStopWithASafeTorqueAndAFlushedLog) {
  for (const int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig == SIGINT ? "SIGINT" : "SIGTERM");
    PlantServer server;
    ASSERT_GT(server.port, 0);
    const fs::path out = fresh_dir("signal"), err = fresh_dir("signal_err");
    // No number of missed replies stops this run: only the signal does.
    const pid_t run = start_run(server.port, 60.0, out, 1000000, {}, err);
    ASSERT_GT(run, 0);
    int early = -1;
    ASSERT_TRUE(wait_rows(out, run, 200, early)) << "ended early: " << early;
    ::kill(run, sig);
    EXPECT_EQ(wait_status(run), 3);
    EXPECT_EQ(server.wait_exit(), 0);  // the run still sent kStop
    // stop_reason "interrupted", as documented and as simulate says; no safety_event (an
    // operator's stop is not a fault); the message names the signal, not the supervisor.
    const std::string timing = read_text(out / "timing.json");
    const std::string metrics = read_text(out / "metrics.json");
    EXPECT_NE(timing.find("\"stop_reason\": \"interrupted\""), std::string::npos) << timing;
    EXPECT_NE(metrics.find("\"stop_reason\": \"interrupted\""), std::string::npos) << metrics;
    EXPECT_EQ(metrics.find("safety_event"), std::string::npos) << metrics;
    const std::string message = read_text(err);
    EXPECT_NE(message.find(sig == SIGINT ? "by SIGINT" : "by SIGTERM"), std::string::npos)
        << message;
    EXPECT_EQ(message.find("safety supervisor"), std::string::npos) << message;
    const double stop = json_numbers(timing, "stop_period").at(0);
    EXPECT_GE(stop, 199);
    EXPECT_EQ(log_lines(out / "log.csv"), static_cast<long>(stop) + 2);  // every row up to it
    fs::remove_all(out);
    fs::remove_all(err);
  }
}

// The issue's case: the plant server frozen (kill -STOP) under a run of an hour. Every period
// waits for a reply that does not come — at most one period, the configuration's bound — and
// Ctrl-C ends the run at once. (Were the wait not bounded or not interruptible, this run would
// last an hour; the guard of wait_status fails it long before.) A timeout beyond the period is
// refused before anything runs.
TEST(HardwareInTheLoop, CtrlCStopsARunWhosePlantServerIsFrozen) {
  PlantServer server;
  ASSERT_GT(server.port, 0);
  const fs::path out = fresh_dir("frozen"), err = fresh_dir("frozen_err");
  const pid_t run = start_run(server.port, 3600.0, out, 1000000, {}, err);
  int early = -1;
  ASSERT_TRUE(wait_rows(out, run, 100, early)) << "ended early: " << early;
  ::kill(server.pid, SIGSTOP);
  const long frozen_at = staged_rows(out, run);
  int unused = -1;
  wait_rows(out, run, frozen_at + 50, unused);  // it goes on, replies missed
  ::kill(run, SIGINT);
  EXPECT_EQ(wait_status(run), 3);
  ::kill(server.pid, SIGCONT);
  const std::string timing = read_text(out / "timing.json");
  EXPECT_NE(timing.find("\"stop_reason\": \"interrupted\""), std::string::npos) << timing;
  EXPECT_GT(json_numbers(timing, "missed_replies").at(0), 0) << timing;
  fs::remove_all(out);
  fs::remove_all(err);

  // hardware.udp.timeout = 30 s (the issue's) and 1e300: refused, exit status 2, nothing run.
  for (const char* t : {"30", "1e300"}) {
    const fs::path o = fresh_dir("timeout");
    EXPECT_EQ(wait_status(start_run(server.port, 1.0, o, 0,
                                    {"--set", std::string("hardware.udp.timeout=") + t}, err)),
              2);
    EXPECT_NE(read_text(err).find("hardware.udp.timeout: expected a time in (0, realtime.period"),
              std::string::npos)
        << read_text(err);
    EXPECT_FALSE(fs::exists(o));
  }
  fs::remove_all(err);
}

// A plant that counts the periods served (the twin's plant, stepped by the in-process server).
class CountingPlant final : public Plant {
 public:
  explicit CountingPlant(Plant& p) : p_(p) {}
  void reset(const VecCRef& q0, const VecCRef& dq0, double t0) override { p_.reset(q0, dq0, t0); }
  void step(const VecCRef& tau, double dt, int substeps) override {
    p_.step(tau, dt, substeps);
    steps.fetch_add(1);
  }
  double time() const override { return p_.time(); }
  const Vec& q() const override { return p_.q(); }
  const Vec& dq() const override { return p_.dq(); }
  const Vec& applied_torque() const override { return p_.applied_torque(); }
  const Vec& torque_limits() const override { return p_.torque_limits(); }
  int num_joints() const override { return p_.num_joints(); }
  std::string name() const override { return p_.name(); }
  std::atomic<long> steps{0};

 private:
  Plant& p_;
};

// SIGKILL (no handler runs): the staging folder's log.csv still holds the rows up to shortly
// before the kill, because the writer thread flushes every 0.1 s. The kill comes once the server
// has served 1300 periods (about 650 KB of rows, less than the writer's 1 MiB buffer: without the
// periodic flush the file would be empty); at least 300 of them must be in the file, a margin of
// 1000 periods over the 0.1 s flush for a busy machine.
TEST(HardwareInTheLoop, SigkillKeepsTheLogStreamedSoFar) {
  const Config cfg = load_config();
  Scenario sc = build_scenario(cfg);
  CountingPlant plant(*sc.plant);
  PlantServerOptions po;
  po.port = 0;
  po.idle_timeout = 60.0;
  UdpPlantServer server(plant, cfg.plant.initial_q, cfg.plant.initial_dq,
                        cfg.simulation.sample_time, cfg.simulation.substeps, po);
  std::atomic<bool> stop_serving{false};
  std::thread serving([&] { server.serve(&stop_serving); });
  const fs::path out = fresh_dir("sigkill");
  const pid_t run = start_run(server.port(), 60.0, out, 1000000);
  const bool ran = test::eventually([&] { return plant.steps.load() >= 1300; });
  ::kill(run, SIGKILL);
  test::wait_status(run);
  stop_serving = true;
  serving.join();
  const fs::path stage = staging_of(out, run);
  const std::string log = read_text(stage / "log.csv");
  const long rows = staged_rows(out, run);
  fs::remove_all(stage);
  fs::remove_all(out);
  ASSERT_TRUE(ran);
  EXPECT_EQ(log.rfind("t,q1,q2,", 0), 0u) << "the header is in the file";
  EXPECT_GE(rows, 300) << log.size() << " bytes";
}

// A full disk (a 200 KiB tmpfs, where the machine lets this test mount one): log.csv is cut
// short and metrics.json and timing.json cannot be written; the one message names all three and
// where what was written is kept, exit status 4.
TEST(HardwareInTheLoop, AFullDiskNamesEveryFileThatFailed) {
  const fs::path dir = fresh_dir("full");
  const fs::path mnt = dir / "tiny";
  fs::create_directories(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=200k") != 0) {
    fs::remove_all(dir);
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << ")";
  }
  struct Remove {  // after the unmount (destroyed after it)
    fs::path p;
    ~Remove() {
      std::error_code ec;
      fs::remove_all(p, ec);
    }
  } remove{dir};
  struct Unmount {
    fs::path p;
    ~Unmount() { ::umount2(p.c_str(), MNT_DETACH); }
  } unmount{mnt};
  // Room for config.yaml and the start of log.csv only.
  struct statvfs st {};
  ASSERT_EQ(::statvfs(mnt.c_str(), &st), 0);
  const auto free_bytes = static_cast<long>(st.f_bavail * st.f_frsize);
  std::ofstream(mnt / "filler") << std::string(static_cast<std::size_t>(free_bytes - 32768), 'x');
  PlantServer server;
  ASSERT_GT(server.port, 0);
  const fs::path err = dir / "err";
  const int status = wait_status(start_run(server.port, 1.0, mnt / "H", 4000, {}, err));
  const std::string message = read_text(err);
  EXPECT_EQ(status, 4) << message;
  for (const char* f : {"log.csv: write failed", "metrics.json: write failed",
                        "timing.json: write failed", "No space left on device", "kept in"}) {
    EXPECT_NE(message.find(f), std::string::npos) << f << " not in: " << message;
  }
  EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << "one line: " << message;
  EXPECT_FALSE(fs::exists(mnt / "H"));
}

// Bad hardware settings and plant-server options: exit status 2 naming them, before anything
// runs (`config` refuses what `run` could not use).
TEST(HardwareInTheLoop, BadHostsAndOptionsAreBadInput) {
  const fs::path dir = fresh_dir("bad");
  fs::create_directories(dir);
  const auto cli = [&](std::vector<std::string> args) {
    test::CliOptions o;
    o.cwd = dir;
    const int st = test::wait_status(test::start_cli(args, o, dir / "out", dir / "err"));
    return std::pair{st, read_text(dir / "err")};
  };
  for (const char* host : {"localhost", "999.1.1.1"}) {
    for (const char* command : {"config", "run"}) {
      const auto [st, err] = cli({command, "--set", std::string("hardware.udp.host=") + host});
      EXPECT_EQ(st, 2) << command << " " << host << ": " << err;
      EXPECT_NE(err.find("hardware.udp.host: expected a unicast IPv4 address"), std::string::npos)
          << err;
    }
  }
  for (const char* idle : {"nan", "inf", "-1", "0", "1e300", "abc"}) {
    const auto [st, err] = cli({"plant-server", "--port", "0", "--idle", idle});
    EXPECT_EQ(st, 2) << idle << ": " << err;
    EXPECT_NE(err.find("--idle"), std::string::npos) << err;
  }
  // `run --duration nan` used to be ignored (the default duration ran).
  for (const char* duration : {"nan", "inf", "-1", "0"}) {
    const auto [st, err] = cli({"run", "--duration", duration, "--out", "never"});
    EXPECT_EQ(st, 2) << duration << ": " << err;
    EXPECT_NE(err.find("--duration"), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(dir / "never"));
  }
  fs::remove_all(dir);
}

TEST(HardwareInTheLoop, NoServerIsBadInputNotACrash) {
  // A port nobody listens on (the plant server's, once it has ended).
  int port = 0;
  {
    PlantServer server(0.2);
    port = server.port;
    ASSERT_GT(port, 0);
    server.wait_exit();
  }
  const fs::path out = fresh_dir("noserver");
  EXPECT_EQ(wait_status(start_run(port, 1.0, out, 0)), 2);
  EXPECT_FALSE(fs::exists(out / "metrics.json"));
}

// The two sides model arms of different sizes — the twin's plant server (2 joints) and `cadapt
// run` on the Panda (7) — so both refuse, as bad input, each naming both numbers.
TEST(HardwareInTheLoop, APlantServerForAnotherNumberOfJointsIsRefusedByBothSides) {
  const fs::path dir = fresh_dir("joints");
  fs::create_directories(dir);
  PlantServer server(8.0, dir / "server.err");
  ASSERT_GT(server.port, 0);
  const pid_t pid = fork();
  if (pid == 0) {
    const int err = open((dir / "run.err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(err, STDERR_FILENO);
    const int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, STDOUT_FILENO);
    const std::string port = std::to_string(server.port),
                      config = std::string(CADAPT_SOURCE_DIR) + "/configs/panda.yaml",
                      out = (dir / "out").string();
    execl(CADAPT_CLI, CADAPT_CLI, "run", config.c_str(), "--hardware", "udp", "--port",
          port.c_str(), "--duration", "1", "--out", out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  EXPECT_EQ(wait_status(pid), 2);
  EXPECT_EQ(server.wait_exit(), 2);
  const std::string run_err = read_text(dir / "run.err"),
                    server_err = read_text(dir / "server.err");
  EXPECT_NE(run_err.find(fmt::format("udp: the peer at 127.0.0.1:{} serves an arm of 2 joints, "
                                     "this configuration's arm has 7",
                                     server.port)),
            std::string::npos)
      << run_err;
  EXPECT_NE(server_err.find("asked for an arm of 7 joints, this configuration's arm has 2"),
            std::string::npos)
      << server_err;
  EXPECT_FALSE(fs::exists(dir / "out" / "metrics.json"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cadapt
