// The probabilistic planner's critic (pa, pa-beta): risks, cost policies, the
// unexplored times, the rejection bound and its safety rule, static obstacles
// under pose uncertainty, bad tracks, and the planner around it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "carenav/planning/critics/collision_probability_critic.hpp"
#include "carenav/planning/dwa.hpp"
#include "carenav/planning/planner_registry.hpp"
#include "planning_test_worlds.hpp"

namespace carenav::planning {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Footprint disc(double r = 0.4) {
  Footprint f;
  f.radius = r;
  return f;
}

/// Trajectories from (1, 5) heading +x: 0 straight 0.8 m/s, 1 left arc, 2 right
/// arc, 3 standing; a free 8 m costmap and an empty static map around them.
struct Fixture {
  explicit Fixture(CollisionProbabilityConfig c = {}, bool marginal = true, Footprint fp = disc())
      : map(test::empty_map(200, 200, 0.05)), nf(map, NavigationFunctionConfig{}), batch(4, 30, 0.1),
        critic(c, marginal, fp, 4, 30, 0.1) {
    const Pose2 start{1.0, 5.0, 0.0};
    batch.set_arc(0, start, 0.8, 0.0);
    batch.set_arc(1, start, 0.6, 1.0);
    batch.set_arc(2, start, 0.6, -1.0);
    batch.set_arc(3, start, 0.0, 0.0);
    world.pose_valid = true;
    world.X_map_base = start;
    world.pose_cov = PoseCovariance::Identity() * 1e-4;
    world.costmap = test::make_costmap({1.0, 5.0}, 8.0);
    test::finalise(world.costmap, 0.3);
    ctx.world = &world;
    ctx.nf = &nf;
    ctx.X_map_base = start;
  }
  PersonEstimate& add(double x, double y, double vx, double vy, double sigma = 0.05) {
    PersonEstimate p;
    p.id = static_cast<std::uint32_t>(world.people.size() + 1);
    p.p_map = {x, y};
    p.v_map = {vx, vy};
    p.cov = Eigen::Matrix4d::Identity() * sigma * sigma;
    p.radius = 0.25;
    world.people.push_back(p);
    return world.people.back();
  }
  int run() {
    std::fill(batch.valid.begin(), batch.valid.end(), std::uint8_t{1});
    // set_arc leaves the clearance infinite; the planner's rollout measures it, and the
    // static model skips trajectories whose clearance no sigma point can bridge.
    std::fill(batch.min_clearance.begin(), batch.min_clearance.end(), 0.0);
    return critic.reject(batch, ctx, batch.valid);
  }
  double risk(int i) const { return critic.risk()[static_cast<std::size_t>(i)]; }
  /// The first candidate still valid (the safety rule's choice), −1 if none.
  int kept() const {
    for (int i = 0; i < batch.count; ++i) {
      if (batch.valid[static_cast<std::size_t>(i)]) return i;
    }
    return -1;
  }
  /// Surrounded: someone close on every side, walking in.
  void surround() {
    add(1.9, 5.0, -0.5, 0.0);
    add(1.0, 5.9, 0.0, -0.5);
    add(1.0, 4.1, 0.0, 0.5);
    add(0.1, 5.0, 0.5, 0.0);
  }
  int valid_count() const { return static_cast<int>(std::count(batch.valid.begin(), batch.valid.end(), 1)); }

