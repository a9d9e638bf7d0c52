// GDWA+MO's constraint: trajectories that meet people predicted at constant velocity
// are rejected. Hand-made batches from the origin heading +x, 0.1 s steps over 3 s.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "carenav/planning/critics/moving_obstacle_critic.hpp"
#include "carenav/planning/dwa.hpp"
#include "carenav/planning/planner_registry.hpp"
#include "planning_test_worlds.hpp"

namespace carenav::planning {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRobotRadius = 0.4;  // footprint 0.3 + padding 0.1

/// Trajectories 0: straight at 0.8 m/s, 1: straight at 0.3 m/s, 2: a left arc at
/// 0.5 m/s, 1.0 rad/s, 3: standing still; all from the origin heading +x.
struct Fixture {
  explicit Fixture(const MovingObstaclesConfig& c = {}) : batch(4, 30, 0.1), critic(c, kRobotRadius, 4, 30) {
    batch.set_arc(0, {}, 0.8, 0.0);
    batch.set_arc(1, {}, 0.3, 0.0);
    batch.set_arc(2, {}, 0.5, 1.0);
    batch.set_arc(3, {}, 0.0, 0.0);
    ctx.world = &world;
  }
  PersonEstimate& add(double x, double y, double vx, double vy, double radius = 0.25) {
    PersonEstimate p;
    p.id = static_cast<std::uint32_t>(world.people.size() + 1);
    p.p_map = {x, y};
    p.v_map = {vx, vy};
    p.radius = radius;
    world.people.push_back(p);
    return world.people.back();
  }
  int run() { return critic.reject(batch, ctx, batch.valid); }
  bool valid(int i) const { return batch.valid[static_cast<std::size_t>(i)] != 0; }

