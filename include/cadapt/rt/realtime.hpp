#pragma once
/// @file realtime.hpp
/// The fixed-period loop of a hardware run: absolute-time sleeps on CLOCK_MONOTONIC
/// (clock_nanosleep TIMER_ABSTIME), optional SCHED_FIFO / mlockall / CPU pinning, timing
/// statistics kept without allocation, and a single-producer/single-consumer ring that carries
/// log rows out of the period to a writer thread.

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "cadapt/sim/log_sink.hpp"

namespace cadapt {

/// Settings of the real-time loop (`realtime.*`).
struct RealtimeOptions {
  double period = 1e-3;      ///< Loop period [s], > 0.
  int priority = 0;          ///< SCHED_FIFO priority 1..99; 0 keeps the default scheduler.
  bool lock_memory = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE).
  int cpu = -1;              ///< Pin the loop thread to this CPU; −1 does not pin.
};

/// Applies priority, memory locking and pinning to the calling thread. Each setting the process
/// is not allowed to apply is skipped; the returned list has one warning per skipped setting.
/// Not real-time safe (call before the loop).
std::vector<std::string> apply_realtime_settings(const RealtimeOptions& options);

/// min / mean / p99 / max of one timing signal [s].
struct TimingSummary {
  long count = 0;     ///< Samples.
  double min = 0.0;   ///< Smallest [s].
  double mean = 0.0;  ///< Mean [s].
  double p99 = 0.0;   ///< 99th percentile [s] (histogram of 1 µs bins, upper edge of the bin).
  double max = 0.0;   ///< Largest [s].
};

/// Streaming statistics of one timing signal: exact min, mean and max, p99 from a histogram of
/// 1 µs bins up to 50 ms (longer samples land in the last bin). Storage sized at construction;
/// `add` is real-time safe.
class TimingAccumulator {
 public:
  TimingAccumulator();
  /// Adds one sample [s] (negative values count as 0).
  void add(double seconds);
  /// The summary so far (zeros if empty).
  TimingSummary summary() const;

 private:
  std::vector<std::uint32_t> bins_;
  long count_ = 0;
  double sum_ = 0.0, min_ = 0.0, max_ = 0.0;
};

/// Statistics of one run of the loop, as ros2_control's controller statistics keep them.
struct TimingStatistics {
  double period_nominal = 0.0;        ///< Configured period [s].
  long periods = 0;                   ///< Periods run.
  long overruns = 0;                  ///< Periods whose work ended after the next period's start.
  TimingSummary period;               ///< Actual period: time between successive wake-ups [s].
  TimingSummary jitter;               ///< |actual period − nominal period| [s].
  TimingSummary latency;              ///< Wake-up latency: wake-up time − scheduled time [s].
  TimingSummary compute;              ///< Work inside the period: wake-up to end of the body [s].
  std::vector<std::string> warnings;  ///< Settings that could not be applied.
};

/// timing.json: the statistics as a JSON object (seconds).
std::string to_json(const TimingStatistics& s);

/// A human-readable table of the statistics in microseconds (one line per signal).
std::string timing_table(const TimingStatistics& s);

/// Calls `body(k)` at t0 + k·period for k = 0, 1, …, until it returns false, `periods` have
/// run, or `*stop` becomes true (checked once per period, before the body). Sleeps with
/// clock_nanosleep (CLOCK_MONOTONIC, TIMER_ABSTIME), in slices of at most kWakeSlice that look
/// at `*wake` between them: once `*wake` is true the loop sleeps no more and runs the bodies at
/// once (each sees the flag itself; a hardware run trips its supervisor), so that a signal is
/// honoured within kWakeSlice whatever the period. When a period overruns by more than a whole
/// period the schedule is re-anchored at the current time (no burst of catch-up periods). The
/// loop itself allocates nothing; `body` must not either.
TimingStatistics run_periodic(const RealtimeOptions& options, long periods,
                              const std::function<bool(long k)>& body,
                              const std::atomic<bool>* stop = nullptr,
                              const std::atomic<bool>* wake = nullptr);

/// Longest uninterrupted sleep or wait of a hardware run or the plant server [s]: every blocking
/// wait looks at its stop flag at least this often.
inline constexpr double kWakeSlice = 0.01;

/// Fixed-capacity lock-free single-producer/single-consumer ring of log rows of equal width.
class LogRing {
 public:
  /// `capacity` rows of `width` values each.
  LogRing(std::size_t capacity, std::size_t width);
  /// Producer: copies one row in; false (and counts a drop) if the ring is full. Real-time safe.
  bool push(const double* row);
  /// Consumer: copies the oldest row out; false if empty.
  bool pop(double* row);
  /// Rows dropped because the ring was full.
  long dropped() const { return dropped_.load(std::memory_order_relaxed); }
  /// Row width.
  std::size_t width() const { return width_; }

 private:
  std::size_t capacity_, width_;
  std::vector<double> data_;
  alignas(64) std::atomic<std::size_t> head_{0};  // next slot to write (producer)
  alignas(64) std::atomic<std::size_t> tail_{0};  // next slot to read (consumer)
  std::atomic<long> dropped_{0};
};

/// A thread that drains a LogRing into a LogSink (e.g. CsvLogWriter) outside the loop, and hands
/// what it wrote to the operating system (`LogSink::flush`) every kLogFlushInterval, so that a
/// run killed outright (SIGKILL, a crash) keeps its log up to about that long before.
class LogWriterThread {
 public:
  /// How often the rows written are flushed while the run goes on [s].
  static constexpr double kLogFlushInterval = 0.1;
  /// Calls `sink.begin(columns)` and starts draining `ring`.
  LogWriterThread(LogRing& ring, LogSink& sink, const std::vector<std::string>& columns);
  /// Stops (see `finish`) if not done yet; never throws.
  ~LogWriterThread();
  LogWriterThread(const LogWriterThread&) = delete;
  LogWriterThread& operator=(const LogWriterThread&) = delete;
  /// Drains what is left, stops the thread and calls `sink.end()` (may throw what it throws).
  void finish();

 private:
  void loop();
  LogRing& ring_;
  LogSink& sink_;
  std::atomic<bool> done_{false};
  bool finished_ = false;
  std::thread thread_;
};

}  // namespace cadapt