  OccupancyGrid map;
  NavigationFunction nf;
  TrajectoryBatch batch;
  CollisionProbabilityCritic critic;
  estimation::WorldSnapshot world;
  CriticContext ctx;
};

TEST(CollisionProbabilityCritic, NobodyNothingRiskFree) {
  Fixture f;
  EXPECT_EQ(f.run(), 0);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(f.risk(i), 0.0);
  EXPECT_FALSE(f.critic.safety_fallback());
}

TEST(CollisionProbabilityCritic, HeadOnPersonMakesDrivingStraightRiskiest) {
  CollisionProbabilityConfig c;
  c.reject_above = 1.0;  // score only
  for (const char* policy : {"trajectory", "step"}) {
    c.policy = policy;
    Fixture f(c);
    f.add(4.5, 5.0, -1.0, 0.0);
    EXPECT_EQ(f.run(), 0);
    EXPECT_GT(f.risk(0), std::string(policy) == "step" ? 0.2 : 0.5) << policy;
    EXPECT_LT(f.risk(1), f.risk(0)) << policy;
    EXPECT_LT(f.risk(2), f.risk(0)) << policy;
    std::vector<double> cost(4, -1.0);
    f.critic.score(f.batch, f.ctx, cost);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(cost[static_cast<std::size_t>(i)], f.risk(i));
  }
}

TEST(CollisionProbabilityCritic, StepPolicyDiscountsLateContact) {
  // The same person met late: the discounted sum weighs it less than the trajectory
  // probability does; met early, both see it.
  CollisionProbabilityConfig t, s;
  t.reject_above = s.reject_above = 1.0;
  t.unexplored = s.unexplored = false;
  t.policy = "trajectory";
  s.policy = "step";
  s.step_discount = 0.8;
  Fixture ft(t), fs(s);
  for (Fixture* f : {&ft, &fs}) f->add(3.6, 5.0, 0.0, 0.0);  // reached after ~2 s straight
  ft.run();
  fs.run();
  EXPECT_GT(ft.risk(0), 0.5);
  EXPECT_LT(fs.risk(0), 0.5 * ft.risk(0));
}

TEST(CollisionProbabilityCritic, UnexploredTimesAddRiskBeyondTheHorizon) {
  CollisionProbabilityConfig on, off;
  on.reject_above = off.reject_above = 1.0;
  on.policy = off.policy = "trajectory";  // the step policy discounts beyond-horizon risk by γ^N
  off.unexplored = false;
  Fixture a(on), b(off);
  for (Fixture* f : {&a, &b}) f->add(4.6, 5.0, 0.0, 0.0);  // just beyond the straight 2.4 m
  a.run();
  b.run();
  EXPECT_GT(a.risk(0), b.risk(0) + 0.01);
  for (int i = 0; i < 4; ++i) EXPECT_GE(a.risk(i), b.risk(i) - 1e-12);
}

TEST(CollisionProbabilityCritic, RiskEndsAtTheGoal) {
  // Goal 1 m ahead on the straight line, a person standing 1 m beyond it: the straight
  // candidate arrives at step 9 (0.8 m/s, tolerance 0.25 m) and stops there, so the
  // steps after it (and the unexplored times) are not its risk.
  for (const char* policy : {"step", "trajectory"}) {
    CollisionProbabilityConfig on, off;
    on.policy = off.policy = policy;
    on.reject_above = off.reject_above = 1.0;
    off.until_goal = false;
    Fixture a(on), b(off), no_goal(on);
    for (Fixture* f : {&a, &b}) {
      f->ctx.goal_map = {2.0, 5.0};
      f->ctx.goal_tolerance = 0.25;
    }
    no_goal.ctx.goal_map = {2.0, 5.0};  // tolerance 0: the planner has no goal
    for (Fixture* f : {&a, &b, &no_goal}) {
      f->add(3.0, 5.0, 0.0, 0.0);
      f->run();
    }
    EXPECT_GT(b.risk(0), 0.05) << policy;
    EXPECT_LT(a.risk(0), 0.5 * b.risk(0)) << policy;
    EXPECT_GT(a.risk(0), 0.0) << policy;  // the steps up to the goal still count
    for (int i = 1; i < 4; ++i) EXPECT_EQ(a.risk(i), b.risk(i)) << policy << " " << i;  // never at the goal
    for (int i = 0; i < 4; ++i) EXPECT_EQ(no_goal.risk(i), b.risk(i)) << policy << " " << i;
    EXPECT_EQ(a.critic.stats().goal_cycles, 1u);
    EXPECT_EQ(a.critic.stats().goal_trajectories, 1u);
    EXPECT_EQ(b.critic.stats().goal_cycles, 0u);
  }
}

TEST(CollisionProbabilityCritic, RiskToTheGoalIsExactWithTheEarlyExit) {
  // The early exit cuts on the whole horizon's risk; near the goal the candidates are
  // evaluated in full, so the decisions are those of the full evaluation.
  CollisionProbabilityConfig fast, full;
  fast.reject_above = full.reject_above = 0.3;
  full.early_exit = false;
  Fixture a(fast), b(full);
  for (Fixture* f : {&a, &b}) {
    f->ctx.goal_map = {2.0, 5.0};
    f->ctx.goal_tolerance = 0.25;
    f->add(2.9, 5.0, 0.0, 0.0);
    f->add(2.0, 6.2, 0.0, -0.3);
  }
  EXPECT_EQ(a.run(), b.run());
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(a.risk(i), b.risk(i)) << i;
    EXPECT_EQ(a.batch.valid[static_cast<std::size_t>(i)], b.batch.valid[static_cast<std::size_t>(i)]) << i;
  }
  EXPECT_EQ(a.critic.stats().cut, 0u);
}

