#include "carenav/rt/clock.hpp"

#include <gtest/gtest.h>
#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <thread>

namespace carenav::rt {
namespace {

TEST(VirtualClock, StartsWhereToldAndAdvancesOnlyForward) {
  VirtualClock clock(5'000);
  EXPECT_EQ(clock.now(), 5'000);
  clock.advance_to(7'500);
  EXPECT_EQ(clock.now(), 7'500);
  clock.advance_to(6'000);  // backwards: ignored
  EXPECT_EQ(clock.now(), 7'500);
  clock.advance_to(7'500);  // same time: fine
  EXPECT_EQ(clock.now(), 7'500);
}

TEST(VirtualClock, SleepUntilReturnsImmediatelyWithoutMovingTime) {
  VirtualClock clock(0);
  const auto t0 = std::chrono::steady_clock::now();
  clock.sleep_until(10 * kNsPerSecond);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(100));
  EXPECT_EQ(clock.now(), 0);
}

TEST(VirtualClock, ReadableFromAnotherThread) {
  VirtualClock clock(0);
  std::atomic<bool> done{false};
  TimeNs last_seen = 0;
  bool monotone = true;
  std::thread reader([&] {
    while (!done.load()) {
      const TimeNs t = clock.now();
      monotone = monotone && t >= last_seen;
      last_seen = t;
    }
  });
  for (TimeNs t = 1; t <= 100'000; ++t) clock.advance_to(t);
  done = true;
  reader.join();
  EXPECT_TRUE(monotone);
  EXPECT_LE(last_seen, 100'000);
}

TEST(MonotonicClock, NeverGoesBackwards) {
  MonotonicClock clock;
  TimeNs prev = clock.now();
  EXPECT_GT(prev, 0);
  for (int i = 0; i < 10'000; ++i) {
    const TimeNs t = clock.now();
    ASSERT_GE(t, prev);
    prev = t;
  }
}

TEST(MonotonicClock, SleepUntilReturnsNotBeforeTheDeadline) {
  MonotonicClock clock;
  for (int i = 0; i < 5; ++i) {
    const TimeNs deadline = clock.now() + 2 * kNsPerMillisecond;
    clock.sleep_until(deadline);
    EXPECT_GE(clock.now(), deadline);
  }
}

TEST(MonotonicClock, SleepUntilAPastDeadlineReturnsAtOnce) {
  MonotonicClock clock;
  const TimeNs t0 = clock.now();
  clock.sleep_until(t0 - kNsPerSecond);
  clock.sleep_until(0);
  clock.sleep_until(-5);
  EXPECT_LT(clock.now() - t0, 50 * kNsPerMillisecond);
}

extern "C" void count_signal(int) {}

TEST(MonotonicClock, SleepUntilResumesAfterASignal) {
  // A handler without SA_RESTART makes clock_nanosleep return EINTR; the clock
  // must sleep on to the same absolute deadline.
  struct sigaction sa {};
  struct sigaction old {};
  sa.sa_handler = count_signal;
  sigemptyset(&sa.sa_mask);
  ASSERT_EQ(sigaction(SIGUSR1, &sa, &old), 0);

  MonotonicClock clock;
  const TimeNs deadline = clock.now() + 60 * kNsPerMillisecond;
  std::atomic<TimeNs> woke{0};
  std::atomic<bool> sleeping{false};
  std::thread sleeper([&] {
    sleeping = true;
    clock.sleep_until(deadline);
    woke = clock.now();
  });
  while (!sleeping) std::this_thread::yield();
  for (int i = 0; i < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    pthread_kill(sleeper.native_handle(), SIGUSR1);
  }
  sleeper.join();
  sigaction(SIGUSR1, &old, nullptr);
  EXPECT_GE(woke.load(), deadline);
}

}  // namespace
}  // namespace carenav::rt
