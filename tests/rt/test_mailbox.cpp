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

}  // namespace
}  // namespace carenav::rt