TEST(CollisionProbabilityCritic, RejectsAboveTheBoundAndKeepsTheRest) {
  // The risks first (nothing rejected), then a bound between the least and the most risky.
  CollisionProbabilityConfig c;
  c.reject_above = 1.0;
  Fixture probe(c);
  probe.add(2.6, 5.0, 0.0, 0.0);  // standing where the straight trajectory ends
  probe.run();
  const double lo = std::min({probe.risk(0), probe.risk(1), probe.risk(2), probe.risk(3)});
  const double hi = std::max({probe.risk(0), probe.risk(1), probe.risk(2), probe.risk(3)});
  ASSERT_LT(lo + 0.05, hi);
  EXPECT_EQ(hi, probe.risk(0));
  c.reject_above = 0.5 * (lo + hi);
  Fixture f(c);
  f.add(2.6, 5.0, 0.0, 0.0);
  const int rejected = f.run();
  EXPECT_GE(rejected, 1);
  EXPECT_FALSE(f.batch.valid[0]);
  EXPECT_FALSE(f.critic.safety_fallback());
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(f.batch.valid[static_cast<std::size_t>(i)] != 0, f.risk(i) <= c.reject_above) << i;
  }
}

TEST(CollisionProbabilityCritic, SafetyRuleKeepsTheLeastRiskyWhenAllExceedTheBound) {
  CollisionProbabilityConfig c;
  c.reject_above = 0.05;
  c.fallback_margin = 0.0;
  Fixture f(c);
  f.surround();
  f.run();
  EXPECT_TRUE(f.critic.safety_fallback());
  ASSERT_EQ(f.valid_count(), 1);
  const int kept = f.kept();
  for (int i = 0; i < 4; ++i) {
    EXPECT_GT(f.risk(i), 0.05);
    EXPECT_LE(f.risk(kept), f.risk(i));
  }
  EXPECT_EQ(f.critic.stats().fallbacks, 1u);
}

TEST(CollisionProbabilityCritic, SafetyRulePrefersTheSlowestOfTheNearlyLeastRisky) {
  // Someone coming head-on just left of the line: the right arc (2) is the least
  // risky and standing (3) close behind it;
  // within a margin wider than the gap the rule brakes; with one below it, it
  // keeps the least risky.
  const auto scene = [](Fixture& f) { f.add(4.0, 5.3, -0.9, 0.0); };
  CollisionProbabilityConfig c;
  c.reject_above = 1e-3;
  c.fallback_margin = 0.0;
  Fixture exact(c);
  scene(exact);
  exact.run();
  ASSERT_TRUE(exact.critic.safety_fallback());
  int least = 0;
  for (int i = 1; i < 4; ++i) {
    if (exact.risk(i) < exact.risk(least)) least = i;
  }
  ASSERT_NE(least, 3) << "the scene must make standing not the least risky";
  EXPECT_TRUE(exact.batch.valid[static_cast<std::size_t>(least)]);
  const double gap = exact.risk(3) - exact.risk(least);
  ASSERT_GT(gap, 0.0);
  c.fallback_margin = std::min(1.0, gap + 1e-6);
  Fixture wide(c);
  scene(wide);
  wide.run();
  EXPECT_TRUE(wide.critic.safety_fallback());
  ASSERT_EQ(wide.valid_count(), 1);
  EXPECT_TRUE(wide.batch.valid[3]) << "the standing command is within the margin: it must be kept";
  c.fallback_margin = 0.5 * gap;
  Fixture narrow(c);
  scene(narrow);
  narrow.run();
  EXPECT_FALSE(narrow.batch.valid[3]);
  // Bad margins are configuration errors naming the key.
  c.fallback_margin = -0.1;
  Validator v("collision_probability");
  c.validate(v);
  EXPECT_FALSE(v.ok());
}

