#include "carenav/hal/sim/walker.hpp"

#include <gtest/gtest.h>

#include "test_helpers.hpp"

namespace carenav::hal::sim {
namespace {

WalkerConfig l_route() {
  WalkerConfig c;
  c.waypoints = {{0.0, 0.0}, {6.0, 0.0}, {6.0, 3.0}};
  c.speed = 1.5;
  c.start_delay_s = 2.0;
  c.pause_s = {1.0};
  return c;
}

void expect_at(Walker& w, double t, Eigen::Vector2d p, Eigen::Vector2d v) {
  const MotionSample m = w.at(t);
  EXPECT_NEAR((m.p - p).norm(), 0.0, 1e-12) << "t=" << t << " p=" << m.p.transpose();
  EXPECT_NEAR((m.v - v).norm(), 0.0, 1e-12) << "t=" << t << " v=" << m.v.transpose();
  EXPECT_TRUE(m.active);
}

TEST(Walker, StartDelayArrivalAndPause) {
  Walker w(l_route());
  EXPECT_DOUBLE_EQ(w.first_arrival_s(1), 6.0);  // 2 s delay + 6 m / 1.5 m/s
  EXPECT_DOUBLE_EQ(w.first_arrival_s(2), 9.0);  // + 1 s pause + 3 m / 1.5 m/s
  expect_at(w, 0.0, {0, 0}, {0, 0});
  expect_at(w, 1.999, {0, 0}, {0, 0});       // still standing: the sudden start comes at 2 s
  expect_at(w, 2.5, {0.75, 0}, {1.5, 0});
  expect_at(w, 6.0, {6, 0}, {0, 0});         // arrived, pausing
  expect_at(w, 6.9, {6, 0}, {0, 0});
  expect_at(w, 8.0, {6, 1.5}, {0, 1.5});
  expect_at(w, 9.5, {6, 3}, {0, 0});         // last waypoint: stands for good
  expect_at(w, 1e4, {6, 3}, {0, 0});
  EXPECT_NEAR(w.at(1e4).distance, 9.0, 1e-12);
  EXPECT_NEAR(w.at(1e4).heading.y(), 1.0, 1e-12);  // keeps facing its last direction
}

TEST(Walker, HeadingWhileWaitingPointsAtTheFirstLeg) {
  Walker w(l_route());
  EXPECT_NEAR(w.at(0.5).heading.x(), 1.0, 1e-12);
}

TEST(Walker, PerWaypointPausesAndLoop) {
  WalkerConfig c;
  c.waypoints = {{0.0, 0.0}, {2.0, 0.0}, {2.0, 2.0}, {0.0, 2.0}};
  c.speed = 1.0;
  c.pause_s = {3.0, 0.0, 1.0, 0.0};
  c.loop = true;
  Walker w(c);
  // Lap: 2 + 0 + 2 + 1 + 2 + 0 + 2 + 3 (pause at the first waypoint on return) = 12 s.
  expect_at(w, 1.0, {1, 0}, {1, 0});
  expect_at(w, 4.5, {2, 2}, {0, 0});    // paused 1 s at waypoint 2 (arrived at 4)
  expect_at(w, 5.5, {1.5, 2}, {-1, 0});
  expect_at(w, 8.0, {0, 1}, {0, -1});   // last leg back to the start
  expect_at(w, 9.5, {0, 0}, {0, 0});    // back at 9 s, pausing 3 s
  expect_at(w, 11.9, {0, 0}, {0, 0});
  expect_at(w, 13.0, {1, 0}, {1, 0});   // second lap
  EXPECT_NEAR(w.at(13.0).distance, 9.0, 1e-9);
  expect_at(w, 12.0 * 50 + 5.5, {1.5, 2}, {-1, 0});
}

TEST(Walker, ResultIndependentOfQueryOrder) {
  WalkerConfig c = l_route();
  c.loop = true;
  Walker forward(c), random_order(c);
  std::vector<MotionSample> ref;
  for (int i = 0; i < 400; ++i) ref.push_back(forward.at(0.1 * i));
  for (int i : {399, 0, 200, 17, 250, 251, 3, 398}) {
    const MotionSample m = random_order.at(0.1 * i);
    EXPECT_EQ(m.p, ref[static_cast<std::size_t>(i)].p) << i;
    EXPECT_EQ(m.v, ref[static_cast<std::size_t>(i)].v) << i;
  }
}

TEST(Walker, SingleWaypointStands) {
  WalkerConfig c;
  c.waypoints = {{3.0, 4.0}};
  Walker w(c);
  expect_at(w, 0.0, {3, 4}, {0, 0});
  expect_at(w, 50.0, {3, 4}, {0, 0});
}

TEST(Walker, OffsetShiftsEveryWaypoint) {
  WalkerConfig c = l_route();
  c.offset = {1.0, -2.0};
  Walker w(c);
  EXPECT_DOUBLE_EQ(w.first_arrival_s(2), 9.0);  // same timeline
  expect_at(w, 0.0, {1, -2}, {0, 0});
  expect_at(w, 2.5, {1.75, -2}, {1.5, 0});
  expect_at(w, 8.0, {7, -0.5}, {0, 1.5});
  expect_at(w, 1e4, {7, 1}, {0, 0});
  EXPECT_EQ(w.waypoints()[1], Eigen::Vector2d(7.0, -2.0));
  EXPECT_EQ(w.config().waypoints[1], Eigen::Vector2d(6.0, 0.0));  // the config keeps the unshifted path
  // A looping single-lap walker without delay is shifted too.
  WalkerConfig l;
  l.waypoints = {{0.0, 0.0}, {2.0, 0.0}};
  l.loop = true;
  l.offset = {0.0, 0.5};
  Walker lw(l);
  // 2 m out at 1.2 m/s takes 1.667 s; by 3 s it has walked 1.6 m back.
  EXPECT_NEAR((lw.at(3.0).p - Eigen::Vector2d(0.4, 0.5)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((lw.at(3.0).v - Eigen::Vector2d(-1.2, 0.0)).norm(), 0.0, 1e-12);
}

TEST(Walker, TriggerStartsTheTimelineWhenTheRobotComesNear) {
  WalkerConfig c = l_route();  // 2 s delay, 6 m at 1.5 m/s, 1 s pause, 3 m
  c.offset = {0.0, 1.0};       // first waypoint (0, 1)
  c.trigger_distance = 2.0;
  Walker w(c);
  EXPECT_FALSE(w.started());
  expect_at(w, 10.0, {0, 1}, {0, 0});       // without the trigger it would have arrived
  EXPECT_NEAR(w.at(10.0).heading.x(), 1.0, 1e-12);  // facing its first leg while waiting
  w.observe_robot({2.0, 1.01}, 10.0);       // 2.00002 m from (0, 1): not yet
  EXPECT_FALSE(w.started());
  w.observe_robot({1.2, 2.5}, 11.0);        // 1.92 m: fires
  EXPECT_TRUE(w.started());
  EXPECT_DOUBLE_EQ(w.start_time_s(), 11.0);
  w.observe_robot({50.0, 50.0}, 12.0);      // once fired it stays fired
  EXPECT_DOUBLE_EQ(w.start_time_s(), 11.0);
  expect_at(w, 12.9, {0, 1}, {0, 0});       // start_delay_s counts from the trigger
  expect_at(w, 13.5, {0.75, 1}, {1.5, 0});
  expect_at(w, 17.0, {6, 1}, {0, 0});       // first arrival 6 s after the trigger
  expect_at(w, 19.0, {6, 2.5}, {0, 1.5});
}

TEST(WalkerConfig, ValidationNamesFieldValueAndRule) {
  WalkerConfig c = l_route();
  c.pause_s = {1.0, 2.0};
  c.speed = -1.0;
  c.loop = true;
  c.waypoints.push_back({std::nan(""), 0.0});
  c.pause_s = {1.0, 2.0};
  c.offset = {0.0, std::nan("")};
  c.trigger_distance = -1.0;
  Validator v("walkers[0]");
  c.validate(v);
  test::expect_config_error([&] { throw_if_invalid(v, "sim.yaml"); },
                            {"sim.yaml: walkers[0].pause_s.size() = 2: must be 0, 1 or the number of waypoints (4)",
                             "walkers[0].speed = -1: must be in (0, 10) m/s", "walkers[0].waypoints[3]",
                             "must be finite", "walkers[0].offset", "walkers[0].trigger_distance = -1"});
  WalkerConfig empty;
  Validator v2;
  empty.validate(v2);
  EXPECT_FALSE(v2.ok());
}

}  // namespace
}  // namespace carenav::hal::sim
