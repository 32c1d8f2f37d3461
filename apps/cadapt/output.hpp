#pragma once
// Output folders that are never half-written and never overwrite a user's results: a run writes
// into a hidden temporary folder next to its destination and renames it into place at the end.

#include <atomic>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace cadapt::app {

/// Bad command-line input (exit status 2).
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// While one is alive, SIGINT and SIGTERM set flag() instead of ending the process: the running
/// simulations stop at their next period and end like a supervisor stop (the log up to that
/// period, metrics.json with "status": "stopped", exit status 3). The default handlers are back
/// after it.
class StopOnSignals {
 public:
  StopOnSignals();
  ~StopOnSignals();
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;
  /// True once a signal came (what simulate's stop_request reads).
  static const std::atomic<bool>* flag();
};

/// A run's output folder.
class OutputDir {
 public:
  /// `out` empty: a new folder out/<scenario>/<date-time>/ (a `latest` link beside it).
  /// `out` given: that folder; refused if it exists and is not empty, unless `force`.
  OutputDir(const std::string& out, const std::string& scenario, bool force);
  /// Removes the temporary folder if the run did not commit.
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  /// Where to write while the run goes on.
  const std::filesystem::path& staging() const { return staging_; }
  /// Where the results will be once committed.
  const std::filesystem::path& final_path() const { return final_; }
  /// Renames the staging folder into place. Never replaces results but under --force: a default
  /// folder taken meanwhile by a concurrent run moves on to the next free suffix (-2, -3, …); an
  /// --out folder filled meanwhile is an error that leaves the results in staging() and says so.
  void commit();

 private:
  std::filesystem::path final_, staging_;
  std::string stamp_;  // default folders: the date-time name the suffixes extend
  int next_suffix_ = 2;
  bool is_default_ = false;
  bool force_ = false;
  bool committed_ = false;
  bool keep_staging_ = false;
};

}  // namespace cadapt::app
