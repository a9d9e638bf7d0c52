// Each person's velocity a second ago, by id (velocity_history.hpp).
#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <vector>

#include "carenav/planning/prediction/velocity_history.hpp"

namespace carenav::planning {
namespace {

constexpr TimeNs kTick = 100 * kNsPerMillisecond;  // the 10 Hz people rate

PersonEstimate person(std::uint32_t id, double x, double vx) {
  PersonEstimate p;
  p.id = id;
  p.p_map = {x, 0.0};
  p.v_map = {vx, 0.0};
  p.cov = Eigen::Matrix4d::Identity() * 0.02;
  return p;
}

TEST(VelocityHistory, FindsTheEstimateALagAgo) {
  VelocityHistory h(1.0, 4, 2.0);
  // Person 7 speeds up 0.1 m/s per tick; at 2 s, a second ago it walked 1.0 m/s.
  for (int i = 0; i <= 20; ++i) {
    const std::vector<PersonEstimate> ppl{person(7, 0.01 * i * i, 0.1 * i), person(9, 5.0, 0.0)};
    h.record(i * kTick, ppl);
  }
  const PastVelocity p = h.lookup(7, 20 * kTick);
  ASSERT_TRUE(p.valid);
  EXPECT_NEAR(p.age_s, 1.0, 1e-9);
  EXPECT_NEAR(p.v.x(), 1.0, 1e-12);
  EXPECT_NEAR(p.cov(0, 0), 0.02, 1e-15);
  EXPECT_FALSE(h.lookup(8, 20 * kTick).valid) << "never seen";
  EXPECT_TRUE(h.lookup(9, 20 * kTick).valid);
}

TEST(VelocityHistory, AYoungTrackHasNoHistoryYet) {
  VelocityHistory h(1.0, 4, 2.0);
  for (int i = 0; i <= 4; ++i) h.record(i * kTick, std::vector<PersonEstimate>{person(1, 0.1 * i, 1.0)});
  EXPECT_FALSE(h.lookup(1, 4 * kTick).valid) << "0.4 s old: less than half the lag";
  h.record(5 * kTick, std::vector<PersonEstimate>{person(1, 0.5, 1.0)});
  const PastVelocity p = h.lookup(1, 5 * kTick);
  ASSERT_TRUE(p.valid);
  EXPECT_NEAR(p.age_s, 0.5, 1e-9) << "the oldest there is, half the lag";
}

TEST(VelocityHistory, ARepeatedStampIsRecordedOnce) {
  VelocityHistory h(0.3, 4, 2.0);
  h.record(0, std::vector<PersonEstimate>{person(1, 0.0, 1.0)});
  h.record(3 * kTick, std::vector<PersonEstimate>{person(1, 0.3, 1.0)});
  h.record(3 * kTick, std::vector<PersonEstimate>{person(1, 0.3, 5.0)});  // the same snapshot again
  h.record(2 * kTick, std::vector<PersonEstimate>{person(1, 0.3, 5.0)});  // older
  h.record(6 * kTick, std::vector<PersonEstimate>{person(1, 0.6, 1.0)});
  const PastVelocity p = h.lookup(1, 6 * kTick);
  ASSERT_TRUE(p.valid);
  EXPECT_NEAR(p.age_s, 0.3, 1e-9);
  EXPECT_DOUBLE_EQ(p.v.x(), 1.0);
}

TEST(VelocityHistory, AJumpStartsAFreshHistory) {
  // A label the tracker gave to someone else, 6 m away a tick later.
  VelocityHistory h(0.5, 4, 2.0);
  for (int i = 0; i <= 10; ++i) h.record(i * kTick, std::vector<PersonEstimate>{person(3, 0.1 * i, 1.0)});
  ASSERT_TRUE(h.lookup(3, 10 * kTick).valid);
  h.record(11 * kTick, std::vector<PersonEstimate>{person(3, 7.0, -1.0)});
  EXPECT_EQ(h.jumps(), 1u);
  EXPECT_FALSE(h.lookup(3, 11 * kTick).valid);
}

TEST(VelocityHistory, SomeoneGoneTooLongStartsAgain) {
  VelocityHistory h(0.5, 4, 2.0);
  for (int i = 0; i <= 10; ++i) h.record(i * kTick, std::vector<PersonEstimate>{person(3, 0.0, 0.5)});
  for (int i = 11; i <= 30; ++i) h.record(i * kTick, std::vector<PersonEstimate>{});  // out of sight for 2 s
  h.record(31 * kTick, std::vector<PersonEstimate>{person(3, 0.2, 0.5)});
  EXPECT_FALSE(h.lookup(3, 31 * kTick).valid) << "the estimate of 2.1 s ago is not a second's history";
  EXPECT_EQ(h.jumps(), 0u);
}

TEST(VelocityHistory, MorePeopleThanSlotsReuseTheOldest) {
  VelocityHistory h(1.0, 2, 2.0);  // 4 slots
  for (std::uint32_t id = 0; id < 6; ++id) {
    h.record(static_cast<TimeNs>(id) * kTick, std::vector<PersonEstimate>{person(id, 0.0, 0.0)});
  }
  EXPECT_EQ(h.reused_slots(), 2u);
  EXPECT_FALSE(h.lookup(0, 6 * kTick).valid) << "the oldest gave its slot";
  EXPECT_TRUE(h.lookup(2, 18 * kTick).valid);
  // Past max_people in one snapshot, and non-finite estimates, are counted, not stored.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  h.record(20 * kTick, std::vector<PersonEstimate>{person(10, nan, 0.0), person(11, 0.0, nan), person(12, 0.0, 0.0),
                                                   person(13, 0.0, 0.0), person(14, 0.0, 0.0)});
  EXPECT_EQ(h.not_stored(), 3u);
}

TEST(VelocityHistory, RejectsABadLag) {
  EXPECT_THROW(VelocityHistory(0.0, 4, 2.0), std::invalid_argument);
  EXPECT_THROW(VelocityHistory(std::numeric_limits<double>::quiet_NaN(), 4, 2.0), std::invalid_argument);
  EXPECT_THROW(VelocityHistory(1.0, 4, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace carenav::planning
