// The per-cycle methods must not allocate (DESIGN §1): this executable replaces the global
// operator new with a counting one and drives the planner through ordinary cycles, an
// overlay replan, the fallbacks and a polygon footprint.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>
#include <new>

#include "carenav/planning/astar.hpp"
#include "carenav/planning/critics/collision_probability_critic.hpp"
#include "carenav/planning/dwa.hpp"
#include "allocation_counter.hpp"
#include "planning_test_worlds.hpp"


namespace carenav::planning {
namespace {

/// Allocations on this thread since construction.
struct Counting {
  carenav::testing::AllocationScope scope;
};

void drive(Planner& planner, const Eigen::Vector2d& blob, int people = 0) {
  estimation::WorldSnapshot w;
  w.people.reserve(static_cast<std::size_t>(people));
  for (int j = 0; j < people; ++j) {  // walking at the robot down the corridor, one beside the blob
    PersonEstimate p;
    p.id = static_cast<std::uint32_t>(j);
    p.p_map = {6.0 + 0.5 * j, 1.0 + 0.3 * (j % 3)};
    p.v_map = {-0.8, 0.05 * j};
    w.people.push_back(p);
  }
  w.pose_valid = true;
  w.X_map_base = {2.0, 1.6, 0.0};
  w.costmap = test::make_costmap(w.X_map_base.translation(), 8.0);
  test::add_lethal_disc(w.costmap, blob, 0.4);
  test::finalise(w.costmap, 0.3);
  std::uint64_t replans = 0;
  long allocations = 0;
  {
    Counting c;
    for (int i = 0; i < 60; ++i) {
      if (people > 0) w.stamp = w.laser_stamp = w.people_stamp = i * 100 * kNsPerMillisecond;
      const PlanResult r = planner.plan(w, i * 100 * kNsPerMillisecond);
      w.X_map_base = integrate_twist(w.X_map_base, r.cmd, 0.1);
      w.velocity = r.cmd;
    }
    if (people >= 4) {
      // Surrounded, everyone walking in: every candidate too risky (the safety rule).
      const Pose2 at = w.X_map_base;
      for (int j = 0; j < people; ++j) {
        const double a = 6.283185307179586 * j / people;
        auto& p = w.people[static_cast<std::size_t>(j)];
        p.p_map = at.translation() + 0.9 * Eigen::Vector2d(std::cos(a), std::sin(a));
        p.v_map = -0.5 * Eigen::Vector2d(std::cos(a), std::sin(a));
        p.cov = Eigen::Matrix4d::Identity() * 0.01;
      }
      w.stamp = w.laser_stamp = w.people_stamp = 6 * kNsPerSecond;
      (void)planner.plan(w, 6 * kNsPerSecond);
    }
    w.velocity = {0.8, 0.0};  // fallbacks: nothing valid at full speed toward the blob
    w.X_map_base = {blob.x() - 1.4, blob.y(), 0.0};
    (void)planner.plan(w, 7 * kNsPerSecond);
    w.pose_valid = false;
    (void)planner.plan(w, 8 * kNsPerSecond);
    allocations = static_cast<long>(c.scope.count());
    replans = planner.global().replans();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(replans, 0u);
}

TEST(NoAllocation, PlannerCyclesWithDiscFootprint) {
  const auto map = test::corridor_map(20.0, 3.0, 0.05, 0.1);
  Planner planner(map, PlannerConfig{});
  ASSERT_TRUE(planner.set_goal({18.0, 1.6}));
  drive(planner, {4.0, 1.4});
}

TEST(NoAllocation, PlannerCyclesWithPolygonFootprint) {
  const auto map = test::corridor_map(20.0, 3.0, 0.05, 0.1);
  PlannerConfig cfg;
  cfg.footprint.polygon = {{0.3, -0.25}, {0.3, 0.25}, {-0.3, 0.25}, {-0.3, -0.25}};
  cfg.footprint.update_circumscribed();
  Planner planner(map, cfg);
  ASSERT_TRUE(planner.set_goal({18.0, 1.6}));
  drive(planner, {4.0, 1.4});
}

TEST(NoAllocation, PlannerCyclesWithGdwaMoAndPeople) {
  const auto map = test::corridor_map(20.0, 3.0, 0.05, 0.1);
  PlannerConfig cfg;
  cfg.variant = "gdwa-mo";
  Planner planner(map, cfg);
  ASSERT_TRUE(planner.set_goal({18.0, 1.6}));
  drive(planner, {4.0, 1.4}, 12);
}

TEST(NoAllocation, PlannerCyclesWithPaAndPeople) {
  // The probabilistic variants: people model, static sigma points, the safety rule.
  const auto map = test::corridor_map(20.0, 3.0, 0.05, 0.1);
  std::uint64_t cut = 0, settled = 0;
  for (const char* variant : {"pa", "pa-beta", "pa-no-history", "pa-latest-contact"}) {
    for (const char* policy : {"trajectory", "step", "step-ramp"}) {
      PlannerConfig cfg;
      // pa's default: the β posterior, with its history and weights; also without.
      const bool history = std::string(variant) == "pa" || std::string(variant) == "pa-latest-contact";
      cfg.variant = std::string(variant) == "pa-beta" ? "pa-beta" : "pa";
      if (std::string(variant) == "pa-no-history") cfg.collision_probability.people.history_s = 0.0;
      if (std::string(variant) == "pa-latest-contact") cfg.collision_probability.fallback_rule = "latest_contact";
      cfg.collision_probability.policy = std::string(policy) == "trajectory" ? "trajectory" : "step";
      if (std::string(policy) == "step-ramp") cfg.dwa.rollout = "ramp";  // ramped rollouts too
      Planner planner(map, cfg);
      ASSERT_TRUE(planner.set_goal({18.0, 1.6}));
      drive(planner, {4.0, 1.4}, 12);
      const auto* c = static_cast<const CollisionProbabilityCritic*>(planner.critics().find(CollisionProbabilityCritic::kName));
      ASSERT_NE(c, nullptr);
      cut += c->stats().cut;
      settled += c->stats().settled;
      if (history) {
        ASSERT_NE(c->velocity_history(), nullptr);
        EXPECT_GT(c->stats().conditioned, 0u);
      } else {
        EXPECT_EQ(c->velocity_history(), nullptr);
      }
    }
  }
  // The early exit and the safety rule's settling ran under the counter.
  EXPECT_GT(cut, 0u);
  EXPECT_GT(settled, 0u);
}

TEST(NoAllocation, PlannerCyclesWithPaAndAPolygonFootprint) {
  const auto map = test::corridor_map(20.0, 3.0, 0.05, 0.1);
  PlannerConfig cfg;
  cfg.variant = "pa";
  cfg.footprint.polygon = {{0.3, -0.25}, {0.3, 0.25}, {-0.3, 0.25}, {-0.3, -0.25}};
  cfg.footprint.update_circumscribed();
  Planner planner(map, cfg);
  ASSERT_TRUE(planner.set_goal({18.0, 1.6}));
  drive(planner, {4.0, 1.4}, 12);
}

TEST(NoAllocation, GoalsAndAStar) {
  const auto map = test::corridor_map(20.0, 3.0, 0.05, 0.1);
  Planner planner(map, PlannerConfig{});
  NavigationFunction nf(map, NavigationFunctionConfig{});
  AStar astar(nf);
  std::vector<Eigen::Vector2d> path(5000);
  long allocations = 0;
  {
    Counting c;
    (void)planner.set_goal({18.0, 1.6});
    (void)nf.compute({10.0, 2.0});
    (void)astar.plan({1.0, 1.0}, {18.0, 2.0}, path);
    allocations = static_cast<long>(c.scope.count());
  }
  EXPECT_EQ(allocations, 0);
}

}  // namespace
}  // namespace carenav::planning

#include "carenav/planning/collision/people_collision.hpp"
#include "carenav/planning/prediction/velocity_history.hpp"

namespace carenav::planning {
namespace {

class NoAllocationPeople : public ::testing::TestWithParam<bool> {};

TEST_P(NoAllocationPeople, PredictAndEvaluate) {
  PeopleCollisionConfig cfg;
  cfg.mixture = GetParam();
  PeopleCollisionModel m(cfg, 30, 0.1, 16);
  TrajectoryBatch b(21, 30, 0.1);
  for (int i = 0; i < 21; ++i) b.set_arc(i, {0.0, 0.0, 0.0}, 0.6, -1.0 + 0.1 * i);
  std::vector<PersonEstimate> people(12);
  for (std::size_t j = 0; j < people.size(); ++j) {
    people[j].p_map = {1.0 + 0.3 * static_cast<double>(j), 0.5 - 0.1 * static_cast<double>(j)};
    people[j].v_map = {-0.5, 0.1};
  }
  people[3].v_map.x() = std::numeric_limits<double>::quiet_NaN();  // the repair path too
  std::vector<double> step(21 * 30), beyond(21);
  long allocations = 0;
  {
    Counting c;
    for (int cycle = 0; cycle < 5; ++cycle) {
      m.predict(people, 0.05 * cycle);
      m.evaluate(b, {0.0, 0.0, 0.0}, PoseCovariance::Identity() * 1e-3, 0.4, true, step, beyond);
    }
    allocations = static_cast<long>(c.scope.count());
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(m.last_integrals(), 0u);
  EXPECT_EQ(m.components(), GetParam() ? cfg.prior.samples : 1);
}
INSTANTIATE_TEST_SUITE_P(MomentMatchedAndMixture, NoAllocationPeople, ::testing::Bool());

TEST_P(NoAllocationPeople, HistoryAndPosterior) {
  // The β posterior: the history's record and lookup, the weights, the per-person
  // moments and (moment-matched) beyond-horizon tables.
  PeopleCollisionConfig cfg;
  cfg.mixture = GetParam();
  cfg.history_s = 1.0;
  PeopleCollisionModel m(cfg, 30, 0.1, 16);
  VelocityHistory h(cfg.history_s, 16, 1.8);
  TrajectoryBatch b(21, 30, 0.1);
  for (int i = 0; i < 21; ++i) b.set_arc(i, {0.0, 0.0, 0.0}, 0.6, -1.0 + 0.1 * i);
  std::vector<PersonEstimate> people(12);
  std::vector<PastVelocity> past(people.size());
  std::vector<double> step(21 * 30), beyond(21);
  long allocations = 0;
  int conditioned = 0;
  {
    Counting c;
    for (int cycle = 0; cycle < 30; ++cycle) {
      for (std::size_t j = 0; j < people.size(); ++j) {
        people[j].id = static_cast<std::uint32_t>(j);
        people[j].p_map = {1.0 + 0.3 * static_cast<double>(j) - 0.05 * cycle, 0.5 - 0.1 * static_cast<double>(j)};
        people[j].v_map = {-0.5 + 0.01 * cycle, 0.1};
      }
      const TimeNs stamp = cycle * 100 * kNsPerMillisecond;
      h.record(stamp, people);
      for (std::size_t j = 0; j < people.size(); ++j) past[j] = h.lookup(people[j].id, stamp);
      m.predict(people, 0.05, past);
      m.evaluate(b, {0.0, 0.0, 0.0}, PoseCovariance::Identity() * 1e-3, 0.4, true, step, beyond);
      conditioned += m.conditioned_people();
    }
    allocations = static_cast<long>(c.scope.count());
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(conditioned, 0);
}

}  // namespace
}  // namespace carenav::planning
