#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "carenav/planning/dwa.hpp"
#include "planning_test_worlds.hpp"

namespace carenav::planning {
namespace {

constexpr TimeNs kPeriod = 100 * kNsPerMillisecond;

estimation::WorldSnapshot snapshot(const Pose2& X, const Twist2& v, const estimation::LocalCostmap& cm) {
  estimation::WorldSnapshot w;
  w.pose_valid = true;
  w.X_map_base = X;
  w.velocity = v;
  w.costmap = cm;
  return w;
}

/// Perfect-tracking kinematic loop: the base does what it is told; the costmap either
/// stays fixed in the world or is a free window re-centred on the robot.
struct Loop {
  Loop(Planner& p, estimation::WorldSnapshot w, bool fixed = false) : planner(p), world(std::move(w)), fixed_costmap(fixed) {}

  PlanResult step() {
    world.stamp = now;  // a fresh snapshot every cycle
    const PlanResult r = planner.plan(world, now);
    world.X_map_base = integrate_twist(world.X_map_base, r.cmd, 0.1);
    world.velocity = r.cmd;
    now += kPeriod;
    if (!fixed_costmap) world.costmap = test::make_costmap(world.X_map_base.translation(), 8.0);
    return r;
  }

  Planner& planner;
  estimation::WorldSnapshot world;
  bool fixed_costmap;
  TimeNs now = 0;
};

PlannerConfig default_config() { return PlannerConfig{}; }

/// 40 cycles from a standstill at X down the empty corridor: full speed from cycle 12
/// on, on the line. Returns the final pose.
Pose2 drive_empty_corridor(Planner& planner, const Pose2& X) {
  Loop loop(planner, snapshot(X, {}, test::make_costmap(X.translation(), 8.0)));
  for (int i = 0; i < 40; ++i) {
    const auto r = loop.step();
    EXPECT_EQ(r.status, PlanStatus::Ok) << "cycle " << i;
    if (i >= 12) {
      EXPECT_GE(r.cmd.v, 0.95 * 0.8) << "cycle " << i;
    }
  }
  EXPECT_NEAR(loop.world.X_map_base.y, 10.0, 0.05);
  return loop.world.X_map_base;
}

class DwaCorridor : public ::testing::Test {
 protected:
  DwaCorridor() : map_(test::corridor_map(40.0, 20.0, 0.05, 0.1)) {}
  OccupancyGrid map_;  // free x in [0.1, 40.1], y in [0.1, 20.1]
};

TEST(DynamicWindow, RespectsAccelerationAndVelocityLimits) {
  DwaConfig c;
  auto w = dynamic_window({0.4, 0.5}, c);
  EXPECT_NEAR(w.v_lo, 0.32, 1e-12);
  EXPECT_NEAR(w.v_hi, 0.48, 1e-12);
  EXPECT_NEAR(w.w_lo, 0.3, 1e-12);
  EXPECT_NEAR(w.w_hi, 0.7, 1e-12);
  w = dynamic_window({0.0, 1.15}, c);
  EXPECT_EQ(w.v_lo, 0.0);
  EXPECT_NEAR(w.v_hi, 0.08, 1e-12);
  EXPECT_EQ(w.w_hi, 1.2);
  w = dynamic_window({1.5, -3.0}, c);  // odometry far beyond the limits
  EXPECT_EQ(w.v_lo, 0.8);
  EXPECT_EQ(w.v_hi, 0.8);
  EXPECT_EQ(w.w_lo, -1.2);
  EXPECT_EQ(w.w_hi, -1.2);
}

TEST(DynamicWindow, SamplesIncludeTheEndsAndExactZero) {
  std::vector<double> s(21);
  sample_interval(-0.213, 0.187, s);
  EXPECT_EQ(s.front(), -0.213);
  EXPECT_EQ(s.back(), 0.187);
  EXPECT_EQ(std::count(s.begin(), s.end(), 0.0), 1);
  std::vector<double> one(1);
  sample_interval(0.2, 0.4, one);
  EXPECT_NEAR(one[0], 0.3, 1e-15);
}

TEST_F(DwaCorridor, BatchCommandsStayInsideTheDynamicWindow) {
  Planner planner(map_, default_config());
  ASSERT_TRUE(planner.set_goal({35.0, 10.0}));
  const Pose2 X{5.0, 10.0, 0.0};
  const auto r = planner.plan(snapshot(X, {0.4, 0.5}, test::make_costmap(X.translation(), 8.0)), 0);
  ASSERT_EQ(r.status, PlanStatus::Ok);
  const TrajectoryBatch& b = planner.trajectories();
  ASSERT_EQ(b.count, 15 * 21);
  ASSERT_EQ(b.steps, 30);
  double vmin = 1e9, vmax = -1e9, wmin = 1e9, wmax = -1e9;
  for (int i = 0; i < b.count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    vmin = std::min(vmin, b.v[u]);
    vmax = std::max(vmax, b.v[u]);
    wmin = std::min(wmin, b.w[u]);
    wmax = std::max(wmax, b.w[u]);
  }
  EXPECT_NEAR(vmin, 0.4 - 0.08, 1e-12);
  EXPECT_NEAR(vmax, 0.4 + 0.08, 1e-12);
  EXPECT_NEAR(wmin, 0.5 - 0.2, 1e-12);
  EXPECT_NEAR(wmax, 0.5 + 0.2, 1e-12);
  EXPECT_GE(r.cmd.v, vmin);
  EXPECT_LE(r.cmd.v, vmax);
  EXPECT_GE(r.cmd.w, wmin);
  EXPECT_LE(r.cmd.w, wmax);
}

TEST_F(DwaCorridor, TrajectoriesIntegrateExactly) {
  Planner planner(map_, default_config());
  ASSERT_TRUE(planner.set_goal({35.0, 10.0}));
  const Pose2 X{5.0, 10.0, 2.9};
  (void)planner.plan(snapshot(X, {0.3, 0.1}, test::make_costmap(X.translation(), 8.0)), 0);
  const TrajectoryBatch& b = planner.trajectories();
  // Rollouts start where the robot will be when the command takes effect.
  const Pose2 X0 = integrate_twist(X, {0.3, 0.1}, default_config().dwa.actuation_latency_s);
  for (int i = 0; i < b.count; ++i) {
    Pose2 p = X0;
    const Twist2 t{b.v[static_cast<std::size_t>(i)], b.w[static_cast<std::size_t>(i)]};
    for (int k = 0; k < b.steps; ++k) {
      p = integrate_twist(p, t, b.dt);
      const Pose2 q = b.pose(i, k);
      ASSERT_NEAR(q.x, p.x, 1e-9) << i << "," << k;
      ASSERT_NEAR(q.y, p.y, 1e-9);
      ASSERT_NEAR(wrap_angle(q.yaw - p.yaw), 0.0, 1e-9);
    }
  }
  // And against the closed form of a circle for one arc.
  TrajectoryBatch one(1, 30, 0.1);
  one.set_arc(0, {0, 0, 0}, 0.5, 0.5);  // radius 1 around (0, 1)
  for (int k = 0; k < 30; ++k) {
    const double th = 0.05 * (k + 1);
    EXPECT_NEAR(one.x[static_cast<std::size_t>(k)], std::sin(th), 1e-12);
    EXPECT_NEAR(one.y[static_cast<std::size_t>(k)], 1.0 - std::cos(th), 1e-12);
  }
}

TEST_F(DwaCorridor, RolloutsStartAheadByTheSnapshotAgeAndTheActuationLatency) {
  PlannerConfig c = default_config();
  const Pose2 X{5.0, 10.0, 0.0};
  const Twist2 v{0.5, 0.0};
  for (const double latency : {0.0, 0.08}) {
    c.dwa.actuation_latency_s = latency;
    Planner planner(map_, c);
    ASSERT_TRUE(planner.set_goal({35.0, 10.0}));
    auto world = snapshot(X, v, test::make_costmap(X.translation(), 8.0));
    world.stamp = 1'000 * kNsPerMillisecond;
    // Planned 50 ms after the snapshot: the robot has gone on at 0.5 m/s for
    // 50 ms + the latency before the command acts. The first pose is one step on.
    (void)planner.plan(world, world.stamp + 50 * kNsPerMillisecond);
    const TrajectoryBatch& b = planner.trajectories();
    const double lead = 0.05 + latency;
    for (int i = 0; i < b.count; ++i) {
      const Pose2 first = b.pose(i, 0);
      const Pose2 expected = integrate_twist(integrate_twist(X, v, lead),
                                             {b.v[static_cast<std::size_t>(i)], b.w[static_cast<std::size_t>(i)]}, b.dt);
      ASSERT_NEAR(first.x, expected.x, 1e-9) << "latency " << latency << " trajectory " << i;
      ASSERT_NEAR(first.y, expected.y, 1e-9);
    }
  }
}

PlannerConfig ramp_config() {
  PlannerConfig c;
  c.dwa.rollout = "ramp";
  return c;
}

TEST_F(DwaCorridor, RampRolloutsApproachTheirTargetsAtTheAccelerationLimits) {
  Planner planner(map_, ramp_config());
  ASSERT_TRUE(planner.set_goal({35.0, 10.0}));
  const Pose2 X{5.0, 10.0, 0.3};
  const Twist2 vel{0.4, 0.5};
  const auto r = planner.plan(snapshot(X, vel, test::make_costmap(X.translation(), 8.0)), 0);
  ASSERT_EQ(r.status, PlanStatus::Ok);
  const TrajectoryBatch& b = planner.trajectories();
  ASSERT_EQ(b.count, 15 * 21);
  // Targets span the whole range, not the window around the current velocity.
  double vmin = 1e9, vmax = -1e9, wmin = 1e9, wmax = -1e9;
  for (int i = 0; i < b.count; ++i) {
    vmin = std::min(vmin, b.v[static_cast<std::size_t>(i)]);
    vmax = std::max(vmax, b.v[static_cast<std::size_t>(i)]);
    wmin = std::min(wmin, b.w[static_cast<std::size_t>(i)]);
    wmax = std::max(wmax, b.w[static_cast<std::size_t>(i)]);
  }
  EXPECT_EQ(vmin, 0.0);
  EXPECT_EQ(vmax, 0.8);
  EXPECT_EQ(wmin, -1.2);
  EXPECT_EQ(wmax, 1.2);
  // Each pose: the velocity steps towards the target by at most acc · dt, then the exact arc.
  const Pose2 X0 = integrate_twist(X, vel, default_config().dwa.actuation_latency_s);
  for (int i = 0; i < b.count; ++i) {
    const double vt = b.v[static_cast<std::size_t>(i)], wt = b.w[static_cast<std::size_t>(i)];
    Pose2 p = X0;
    Twist2 t = vel;
    for (int k = 0; k < b.steps; ++k) {
      t.v += std::clamp(vt - t.v, -0.08, 0.08);
      t.w += std::clamp(wt - t.w, -0.2, 0.2);
      p = integrate_twist(p, t, b.dt);
      const Pose2 q = b.pose(i, k);
      ASSERT_NEAR(q.x, p.x, 1e-9) << i << "," << k;
      ASSERT_NEAR(q.y, p.y, 1e-9);
      ASSERT_NEAR(wrap_angle(q.yaw - p.yaw), 0.0, 1e-9);
    }
  }
  // The command sent is the first step towards the chosen target: inside the window.
  EXPECT_GE(r.cmd.v, 0.4 - 0.08 - 1e-12);
  EXPECT_LE(r.cmd.v, 0.4 + 0.08 + 1e-12);
  EXPECT_GE(r.cmd.w, 0.5 - 0.2 - 1e-12);
  EXPECT_LE(r.cmd.w, 0.5 + 0.2 + 1e-12);
}

TEST_F(DwaCorridor, RampRolloutsSeeTheRobotDriveAwayFromAStandstill) {
  // From a standstill the constant rollouts all stay within 0.24 m of the start (at
  // most 0.08 m/s for 3 s); ramped ones reach across the window: one of them ends
  // more than 1.5 m ahead, and the robot still drives to the goal at full speed.
  const Pose2 X{2.0, 10.0, 0.0};
  for (const bool ramp : {false, true}) {
    Planner planner(map_, ramp ? ramp_config() : default_config());
    ASSERT_TRUE(planner.set_goal({35.0, 10.0}));
    (void)planner.plan(snapshot(X, {}, test::make_costmap(X.translation(), 8.0)), 0);
    const TrajectoryBatch& b = planner.trajectories();
    double farthest = 0.0;
    for (int i = 0; i < b.count; ++i) farthest = std::max(farthest, b.pose(i, b.steps - 1).x - X.x);
    if (ramp) {
      EXPECT_GT(farthest, 1.5);
    } else {
      EXPECT_LT(farthest, 0.25);
    }
  }
  Planner planner(map_, ramp_config());
  ASSERT_TRUE(planner.set_goal({35.0, 10.0}));
  (void)drive_empty_corridor(planner, X);
}

TEST_F(DwaCorridor, TrajectoriesThroughLethalCellsAreRejected) {
  Planner planner(map_, default_config());
  ASSERT_TRUE(planner.set_goal({35.0, 10.0}));
  const Pose2 X{5.0, 10.0, 0.0};
  auto cm = test::make_costmap(X.translation(), 8.0);
  test::add_lethal_disc(cm, {6.8, 10.0}, 0.2);
  test::finalise(cm, 0.3);
  const auto r = planner.plan(snapshot(X, {0.6, 0.0}, cm), 0);
  const TrajectoryBatch& b = planner.trajectories();
  int valid = 0;
  for (int i = 0; i < b.count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    int first_hit = -1;
    for (int k = 0; k < b.steps && first_hit < 0; ++k) {
      const Pose2 q = b.pose(i, k);
      if (static_cast<double>(cm.distance_at(q.x, q.y)) < 0.3 || planner.global().nf().static_distance({q.x, q.y}) < 0.3) first_hit = k;
    }
    EXPECT_EQ(b.collision_step[u], first_hit) << "trajectory " << i;
    EXPECT_EQ(b.valid[u] != 0, first_hit < 0);
    valid += b.valid[u];
  }
  EXPECT_EQ(r.valid_trajectories, valid);
  EXPECT_GT(valid, 0);
  EXPECT_LT(valid, b.count);
  // Straight ahead at the current speed runs into the blob.
  const int straight = 7 * 21 + 10;  // middle v sample, ω = 0
  ASSERT_EQ(b.w[static_cast<std::size_t>(straight)], 0.0);
  EXPECT_FALSE(b.valid[static_cast<std::size_t>(straight)]);
  ASSERT_EQ(r.status, PlanStatus::Ok);
  EXPECT_TRUE(b.valid[static_cast<std::size_t>(r.best_index)]);
}

TEST_F(DwaCorridor, StaticMapWallsAreRejectedToo) {
  Planner planner(map_, default_config());
  ASSERT_TRUE(planner.set_goal({35.0, 10.0}));
  const Pose2 X{39.0, 10.0, 0.0};  // 1.1 m from the end wall, costmap empty
  const auto r = planner.plan(snapshot(X, {0.8, 0.0}, test::make_costmap(X.translation(), 8.0)), 0);
  EXPECT_EQ(r.valid_trajectories, 0);
  EXPECT_NE(r.status, PlanStatus::Ok);
}

TEST_F(DwaCorridor, FacingAWallWithThePathToTheSideRotates) {
  // L-shaped free space: the corridor y ∈ [0.1, 2.1] turns up at its end (x ∈ [4.1, 6.1]).
  auto map = test::empty_map(130, 250, 0.05);
  test::fill_rect(map, -1, -1, 100, 100);
  test::fill_rect(map, 0.1, 0.1, 6.1, 2.1, kCellFree);
  test::fill_rect(map, 4.1, 0.1, 6.1, 12.0, kCellFree);
  Planner planner(map, default_config());
  ASSERT_TRUE(planner.set_goal({5.1, 11.0}));
  const Pose2 X{4.2, 1.1, 0.0};  // 1.9 m from the end wall at full speed
  const auto r = planner.plan(snapshot(X, {0.8, 0.0}, test::make_costmap(X.translation(), 8.0)), 0);
  EXPECT_EQ(r.valid_trajectories, 0);
  ASSERT_EQ(r.status, PlanStatus::Rotating);
  EXPECT_EQ(r.cmd.v, 0.0);
  EXPECT_GT(r.cmd.w, 0.0);  // the path turns left
  EXPECT_LE(r.cmd.w, 0.2 + 1e-12);  // within the window around ω = 0
}

TEST_F(DwaCorridor, FacingAWallWithThePathBehindItStops) {
  Planner planner(map_, default_config());
  ASSERT_TRUE(planner.set_goal({35.0, 10.0}));
  const Pose2 X{5.0, 10.0, 0.0};
  auto cm = test::make_costmap(X.translation(), 8.0);
  test::add_lethal_rect(cm, 6.6, 8.0, 6.8, 12.0);  // 1.6 m ahead, wide
  test::finalise(cm, 0.3);
  const auto r = planner.plan(snapshot(X, {0.8, 0.0}, cm), 0);
  EXPECT_EQ(r.valid_trajectories, 0);
  EXPECT_EQ(r.status, PlanStatus::Stopped);
  EXPECT_EQ(r.cmd.v, 0.0);
  EXPECT_EQ(r.cmd.w, 0.0);
}

TEST_F(DwaCorridor, RobotAlreadyTouchingAnObstacleOnlyMovesAway) {
  Planner planner(map_, default_config());
  ASSERT_TRUE(planner.set_goal({5.0, 2.0}));  // behind the robot: rotation would be wanted
  const Pose2 X{5.0, 10.0, 0.0};
  auto cm = test::make_costmap(X.translation(), 8.0);
  test::add_lethal_disc(cm, {5.2, 10.0}, 0.04);  // 0.2 m ahead, inside the 0.3 m radius
  test::finalise(cm, 0.3);
  const auto r = planner.plan(snapshot(X, {0.0, 0.0}, cm), 0);
  // Trapped inside its radius, the robot may only take trajectories that never get
  // closer than it already is: it must not drive forward into the obstacle.
  const float d0 = cm.distance_at(X.x, X.y);
  const auto& b = planner.trajectories();
  int valid = 0;
  for (int i = 0; i < b.count; ++i) {
    if (!b.valid[static_cast<std::size_t>(i)]) continue;
    ++valid;
    for (int k = 0; k < b.steps; ++k) {
      const std::size_t j = b.at(i, k);
      ASSERT_GE(cm.distance_at(b.x[j], b.y[j]), d0 - 0.021f) << "trajectory " << i << " step " << k;
    }
  }
  EXPECT_EQ(r.valid_trajectories, valid);
  EXPECT_LE(r.cmd.v, 0.05);  // straight ahead is towards the obstacle
}

TEST_F(DwaCorridor, NeverDrivesIntoAWallAcrossTheCorridor) {
  Planner planner(map_, default_config());
  ASSERT_TRUE(planner.set_goal({35.0, 10.0}));
  // A wall the static map does not know, fixed in the world, 4 m ahead.
  auto world_cm = test::make_costmap({8.0, 10.0}, 24.0);  // covers the corridor's full width
  test::add_lethal_rect(world_cm, 9.0, 0.0, 9.2, 20.0);
  test::finalise(world_cm, 0.3);
  const Pose2 X{5.0, 10.0, 0.0};
  Loop loop(planner, snapshot(X, {0.5, 0.0}, world_cm), true);
  bool saw_stuck = false;
  for (int i = 0; i < 200; ++i) {
    const auto r = loop.step();
    const Pose2& p = loop.world.X_map_base;
    ASSERT_GE(static_cast<double>(world_cm.distance_at(p.x, p.y)), 0.3) << "cycle " << i << " status " << to_string(r.status);
    saw_stuck = saw_stuck || r.status == PlanStatus::Stuck;
  }
  EXPECT_LT(std::abs(loop.world.velocity.v), 0.1);  // it has come to rest in front of the wall
  EXPECT_TRUE(saw_stuck);                            // and says so after stuck_time
  EXPECT_GT(planner.global().replans(), 0u);
}

TEST_F(DwaCorridor, EmptyWorldDrivesTowardTheGoalAtNearMaxSpeed) {
  Planner planner(map_, default_config());
  ASSERT_TRUE(planner.set_goal({35.0, 10.0}));
  const Pose2 X{2.0, 10.0, 0.0};
  EXPECT_NEAR(drive_empty_corridor(planner, X).yaw, 0.0, 0.05);
}

TEST_F(DwaCorridor, TurnsAroundAndReachesTheGoal) {
  Planner planner(map_, default_config());
  const Eigen::Vector2d goal(12.0, 14.0);
  ASSERT_TRUE(planner.set_goal(goal));
  const Pose2 X{4.0, 8.0, std::numbers::pi};  // facing away
  Loop loop(planner, snapshot(X, {}, test::make_costmap(X.translation(), 8.0)));
  PlanResult r;
  int cycles = 0;
  for (; cycles < 600; ++cycles) {
    r = loop.step();
    if (r.status == PlanStatus::GoalReached) break;
    ASSERT_TRUE(r.status == PlanStatus::Ok || r.status == PlanStatus::Rotating) << to_string(r.status);
  }
  ASSERT_EQ(r.status, PlanStatus::GoalReached) << "after " << cycles << " cycles";
  EXPECT_EQ(r.cmd.v, 0.0);
  EXPECT_EQ(r.cmd.w, 0.0);
  EXPECT_LE((loop.world.X_map_base.translation() - goal).norm(), 0.25 + 0.08);
  EXPECT_LT(cycles, 300);  // ~11 m at up to 0.8 m/s plus the turn
  // Latched until a new goal.
  EXPECT_EQ(loop.step().status, PlanStatus::GoalReached);
  ASSERT_TRUE(planner.set_goal({20.0, 10.0}));
  EXPECT_EQ(loop.step().status, PlanStatus::Ok);
}

TEST_F(DwaCorridor, GoalWithinToleranceGivesZeroCommand) {
  Planner planner(map_, default_config());
  ASSERT_TRUE(planner.set_goal({10.0, 10.0}));
  const Pose2 X{9.8, 10.1, 1.0};
  const auto r = planner.plan(snapshot(X, {0.3, 0.2}, test::make_costmap(X.translation(), 8.0)), 0);
  EXPECT_EQ(r.status, PlanStatus::GoalReached);
  EXPECT_EQ(r.cmd.v, 0.0);
  EXPECT_EQ(r.cmd.w, 0.0);
  EXPECT_EQ(r.best_index, -1);
}

TEST_F(DwaCorridor, OscillationGuardHoldsTheTurnDirectionWithinTheWindow) {
  for (const double weight : {0.0, 0.5}) {
    PlannerConfig cfg;
    cfg.dwa.weight_oscillation = weight;
    Planner planner(map_, cfg);
    ASSERT_TRUE(planner.set_goal({30.0, 10.0}));
    const auto cm = test::make_costmap({5.0, 10.0}, 8.0);
    // Goal 0.5 rad to the left: turns left.
    auto r1 = planner.plan(snapshot({5.0, 10.0, -0.5}, {0.3, 0.1}, cm), 0);
    ASSERT_EQ(r1.status, PlanStatus::Ok);
    ASSERT_GT(r1.cmd.w, 0.05);
    // Next cycle the goal is 0.3 rad to the right; the window still allows ω down to -0.1.
    auto r2 = planner.plan(snapshot({5.0, 10.0, 0.3}, {0.3, 0.1}, cm), kPeriod);
    ASSERT_EQ(r2.status, PlanStatus::Ok);
    if (weight == 0.0) {
      EXPECT_LT(r2.cmd.w, -0.05);
    } else {
      EXPECT_GE(r2.cmd.w, -0.05);
      // Once the window has passed, reversing is allowed again.
      auto r3 = planner.plan(snapshot({5.0, 10.0, 0.3}, {0.3, 0.1}, cm), 3 * kNsPerSecond);
      EXPECT_LT(r3.cmd.w, -0.05);
    }
  }
}

TEST_F(DwaCorridor, StuckIsReportedAfterStuckTimeWithoutProgress) {
  Planner planner(map_, default_config());
  ASSERT_TRUE(planner.set_goal({35.0, 10.0}));
  const Pose2 X{5.0, 10.0, 0.0};
  auto w = snapshot(X, {}, test::make_costmap(X.translation(), 8.0));  // wheels spin, the robot does not move
  TimeNs now = 5 * kNsPerSecond;
  for (int i = 0; i < 100; ++i, now += kPeriod) {
    const auto r = planner.plan(w, now);
    ASSERT_FALSE(r.stuck) << "cycle " << i;
    ASSERT_EQ(r.status, PlanStatus::Ok);
  }
  auto r = planner.plan(w, now);  // 10 s after the first cycle
  EXPECT_TRUE(r.stuck);
  EXPECT_EQ(r.status, PlanStatus::Stuck);
  EXPECT_GT(r.cmd.v, 0.0);  // the command is still the DWA's: the runtime decides
  w.X_map_base.x += 0.35;  // progress clears it
  r = planner.plan(w, now + kPeriod);
  EXPECT_FALSE(r.stuck);
  EXPECT_EQ(r.status, PlanStatus::Ok);
}

TEST_F(DwaCorridor, StatusWithoutPoseGoalOrSaneInput) {
  Planner planner(map_, default_config());
  const Pose2 X{5.0, 10.0, 0.0};
  auto w = snapshot(X, {}, test::make_costmap(X.translation(), 8.0));
  EXPECT_EQ(planner.plan(w, 0).status, PlanStatus::Idle);
  ASSERT_TRUE(planner.set_goal({35.0, 10.0}));
  w.pose_valid = false;
  auto r = planner.plan(w, 0);
  EXPECT_EQ(r.status, PlanStatus::NoPose);
  EXPECT_EQ(r.cmd.v, 0.0);
  w.pose_valid = true;
  w.X_map_base.yaw = NAN;
  EXPECT_EQ(planner.plan(w, 0).status, PlanStatus::NoPose);
  w.X_map_base.yaw = 0.0;
  w.costmap.distance.pop_back();
  EXPECT_EQ(planner.plan(w, 0).status, PlanStatus::BadInput);
  EXPECT_EQ(planner.bad_costmaps(), 1u);
  w.costmap = test::make_costmap(X.translation(), 8.0);
  w.velocity = {NAN, 0.0};
  r = planner.plan(w, 0);
  EXPECT_EQ(r.status, PlanStatus::Ok);
  EXPECT_EQ(planner.bad_velocities(), 1u);
  // A NaN in the distance field counts as an obstacle, never as free space.
  w.velocity = {};
  std::fill(w.costmap.distance.begin(), w.costmap.distance.end(), NAN);
  r = planner.plan(w, 0);
  EXPECT_EQ(r.valid_trajectories, 0);
  // A robot in a closed-off region has no path.
  auto boxed = test::corridor_map(40.0, 20.0, 0.05, 0.1);
  test::fill_rect(boxed, 10.0, 0.0, 10.2, 30.0);
  Planner p2(boxed, default_config());
  ASSERT_TRUE(p2.set_goal({35.0, 10.0}));
  EXPECT_EQ(p2.plan(snapshot(X, {}, test::make_costmap(X.translation(), 8.0)), 0).status, PlanStatus::NoPath);
}

TEST(PlanStatus, Names) {
  EXPECT_STREQ(to_string(PlanStatus::Ok), "ok");
  EXPECT_STREQ(to_string(PlanStatus::GoalReached), "goal_reached");
  EXPECT_STREQ(to_string(PlanStatus::Stuck), "stuck");
  EXPECT_STREQ(to_string(PlanStatus::NoPose), "no_pose");
}

}  // namespace
}  // namespace carenav::planning
