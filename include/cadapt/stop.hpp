#pragma once
/// @file stop.hpp
/// Stopping the long offline computations (identification, the excitation's optimization) on
/// request: they poll a flag the caller owns — the command line sets it from SIGINT/SIGTERM —
/// and give up with StopRequested, having written nothing.

#include <atomic>
#include <stdexcept>
#include <string>

namespace cadapt {

/// The computation saw its stop flag set and ended without a result. what() names it.
struct StopRequested : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Whether `flag` (nullptr: none) is set.
inline bool stop_requested(const std::atomic<bool>* flag) {
  return flag != nullptr && flag->load(std::memory_order_relaxed);
}

/// Throws StopRequested ("<what> stopped before it finished") if `flag` is set.
inline void throw_if_stop_requested(const std::atomic<bool>* flag, const std::string& what) {
  if (stop_requested(flag)) throw StopRequested(what + " stopped before it finished");
}

}  // namespace cadapt
