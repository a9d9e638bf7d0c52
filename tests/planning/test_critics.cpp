#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "carenav/planning/critics/clearance_critic.hpp"
#include "carenav/planning/critics/heading_critic.hpp"
#include "carenav/planning/critics/nf_progress_critic.hpp"
#include "carenav/planning/critics/oscillation_critic.hpp"
#include "carenav/planning/critics/speed_critic.hpp"
#include "carenav/planning/dwa.hpp"
#include "carenav/planning/navigation_function.hpp"
#include "planning_test_worlds.hpp"

namespace carenav::planning {
namespace {

constexpr double kSentinel = 42.0;

/// n single-pose trajectories, all valid, costs pre-filled with a sentinel.
struct Batch {
  explicit Batch(int n) : b(n, 1, 0.1), cost(static_cast<std::size_t>(n), kSentinel) {
    std::fill(b.valid.begin(), b.valid.end(), 1);
  }
  void end(int i, double x, double y, double yaw) {
    b.x[static_cast<std::size_t>(i)] = x;
    b.y[static_cast<std::size_t>(i)] = y;
    b.yaw[static_cast<std::size_t>(i)] = yaw;
  }
  TrajectoryBatch b;
  std::vector<double> cost;
};

TEST(NfProgressCritic, RanksByNavigationFunctionGainOverAFixedScale) {
  const auto map = test::empty_map(100, 20, 0.1);
  NavigationFunctionConfig c;
  c.robot_radius = 0.0;
  c.clearance_weight = 0.0;
  c.unknown_is_free = true;
  NavigationFunction nf(map, c);
  const Eigen::Vector2d goal = map.geometry.centre(90, 10);
  ASSERT_TRUE(nf.compute(goal));
  Batch t(4);
  const Eigen::Vector2d robot = map.geometry.centre(10, 10);  // NF = 8.0
  t.end(0, robot.x() + 2.4, robot.y(), 0);  // 2.4 m closer
  t.end(1, robot.x() + 1.0, robot.y(), 0);
  t.end(2, robot.x() - 1.0, robot.y(), 0);  // away
  t.end(3, -5.0, robot.y(), 0);             // off the map: no NF
  t.b.valid[1] = 1;
  CriticContext ctx;
  ctx.nf = &nf;
  ctx.nf_start = nf.value_at(robot);
  ASSERT_NEAR(ctx.nf_start, 8.0, 1e-9);
  NfProgressCritic critic(1.0, 2.4, 5.0);
  critic.score(t.b, ctx, t.cost);
  EXPECT_NEAR(t.cost[0], -1.0, 1e-9);
  EXPECT_NEAR(t.cost[1], -1.0 / 2.4, 1e-9);
  EXPECT_NEAR(t.cost[2], 1.0 / 2.4, 1e-9);
  EXPECT_EQ(t.cost[3], 5.0);
  EXPECT_EQ(critic.name(), "nf_progress");
}

TEST(SpeedCritic, PrefersFastForwardMotion) {
  Batch t(4);
  t.b.v = {0.8, 0.4, 0.0, -0.2};
  t.b.valid[3] = 0;
  SpeedCritic critic(0.3, 0.8);
  critic.score(t.b, {}, t.cost);
  EXPECT_DOUBLE_EQ(t.cost[0], 0.0);
  EXPECT_DOUBLE_EQ(t.cost[1], 0.5);
  EXPECT_DOUBLE_EQ(t.cost[2], 1.0);
  EXPECT_EQ(t.cost[3], kSentinel);  // invalid: untouched
}

TEST(HeadingCritic, MeasuresEndHeadingAgainstTheDirectionToTheLocalGoal) {
  Batch t(4);
  t.end(0, 0, 0, 0.5);
  t.end(1, 0, 0, 0.5 + std::numbers::pi / 2);
  t.end(2, 0, 0, 0.5 - std::numbers::pi);
  t.end(3, 0, 0, 0.5 + 4 * std::numbers::pi);  // unwrapped yaw is fine
  CriticContext ctx;
  ctx.heading_to_local_goal = 0.5;
  HeadingCritic critic(0.2);
  critic.score(t.b, ctx, t.cost);
  EXPECT_NEAR(t.cost[0], 0.0, 1e-12);
  EXPECT_NEAR(t.cost[1], 0.5, 1e-12);
  EXPECT_NEAR(t.cost[2], 1.0, 1e-12);
  EXPECT_NEAR(t.cost[3], 0.0, 1e-12);
}

TEST(ClearanceCritic, FallsLinearlyAndSaturates) {
  Batch t(5);
  t.b.min_clearance = {0.0, 0.25, 0.5, 2.0, std::numeric_limits<double>::infinity()};
  ClearanceCritic critic(0.3, 1.0);
  critic.score(t.b, {}, t.cost);
  EXPECT_DOUBLE_EQ(t.cost[0], 1.0);
  EXPECT_DOUBLE_EQ(t.cost[1], 0.75);
  EXPECT_DOUBLE_EQ(t.cost[2], 0.5);
  EXPECT_DOUBLE_EQ(t.cost[3], 0.0);
  EXPECT_DOUBLE_EQ(t.cost[4], 0.0);
}

TEST(OscillationCritic, PenalisesReversalsOfRecentSigns) {
  Batch t(5);
  t.b.w = {0.3, -0.3, -0.01, 0.0, -0.3};
  t.b.v = {0.5, 0.5, 0.5, -0.2, -0.2};
  CriticContext ctx;
  ctx.recent_w_sign = 1;
  ctx.recent_v_sign = 1;
  OscillationCritic critic(0.5, 0.02, 0.05);
  critic.score(t.b, ctx, t.cost);
  EXPECT_EQ(t.cost[0], 0.0);
  EXPECT_EQ(t.cost[1], 1.0);
  EXPECT_EQ(t.cost[2], 0.0);  // below epsilon: no sign
  EXPECT_EQ(t.cost[3], 1.0);  // reversing v
  EXPECT_EQ(t.cost[4], 2.0);
  ctx.recent_w_sign = 0;  // no recent history: nothing to penalise
  ctx.recent_v_sign = 0;
  critic.score(t.b, ctx, t.cost);
  for (double c : t.cost) EXPECT_EQ(c, 0.0);
}

class ForbidLeftTurns final : public Critic {
 public:
  ForbidLeftTurns() : Critic("no_left", 100.0) {}
  void score(const TrajectoryBatch& b, const CriticContext&, std::span<double> cost) const override {
    for (int i = 0; i < b.count; ++i) cost[static_cast<std::size_t>(i)] = b.w[static_cast<std::size_t>(i)] > 0.0 ? 1.0 : 0.0;
  }
};

TEST(CriticRegistry, FindsByNameRejectsDuplicatesAndDrivesSelection) {
  const auto map = test::corridor_map(20.0, 10.0);
  Planner planner(map, PlannerConfig{});
  for (const char* name : {"nf_progress", "speed", "heading", "clearance", "oscillation"}) {
    EXPECT_NE(planner.critics().find(name), nullptr) << name;
  }
  EXPECT_EQ(planner.critics().find("nope"), nullptr);
  EXPECT_THROW(planner.add_critic(std::make_unique<SpeedCritic>(1.0, 0.8)), ConfigError);
  EXPECT_THROW(planner.add_critic(nullptr), ConfigError);

  ASSERT_TRUE(planner.set_goal({15.0, 8.0}));  // up and to the left of the robot
  const Pose2 X{3.0, 3.0, 0.0};
  estimation::WorldSnapshot w;
  w.pose_valid = true;
  w.X_map_base = X;
  w.costmap = test::make_costmap(X.translation(), 8.0);
  auto r = planner.plan(w, 0);
  ASSERT_EQ(r.status, PlanStatus::Ok);
  EXPECT_GT(r.cmd.w, 0.0);
  // The raw costs of each critic are kept for the last cycle.
  EXPECT_DOUBLE_EQ(planner.critic_costs(1)[static_cast<std::size_t>(r.best_index)],
                   (0.8 - r.cmd.v) / 0.8);

  planner.add_critic(std::make_unique<ForbidLeftTurns>());
  r = planner.plan(w, kNsPerSecond);
  EXPECT_LE(r.cmd.w, 0.0);
  planner.critics().find("no_left")->set_enabled(false);
  r = planner.plan(w, 2 * kNsPerSecond);
  EXPECT_GT(r.cmd.w, 0.0);
}

}  // namespace
}  // namespace carenav::planning
