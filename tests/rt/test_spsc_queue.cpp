#include "carenav/rt/spsc_queue.hpp"

#include <gtest/gtest.h>

#include <set>
#include <vector>

#include "carenav/core/samples.hpp"

namespace carenav::rt {
namespace {

TEST(SpscQueue, FifoOrderAndCounters) {
  SpscQueue<int, 8> q;
  static_assert(SpscQueue<int, 8>::capacity() == 8);
  int out = -1;
  EXPECT_FALSE(q.pop(out));
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(q.push(i));
  EXPECT_EQ(q.size_approx(), 5u);
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(q.pop(out));
    EXPECT_EQ(out, i);
  }
  EXPECT_FALSE(q.pop(out));
  EXPECT_EQ(q.pushed(), 5u);
  EXPECT_EQ(q.drops(), 0u);
  EXPECT_EQ(q.size_approx(), 0u);
}

TEST(SpscQueue, WrapsAroundManyTimes) {
  SpscQueue<int, 4> q;
  int out = 0;
  for (int i = 0; i < 1000; ++i) {
    ASSERT_TRUE(q.push(i));
    ASSERT_TRUE(q.push(-i));
    ASSERT_TRUE(q.pop(out));
    EXPECT_EQ(out, i);
    ASSERT_TRUE(q.pop(out));
    EXPECT_EQ(out, -i);
  }
  EXPECT_EQ(q.drops(), 0u);
}

TEST(SpscQueue, FullQueueDropsTheOldest) {
  SpscQueue<int, 4> q;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(q.push(i));
  EXPECT_FALSE(q.push(4));  // drops 0
  EXPECT_FALSE(q.push(5));  // drops 1
  EXPECT_EQ(q.drops(), 2u);
  EXPECT_EQ(q.pushed(), 6u);
  EXPECT_EQ(q.size_approx(), 4u);
  int out = 0;
  for (int expect = 2; expect <= 5; ++expect) {
    ASSERT_TRUE(q.pop(out));
    EXPECT_EQ(out, expect);
  }
  EXPECT_FALSE(q.pop(out));
  // After draining, the queue behaves normally again.
  EXPECT_TRUE(q.push(6));
  ASSERT_TRUE(q.pop(out));
  EXPECT_EQ(out, 6);
  EXPECT_EQ(q.pushed(), 7u);
  EXPECT_EQ(q.drops(), 2u);
}

TEST(SpscQueue, LongOverflowKeepsTheNewestCapacitySamples) {
  SpscQueue<int, 8> q;
  for (int i = 0; i < 1000; ++i) (void)q.push(i);
  EXPECT_EQ(q.drops(), 992u);
  int out = 0;
  for (int expect = 992; expect < 1000; ++expect) {
    ASSERT_TRUE(q.pop(out));
    EXPECT_EQ(out, expect);
  }
}

TEST(SpscQueue, SlotBeingReadMakesTheProducerDropTheNewSample) {
  // The same thread plays both roles: while pop_with holds the oldest slot, a
  // push into a full ring finds that slot busy and must drop the new sample.
  SpscQueue<int, 4> q;
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(q.push(i));
  bool pushed_inside = true;
  int seen = -1;
  ASSERT_TRUE(q.pop_with([&](const int& v) {
    pushed_inside = q.push(100);  // needs slot of item 0, which we are reading
    seen = v;                     // not overwritten under our feet
  }));
  EXPECT_FALSE(pushed_inside);
  EXPECT_EQ(seen, 0);
  EXPECT_EQ(q.drops(), 1u);
  EXPECT_EQ(q.pushed(), 5u);
  EXPECT_TRUE(q.push(4));  // the slot is free again
  int out = 0;
  for (int expect = 1; expect <= 4; ++expect) {
    ASSERT_TRUE(q.pop(out));
    EXPECT_EQ(out, expect);
  }
  EXPECT_FALSE(q.pop(out));
}

TEST(SpscQueue, SizedPrototypeIsNeverReallocated) {
  LaserScan proto;
  proto.ranges.assign(1081, 0.0f);
  SpscQueue<LaserScan, 4> q(proto);

  LaserScan in = proto;
  LaserScan out = proto;
  const float* out_data = out.ranges.data();

  // Record which buffers the slots own, then cycle many samples (with drops) and
  // check that the same buffers keep being used.
  std::set<const float*> slot_buffers;
  for (int i = 0; i < 4; ++i) {
    in.seq = static_cast<std::uint64_t>(i);
    ASSERT_TRUE(q.push(in));
  }
  for (int i = 0; i < 4; ++i)
    ASSERT_TRUE(q.pop_with([&](const LaserScan& s) { slot_buffers.insert(s.ranges.data()); }));
  ASSERT_EQ(slot_buffers.size(), 4u);

  for (std::uint64_t i = 0; i < 50; ++i) {
    in.seq = i;
    in.ranges[i % 1081] = static_cast<float>(i);
    (void)q.push(in);
    if (i % 3 == 0) {
      ASSERT_TRUE(q.pop(out));
      EXPECT_EQ(out.ranges.data(), out_data);
      EXPECT_EQ(out.ranges.size(), 1081u);
      EXPECT_EQ(out.ranges[out.seq % 1081], static_cast<float>(out.seq));
    }
  }
  while (q.pop_with([&](const LaserScan& s) { EXPECT_EQ(slot_buffers.count(s.ranges.data()), 1u); })) {
  }
}

TEST(SpscQueue, PopWithSeesTheSampleInPlace) {
  SpscQueue<std::vector<int>, 2> q(std::vector<int>(3, 0));
  ASSERT_TRUE(q.push({1, 2, 3}));
  int sum = 0;
  EXPECT_TRUE(q.pop_with([&](const std::vector<int>& v) {
    for (const int x : v) sum += x;
  }));
  EXPECT_EQ(sum, 6);
  EXPECT_FALSE(q.pop_with([](const std::vector<int>&) { FAIL() << "called on empty queue"; }));
}

}  // namespace
}  // namespace carenav::rt