  TrajectoryBatch batch;
  MovingObstacleCritic critic;
  estimation::WorldSnapshot world;
  CriticContext ctx;
};

TEST(MovingObstacleCritic, NoPeopleRejectsNothing) {
  Fixture f;
  EXPECT_EQ(f.run(), 0);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(f.valid(i));
  f.ctx.world = nullptr;
  EXPECT_EQ(f.run(), 0);
}

TEST(MovingObstacleCritic, PersonApproachingHeadOnRejectsTheStraightTrajectory) {
  Fixture f;
  // 4 m ahead, walking towards the robot at 1.5 m/s: at 0.8 m/s they meet within 1.5 s.
  f.add(4.0, 0.0, -1.5, 0.0);
  const int rejected = f.run();
  EXPECT_FALSE(f.valid(0));
  EXPECT_FALSE(f.valid(1));  // slower, still met (the person keeps walking)
  EXPECT_FALSE(f.valid(3));  // standing still in their way is met too
  EXPECT_TRUE(f.valid(2));   // the arc turns away: it stays on a 0.5 m circle left of the person's line
  EXPECT_EQ(rejected, 3);
  EXPECT_EQ(f.critic.stats().rejected, 3u);
  EXPECT_EQ(f.critic.stats().people_checked, 1u);
}

TEST(MovingObstacleCritic, TheSameGeometryWithoutPredictionIsNotRejected) {
  // The control of the test above: the person standing 4 m ahead is out of reach of
  // every trajectory (0.8 m/s × 3 s = 2.4 m < 4 − 0.4 − 0.25 − 0.1).
  Fixture f;
  f.add(4.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(f.run(), 0);
}

TEST(MovingObstacleCritic, PersonMovingAwayIsNotRejected) {
  Fixture f;
  f.add(1.6, 0.0, 1.0, 0.0);  // ahead, walking away faster than the robot drives
  EXPECT_EQ(f.run(), 0);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(f.valid(i));
}

TEST(MovingObstacleCritic, ZeroVelocityIsAStaticCheck) {
  Fixture f;
  f.add(2.0, 0.0, 0.0, 0.0);  // standing 2 m ahead
  EXPECT_EQ(f.run(), 1);
  EXPECT_FALSE(f.valid(0));  // reaches 2.4 m
  EXPECT_TRUE(f.valid(1));   // reaches 0.9 m: 1.1 m > 0.75 m threshold
  EXPECT_TRUE(f.valid(3));
}

TEST(MovingObstacleCritic, ThresholdIsFootprintPlusPersonRadiusPlusMargin) {
  // Standing beside the straight line at lateral offset d: rejected iff d < 0.4 + 0.25 + 0.1.
  for (const double d : {0.74, 0.76}) {
    Fixture f;
    f.add(1.0, d, 0.0, 0.0);
    (void)f.run();
    EXPECT_EQ(f.valid(0), d >= 0.75) << "offset " << d;
  }
}

TEST(MovingObstacleCritic, OnlyTheHorizonIsChecked) {
  // Head-on from 5.5 m at 1 m/s: the 0.8 m/s trajectory meets them after 2.6 s.
  MovingObstaclesConfig c;
  c.horizon_s = 2.0;
  Fixture f(c);
  f.add(5.5, 0.0, -1.0, 0.0);
  EXPECT_EQ(f.run(), 0);
  Fixture g;  // the default 3 s horizon sees it
  g.add(5.5, 0.0, -1.0, 0.0);
  EXPECT_EQ(g.run(), 1);
  EXPECT_FALSE(g.valid(0));
}

TEST(MovingObstacleCritic, PredictionStartsAtThePeopleStamp) {
  // Observed 0.5 s before the rollout starts while walking +y at 1 m/s: by the rollout
  // they are 0.5 m further on, clear of the line they were about to leave.
  Fixture f;
  f.add(1.0, 0.3, 0.0, 1.0);
  f.world.people_stamp = from_seconds(10.0);
  f.ctx.rollout_start = from_seconds(10.5);
  (void)f.run();
  EXPECT_TRUE(f.valid(1));  // 0.3 m/s: at x = 1.0 at 3.3 s, the person is long gone
  Fixture g;  // observed at the rollout start: still in the way of the first steps
  g.add(0.6, 0.3, 0.0, 0.2);
  (void)g.run();
  EXPECT_FALSE(g.valid(1));
}

TEST(MovingObstacleCritic, StaleObservationsAreIgnoredAndCounted) {
  Fixture f;
  f.add(1.0, 0.0, 0.0, 0.0);
  f.world.people_stamp = 0;
  f.ctx.rollout_start = from_seconds(1.5);  // older than max_age_s = 1 s
  EXPECT_EQ(f.run(), 0);
  EXPECT_EQ(f.critic.stats().ignored_stale, 1u);
}

TEST(MovingObstacleCritic, PersonAlreadyTooCloseOnlyForbidsGettingCloser) {
  Fixture f;
  f.add(-0.6, 0.0, 0.0, 0.0);  // standing 0.6 m behind the robot (< 0.75 m)
  EXPECT_EQ(f.run(), 0);       // driving forward moves away; standing still keeps the distance
  Fixture g;
  g.add(0.6, 0.0, 0.0, 0.0);  // 0.6 m ahead: every forward trajectory gets closer
  (void)g.run();
  EXPECT_FALSE(g.valid(0));
  EXPECT_FALSE(g.valid(1));
  EXPECT_TRUE(g.valid(3));  // standing still does not get closer
}

TEST(MovingObstacleCritic, BadPeopleAreCountedAndNeverProduceNaN) {
  Fixture f;
  f.add(kNaN, 0.0, 0.0, 0.0);                           // position unknown: ignored
  f.add(1.0, 0.0, 0.0, 0.0).cov(0, 0) = 1e6;            // position σ 1 km: ignored
  f.add(1.0, 0.0, 0.0, 0.0).cov(1, 1) = kNaN;           // NaN covariance: ignored
  f.add(2.0, 3.0, kNaN, 0.0);                           // velocity unknown: checked as standing (out of reach)
  f.add(2.0, -3.0, 0.0, -1.0).cov(2, 2) = 1e6;          // velocity untrusted: standing (out of reach)
  f.add(6.0, 0.0, 0.0, 0.0, kNaN);                      // radius NaN → 0, out of reach
  f.add(6.0, 0.0, 0.0, 0.0, -1.0);                      // negative radius → 0
  EXPECT_EQ(f.run(), 0);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(f.valid(i));
  const auto& s = f.critic.stats();
  EXPECT_EQ(s.people_seen, 7u);
  EXPECT_EQ(s.ignored_position, 1u);
  EXPECT_EQ(s.ignored_uncertain, 2u);
  EXPECT_EQ(s.velocity_untrusted, 2u);
  EXPECT_EQ(s.bad_radius, 2u);
}

TEST(MovingObstacleCritic, NaNVelocityStillAvoidsThePersonsPosition) {
  Fixture f;
  f.add(2.0, 0.0, kNaN, kNaN);  // as the standing person of ZeroVelocityIsAStaticCheck
  EXPECT_EQ(f.run(), 1);
  EXPECT_FALSE(f.valid(0));
  EXPECT_EQ(f.critic.stats().velocity_untrusted, 1u);
}

TEST(MovingObstacleCritic, InvalidTrajectoriesStayInvalidAndAreNotCounted) {
  Fixture f;
  f.batch.valid[0] = 0;  // e.g. a wall
  f.add(4.0, 0.0, -1.5, 0.0);
  EXPECT_EQ(f.run(), 2);  // 1 and 3; 0 was already out
  EXPECT_FALSE(f.valid(0));
}

TEST(MovingObstacleCritic, ScoreCostsLessRoomToPredictedPeopleMore) {
  Fixture f;
  std::vector<double> cost(4, 7.0);
  f.critic.score(f.batch, f.ctx, cost);  // reject() has not seen this batch: no gaps
  EXPECT_EQ(cost[0], 0.0);
  f.add(1.2, -1.3, 0.0, 0.0);  // standing right of the line, 1.3 m off it
  EXPECT_EQ(f.run(), 0);
  f.batch.valid[3] = 0;  // invalid ones keep their entry
  std::fill(cost.begin(), cost.end(), 7.0);
  f.critic.score(f.batch, f.ctx, cost);
  // 0.8 m/s passes x = 1.2: least room 1.3 − 0.75 = 0.55 m → (1 − 0.55) / 1 (saturation
  // 1 m); 0.3 m/s stops short at x = 0.9; the left arc keeps more room still.
  EXPECT_NEAR(cost[0], 0.45, 1e-9);
  EXPECT_NEAR(cost[1], 1.0 - (std::hypot(0.3, 1.3) - 0.75), 1e-9);
  EXPECT_GE(cost[2], 0.0);
  EXPECT_LT(cost[2], cost[0]);
  EXPECT_EQ(cost[3], 7.0);
  EXPECT_EQ(f.critic.weight(), MovingObstaclesConfig{}.weight);
  f.world.people.clear();  // nobody: no cost
  EXPECT_EQ(f.run(), 0);
  f.critic.score(f.batch, f.ctx, cost);
  EXPECT_EQ(cost[0], 0.0);
}

TEST(MovingObstacleCritic, BadConfigIsAConfigErrorNamingTheKey) {
  MovingObstaclesConfig c;
  c.margin = -0.1;
  c.horizon_s = kNaN;
  try {
    MovingObstacleCritic critic(c, kRobotRadius, 4, 30);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("moving_obstacles.margin = -0.1: must be finite and >= 0 (m)"), std::string::npos) << m;
    EXPECT_NE(m.find("moving_obstacles.horizon_s = nan"), std::string::npos) << m;
  }
}

// --- in the planner ---------------------------------------------------------

/// A 3 m wide corridor; the robot at (2, 1.6) heading +x driving 0.5 m/s; goal far ahead.
struct CorridorWorld {
  explicit CorridorWorld(const std::string& variant) : map(test::corridor_map(20.0, 3.0, 0.05, 0.1)) {
    cfg.variant = variant;
    cfg.footprint.radius = kRobotRadius;
    cfg.global.nf.robot_radius = kRobotRadius;
    planner = std::make_unique<Planner>(map, cfg);
    EXPECT_TRUE(planner->set_goal({18.0, 1.6}));
    world.pose_valid = true;
    world.X_map_base = {2.0, 1.6, 0.0};
    world.velocity = {0.5, 0.0};
    world.stamp = world.laser_stamp = world.people_stamp = from_seconds(1.0);
    world.costmap = test::make_costmap(world.X_map_base.translation(), 8.0);
    test::finalise(world.costmap, kRobotRadius);
  }
  void person(double x, double y, double vx, double vy) {
    PersonEstimate p;
    p.p_map = {x, y};
    p.v_map = {vx, vy};
    p.radius = 0.25;
    world.people.push_back(p);
  }
  PlanResult plan() { return planner->plan(world, from_seconds(1.0)); }

