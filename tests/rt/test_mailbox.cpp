#include "carenav/rt/mailbox.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace carenav::rt {
namespace {

TEST(Mailbox, NothingFetchedBeforeTheFirstPublish) {
  Mailbox<int> box(42);
  EXPECT_FALSE(box.fetch());
  EXPECT_EQ(box.read(), 42);  // the prototype
  EXPECT_EQ(box.version(), 0u);
}

TEST(Mailbox, LatestValueWins) {
  Mailbox<int> box;
  box.write(1);
  box.write(2);
  box.write(3);
  ASSERT_TRUE(box.fetch());
  EXPECT_EQ(box.read(), 3);
  EXPECT_EQ(box.version(), 3u);
  EXPECT_FALSE(box.fetch());  // nothing newer
  EXPECT_EQ(box.read(), 3);   // the fetched value stays readable
  box.write(4);
  ASSERT_TRUE(box.fetch());
  EXPECT_EQ(box.read(), 4);
  EXPECT_EQ(box.version(), 4u);
}

TEST(Mailbox, AlternatingWritesAndFetchesSeeEveryValue) {
  Mailbox<int> box;
  for (int i = 1; i <= 100; ++i) {
    box.write(i);
    ASSERT_TRUE(box.fetch());
    EXPECT_EQ(box.read(), i);
    EXPECT_EQ(box.version(), static_cast<std::uint64_t>(i));
  }
}

TEST(Mailbox, WriteBufferInPlaceKeepsThePrototypeCapacity) {
  Mailbox<std::vector<double>> box(std::vector<double>(1000, 0.0));
  for (int i = 1; i <= 10; ++i) {
    std::vector<double>& w = box.write_buffer();
    ASSERT_EQ(w.size(), 1000u);
    const double* before = w.data();
    w[0] = i;
    w[999] = -i;
    box.publish();
    EXPECT_EQ(before, w.data());  // nothing reallocated
    ASSERT_TRUE(box.fetch());
    EXPECT_EQ(box.read()[0], i);
    EXPECT_EQ(box.read()[999], -i);
  }
}

TEST(Mailbox, ForEachSlotPreparesEverySlot) {
  // A vector prototype's reserved capacity is lost in the slots' copies; for_each_slot
  // restores it, so filling any slot up to that capacity keeps its storage.
  std::vector<int> proto;
  proto.reserve(16);
  Mailbox<std::vector<int>> box(proto);
  box.for_each_slot([](std::vector<int>& v) { v.reserve(16); });
  for (int round = 0; round < 6; ++round) {
    std::vector<int>& w = box.write_buffer();
    ASSERT_GE(w.capacity(), 16u) << "round " << round;
    const int* data = w.data();
    w.assign(16, round);
    EXPECT_EQ(w.data(), data) << "round " << round;
    box.publish();
    ASSERT_TRUE(box.fetch());
    EXPECT_EQ(box.read().size(), 16u);
    EXPECT_EQ(box.read()[0], round);
  }
}

}  // namespace
}  // namespace carenav::rt
