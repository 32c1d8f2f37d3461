// Running a program without a shell: the argument vector reaches it byte for byte, it runs in
// the folder given, reads nothing, inherits no descriptor but its output, and every way it can
// fail is a result that says why.

#include "cadapt/io/process.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <sstream>
#include <thread>

#include "io_support.hpp"

namespace cadapt {
namespace {

using test::contains;
namespace fs = std::filesystem;

class Process : public test::TempDirTest {};

TEST_F(Process, ArgumentsAreNeverParsedByAShell) {
  const std::vector<std::string> hostile = {"a b", "$HOME",      "`id`", "'q'\"",
                                            "-n",  "; rm -rf x", ""};
  std::vector<std::string> argv = {"printf", "%s|"};
  argv.insert(argv.end(), hostile.begin(), hostile.end());
  const ProgramResult r = run_program(argv, dir_);
  ASSERT_TRUE(r.ok()) << r.error;
  std::string expected;
  for (const auto& a : hostile) expected += a + "|";
  EXPECT_EQ(r.output, expected);
  EXPECT_TRUE(r.error.empty());
}

TEST_F(Process, RunsInTheFolderGivenWithStdinEmpty) {
  const fs::path odd = dir_ / "a folder; with 'quotes' and $x";
  fs::create_directory(odd);
  const ProgramResult pwd = run_program({"pwd"}, odd);
  ASSERT_TRUE(pwd.ok()) << pwd.error;
  EXPECT_EQ(pwd.output, odd.string() + "\n");
  const ProgramResult cat = run_program({"cat"}, dir_);  // returns at once: stdin is /dev/null
  EXPECT_TRUE(cat.ok()) << cat.error;
  EXPECT_EQ(cat.output, "");
}

TEST_F(Process, NoDescriptorOfTheCallerReachesTheProgram) {
  const int fd = ::open("/dev/null", O_RDONLY);  // inheritable: no O_CLOEXEC
  ASSERT_GE(fd, 0);
  const int high = ::dup2(fd, 77);
  ASSERT_EQ(high, 77);
  const ProgramResult r = run_program({"ls", "/proc/self/fd"}, dir_);
  ::close(fd);
  ::close(high);
  ASSERT_TRUE(r.ok()) << r.error;
  std::istringstream in(r.output);
  std::vector<std::string> fds;
  for (std::string line; std::getline(in, line);) fds.push_back(line);
  // stdin, stdout, stderr and the descriptor ls opens to list the folder; never 77.
  EXPECT_EQ(fds, (std::vector<std::string>{"0", "1", "2", "3"})) << r.output;
}

// The command line ignores SIGPIPE (to report a failed stdout write) and SIGXFSZ (to report a
// file-size limit): the program gets SIGPIPE's default back, SIGXFSZ stays ignored (its writes
// past a limit fail and the caller checks them).
TEST_F(Process, TheProgramGetsSigpipesDefaultAndKeepsSigxfszIgnored) {
  const auto old_pipe = std::signal(SIGPIPE, SIG_IGN);
  const auto old_xfsz = std::signal(SIGXFSZ, SIG_IGN);
  const ProgramResult r = run_program({"grep", "^SigIgn:", "/proc/self/status"}, dir_);
  std::signal(SIGPIPE, old_pipe);
  std::signal(SIGXFSZ, old_xfsz);
  ASSERT_TRUE(r.ok()) << r.error;
  const unsigned long long ignored =
      std::stoull(r.output.substr(r.output.find(':') + 1), nullptr, 16);
  EXPECT_FALSE((ignored >> (SIGPIPE - 1)) & 1ULL) << r.output;
  EXPECT_TRUE((ignored >> (SIGXFSZ - 1)) & 1ULL) << r.output;
}

// A stop asked for while the program runs ends it; one asked for before it started is not its.
TEST_F(Process, AStopAskedForWhileTheProgramRunsEndsIt) {
  std::atomic<bool> stop{false};
  std::thread asker([&] {  // once the program has started: it made `started`
    for (int i = 0; i < 6000 && !fs::exists(dir_ / "started"); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    stop = true;
  });
  const ProgramResult r = run_program({"sh", "-c", "touch started; exec sleep 120"}, dir_, &stop);
  asker.join();
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.error, "sh was killed by signal 15 (Terminated)");
  const ProgramResult before = run_program({"true"}, dir_, &stop);  // stop already set
  EXPECT_TRUE(before.ok()) << before.error;
}

TEST_F(Process, FailuresSayWhy) {
  const ProgramResult missing = run_program({"cadapt-no-such-program"}, dir_);
  EXPECT_FALSE(missing.started);
  EXPECT_EQ(missing.error, "cadapt-no-such-program: not found (not an executable file on PATH)");

  const ProgramResult status = run_program({"false"}, dir_);
  EXPECT_TRUE(status.started);
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(status.status, 1);
  EXPECT_EQ(status.error, "false exited with status 1");

  const ProgramResult killed = run_program({"sh", "-c", "kill -TERM $$"}, dir_);
  EXPECT_TRUE(killed.started);
  EXPECT_EQ(killed.status, -1);
  EXPECT_TRUE(contains(killed.error, "sh was killed by signal 15")) << killed.error;

  const ProgramResult no_dir = run_program({"pwd"}, dir_ / "missing");
  EXPECT_FALSE(no_dir.started);
  EXPECT_EQ(no_dir.error,
            "cannot enter " + (dir_ / "missing").string() + ": No such file or directory");

  EXPECT_EQ(run_program({}, dir_).error, "no program given");
}

TEST_F(Process, OutputIsCappedAndTheProgramNeverBlocksOnIt) {
  const ProgramResult r = run_program({"head", "-c", "1000000", "/dev/zero"}, dir_);
  EXPECT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.output.size(), 64u * 1024u);
}

TEST_F(Process, FindProgramLooksOnPathOrTakesAPath) {
  const std::string sh = find_program("sh");
  ASSERT_FALSE(sh.empty());
  EXPECT_EQ(fs::path(sh).filename(), "sh");
  EXPECT_EQ(find_program(sh), sh);
  EXPECT_EQ(find_program("cadapt-no-such-program"), "");
  test::write_text(dir_ / "not-executable", "#!/bin/sh\n");
  EXPECT_EQ(find_program((dir_ / "not-executable").string()), "");
  const test::ScopedPath path(dir_.string());
  EXPECT_EQ(find_program("sh"), "");
}

}  // namespace
}  // namespace cadapt
