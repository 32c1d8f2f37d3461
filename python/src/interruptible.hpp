#pragma once
// Ctrl-C during a long C++ call (simulate, compare, identify, excite): the call runs on a worker
// thread with the GIL released while the calling thread turns a signal into the stop request the
// command line's SIGINT/SIGTERM sets, then raises the signal's exception (KeyboardInterrupt).

#include <pybind11/pybind11.h>

#include <atomic>
#include <chrono>
#include <exception>
#include <future>
#include <optional>
#include <thread>
#include <utility>

#include "cadapt/stop.hpp"

namespace cadapt::python {

// Runs job(stop) on a worker thread with the GIL released; the calling thread checks for
// signals every 20 ms and sets `stop` on one (a run ends at its next period, identification and
// the excitation's optimization with StopRequested, having written nothing). Rethrows what the
// job threw — but StopRequested, the signal's own doing, gives way to the signal's exception —
// then raises the signal's exception (KeyboardInterrupt) if there was one.
template <class Job>
void run_interruptibly(Job&& job) {
  std::atomic<bool> stop{false};
  std::exception_ptr error;
  std::optional<pybind11::error_already_set> signal;
  {
    pybind11::gil_scoped_release release;
    std::promise<void> done;
    std::future<void> finished = done.get_future();
    std::thread worker([&] {
      try {
        job(&stop);
      } catch (...) {
        error = std::current_exception();
      }
      done.set_value();
    });
    while (finished.wait_for(std::chrono::milliseconds(20)) != std::future_status::ready) {
      pybind11::gil_scoped_acquire gil;
      if (!signal && PyErr_CheckSignals() != 0) {
        signal.emplace();  // fetches the pending exception
        stop = true;
      }
    }
    worker.join();
  }
  if (error && signal) {
    try {
      std::rethrow_exception(error);
    } catch (const StopRequested&) {
      error = nullptr;  // the stop the signal asked for: the signal's exception below
    } catch (...) {
    }
  }
  if (error) std::rethrow_exception(error);
  if (signal) throw std::move(*signal);
}

}  // namespace cadapt::python
