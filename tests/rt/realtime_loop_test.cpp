// The real-time loop (realtime.hpp): statistics, the SPSC log ring and its writer thread, and a
// short periodic run at 1 kHz.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

#include "cadapt/config/factory.hpp"
#include "cadapt/io/csv_log.hpp"
#include "cadapt/io/metrics_json.hpp"
#include "cadapt/rt/realtime.hpp"

namespace cadapt {
namespace {

TEST(TimingAccumulator, MinMeanP99Max) {
  TimingAccumulator a;
  for (int i = 1; i <= 1000; ++i) a.add(i * 1e-6);  // 1 … 1000 µs
  const TimingSummary s = a.summary();
  EXPECT_EQ(s.count, 1000);
  EXPECT_DOUBLE_EQ(s.min, 1e-6);
  EXPECT_DOUBLE_EQ(s.max, 1e-3);
  EXPECT_NEAR(s.mean, 500.5e-6, 1e-12);
  EXPECT_NEAR(s.p99, 990e-6, 1.01e-6);  // 1 µs bins
  EXPECT_EQ(TimingAccumulator().summary().count, 0);
}

TEST(LogRing, FifoAndDropsWhenFull) {
  LogRing r(3, 2);
  const double a[2] = {1, 2}, b[2] = {3, 4};
  double out[2];
  EXPECT_FALSE(r.pop(out));
  EXPECT_TRUE(r.push(a));
  EXPECT_TRUE(r.push(b));
  EXPECT_TRUE(r.push(a));
  EXPECT_FALSE(r.push(b));  // full
  EXPECT_EQ(r.dropped(), 1);
  ASSERT_TRUE(r.pop(out));
  EXPECT_EQ(out[0], 1);
  ASSERT_TRUE(r.pop(out));
  EXPECT_EQ(out[1], 4);
}

TEST(LogWriterThread, EveryRowReachesTheSinkInOrder) {
  LogRing ring(64, 1);
  MemoryLog log;
  {
    LogWriterThread w(ring, log, {"k"});
    for (int k = 0; k < 5000; ++k) {
      const double v = k;
      while (!ring.push(&v)) std::this_thread::yield();  // the writer keeps up
    }
    w.finish();
  }
  ASSERT_EQ(log.rows().size(), 5000u);
  for (int k = 0; k < 5000; ++k) ASSERT_EQ(log.rows()[static_cast<std::size_t>(k)][0], k);
}

TEST(RunPeriodic, OneKilohertzForHalfASecond) {
  RealtimeOptions o;
  o.period = 1e-3;
  long calls = 0;
  const TimingStatistics s = run_periodic(o, 500, [&](long k) {
    EXPECT_EQ(k, calls);
    ++calls;
    return true;
  });
  EXPECT_EQ(calls, 500);
  EXPECT_EQ(s.periods, 500);
  EXPECT_EQ(s.period.count, 499);
  // Absolute-time sleeps never wake early: every wake-up is at or after its scheduled time, so
  // the mean period is at least the nominal one (less the first wake-up's latency spread over
  // the run); without overruns the schedule does not drift and the mean is the nominal period.
  EXPECT_GE(s.latency.min, 0.0);
  EXPECT_GE(s.period.mean, 0.99e-3);
  if (s.overruns == 0) {
    EXPECT_NEAR(s.period.mean, 1e-3, 0.05e-3);
  }
  EXPECT_GE(s.period.max, s.period.p99);
  EXPECT_GE(s.compute.min, 0.0);
  EXPECT_NE(to_json(s).find("\"overruns\""), std::string::npos);
  EXPECT_NE(timing_table(s).find("compute"), std::string::npos);
}

TEST(RunPeriodic, StopsWhenTheBodySaysSoOrOnTheFlag) {
  RealtimeOptions o;
  o.period = 2e-4;
  EXPECT_EQ(run_periodic(o, 1000, [](long k) { return k < 9; }).periods, 10);
  std::atomic<bool> stop{true};
  EXPECT_EQ(run_periodic(
                o, 1000, [](long) { return true; }, &stop)
                .periods,
            0);
}

// A stop request cuts the sleep short whatever the period: with a period of an hour the two
// bodies run as soon as the flag is set (the guard below is against a hang, not a timing check:
// without the wake-up the loop would sleep for two hours).
TEST(RunPeriodic, AWakeRequestCutsEvenAnHourLongSleepShort) {
  RealtimeOptions o;
  o.period = 3600.0;
  std::atomic<bool> wake{false};
  std::thread requester([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    wake = true;
  });
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<long> ran;
  const TimingStatistics s = run_periodic(
      o, 2,
      [&](long k) {
        ran.push_back(k);
        return true;
      },
      nullptr, &wake);
  requester.join();
  EXPECT_EQ(ran, (std::vector<long>{0, 1}));  // both bodies ran: they see the flag themselves
  EXPECT_EQ(s.periods, 2);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::minutes(10));
}

// A sink that counts the rows it has been asked to flush.
class FlushCountingSink final : public LogSink {
 public:
  void begin(const std::vector<std::string>&) override {}
  void row(const double*, std::size_t) override { rows.fetch_add(1); }
  void flush() override { flushed.store(rows.load()); }
  std::atomic<long> rows{0}, flushed{0};
};

// While the loop goes on (no finish()), the writer thread hands what it wrote to the system within
// about kLogFlushInterval, so that a run killed outright keeps its log. (Without the periodic
// flush nothing is flushed before finish(): the wait below would end without it.)
TEST(LogWriterThread, FlushesTheRowsWrittenWhileTheRunGoesOn) {
  LogRing ring(64, 1);
  FlushCountingSink sink;
  LogWriterThread w(ring, sink, {"k"});
  for (int k = 0; k < 10; ++k) {
    const double v = k;
    ASSERT_TRUE(ring.push(&v));
  }
  for (int i = 0; i < 6000 && sink.flushed.load() < 10; ++i) {  // up to a minute: a hang guard
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(sink.flushed.load(), 10);
  w.finish();
}

TEST(RealtimeSettings, EachSettingAppliesOrWarnsOnce) {
  RealtimeOptions o;
  o.priority = 10;
  o.cpu = 0;
  const auto w = apply_realtime_settings(o);
  EXPECT_LE(w.size(), 2u);  // at most one per setting asked for
  for (const auto& m : w) {
    EXPECT_TRUE(m.rfind("realtime.priority", 0) == 0 || m.rfind("realtime.cpu", 0) == 0) << m;
  }
  // Back to the default scheduler for the rest of the tests.
  sched_param sp{};
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
}

}  // namespace
}  // namespace cadapt
