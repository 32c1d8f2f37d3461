#include "cadapt/rt/realtime.hpp"

#include <fmt/format.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace cadapt {

namespace {
constexpr double kBin = 1e-6;         // histogram bin width [s]
constexpr std::size_t kBins = 50000;  // 50 ms

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

// Sleeps until the absolute time t [ns], in slices of at most kWakeSlice, and returns early once
// `*wake` is true (a signal handler sets it: the slices bound how late it is seen, whether or not
// the signal interrupted this thread's sleep).
void sleep_until_ns(std::int64_t t, const std::atomic<bool>* wake) {
  const auto slice = static_cast<std::int64_t>(kWakeSlice * 1e9);
  for (;;) {
    if (wake && wake->load(std::memory_order_relaxed)) return;
    const std::int64_t now = now_ns();
    if (now >= t) return;
    const std::int64_t until = std::min(t, now + slice);
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(until / 1000000000LL);
    ts.tv_nsec = static_cast<long>(until % 1000000000LL);
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);  // EINTR: look again
  }
}
}  // namespace

std::vector<std::string> apply_realtime_settings(const RealtimeOptions& o) {
  std::vector<std::string> warnings;
  if (o.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    warnings.push_back(
        fmt::format("realtime.lock_memory: mlockall failed ({}); memory stays pageable (needs "
                    "CAP_IPC_LOCK or a memlock limit: ulimit -l)",
                    std::strerror(errno)));
  }
  if (o.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(o.cpu, &set);
    const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (rc != 0) {
      warnings.push_back(fmt::format("realtime.cpu: cannot pin to CPU {} ({}); not pinned", o.cpu,
                                     std::strerror(rc)));
    }
  }
  if (o.priority > 0) {
    sched_param sp{};
    sp.sched_priority = o.priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc != 0) {
      warnings.push_back(fmt::format(
          "realtime.priority: cannot use SCHED_FIFO priority {} ({}); running under the default "
          "scheduler (needs CAP_SYS_NICE or an rtprio limit)",
          o.priority, std::strerror(rc)));
    }
  }
  return warnings;
}

// --- statistics -------------------------------------------------------------------------------

TimingAccumulator::TimingAccumulator() : bins_(kBins, 0) {}

void TimingAccumulator::add(double s) {
  s = std::max(s, 0.0);
  const auto b = std::min(static_cast<std::size_t>(s / kBin), kBins - 1);
  ++bins_[b];
  if (count_ == 0) {
    min_ = max_ = s;
  } else {
    min_ = std::min(min_, s);
    max_ = std::max(max_, s);
  }
  sum_ += s;
  ++count_;
}

TimingSummary TimingAccumulator::summary() const {
  TimingSummary r;
  r.count = count_;
  if (count_ == 0) return r;
  r.min = min_;
  r.max = max_;
  r.mean = sum_ / static_cast<double>(count_);
  const auto target = static_cast<long>(std::ceil(0.99 * static_cast<double>(count_)));
  long seen = 0;
  for (std::size_t b = 0; b < kBins; ++b) {
    seen += bins_[b];
    if (seen >= target) {
      r.p99 = std::min(static_cast<double>(b + 1) * kBin, max_);
      break;
    }
  }
  return r;
}

namespace {
std::string summary_json(const TimingSummary& s) {
  return fmt::format("{{\"count\": {}, \"min\": {}, \"mean\": {}, \"p99\": {}, \"max\": {}}}",
                     s.count, s.min, s.mean, s.p99, s.max);
}
}  // namespace

std::string to_json(const TimingStatistics& s) {
  std::string w = "[";
  for (std::size_t i = 0; i < s.warnings.size(); ++i) {
    std::string esc;
    for (char c : s.warnings[i]) {
      if (c == '"' || c == '\\') esc += '\\';
      esc += c;
    }
    w += fmt::format("{}\"{}\"", i ? ", " : "", esc);
  }
  w += "]";
  return fmt::format(
      "{{\n  \"unit\": \"s\",\n  \"period_nominal\": {},\n  \"periods\": {},\n  \"overruns\": {},\n"
      "  \"period\": {},\n  \"jitter\": {},\n  \"latency\": {},\n  \"compute\": {},\n"
      "  \"warnings\": {}\n}}\n",
      s.period_nominal, s.periods, s.overruns, summary_json(s.period), summary_json(s.jitter),
      summary_json(s.latency), summary_json(s.compute), w);
}