TEST(CollisionProbabilityCritic, LatestContactRuleKeepsTheLongestContactFreeTime) {
  // Surrounded, every candidate past the bound: the rule keeps the candidate
  // whose expected contact-free time Σ_k Π_{m≤k} (1 − P_m) is the longest.
  CollisionProbabilityConfig c;
  c.reject_above = 0.05;
  c.fallback_rule = "latest_contact";
  c.early_exit = false;
  Fixture f(c);
  f.surround();
  f.run();
  ASSERT_TRUE(f.critic.safety_fallback());
  ASSERT_EQ(f.valid_count(), 1);
  const double longest = f.critic.contact_free_steps(f.batch, f.kept());
  for (int i = 0; i < 4; ++i) {
    const double t = f.critic.contact_free_steps(f.batch, i);
    EXPECT_GE(t, 0.0);
    EXPECT_LE(t, 31.0) << "30 steps and the time beyond";
    EXPECT_LE(t, longest) << i;
  }
  // Someone standing just ahead and left, close: the left arc meets them within
  // a few steps. Someone walking in from far ahead on the line: driving straight
  // meets them later but more surely. The two rules keep different candidates.
  const auto scene = [](Fixture& g) {
    g.add(1.6, 5.45, 0.0, 0.0, 0.03);
    g.add(4.5, 5.0, -1.2, 0.0, 0.03);
  };
  c.reject_above = 1e-3;
  Fixture latest(c);
  scene(latest);
  latest.run();
  c.fallback_rule = "least_risk";
  Fixture least(c);
  scene(least);
  least.run();
  ASSERT_TRUE(latest.critic.safety_fallback());
  ASSERT_TRUE(least.critic.safety_fallback());
  const int a = latest.kept(), b = least.kept();
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  for (int i = 0; i < 4; ++i) {
    EXPECT_LE(latest.critic.contact_free_steps(latest.batch, i), latest.critic.contact_free_steps(latest.batch, a));
    EXPECT_GE(least.risk(i), least.risk(b));
  }
  EXPECT_NE(a, b) << "the scene must tell the rules apart";
  // Not this critic's batch, or no such trajectory: nothing known.
  EXPECT_EQ(latest.critic.contact_free_steps(least.batch, 0), 0.0);
  EXPECT_EQ(latest.critic.contact_free_steps(latest.batch, 4), 0.0);
  // A bad rule is a configuration error naming the key.
  c.fallback_rule = "bravest";
  Validator v("collision_probability");
  c.validate(v);
  ASSERT_EQ(v.issues().size(), 1u);
  EXPECT_EQ(v.issues()[0].key, "collision_probability.fallback_rule");
}

TEST(CollisionProbabilityCritic, BadTracksGiveNoNaNAndPeopleInsideTheFootprintAreCertainContact) {
  CollisionProbabilityConfig c;
  c.reject_above = 1.0;
  Fixture f(c);
  f.add(kNaN, 5.0, 0.0, 0.0);
  f.add(3.0, 5.0, kNaN, 0.0);
  auto& indefinite = f.add(3.0, 6.0, 0.0, 0.0);
  indefinite.cov(0, 0) = -2.0;
  auto& huge = f.add(2.0, 4.0, 0.0, 0.0);
  huge.cov *= 1e14;
  f.add(1.05, 5.0, 0.0, 0.0);  // inside the footprint
  f.world.pose_cov(2, 2) = kNaN;
  f.run();
  for (int i = 0; i < 4; ++i) {
    ASSERT_FALSE(std::isnan(f.risk(i))) << i;
    EXPECT_GE(f.risk(i), 0.0);
    EXPECT_LE(f.risk(i), 1.0);
  }
  EXPECT_GT(f.risk(3), 0.99);  // standing on a person
  EXPECT_EQ(f.critic.stats().non_finite, 0u);
}

