// The suite's metric functions on hand-made trajectories with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "carenav/eval/metrics.hpp"
#include "../integration/scenario_util.hpp"

namespace carenav::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<double> times(std::size_t n, double dt) {
  std::vector<double> t(n);
  for (std::size_t k = 0; k < n; ++k) t[k] = static_cast<double>(k) * dt;
  return t;
}

TEST(Metrics, MinPersonDistanceIsEdgeToEdgeOverPresentPeople) {
  // Robot on the x axis from 0 to 4 m; a person standing at (2, 1.5), radius 0.25;
  // robot radius 0.3 → closest when the robot is at x = 2: 1.5 − 0.25 − 0.3 = 0.95.
  std::vector<Pose2> robot;
  for (int k = 0; k <= 40; ++k) robot.push_back({0.1 * k, 0.0, 0.0});
  std::vector<Eigen::Vector2d> p1(robot.size(), Eigen::Vector2d(2.0, 1.5));
  // A second, closer person who is only present while the robot is far from him.
  std::vector<Eigen::Vector2d> p2(robot.size(), Eigen::Vector2d(kNaN, kNaN));
  for (std::size_t k = 0; k < 5; ++k) p2[k] = {3.0, 0.5};  // robot at x ≤ 0.4: distance ≥ 2.6 − 0.55
  const std::vector<PersonTrack> people{{p1, 0.25}, {p2, 0.25}};
  EXPECT_NEAR(min_person_distance(robot, people, 0.3), 0.95, 1e-12);
  // Nobody present at all → no distance.
  const std::vector<Eigen::Vector2d> absent(robot.size(), Eigen::Vector2d(kNaN, kNaN));
  const std::vector<PersonTrack> none{{absent, 0.25}};
  EXPECT_EQ(min_person_distance(robot, none, 0.3), kNoPerson);
  EXPECT_EQ(min_person_distance(robot, {}, 0.3), kNoPerson);
}

TEST(Metrics, IntrusionSharesCountTheTimeSomeoneIsInside) {
  // 11 samples at 1 s (10 s). Person at lateral offset d_k from the robot's centre;
  // edge distance = d − 0.55. Inside 0.45 m: d < 1.0; inside 1.2 m: d < 1.75.
  const auto t = times(11, 1.0);
  std::vector<Pose2> robot(11, Pose2{0.0, 0.0, 0.0});
  const double d[11] = {3.0, 3.0, 1.5, 1.5, 0.9, 0.9, 0.9, 1.5, 3.0, 3.0, 0.5};  // the last sample counts for nothing
  std::vector<Eigen::Vector2d> p(11);
  for (int k = 0; k < 11; ++k) p[static_cast<std::size_t>(k)] = {0.0, d[k]};
  const std::vector<PersonTrack> people{{p, 0.25}};
  EXPECT_NEAR(intrusion_share(t, robot, people, 0.3, 0.45), 3.0 / 10.0, 1e-12);
  EXPECT_NEAR(intrusion_share(t, robot, people, 0.3, 1.2), 6.0 / 10.0, 1e-12);
  // Non-uniform times weigh each sample by its interval.
  const std::vector<double> t2{0.0, 1.0, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 6.0, 7.0};
  EXPECT_NEAR(intrusion_share(t2, robot, people, 0.3, 0.45), 1.5 / 7.0, 1e-12);
  // Too short, or nobody.
  EXPECT_EQ(intrusion_share(std::vector<double>{0.0}, robot, people, 0.3, 0.45), 0.0);
  EXPECT_EQ(intrusion_share(t, robot, {}, 0.3, 0.45), 0.0);
}

TEST(Metrics, JerkIsTheSecondDerivativeOfTheLinearVelocity) {
  // v = 1.5 t² → jerk = dv²/dt² = 3 m/s³ everywhere (exact for the 3-point rule).
  const auto t = times(21, 0.1);
  std::vector<double> v(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) v[k] = 1.5 * t[k] * t[k];
  JerkStats j = linear_jerk(t, v);
  EXPECT_NEAR(j.mean, 3.0, 1e-9);
  EXPECT_NEAR(j.max, 3.0, 1e-9);
  // Constant acceleration (v linear) has no jerk.
  for (std::size_t k = 0; k < t.size(); ++k) v[k] = 0.8 * t[k];
  j = linear_jerk(t, v);
  EXPECT_NEAR(j.mean, 0.0, 1e-9);
  EXPECT_NEAR(j.max, 0.0, 1e-9);
  // A step in acceleration: v = 0 up to t = 1 s, then 1 m/s² → one interior sample
  // sees (0.1 − 0 + 0)/0.01 = 10 m/s³; mean over the 19 interior samples 10/19.
  for (std::size_t k = 0; k < t.size(); ++k) v[k] = std::max(0.0, t[k] - 1.0);
  j = linear_jerk(t, v);
  EXPECT_NEAR(j.max, 10.0, 1e-6);
  EXPECT_NEAR(j.mean, 10.0 / 19.0, 1e-6);
  // Unequal spacing: v = 1.5 t² is still exact.
  const std::vector<double> tu{0.0, 0.1, 0.3, 0.35, 0.6, 1.0};
  std::vector<double> vu(tu.size());
  for (std::size_t k = 0; k < tu.size(); ++k) vu[k] = 1.5 * tu[k] * tu[k];
  EXPECT_NEAR(linear_jerk(tu, vu).mean, 3.0, 1e-9);
  EXPECT_EQ(linear_jerk(std::vector<double>{0.0, 0.1}, std::vector<double>{0.0, 1.0}).max, 0.0);
}

