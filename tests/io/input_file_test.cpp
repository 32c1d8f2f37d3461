// Every reader of a file a user names (configuration, URDF, MJCF, CSV log) opens it through
// InputFile: a FIFO, a device, a folder, a file over its bound or a name with a NUL is refused
// at once, naming the file, and never blocks. Each reader runs in a child process that is killed
// if it does not finish within a minute, so that a reader that blocks fails instead of hanging
// the suite.

#include "cadapt/io/input_file.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <functional>
#include <thread>

#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "cadapt/io/csv_read.hpp"
#include "cadapt/model/urdf.hpp"
#include "cadapt/sim/mujoco_plant.hpp"
#include "io_support.hpp"

namespace cadapt::test {
namespace {

// What a reader did in the child: "refused: <message>", "read", or "threw: <other exception>".
struct Outcome {
  bool finished = false;  // false: it blocked and was killed
  std::string what;
};

// Runs `reader` in a child process; its outcome comes back through a pipe.
Outcome run_in_child(const std::function<void()>& reader) {
  int fds[2];
  if (::pipe(fds) != 0) return {false, "pipe failed"};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    std::string out;
    try {
      reader();
      out = "read";
    } catch (const std::invalid_argument& e) {  // InputFileError, CsvError, MJCF errors
      out = std::string("refused: ") + e.what();
    } catch (const std::runtime_error& e) {  // ConfigError, UrdfError
      out = std::string("refused: ") + e.what();
    } catch (...) {
      out = "threw: something else";
    }
    const ssize_t w = ::write(fds[1], out.data(), out.size());
    ::_exit(w == static_cast<ssize_t>(out.size()) ? 0 : 1);
  }
  ::close(fds[1]);
  // A guard against a reader that blocks (the failure this test is about), not a timing check.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  int status = 0;
  bool finished = false;
  while (!finished) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) {
      finished = true;
    } else if (r < 0 || std::chrono::steady_clock::now() > give_up) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      break;
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  std::string what;
  char buf[4096];
  ssize_t n;
  while ((n = ::read(fds[0], buf, sizeof buf)) > 0) what.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  return {finished, what};
}

class InputFileTest : public TempDirTest {
 protected:
  // Every reader, by name, reading `path`.
  std::vector<std::pair<std::string, std::function<void()>>> readers(const fs::path& path) const {
    const std::string p = path.string();
    std::vector<std::pair<std::string, std::function<void()>>> r{
        {"InputFile", [p] { read_input_file(p, "test file", 1 << 20); }},
        {"load_config", [p] { load_config(p); }},
        {"load_config (several)",
         [p] {
           load_config(std::vector<std::string>{p, p});
         }},
        {"read_urdf_file", [p] { read_urdf_file(p); }},
        {"load_urdf_file", [p] { load_urdf_file(p); }},
        {"robot.urdf",
         [p] {
           load_config("", {"robot.model=urdf", "robot.urdf=" + p});
         }},
        {"read_csv", [p] { read_csv(p, [](const std::string&) { return true; }); }},
    };
    if (mujoco_available()) {
      r.emplace_back("MujocoPlant::from_file", [p] {
        MujocoPlant::from_file(p, std::make_shared<NoFriction>(2), Vec::Constant(2, 1.0));
      });
      r.emplace_back("plant.model_file", [p] {
        build_scenario(load_config("", {"plant.backend=mujoco", "plant.model_file=" + p}));
      });
    }
    return r;
  }
  // Every reader refuses `path` without blocking, the message naming it with the fragments.
  void expect_refused(const fs::path& path, const std::vector<std::string>& fragments) {
    for (const auto& [name, reader] : readers(path)) {
      const Outcome o = run_in_child(reader);
      ASSERT_TRUE(o.finished) << name << " blocked on " << path << " (killed after a minute)";
      EXPECT_TRUE(contains(o.what, "refused: ")) << name << ": " << o.what;
      EXPECT_TRUE(contains(o.what, path.string())) << name << ": " << o.what;
      for (const auto& f : fragments) EXPECT_TRUE(contains(o.what, f)) << name << ": " << o.what;
      EXPECT_FALSE(contains(o.what, "\n")) << name << ": one line: " << o.what;
    }
  }
};