TEST(CollisionProbabilityCritic, StalePeopleAreIgnoredAndCounted) {
  CollisionProbabilityConfig c;
  c.max_age_s = 0.5;
  Fixture f(c);
  f.add(2.0, 5.0, 0.0, 0.0);
  f.ctx.rollout_start = 2 * kNsPerSecond;
  f.world.people_stamp = 0;
  f.run();
  EXPECT_EQ(f.risk(0), 0.0);
  EXPECT_EQ(f.critic.stats().stale_people, 1u);
}

TEST(CollisionProbabilityCritic, HistoryConditionsAWalkerAfterASecondOfSnapshots) {
  // pa's default: the critic keeps each person's velocity by id; from about a
  // second of snapshots on, a walker who kept their speed gets the posterior, which
  // expects them to keep walking: a walker from behind is riskier than the prior says.
  Fixture f;
  ASSERT_NE(f.critic.velocity_history(), nullptr);
  CollisionProbabilityConfig off;
  off.people.history_s = 0.0;
  Fixture g(off);
  EXPECT_EQ(g.critic.velocity_history(), nullptr);
  for (Fixture* x : {&f, &g}) x->add(-1.5, 5.0, 1.4, 0.0);
  for (int i = 0; i <= 10; ++i) {
    for (Fixture* x : {&f, &g}) {
      x->world.people_stamp = i * 100 * kNsPerMillisecond;
      x->ctx.rollout_start = x->world.people_stamp;
      x->run();
      x->run();  // the same snapshot twice: recorded once
    }
    EXPECT_EQ(f.critic.people_model().conditioned_people(), i >= 5 ? 1 : 0) << i;
  }
  EXPECT_EQ(f.critic.stats().conditioned, 12u);  // cycles 5..10, two calls each
  EXPECT_EQ(g.critic.stats().conditioned, 0u);
  EXPECT_GT(f.risk(3), g.risk(3) + 0.05) << "standing still, the walker from behind reaches the robot";
  // A stale snapshot is not recorded and conditions nobody.
  f.ctx.rollout_start = f.world.people_stamp + 5 * kNsPerSecond;
  f.run();
  EXPECT_EQ(f.critic.people_model().conditioned_people(), 0);
}

TEST(CollisionProbabilityCritic, StaticObstaclesUnderPoseUncertainty) {
  // A wall 0.55 m beside the straight path: clear of the nominal footprint (0.4 m),
  // hit by the sigma points once the pose is uncertain by 10 cm.
  CollisionProbabilityConfig c, off;
  c.reject_above = off.reject_above = 1.0;
  off.static_obstacles = false;
  for (const bool enabled : {true, false}) {
    Fixture f(enabled ? c : off);
    test::add_lethal_rect(f.world.costmap, 0.0, 5.55, 5.0, 5.8);
    test::finalise(f.world.costmap, 0.3);
    f.world.pose_cov = PoseCovariance::Zero();
    f.world.pose_cov(0, 0) = f.world.pose_cov(1, 1) = 0.1 * 0.1;
    f.run();
    if (enabled) {
      EXPECT_GT(f.risk(0), 0.1);
      EXPECT_LT(f.risk(2), f.risk(0));  // turning right, away from the wall
    } else {
      EXPECT_EQ(f.risk(0), 0.0);
    }
  }
}

TEST(CollisionProbabilityCritic, PolygonFootprintUsesTheConvexTest) {
  CollisionProbabilityConfig c;
  c.reject_above = 1.0;
  Footprint rect;
  rect.polygon = {{0.5, -0.25}, {0.5, 0.25}, {-0.3, 0.25}, {-0.3, -0.25}};
  rect.update_circumscribed();
  Fixture f(c, true, rect);
  // A post beside the path: between the inscribed (0.25) and circumscribed radii.
  test::add_lethal_disc(f.world.costmap, {2.0, 5.36}, 0.03);
  test::finalise(f.world.costmap, 0.25);
  f.world.pose_cov = PoseCovariance::Zero();
  f.world.pose_cov(0, 0) = f.world.pose_cov(1, 1) = 0.05 * 0.05;
  f.world.pose_cov(2, 2) = 0.1 * 0.1;
  f.run();
  EXPECT_GT(f.critic.people_model().people(), -1);
  EXPECT_GT(f.risk(0), 0.0);
}

