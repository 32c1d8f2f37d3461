#include "cadapt/io/process.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>

namespace cadapt {
namespace {

constexpr std::size_t kMaxOutput = 64 * 1024;

bool is_executable_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

void close_fd(int fd) {
  if (fd >= 0) ::close(fd);
}

// What the child reports through its close-on-exec pipe when it could not exec: the step that
// failed and errno. Nothing arrives when exec succeeded (the pipe closes).
struct ChildFailure {
  int step;  // 1: chdir, 2: exec
  int error;
};

[[noreturn]] void child(const char* exe, char* const* args, const char* cwd, int devnull, int out,
                        int report) {
  // Only async-signal-safe calls here: the parent may have other threads.
  ChildFailure f{1, 0};
  // The command line ignores SIGPIPE (a failed write to stdout is reported, not fatal); the
  // program gets the usual default. (An ignored SIGXFSZ stays ignored: its writes past a
  // file-size limit fail instead of killing it, and run_gnuplot checks what it wrote.)
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  ::sigaction(SIGPIPE, &dfl, nullptr);
  if (::chdir(cwd) == 0) {
    if (::dup2(devnull, STDIN_FILENO) >= 0 && ::dup2(out, STDOUT_FILENO) >= 0 &&
        ::dup2(out, STDERR_FILENO) >= 0) {
      // Nothing else of ours reaches the program (the report pipe is close-on-exec).
      const auto r = static_cast<unsigned>(report);
      const bool closed =
          (r == 3 || ::close_range(3, r - 1, 0) == 0) && ::close_range(r + 1, ~0U, 0) == 0;
      if (!closed) {  // a kernel without close_range (before 5.9)
        for (int fd = 3; fd < 1024; ++fd) {
          if (fd != report) ::close(fd);
        }
      }
      ::execv(exe, args);
    }
    f.step = 2;
  }
  f.error = errno;
  [[maybe_unused]] const ssize_t w = ::write(report, &f, sizeof f);
  ::_exit(127);
}

}  // namespace

std::string find_program(const std::string& name) {
  if (name.empty()) return "";
  if (name.find('/') != std::string::npos) return is_executable_file(name) ? name : "";
  const char* env = std::getenv("PATH");
  const std::string path = env ? env : "/usr/local/bin:/usr/bin:/bin";
  std::size_t pos = 0;
  for (;;) {
    const std::size_t colon = path.find(':', pos);
    const std::string dir =
        path.substr(pos, colon == std::string::npos ? std::string::npos : colon - pos);
    const std::string candidate = fmt::format("{}/{}", dir.empty() ? "." : dir, name);
    if (is_executable_file(candidate)) return candidate;
    if (colon == std::string::npos) return "";
    pos = colon + 1;
  }
}

ProgramResult run_program(const std::vector<std::string>& argv, const std::filesystem::path& cwd,
                          const std::atomic<bool>* stop_request,
                          const std::function<void()>& tick) {
  // Only a stop asked for while the program runs ends it (false: none to watch).
  const bool stoppable = stop_request != nullptr && !stop_request->load();
  const bool watch = stoppable || static_cast<bool>(tick);
  ProgramResult r;
  if (argv.empty()) {
    r.error = "no program given";
    return r;
  }
  const std::string exe = find_program(argv[0]);
  if (exe.empty()) {
    r.error = argv[0] + ": not found (not an executable file on PATH)";
    return r;
  }
  // Everything the child needs is prepared before fork.
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const std::string dir = cwd.string();
  int out[2] = {-1, -1}, report[2] = {-1, -1};
  const int devnull = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (devnull < 0 || ::pipe2(out, O_CLOEXEC) != 0 || ::pipe2(report, O_CLOEXEC) != 0) {
    r.error = fmt::format("cannot start {}: {}", argv[0], std::strerror(errno));
    for (int fd : {devnull, out[0], out[1], report[0], report[1]}) close_fd(fd);
    return r;
  }
  const pid_t pid = ::fork();
  if (pid == 0) child(exe.c_str(), args.data(), dir.c_str(), devnull, out[1], report[1]);
  const int fork_errno = errno;
  for (int fd : {devnull, out[1], report[1]}) close_fd(fd);
  if (pid < 0) {
    r.error = fmt::format("cannot start {}: {}", argv[0], std::strerror(fork_errno));
    for (int fd : {out[0], report[0]}) close_fd(fd);
    return r;
  }
  // Its output until it closes it (the tail beyond kMaxOutput is read and dropped, so that the
  // program never blocks on a full pipe).
  char buf[4096];
  bool terminated = false;
  for (;;) {
    if (watch) {
      pollfd p{out[0], POLLIN, 0};
      const int ready = ::poll(&p, 1, 50);
      if (ready < 0 && errno != EINTR) break;
      if (tick) tick();
      if (stoppable && !terminated && stop_request->load()) {
        ::kill(pid, SIGTERM);
        terminated = true;
      }
      if (ready <= 0) continue;
    }
    const ssize_t n = ::read(out[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    const std::size_t room = kMaxOutput - std::min(kMaxOutput, r.output.size());
    r.output.append(buf, std::min(static_cast<std::size_t>(n), room));
  }
  ChildFailure f{0, 0};
  ssize_t got = 0;
  do {
    got = ::read(report[0], &f, sizeof f);
  } while (got < 0 && errno == EINTR);
  for (int fd : {out[0], report[0]}) close_fd(fd);
  int raw = 0;
  while (::waitpid(pid, &raw, 0) < 0 && errno == EINTR) {
  }
  if (got == static_cast<ssize_t>(sizeof f)) {
    r.error = f.step == 1 ? fmt::format("cannot enter {}: {}", dir, std::strerror(f.error))
                          : fmt::format("cannot execute {}: {}", exe, std::strerror(f.error));
    return r;
  }
  r.started = true;
  if (WIFEXITED(raw)) {
    r.status = WEXITSTATUS(raw);
    if (r.status != 0) r.error = fmt::format("{} exited with status {}", argv[0], r.status);
  } else if (WIFSIGNALED(raw)) {
    r.error = fmt::format("{} was killed by signal {} ({})", argv[0], WTERMSIG(raw),
                          ::strsignal(WTERMSIG(raw)));
  }
  return r;
}

}  // namespace cadapt