TEST(Metrics, StalledTimeCountsStandingStillAwayFromTheGoal) {
  // 1 s samples: moving 0–3 s, still 3–6 s (3 s), creeping at 0.04 m/s but turning
  // at 0.2 rad/s 6–7 s (not stalled), still at the goal 7–10 s (not stalled).
  const auto t = times(11, 1.0);
  std::vector<Pose2> robot(11, Pose2{1.0, 0.0, 0.0});
  std::vector<Twist2> tw(11, Twist2{0.5, 0.0});
  for (int k = 3; k < 6; ++k) tw[static_cast<std::size_t>(k)] = {0.01, 0.05};
  tw[6] = {0.04, 0.2};
  for (int k = 7; k < 11; ++k) {
    tw[static_cast<std::size_t>(k)] = {0.0, 0.0};
    robot[static_cast<std::size_t>(k)] = {5.1, 0.0, 0.0};
  }
  const Eigen::Vector2d goal(5.0, 0.0);
  EXPECT_NEAR(stalled_time(t, robot, tw, goal), 3.0, 1e-12);
  StallThresholds strict;
  strict.goal_tolerance = 0.05;  // now the robot at 5.1 is not at the goal: + 3 s
  EXPECT_NEAR(stalled_time(t, robot, tw, goal, strict), 6.0, 1e-12);
  // Standing still before the first motion (drives enabling) does not count.
  tw[0] = tw[1] = {0.0, 0.0};
  EXPECT_NEAR(stalled_time(t, robot, tw, goal), 3.0, 1e-12);
  const std::vector<Twist2> never(11, Twist2{0.0, 0.0});
  EXPECT_EQ(stalled_time(t, robot, never, goal), 0.0);
}


TEST(Metrics, ShortestPathIsStraightInOpenSpaceAndBendsAroundWalls) {
  OccupancyGrid g = testing::walled_box(10.0, 6.0);
  // Open space, a diagonal: the grid's octile path is 8 % longer, the shortcut is not.
  const double open = shortest_path_length(g, 0.3, {1.0, 1.0}, {9.0, 5.0});
  EXPECT_NEAR(open, std::hypot(8.0, 4.0), 0.06);
  // A wall from y = 0 to y = 4 at x = 5 (0.1 m thick): around its end, whose corner
  // is inflated by r = 0.3. Lower bound: via the corner (5, 4.25); the path cannot be
  // shorter, and the grid costs it at most a few cells more.
  for (int cy = 0; cy < g.geometry.height; ++cy) {
    for (int cx = 0; cx < g.geometry.width; ++cx) {
      const auto c = g.geometry.centre(cx, cy);
      if (c.x() >= 4.95 && c.x() <= 5.05 && c.y() <= 4.0) g.cells[g.geometry.index(cx, cy)] = kCellOccupied;
    }
  }
  const double around = shortest_path_length(g, 0.3, {2.0, 1.0}, {8.0, 1.0});
  const double lower = 2.0 * std::hypot(3.0, 3.25);
  EXPECT_GE(around, lower - 0.05);
  EXPECT_LE(around, lower + 0.4);
  // Sealed off: no path.
  for (int cx = 0; cx < g.geometry.width; ++cx) g.cells[g.geometry.index(cx, 90)] = kCellOccupied;  // y = 4.5
  for (int cy = 0; cy < g.geometry.height; ++cy) {
    for (int cx = 0; cx < g.geometry.width; ++cx) {
      const auto c = g.geometry.centre(cx, cy);
      if (c.x() >= 4.95 && c.x() <= 5.05) g.cells[g.geometry.index(cx, cy)] = kCellOccupied;
    }
  }
  EXPECT_FALSE(std::isfinite(shortest_path_length(g, 0.3, {2.0, 1.0}, {8.0, 1.0})));
}

TEST(Metrics, WilsonIntervalMatchesKnownValues) {
  // Reference values of the Wilson score interval at z = 1.96 (95 %).
  struct Case {
    std::size_t k, n;
    double lo, hi;
  };
  for (const Case c : {Case{0, 10, 0.0, 0.277533}, Case{5, 10, 0.236593, 0.763407}, Case{10, 10, 0.722467, 1.0},
                       Case{45, 50, 0.786398, 0.956524}, Case{1, 3, 0.061492, 0.792340}}) {
    const Interval w = wilson_interval(c.k, c.n);
    EXPECT_NEAR(w.lo, c.lo, 1e-6) << c.k << "/" << c.n;
    EXPECT_NEAR(w.hi, c.hi, 1e-6) << c.k << "/" << c.n;
  }
  const Interval empty = wilson_interval(0, 0);
  EXPECT_EQ(empty.lo, 0.0);
  EXPECT_EQ(empty.hi, 1.0);
}

TEST(Metrics, MedianAndQuartilesInterpolateLikeNumpy) {
  // numpy.percentile([7, 1, 3, 5], [25, 50, 75]) = [2.5, 4.0, 5.5]
  EXPECT_DOUBLE_EQ(quantile({7, 1, 3, 5}, 0.25), 2.5);
  EXPECT_DOUBLE_EQ(median({7, 1, 3, 5}), 4.0);
  EXPECT_DOUBLE_EQ(quantile({7, 1, 3, 5}, 0.75), 5.5);
  EXPECT_DOUBLE_EQ(median({2, 9, 4}), 4.0);
  EXPECT_DOUBLE_EQ(quantile({3.0}, 0.25), 3.0);
  EXPECT_TRUE(std::isnan(median({})));
}

}  // namespace
}  // namespace carenav::eval
