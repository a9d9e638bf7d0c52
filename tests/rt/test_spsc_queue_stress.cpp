#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <thread>

#include "carenav/rt/spsc_queue.hpp"

#if defined(__SANITIZE_THREAD__)
#define CARENAV_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define CARENAV_TSAN 1
#endif
#endif

namespace carenav::rt {
namespace {

#ifdef CARENAV_TSAN
constexpr double kBudgetSeconds = 60.0;  // TSan is 5-15x slower
#else
constexpr double kBudgetSeconds = 2.0;
#endif

struct Sample {
  std::uint64_t seq = 0;
  std::uint64_t check = 0;  // ~seq: a torn slot would break the pair
};

// Producer and consumer race through a small ring: every sample the consumer
// gets is whole, in order, and none is lost without being counted.
template <std::size_t N, class ProducerPause, class ConsumerPause>
void run_stress(ProducerPause producer_pause, ConsumerPause pause) {
  constexpr std::uint64_t kCount = 1'000'000;
  SpscQueue<Sample, N> q;
  std::atomic<bool> producer_done{false};
  std::uint64_t popped = 0;
  bool ordered = true;
  bool whole = true;

  const auto t0 = std::chrono::steady_clock::now();
  std::thread consumer([&] {
    std::uint64_t last = 0;
    bool first = true;
    Sample s;
    for (;;) {
      if (q.pop(s)) {
        ordered = ordered && (first || s.seq > last);
        whole = whole && s.check == ~s.seq;
        first = false;
        last = s.seq;
        ++popped;
        pause(popped);
      } else if (producer_done.load(std::memory_order_acquire)) {
        if (!q.pop(s)) break;  // drain whatever the last pushes left
        ordered = ordered && (first || s.seq > last);
        whole = whole && s.check == ~s.seq;
        first = false;
        last = s.seq;
        ++popped;
      } else {
        std::this_thread::yield();
      }
    }
  });
  for (std::uint64_t i = 1; i <= kCount; ++i) {
    (void)q.push(Sample{i, ~i});
    producer_pause(i);
  }
  producer_done.store(true, std::memory_order_release);
  consumer.join();
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  EXPECT_TRUE(ordered);
  EXPECT_TRUE(whole);
  EXPECT_EQ(q.pushed(), kCount);
  EXPECT_EQ(q.pushed(), popped + q.drops());
  EXPECT_GT(popped, 0u);
  EXPECT_LT(elapsed, kBudgetSeconds);
  std::printf("[ stress   ] N=%zu popped %llu dropped %llu in %.3f s\n", N,
              static_cast<unsigned long long>(popped), static_cast<unsigned long long>(q.drops()), elapsed);
}

// A short spin that the optimiser cannot remove.
void spin(int n) {
  volatile int sink = 0;
  for (int k = 0; k < n; ++k) sink = sink + k;
}

TEST(SpscQueueStress, PacedProducer) {
  run_stress<64>([](std::uint64_t) { spin(40); }, [](std::uint64_t) {});
}

TEST(SpscQueueStress, UnpacedProducerDropsTheOldest) {
  run_stress<1024>([](std::uint64_t) {}, [](std::uint64_t) {});
}

TEST(SpscQueueStress, TinyRingSlowConsumerContendsForTheOldestSlot) {
  run_stress<2>([](std::uint64_t) {},
                [](std::uint64_t n) {
                  if (n % 64 == 0) std::this_thread::yield();
                });
}

}  // namespace
}  // namespace carenav::rt
