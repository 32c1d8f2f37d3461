#pragma once
/// @file process.hpp
/// Running an external program (gnuplot) without a shell: an argument vector and a working
/// folder set in the child, so that no file name — quotes, spaces, `$`, backticks, a leading `-`
/// — is ever parsed as a command.

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace cadapt {

/// What became of a program run by run_program.
struct ProgramResult {
  bool started = false;  ///< False if the program was not found or could not be executed.
  int status = -1;       ///< Exit status; -1 if it did not exit normally (a signal) or never ran.
  std::string output;    ///< Its stdout and stderr, interleaved (the first 64 KiB).
  std::string error;     ///< Why it did not start or did not exit normally (empty otherwise).
  bool ok() const { return started && status == 0; }
};

/// The program `name` as found on PATH (or `name` itself if it contains a '/'); empty if there is
/// no such executable file.
std::string find_program(const std::string& name);

/// Runs `argv` (argv[0] is looked up with find_program) in the folder `cwd`, with stdin from
/// /dev/null, and waits for it. Never involves a shell; no descriptor of this process but the
/// output pipe reaches the program. If `*stop_request` becomes true while the program runs (it
/// was false when it started: a stop asked for before is not this program's), the program gets
/// SIGTERM (checked every 50 ms) and the result says it was killed by it. `tick`, when not empty,
/// is called about every 50 ms while the program runs (e.g. to show its progress).
ProgramResult run_program(const std::vector<std::string>& argv, const std::filesystem::path& cwd,
                          const std::atomic<bool>* stop_request = nullptr,
                          const std::function<void()>& tick = {});

}  // namespace cadapt
