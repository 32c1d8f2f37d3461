#pragma once
// Runs the `cadapt` executable without a shell (an argument vector, so that hostile file names
// reach it byte for byte), optionally with a file-size limit that makes its writes fail as on a
// full disk, in a fresh folder per test.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "test_support.hpp"

namespace cadapt::test {

namespace fs = std::filesystem;

inline bool has(const std::string& hay, const std::string& needle) {
  return hay.find(needle) != std::string::npos;
}

struct CliResult {
  int status = -1;  ///< exit status, or -1 if the process did not exit normally
  std::string out, err;
};

/// Options of one run.
struct CliOptions {
  fs::path cwd;              ///< working folder
  long file_size_limit = 0;  ///< > 0: RLIMIT_FSIZE [bytes], SIGXFSZ ignored (writes fail, EFBIG)
  /// With file_size_limit: SIGXFSZ left at its default (which ends a process that does not
  /// ignore it itself), as a shell's `ulimit -f` leaves it.
  bool sigxfsz_default = false;
  std::string stdout_path;  ///< where stdout goes (default: a file read back into out)
  int stdout_fd = -1;       ///< >= 0: stdout is this descriptor instead (e.g. a pipe's end)
  std::string path;         ///< not empty: PATH of the process (e.g. a stand-in gnuplot)
};

/// Starts `cadapt args...` in the background (stdout and stderr to the given files).
inline pid_t start_cli(const std::vector<std::string>& args, const CliOptions& o,
                       const fs::path& out, const fs::path& err) {
  std::vector<std::string> argv{CADAPT_CLI};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> cargv;
  for (auto& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  std::vector<std::string> env;  // this process's, PATH replaced if asked
  for (char** e = environ; *e != nullptr; ++e) {
    if (o.path.empty() || std::string(*e).rfind("PATH=", 0) != 0) env.emplace_back(*e);
  }
  if (!o.path.empty()) env.push_back("PATH=" + o.path);
  std::vector<char*> cenv;
  for (auto& e : env) cenv.push_back(e.data());
  cenv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int in = ::open("/dev/null", O_RDONLY);
    const int fo = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int fe = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || fo < 0 || fe < 0 || ::chdir(o.cwd.c_str()) != 0) ::_exit(126);
    ::dup2(in, STDIN_FILENO);
    ::dup2(o.stdout_fd >= 0 ? o.stdout_fd : fo, STDOUT_FILENO);
    ::dup2(fe, STDERR_FILENO);
    if (o.file_size_limit > 0) {
      // Ignored signals stay ignored across exec.
      if (!o.sigxfsz_default) ::signal(SIGXFSZ, SIG_IGN);
      const rlimit lim{static_cast<rlim_t>(o.file_size_limit),
                       static_cast<rlim_t>(o.file_size_limit)};
      ::setrlimit(RLIMIT_FSIZE, &lim);
    }
    ::execve(cargv[0], cargv.data(), cenv.data());
    ::_exit(127);
  }
  return pid;
}

/// Waits for `pid`; kills it after `limit_s` (a guard against a hang: that is a failure, -1).
inline int wait_status(pid_t pid, double limit_s = 120.0) {
  int raw = 0;
  if (pid <= 0) return -1;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
  for (;;) {
    const pid_t r = ::waitpid(pid, &raw, WNOHANG);
    if (r == pid) break;
    if (r < 0) return -1;
    if (std::chrono::steady_clock::now() > give_up) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &raw, 0);
      ADD_FAILURE() << "cadapt did not end within " << limit_s << " s; killed";
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

/// Polls `done` every 10 ms for up to a minute (a guard against hanging, not a timing check).
inline bool eventually(const std::function<bool()>& done) {
  for (int i = 0; i < 6000; ++i) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return done();
}

/// Whether process `pid` has a handler for `sig` (its SigCgt mask in /proc/<pid>/status): cadapt
/// is past installing StopOnSignals, so a signal now is its stop request and cannot end the
/// process before the handler is there.
inline bool catches(pid_t pid, int sig) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("SigCgt:", 0) == 0) {
      const unsigned long long mask = std::stoull(line.substr(7), nullptr, 16);
      return (mask >> (sig - 1)) & 1ULL;
    }
  }
  return false;
}

/// Waits for `pid` (started by start_cli) to catch SIGINT, then sends `sig`; its exit status
/// (-1: it never caught SIGINT, or it did not end). A signal sent after a fixed sleep instead may
/// come before the handler (the default action kills cadapt) on a busy machine.
inline int signal_when_caught(pid_t pid, int sig) {
  if (!eventually([&] { return catches(pid, SIGINT); })) {
    ADD_FAILURE() << "cadapt never installed its SIGINT handler";
    ::kill(pid, SIGKILL);
    wait_status(pid);
    return -1;
  }
  ::kill(pid, sig);
  return wait_status(pid);
}

/// A fresh folder under /tmp per test; run() runs cadapt there (or in `cwd`).
class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/cadapt_cli_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    io_ = dir_ / ".io";
    fs::create_directories(io_);
    ASSERT_TRUE(fs::exists(CADAPT_CLI)) << CADAPT_CLI << " not built";
  }
  void TearDown() override {
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }
  /// Runs `cadapt args...` and waits for it (at most two minutes).
  CliResult run(const std::vector<std::string>& args, CliOptions o = {}) {
    if (o.cwd.empty()) o.cwd = dir_;
    const fs::path out = o.stdout_path.empty() ? io_ / "stdout" : fs::path(o.stdout_path);
    CliResult r;
    r.status = wait_status(start_cli(args, o, out, io_ / "stderr"));
    if (o.stdout_path.empty()) r.out = read_text(out);
    r.err = read_text(io_ / "stderr");
    return r;
  }
  /// Names in `folder` (not recursive), without the test's own .io.
  std::vector<std::string> names(const fs::path& folder) const { return folder_names(folder, io_); }
  fs::path dir_, io_;
};

}  // namespace cadapt::test