TEST_F(InputFileTest, AFifoIsRefusedWithoutBlockingWithOrWithoutAWriter) {
  const fs::path fifo = dir_ / "arm.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // No writer: a blocking open would wait for one for ever.
  expect_refused(fifo, {"a FIFO, not a regular file"});
  // A writer that never writes: a blocking read would wait for ever.
  const int writer = ::open(fifo.c_str(), O_RDWR | O_NONBLOCK);
  ASSERT_GE(writer, 0);
  expect_refused(fifo, {"a FIFO, not a regular file"});
  ::close(writer);
}

TEST_F(InputFileTest, DevicesAndFoldersAreRefusedUnread) {
  expect_refused("/dev/zero", {"a character device, not a regular file"});  // endless
  expect_refused("/dev/null", {"a character device, not a regular file"});
  expect_refused(dir_, {"is a folder, not a regular file"});
}

TEST_F(InputFileTest, AFileOverItsBoundIsRefusedBeforeItIsRead) {
  const fs::path big = dir_ / "big";
  write_text(big, "x");
  // Sparse: no disk used. Over every reader's bound (the largest is the CSV file's 2 GiB).
  fs::resize_file(big, (std::uintmax_t{2} << 30) + 1);
  expect_refused(big, {"2147483649 bytes", "regular files of at most"});
  // Each kind names its own bound.
  const auto message = [&](const std::function<void()>& f) { return run_in_child(f).what; };
  EXPECT_TRUE(contains(message([&] { load_config(big.string()); }),
                       "configuration files are regular files of at most 262144 bytes (256 KiB)"));
  EXPECT_TRUE(contains(message([&] { read_urdf_file(big.string()); }),
                       "URDF files are regular files of at most 16777216 bytes (16 MiB)"));
  EXPECT_TRUE(contains(message([&] { read_csv(big, [](const std::string&) { return true; }); }),
                       "CSV files are regular files of at most 2147483648 bytes (2 GiB)"));
}

TEST_F(InputFileTest, ANameWithANulIsRefusedNotCutShort) {
  // The system would read "<dir>/arm" (a file that exists) for "<dir>/arm\0.urdf".
  write_text(dir_ / "arm", "not this one");
  const std::string name = (dir_ / "arm").string() + std::string(1, '\0') + ".urdf";
  try {
    read_input_file(name, "URDF file", 1 << 20);
    FAIL() << "read the truncated name";
  } catch (const InputFileError& e) {
    EXPECT_TRUE(contains(e.what(), "arm\\x00.urdf: the name has a NUL character")) << e.what();
  }
  EXPECT_THROW(read_urdf_file(name), UrdfError);
  EXPECT_THROW(load_config(name), ConfigError);
  EXPECT_THROW(load_config("", {"robot.model=urdf",
                                "robot.urdf=\"" + (dir_ / "arm").string() + "\\0.urdf\""}),
               ConfigError);
}

TEST_F(InputFileTest, ReadsRegularFilesWholeAndFilesWithoutASize) {
  write_text(dir_ / "a.txt", "hello\nworld\n");
  EXPECT_EQ(read_input_file(dir_ / "a.txt", "test file", 12), "hello\nworld\n");
  EXPECT_EQ(read_input_file(dir_ / "a.txt", "test file", 100), "hello\nworld\n");
  write_text(dir_ / "empty", "");
  EXPECT_EQ(read_input_file(dir_ / "empty", "test file", 0), "");
  try {
    read_input_file(dir_ / "a.txt", "test file", 11);
    FAIL() << "read over the bound";
  } catch (const InputFileError& e) {
    EXPECT_TRUE(contains(e.what(), "12 bytes; test files are regular files of at most 11 bytes"))
        << e.what();
  }
  // /proc files are regular files of size 0 with contents: read to the end, within the bound.
  EXPECT_TRUE(contains(read_input_file("/proc/self/status", "test file", 1 << 20), "Pid:"));
  try {
    read_input_file("/proc/self/status", "test file", 16);
    FAIL() << "read over the bound";
  } catch (const InputFileError& e) {
    EXPECT_TRUE(contains(e.what(), "more than 16 bytes")) << e.what();
  }
  EXPECT_THROW(read_input_file(dir_ / "missing", "test file", 100), InputFileError);
  // A file name with a newline is shown on one line.
  try {
    read_input_file(dir_ / "two\nlines", "test file", 100);
    FAIL();
  } catch (const InputFileError& e) {
    EXPECT_TRUE(contains(e.what(), "two\\x0alines: cannot open the test file")) << e.what();
  }
}

}  // namespace
}  // namespace cadapt::test