TEST(CollisionProbabilityCritic, FixedBetaVariantsDiffer) {
  CollisionProbabilityConfig slow, fast;
  slow.reject_above = fast.reject_above = 1.0;
  slow.unexplored = fast.unexplored = false;
  slow.beta = 0.61;
  fast.beta = 1.59;
  Fixture a(slow, false), b(fast, false);
  // Walking across the path's end: a person who slows sooner (larger β) gets there less.
  for (Fixture* f : {&a, &b}) f->add(3.2, 7.5, 0.0, -1.2);
  a.run();
  b.run();
  EXPECT_GT(a.risk(0), b.risk(0));
}

TEST(CollisionProbabilityCritic, ConfigValidationNamesTheKey) {
  CollisionProbabilityConfig c;
  c.policy = "sometimes";
  c.reject_above = 0.0;
  Validator v;
  c.validate(v);
  ASSERT_EQ(v.issues().size(), 2u);
  EXPECT_EQ(v.issues()[0].key, "policy");
  EXPECT_EQ(v.issues()[1].key, "reject_above");
  EXPECT_THROW(CollisionProbabilityCritic(c, true, disc(), 4, 30, 0.1), ConfigError);
}

// --- the planner with pa ---

struct PaCorridor : ::testing::Test {
  OccupancyGrid map = test::corridor_map(20.0, 4.0, 0.05, 0.1);
  static PlannerConfig config(const char* variant = "pa") {
    PlannerConfig c;
    c.variant = variant;
    return c;
  }
  estimation::WorldSnapshot world(const Pose2& X, const Twist2& v) const { return test::open_world(X, v, 1e-4); }
  static PersonEstimate person(double x, double y, double vx, double vy) {
    PersonEstimate p;
    p.p_map = {x, y};
    p.v_map = {vx, vy};
    p.cov = Eigen::Matrix4d::Identity() * 0.0025;
    p.radius = 0.25;
    return p;
  }
};

TEST_F(PaCorridor, RegistryHasPaAndPaBetaThatNeedPeople) {
  for (const char* name : {"pa", "pa-beta"}) {
    const PlannerVariant* v = find_planner_variant(name);
    ASSERT_NE(v, nullptr) << name;
    EXPECT_TRUE(v->needs_people);
    Planner planner(map, config(name));
    EXPECT_NE(planner.critics().find(CollisionProbabilityCritic::kName), nullptr);
  }
}

TEST_F(PaCorridor, DrivesOnWhenNobodyIsAround) {
  Planner planner(map, config());
  ASSERT_TRUE(planner.set_goal({18.0, 2.1}));
  const PlanResult r = planner.plan(world({2.0, 2.1, 0.0}, {0.5, 0.0}), 0);
  EXPECT_EQ(r.status, PlanStatus::Ok);
  EXPECT_GT(r.cmd.v, 0.4);
}