std::string timing_table(const TimingStatistics& s) {
  std::string t = fmt::format("| {:<24} | {:>9} | {:>9} | {:>9} | {:>9} |\n", "[us]", "min", "mean",
                              "p99", "max");
  t += "|--------------------------|----------:|----------:|----------:|----------:|\n";
  auto line = [&](const char* name, const TimingSummary& x) {
    t += fmt::format("| {:<24} | {:>9.1f} | {:>9.1f} | {:>9.1f} | {:>9.1f} |\n", name, x.min * 1e6,
                     x.mean * 1e6, x.p99 * 1e6, x.max * 1e6);
  };
  line("period", s.period);
  line("jitter |period - T|", s.jitter);
  line("wake-up latency", s.latency);
  line("compute", s.compute);
  t += fmt::format("\n{} periods of {:g} ms, {} overruns\n", s.periods, s.period_nominal * 1e3,
                   s.overruns);
  return t;
}

// --- the loop ---------------------------------------------------------------------------------

TimingStatistics run_periodic(const RealtimeOptions& o, long periods,
                              const std::function<bool(long)>& body, const std::atomic<bool>* stop,
                              const std::atomic<bool>* wake) {
  if (!(o.period > 0.0)) throw std::invalid_argument("realtime.period: must be > 0");
  TimingStatistics st;
  st.period_nominal = o.period;
  TimingAccumulator period, jitter, latency, compute;
  const auto T = static_cast<std::int64_t>(std::llround(o.period * 1e9));
  std::int64_t next = now_ns() + T;  // first period one period from now
  std::int64_t prev_wake = 0;
  for (long k = 0; k < periods; ++k) {
    if (stop && stop->load(std::memory_order_relaxed)) break;
    sleep_until_ns(next, wake);
    const std::int64_t wake = now_ns();
    latency.add(static_cast<double>(wake - next) * 1e-9);
    if (k > 0) {
      const double p = static_cast<double>(wake - prev_wake) * 1e-9;
      period.add(p);
      jitter.add(std::abs(p - o.period));
    }
    prev_wake = wake;
    const bool go_on = body(k);
    const std::int64_t done = now_ns();
    compute.add(static_cast<double>(done - wake) * 1e-9);
    ++st.periods;
    next += T;
    if (done > next) {
      ++st.overruns;
      if (done > next + T) next = done + T;  // too far behind: re-anchor, no catch-up burst
    }
    if (!go_on) break;
  }
  st.period = period.summary();
  st.jitter = jitter.summary();
  st.latency = latency.summary();
  st.compute = compute.summary();
  return st;
}

// --- log ring ---------------------------------------------------------------------------------

LogRing::LogRing(std::size_t capacity, std::size_t width)
    : capacity_(capacity + 1), width_(width), data_((capacity + 1) * width, 0.0) {
  if (capacity == 0 || width == 0) throw std::invalid_argument("LogRing: capacity and width > 0");
}

bool LogRing::push(const double* row) {
  const std::size_t h = head_.load(std::memory_order_relaxed);
  const std::size_t next = h + 1 == capacity_ ? 0 : h + 1;
  if (next == tail_.load(std::memory_order_acquire)) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  std::copy(row, row + width_, data_.data() + h * width_);
  head_.store(next, std::memory_order_release);
  return true;
}

bool LogRing::pop(double* row) {
  const std::size_t t = tail_.load(std::memory_order_relaxed);
  if (t == head_.load(std::memory_order_acquire)) return false;
  std::copy(data_.data() + t * width_, data_.data() + (t + 1) * width_, row);
  tail_.store(t + 1 == capacity_ ? 0 : t + 1, std::memory_order_release);
  return true;
}

LogWriterThread::LogWriterThread(LogRing& ring, LogSink& sink,
                                 const std::vector<std::string>& columns)
    : ring_(ring), sink_(sink) {
  sink_.begin(columns);
  thread_ = std::thread([this] { loop(); });
}

LogWriterThread::~LogWriterThread() {
  try {
    finish();
  } catch (...) {
  }
}

void LogWriterThread::loop() {
  std::vector<double> row(ring_.width());
  const auto every = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(kLogFlushInterval));
  auto next_flush = std::chrono::steady_clock::now() + every;
  bool unflushed = false;  // rows written since the last flush
  for (;;) {
    bool any = false;
    while (ring_.pop(row.data())) {
      sink_.row(row.data(), row.size());
      any = unflushed = true;
    }
    if (unflushed && std::chrono::steady_clock::now() >= next_flush) {
      sink_.flush();  // this thread's, never the loop's: the period does no I/O
      unflushed = false;
      next_flush = std::chrono::steady_clock::now() + every;
    }
    if (!any) {
      if (done_.load(std::memory_order_acquire)) {
        while (ring_.pop(row.data())) sink_.row(row.data(), row.size());
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
}

void LogWriterThread::finish() {
  if (finished_) return;
  finished_ = true;
  done_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  sink_.end();
}

}  // namespace cadapt
