#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "carenav/rt/histogram.hpp"
#include "carenav/rt/periodic_loop.hpp"

namespace carenav::rt {
namespace {

// The main thread prints statistics while the loop records: no data race, and
// what it reads is always plausible.
TEST(HistogramStress, ReadWhileRecording) {
  LatencyHistogram h;
  std::atomic<bool> done{false};
  bool sane = true;
  std::thread reader([&] {
    LatencyHistogram snapshot;
    while (!done.load(std::memory_order_acquire)) {
      const TimeNs p50 = h.percentile(0.5);
      const TimeNs mx = h.max();
      sane = sane && p50 >= 0 && p50 <= 1'100'000 && mx <= 1'000'000 && h.mean_ns() <= 1e6;
      snapshot.reset();
      snapshot.merge(h);
    }
  });
  for (int round = 0; round < 200; ++round)
    for (TimeNs v = 1'000; v <= 1'000'000; v += 997) h.record(v);
  done.store(true, std::memory_order_release);
  reader.join();
  EXPECT_TRUE(sane);
  EXPECT_EQ(h.count(), 200u * 1003u);
}

TEST(HistogramStress, LoopStatsReadWhileRunning) {
  VirtualClock clock(0);
  PeriodicLoop loop(clock, PeriodicLoopConfig{1'000'000, 1'000'000});
  loop.start(1'000'000);
  std::atomic<bool> done{false};
  std::uint64_t last_cycles = 0;
  bool monotone = true;
  std::thread reader([&] {
    while (!done.load(std::memory_order_acquire)) {
      const LoopStats s = loop.stats();
      monotone = monotone && s.cycles >= last_cycles && s.overruns <= s.cycles;
      last_cycles = s.cycles;
      (void)loop.wakeup_latency().percentile(0.99);
    }
  });
  for (int i = 0; i < 100'000; ++i) {
    clock.advance_to(loop.next_deadline() + 10'000);
    (void)loop.wait_next();
    clock.advance_to(clock.now() + (i % 10 == 0 ? 1'500'000 : 100'000));
    (void)loop.end_cycle();
  }
  done.store(true, std::memory_order_release);
  reader.join();
  EXPECT_TRUE(monotone);
  EXPECT_EQ(loop.stats().cycles, 100'000u);
  EXPECT_EQ(loop.stats().overruns, 10'000u);
}

}  // namespace
}  // namespace carenav::rt