  OccupancyGrid map;
  PlannerConfig cfg;
  std::unique_ptr<Planner> planner;
  estimation::WorldSnapshot world;
};

TEST(MovingObstaclesInPlanner, GdwaMoSwervesFromAPersonWalkingHeadOnGdwaDoesNot) {
  CorridorWorld mo("gdwa-mo"), plain("gdwa");
  // 4.5 m ahead, 0.5 m to the left, walking at the robot at 1 m/s.
  constexpr double kPx = 6.5, kPy = 2.1;
  for (auto* w : {&mo, &plain}) w->person(kPx, kPy, -1.0, 0.0);
  const PlanResult a = mo.plan();
  const PlanResult b = plain.plan();
  ASSERT_EQ(b.status, PlanStatus::Ok);
  EXPECT_EQ(b.rejected_by_critics, 0);
  EXPECT_NEAR(b.cmd.w, 0.0, 0.15);  // people are invisible to gdwa without the costmap
  EXPECT_GT(a.rejected_by_critics, 0);
  EXPECT_LT(a.valid_trajectories, b.valid_trajectories);
  ASSERT_EQ(a.status, PlanStatus::Ok);
  EXPECT_LT(a.cmd.w, -0.05);  // turns right, away from the person's line
  {
    // The chosen trajectory keeps the threshold from the predicted person at every step.
    const auto& batch = mo.planner->trajectories();
    for (int k = 0; k < batch.steps; ++k) {
      const double t = 0.08 + (k + 1) * batch.dt;  // rollout starts after the actuation latency
      const Eigen::Vector2d q(kPx - t, kPy);
      const Eigen::Vector2d r(batch.x[batch.at(a.best_index, k)], batch.y[batch.at(a.best_index, k)]);
      EXPECT_GE((r - q).norm(), kRobotRadius + 0.25 + 0.1 - 1e-9) << "step " << k;
    }
  }
}

TEST(MovingObstaclesInPlanner, NoRotationIntoAPredictedPersonWhenEverythingIsRejected) {
  // Facing away from the goal, driving 0.8 m/s at the corridor's end wall 1.5 m
  // ahead: no command in the window can stop in time, so the fallback rotates toward
  // the path — unless a person is predicted to reach the robot while it turns.
  auto scene = [](const std::string& variant, double person_vx) {
    CorridorWorld w(variant);
    w.world.X_map_base = {2.0, 1.6, 3.14159};
    w.world.velocity = {0.8, 0.0};
    w.person(2.9, 1.6, person_vx, 0.0);  // 0.9 m behind the robot
    return w.plan();
  };
  const PlanResult plain = scene("gdwa", -1.5);
  EXPECT_EQ(plain.valid_trajectories, 0);
  EXPECT_EQ(plain.status, PlanStatus::Rotating);  // gdwa does not see the person
  const PlanResult approaching = scene("gdwa-mo", -1.5);  // walking at the robot at 1.5 m/s
  EXPECT_EQ(approaching.valid_trajectories, 0);
  EXPECT_EQ(approaching.status, PlanStatus::Stopped);
  EXPECT_EQ(approaching.cmd.w, 0.0);
  const PlanResult leaving = scene("gdwa-mo", 1.5);  // walking away
  EXPECT_EQ(leaving.valid_trajectories, 0);
  EXPECT_EQ(leaving.status, PlanStatus::Rotating);
  EXPECT_NE(leaving.cmd.w, 0.0);
}

}  // namespace
}  // namespace carenav::planning
