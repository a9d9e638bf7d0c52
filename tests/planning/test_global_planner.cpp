#include <gtest/gtest.h>

#include <cmath>

#include "carenav/planning/global_planner.hpp"
#include "planning_test_worlds.hpp"

namespace carenav::planning {
namespace {

// 20 m × 3 m corridor, free y in [0.1, 3.1], centre line y = 1.6.
class GlobalPlannerTest : public ::testing::Test {
 protected:
  GlobalPlannerTest() : map_(test::corridor_map(20.0, 3.0, 0.05, 0.1)) {}
  /// The 8 m window around X with a lethal disc of 0.3 m at `centre` (a person standing).
  static estimation::LocalCostmap blob(const Pose2& X, const Eigen::Vector2d& centre) {
    auto cm = test::make_costmap(X.translation(), 8.0);
    test::add_lethal_disc(cm, centre, 0.3);
    test::finalise(cm, 0.3);
    return cm;
  }
  /// A planner on the corridor, goal at its far end, with these replan settings.
  GlobalPlanner planner(int blocked_cycles, int refresh_cycles) const {
    GlobalPlannerConfig cfg;
    cfg.blocked_cycles_to_replan = blocked_cycles;
    cfg.overlay_refresh_cycles = refresh_cycles;
    GlobalPlanner gp(map_, cfg);
    EXPECT_TRUE(gp.set_goal({19.0, 1.6}));
    return gp;
  }
  OccupancyGrid map_;
};

double path_length_to(std::span<const Eigen::Vector2d> path, const Eigen::Vector2d& p) {
  // Arc length from path[0] to the path point closest to p.
  double best = 1e9, at = 0.0, s = 0.0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (i > 0) s += (path[i] - path[i - 1]).norm();
    const double d = (path[i] - p).norm();
    if (d < best) {
      best = d;
      at = s;
    }
  }
  return at;
}

TEST_F(GlobalPlannerTest, LocalGoalIsLookaheadAlongThePath) {
  GlobalPlannerConfig cfg;
  GlobalPlanner gp(map_, cfg);
  ASSERT_TRUE(gp.set_goal({19.0, 1.6}));
  const Pose2 X{2.0, 1.6, 0.0};
  const auto cm = test::make_costmap(X.translation(), 8.0);
  const auto st = gp.update(X, cm);
  ASSERT_TRUE(st.has_path);
  EXPECT_FALSE(st.replanned);
  EXPECT_EQ(st.path_points, gp.path().size());
  EXPECT_NEAR(st.local_goal.x(), 3.5, 0.03);
  EXPECT_NEAR(st.local_goal.y(), 1.6, 0.03);
  EXPECT_NEAR(path_length_to(gp.path(), st.local_goal), 1.5, 0.06);
  EXPECT_NEAR(st.distance_to_goal, 17.0, 0.06);  // centred corridor: no clearance cost
  EXPECT_NEAR(st.distance_to_goal, gp.nf().value_at(X.translation()), 1e-12);
}

TEST_F(GlobalPlannerTest, LocalGoalIsClippedToTheWindowAndIsTheGoalNearTheEnd) {
  GlobalPlannerConfig cfg;
  cfg.lookahead = 6.0;
  GlobalPlanner gp(map_, cfg);
  ASSERT_TRUE(gp.set_goal({19.0, 1.6}));
  const Pose2 X{2.0, 1.6, 0.0};
  const auto cm = test::make_costmap(X.translation(), 4.0);  // x in [0, 4]
  auto st = gp.update(X, cm);
  ASSERT_TRUE(st.has_path);
  EXPECT_LT(st.local_goal.x(), cm.geometry.origin_x + cm.geometry.size_x());
  EXPECT_GT(st.local_goal.x(), cm.geometry.origin_x + cm.geometry.size_x() - 0.1);
  const Pose2 near{18.0, 1.6, 0.0};
  st = gp.update(near, test::make_costmap(near.translation(), 8.0));
  ASSERT_TRUE(st.has_path);
  EXPECT_EQ(st.local_goal, Eigen::Vector2d(19.0, 1.6));
}

TEST_F(GlobalPlannerTest, NoGoalNoPath) {
  GlobalPlanner gp(map_, {});
  const Pose2 X{2.0, 1.6, 0.0};
  const auto st = gp.update(X, test::make_costmap(X.translation(), 8.0));
  EXPECT_FALSE(st.has_path);
  EXPECT_TRUE(gp.path().empty());
  EXPECT_FALSE(gp.set_goal({0.05, 1.6}));  // in the wall
  EXPECT_FALSE(gp.update(X, test::make_costmap(X.translation(), 8.0)).has_path);
}

TEST_F(GlobalPlannerTest, ReplansAfterNBlockedCyclesNotBefore) {
  GlobalPlannerConfig cfg;
  cfg.blocked_cycles_to_replan = 5;
  GlobalPlanner gp(map_, cfg);
  const Eigen::Vector2d goal(19.0, 1.6);
  ASSERT_TRUE(gp.set_goal(goal));
  const Pose2 X{2.0, 1.6, 0.0};
  // A blob on the centre line 2 m ahead, leaving the upper part of the corridor free.
  auto cm = test::make_costmap(X.translation(), 8.0);
  test::add_lethal_disc(cm, {4.0, 1.4}, 0.5);
  test::finalise(cm, 0.3);

  for (int cycle = 1; cycle < 5; ++cycle) {
    const auto st = gp.update(X, cm);
    EXPECT_TRUE(st.path_blocked);
    EXPECT_FALSE(st.replanned) << "cycle " << cycle;
    EXPECT_EQ(st.blocked_cycles, cycle);
  }
  EXPECT_EQ(gp.replans(), 0u);
  const auto st = gp.update(X, cm);
  EXPECT_TRUE(st.replanned);
  EXPECT_EQ(gp.replans(), 1u);
  EXPECT_FALSE(st.path_blocked);
  ASSERT_TRUE(st.has_path);
  for (const auto& p : gp.path()) {
    const std::uint8_t c = cm.cost_at(p.x(), p.y());
    EXPECT_TRUE(c != estimation::kCostLethal && c != estimation::kCostInscribed) << p.transpose();
  }
  // The detour goes above the blob.
  double max_y = 0.0;
  for (const auto& p : gp.path()) {
    if (std::abs(p.x() - 4.0) < 0.1) max_y = std::max(max_y, p.y());
  }
  EXPECT_GT(max_y, 2.2);
  // Later cycles follow the detour without replanning again.
  EXPECT_FALSE(gp.update(X, cm).replanned);
  EXPECT_EQ(gp.replans(), 1u);
}

TEST_F(GlobalPlannerTest, OverlayIsDroppedOnceWhatBlockedThePathHasGone) {
  // A person stood on the path long enough for a replan, then walked away: the
  // overlay must not keep fencing off where they stood.
  GlobalPlanner gp = planner(2, 4);
  const Pose2 X{2.0, 1.6, 0.0};
  const auto blocked = blob(X, {4.0, 1.6});
  const auto clear = test::make_costmap(X.translation(), 8.0);
  EXPECT_FALSE(gp.update(X, blocked).replanned);
  ASSERT_TRUE(gp.update(X, blocked).replanned);
  ASSERT_TRUE(gp.overlay_active());
  EXPECT_FALSE(std::isfinite(gp.nf().value_at({4.0, 1.6})));
  const std::uint64_t version = gp.nf_version();
  // Gone: the detour is kept until the check, then the static NF is back.
  for (int i = 1; i < 4; ++i) {
    const auto st = gp.update(X, clear);
    EXPECT_FALSE(st.refreshed) << i;
    EXPECT_FALSE(std::isfinite(gp.nf().value_at({4.0, 1.6}))) << i;
  }
  const auto st = gp.update(X, clear);
  EXPECT_TRUE(st.refreshed);
  EXPECT_FALSE(st.replanned);
  EXPECT_FALSE(gp.overlay_active());
  EXPECT_EQ(gp.overlay_refreshes(), 1u);
  EXPECT_EQ(gp.overlays_cleared(), 1u);
  EXPECT_NE(gp.nf_version(), version);
  EXPECT_NEAR(gp.nf().value_at({4.0, 1.6}), 15.0, 0.06);
  EXPECT_NEAR(st.distance_to_goal, 17.0, 0.06);
  // No overlay, no further checks.
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(gp.update(X, clear).refreshed);
  EXPECT_EQ(gp.overlay_refreshes(), 1u);
}

TEST_F(GlobalPlannerTest, OverlayIsRecomputedWhileTheBlockageStays) {
  // Still there at the check but moved 0.6 m: where it was has cleared, so the overlay
  // is recomputed from the current costmap (the static path is still blocked).
  GlobalPlanner gp = planner(5, 3);  // no ordinary replan within the 3 cycles
  const Pose2 X{2.0, 1.6, 0.0};
  const auto first = blob(X, {4.0, 1.6}), moved = blob(X, {4.6, 1.6});
  for (int i = 0; i < 4; ++i) ASSERT_FALSE(gp.update(X, first).replanned);
  ASSERT_TRUE(gp.update(X, first).replanned);
  EXPECT_FALSE(gp.update(X, moved).refreshed);
  EXPECT_FALSE(gp.update(X, moved).refreshed);
  const auto st = gp.update(X, moved);
  EXPECT_TRUE(st.refreshed);
  EXPECT_FALSE(st.replanned);
  EXPECT_TRUE(gp.overlay_active());
  EXPECT_EQ(gp.overlay_refreshes(), 1u);
  EXPECT_EQ(gp.overlays_cleared(), 0u);
  EXPECT_TRUE(std::isfinite(gp.nf().value_at({3.9, 1.6})));   // where it was: free again
  EXPECT_FALSE(std::isfinite(gp.nf().value_at({4.6, 1.6})));  // where it is
  ASSERT_TRUE(st.has_path);
  EXPECT_FALSE(st.path_blocked);
}

TEST_F(GlobalPlannerTest, LastingBlockageIsCheckedButNotRecomputed) {
  // Still there, unchanged: each check is one pass over the costmap, no wavefront.
  GlobalPlanner gp = planner(1, 2);
  const Pose2 X{2.0, 1.6, 0.0};
  const auto blocked = blob(X, {4.0, 1.6});
  ASSERT_TRUE(gp.update(X, blocked).replanned);
  const std::uint64_t version = gp.nf_version();
  for (int i = 0; i < 10; ++i) {
    const auto st = gp.update(X, blocked);
    EXPECT_FALSE(st.refreshed) << i;
    EXPECT_FALSE(st.replanned) << i;
  }
  EXPECT_EQ(gp.overlay_checks(), 5u);
  EXPECT_EQ(gp.overlay_refreshes(), 0u);
  EXPECT_EQ(gp.nf_version(), version);
  EXPECT_TRUE(gp.overlay_active());
  // Cleared: the next check restores the static NF.
  const auto clear = test::make_costmap(X.translation(), 8.0);
  EXPECT_FALSE(gp.update(X, clear).refreshed);
  EXPECT_TRUE(gp.update(X, clear).refreshed);
  EXPECT_FALSE(gp.overlay_active());
}

TEST_F(GlobalPlannerTest, OverlayRefreshOffKeepsTheOverlay) {
  GlobalPlanner gp = planner(1, 0);
  const Pose2 X{2.0, 1.6, 0.0};
  ASSERT_TRUE(gp.update(X, blob(X, {4.0, 1.6})).replanned);
  const auto clear = test::make_costmap(X.translation(), 8.0);
  for (int i = 0; i < 50; ++i) EXPECT_FALSE(gp.update(X, clear).refreshed);
  EXPECT_TRUE(gp.overlay_active());
  EXPECT_FALSE(std::isfinite(gp.nf().value_at({4.0, 1.6})));
}

TEST_F(GlobalPlannerTest, TransientBlockageDoesNotReplan) {
  GlobalPlannerConfig cfg;
  cfg.blocked_cycles_to_replan = 3;
  GlobalPlanner gp(map_, cfg);
  ASSERT_TRUE(gp.set_goal({19.0, 1.6}));
  const Pose2 X{2.0, 1.6, 0.0};
  auto blocked = test::make_costmap(X.translation(), 8.0);
  test::add_lethal_disc(blocked, {4.0, 1.6}, 0.3);
  test::finalise(blocked, 0.3);
  const auto clear = test::make_costmap(X.translation(), 8.0);
  for (int i = 0; i < 10; ++i) {
    EXPECT_FALSE(gp.update(X, blocked).replanned);
    EXPECT_FALSE(gp.update(X, blocked).replanned);
    EXPECT_FALSE(gp.update(X, clear).replanned);  // resets the count
  }
  EXPECT_EQ(gp.replans(), 0u);
}

TEST_F(GlobalPlannerTest, ObstacleTouchingTheRobotDoesNotReplan) {
  GlobalPlannerConfig cfg;
  cfg.blocked_cycles_to_replan = 1;
  GlobalPlanner gp(map_, cfg);
  ASSERT_TRUE(gp.set_goal({19.0, 1.6}));
  const Pose2 X{2.0, 1.6, 0.0};
  auto cm = test::make_costmap(X.translation(), 8.0);
  test::add_lethal_disc(cm, {2.1, 1.6}, 0.05);  // within robot_radius: the DWA's problem
  test::finalise(cm, 0.1);
  EXPECT_FALSE(gp.update(X, cm).replanned);
}

TEST_F(GlobalPlannerTest, FullyBlockedCorridorKeepsTheStaticPlan) {
  GlobalPlannerConfig cfg;
  cfg.blocked_cycles_to_replan = 2;
  GlobalPlanner gp(map_, cfg);
  ASSERT_TRUE(gp.set_goal({19.0, 1.6}));
  const Pose2 X{2.0, 1.6, 0.0};
  auto cm = test::make_costmap(X.translation(), 8.0);
  test::add_lethal_rect(cm, 4.0, 0.0, 4.2, 4.0);  // wall across the corridor
  test::finalise(cm, 0.3);
  EXPECT_FALSE(gp.update(X, cm).replanned);
  const auto st = gp.update(X, cm);
  EXPECT_TRUE(st.replanned);
  EXPECT_EQ(gp.failed_replans(), 1u);
  ASSERT_TRUE(st.has_path);  // static plan restored: the local planner waits in front
  EXPECT_NEAR(st.distance_to_goal, 17.0, 0.06);
  // Backing off: the next attempt needs 4 blocked cycles, then 8.
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(gp.update(X, cm).replanned);
  EXPECT_TRUE(gp.update(X, cm).replanned);
  EXPECT_EQ(gp.failed_replans(), 2u);
  for (int i = 0; i < 7; ++i) EXPECT_FALSE(gp.update(X, cm).replanned);
  EXPECT_TRUE(gp.update(X, cm).replanned);
  // A free cycle resets the wait.
  EXPECT_FALSE(gp.update(X, test::make_costmap(X.translation(), 8.0)).replanned);
  EXPECT_FALSE(gp.update(X, cm).replanned);
  EXPECT_TRUE(gp.update(X, cm).replanned);
}

TEST(GlobalPlannerConfig, ValidationNamesNestedKeys) {
  GlobalPlannerConfig c;
  c.lookahead = 0.0;
  c.blocked_cycles_to_replan = 0;
  c.overlay_refresh_cycles = -1;
  c.nf.clearance_weight = 1000.0;
  Validator v("global");
  c.validate(v);
  ASSERT_EQ(v.issues().size(), 4u);
  EXPECT_EQ(v.issues()[0].key, "global.nf.clearance_weight");
  EXPECT_EQ(v.issues()[0].rule, "must be in [0, 100]");
  EXPECT_EQ(v.issues()[1].key, "global.lookahead");
  EXPECT_EQ(v.issues()[2].key, "global.blocked_cycles_to_replan");
  EXPECT_EQ(v.issues()[3].key, "global.overlay_refresh_cycles");
  EXPECT_EQ(v.issues()[3].rule, "must be >= 0 (0: never)");
  EXPECT_THROW(GlobalPlanner(test::corridor_map(4, 2), c), ConfigError);
}

}  // namespace
}  // namespace carenav::planning