TEST_F(PaCorridor, PersonWalkingAtTheRobotMakesItSlowOrSwerve) {
  Planner gdwa(map, config("gdwa")), pa(map, config());
  auto w = world({2.0, 2.1, 0.0}, {0.5, 0.0});
  w.people.push_back(person(4.0, 2.1, -1.0, 0.0));
  for (Planner* p : {&gdwa, &pa}) ASSERT_TRUE(p->set_goal({18.0, 2.1}));
  const PlanResult rg = gdwa.plan(w, 0), rp = pa.plan(w, 0);
  const auto* critic = static_cast<const CollisionProbabilityCritic*>(pa.critics().find(CollisionProbabilityCritic::kName));
  ASSERT_NE(critic, nullptr);
  ASSERT_GE(rp.best_index, 0);
  const auto risk = critic->risk();
  const double chosen = risk[static_cast<std::size_t>(rp.best_index)];
  EXPECT_FALSE(std::isnan(rp.best_cost));
  if (rp.status == PlanStatus::MinRisk) {
    // Nothing under the bound: the slowest of those within the margin of the least
    // risky obstacle-free candidate. The early exit leaves only lower bounds of the
    // others' risks: the full evaluation's, which must choose the same, are read.
    PlannerConfig c = config();
    c.collision_probability.early_exit = false;
    Planner full(map, c);
    ASSERT_TRUE(full.set_goal({18.0, 2.1}));
    const PlanResult rf = full.plan(w, 0);
    EXPECT_EQ(rf.best_index, rp.best_index);
    const auto* fc = static_cast<const CollisionProbabilityCritic*>(full.critics().find(CollisionProbabilityCritic::kName));
    ASSERT_NE(fc, nullptr);
    EXPECT_EQ(fc->risk()[static_cast<std::size_t>(rf.best_index)], chosen);
    for (std::size_t i = 0; i < fc->risk().size(); ++i) {
      if (full.trajectories().collision_step[i] < 0) {
        EXPECT_LE(chosen, fc->risk()[i] + c.collision_probability.fallback_margin) << i;
      }
    }
  } else {
    EXPECT_EQ(rp.status, PlanStatus::Ok);
    EXPECT_LE(chosen, critic->config().reject_above + 1e-12);
  }
  // gdwa drives straight at them; pa does not keep doing so.
  EXPECT_TRUE(rp.cmd.v < rg.cmd.v - 0.05 || std::abs(rp.cmd.w) > std::abs(rg.cmd.w) + 0.1)
      << "gdwa (" << rg.cmd.v << ", " << rg.cmd.w << ") pa (" << rp.cmd.v << ", " << rp.cmd.w << ")";
}

TEST_F(PaCorridor, ReachesAGoalBesideAStandingPerson) {
  // A care robot's goal is often next to someone: the goal 0.76 m from a person who
  // stands there (0.21 m between the 0.3 m footprint and the body at the goal).
  // Stepped on an ideal unicycle at 10 Hz; without until_goal the robot waits short
  // of the goal.
  const auto drive = [&](bool until_goal) {
    PlannerConfig c = config();
    c.collision_probability.until_goal = until_goal;
    Planner pa(map, c);
    EXPECT_TRUE(pa.set_goal({10.0, 2.1}));
    Pose2 X{7.0, 2.1, 0.0};
    Twist2 v{0.0, 0.0};
    for (int cycle = 0; cycle < 200; ++cycle) {
      auto w = world(X, v);
      w.people.push_back(person(10.7, 1.8, 0.0, 0.0));
      const PlanResult r = pa.plan(w, static_cast<TimeNs>(cycle) * 100'000'000);
      if (r.status == PlanStatus::GoalReached) return cycle;
      v = r.cmd;
      X.yaw += 0.05 * v.w;
      X.x += 0.1 * v.v * std::cos(X.yaw);
      X.y += 0.1 * v.v * std::sin(X.yaw);
      X.yaw += 0.05 * v.w;
    }
    return -1;
  };
  const int with = drive(true);
  EXPECT_GT(with, 0);
  EXPECT_LT(with, 100);
  EXPECT_EQ(drive(false), -1);
}

TEST_F(PaCorridor, EveryCommandTooRiskyChoosesTheLeastRiskyAndReportsIt) {
  Planner pa(map, config());
  ASSERT_TRUE(pa.set_goal({18.0, 2.1}));
  auto w = world({5.0, 2.1, 0.0}, {0.5, 0.0});
  // People inside the footprint and around it, with bad tracks among them.
  w.people.push_back(person(5.1, 2.1, 0.0, 0.0));
  w.people.push_back(person(5.9, 2.1, -0.5, 0.0));
  w.people.push_back(person(5.5, 2.9, kNaN, 0.0));
  PersonEstimate bad = person(5.5, 1.4, 0.0, 0.3);
  bad.cov(1, 1) = -1.0;
  w.people.push_back(bad);
  const PlanResult r = pa.plan(w, 0);
  EXPECT_EQ(r.status, PlanStatus::MinRisk);
  EXPECT_TRUE(r.min_risk);
  EXPECT_EQ(r.valid_trajectories, 1);
  EXPECT_FALSE(std::isnan(r.best_cost));
  EXPECT_LE(r.cmd.v, 0.5);  // not faster than it was going: slows or stops
  EXPECT_STREQ(to_string(PlanStatus::MinRisk), "min_risk");
}

}  // namespace
}  // namespace carenav::planning
