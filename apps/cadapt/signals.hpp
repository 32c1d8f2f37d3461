#pragma once
// Ctrl-C during `cadapt simulate`, `compare`, `identify` and `excite`: the library takes a stop
// flag, the command line sets it from a signal handler.

#include <atomic>
#include <filesystem>

namespace cadapt::app {

/// While one is alive, SIGINT and SIGTERM set flag() instead of ending the process: the running
/// simulations stop at their next period and end like a supervisor stop (the log up to that
/// period, metrics.json with "status": "stopped", exit status 3); identification and the
/// excitation's optimization end with StopRequested (nothing written, exit status 3). The
/// default handlers are back after it.
class StopOnSignals {
 public:
  StopOnSignals();
  ~StopOnSignals();
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;
  /// True once a signal came (what the library's stop_request reads).
  static const std::atomic<bool>* flag();
};

/// The exit status of a command whose results are complete and in `folder`: 0, or 3 with a
/// line on stderr if a signal came meanwhile — while the figures were rendered (gnuplot gets
/// Ctrl-C too and stops: the figures it did not finish are named in the warning before).
int status_after_writing(const std::filesystem::path& folder);

}  // namespace cadapt::app
