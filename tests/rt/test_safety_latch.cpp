#include "carenav/rt/safety_latch.hpp"

#include <gtest/gtest.h>

#include <string>
#include <thread>
#include <vector>

namespace carenav::rt {
namespace {

TEST(SafetyLatch, StartsClear) {
  SafetyLatch l;
  EXPECT_FALSE(l.latched());
  EXPECT_EQ(l.reason(), SafeReason::kNone);
  EXPECT_EQ(l.detail(), "");
}

TEST(SafetyLatch, FirstCauseWinsLaterAttemptsAreCounted) {
  SafetyLatch l;
  EXPECT_TRUE(l.latch(SafeReason::kDriveLost, "left drive (node 1): no heartbeat for 310 ms", 5'000));
  EXPECT_FALSE(l.latch(SafeReason::kPlannerOverruns, "overruns", 6'000));
  EXPECT_TRUE(l.latched());
  EXPECT_EQ(l.reason(), SafeReason::kDriveLost);
  EXPECT_EQ(l.time(), 5'000);
  EXPECT_EQ(l.detail(), "left drive (node 1): no heartbeat for 310 ms");
  EXPECT_EQ(l.later_attempts(), 1u);
  EXPECT_STREQ(to_string(l.reason()), "drive_lost");
}

TEST(SafetyLatch, LongDetailIsTruncatedNotOverrun) {
  SafetyLatch l;
  const std::string detail(1000, 'x');
  ASSERT_TRUE(l.latch(SafeReason::kDriveFault, detail.c_str(), 1));
  EXPECT_EQ(l.detail().size(), 159u);
  SafetyLatch n;
  ASSERT_TRUE(n.latch(SafeReason::kBusOff, nullptr, 1));
  EXPECT_EQ(n.detail(), "");
}

TEST(SafetyLatch, ExactlyOneOfManyThreadsWins) {
  for (int round = 0; round < 50; ++round) {
    SafetyLatch l;
    std::vector<std::thread> threads;
    std::vector<int> won(4, 0);
    for (int i = 0; i < 4; ++i) {
      threads.emplace_back([&, i] { won[static_cast<std::size_t>(i)] = l.latch(SafeReason::kDeviceStale, "t", i) ? 1 : 0; });
    }
    for (auto& t : threads) t.join();
    EXPECT_EQ(won[0] + won[1] + won[2] + won[3], 1);
    EXPECT_EQ(l.later_attempts(), 3u);
    EXPECT_EQ(l.detail(), "t");
  }
}

}  // namespace
}  // namespace carenav::rt
