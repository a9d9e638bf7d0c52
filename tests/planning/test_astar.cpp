#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "carenav/core/random.hpp"
#include "carenav/planning/astar.hpp"
#include "planning_test_worlds.hpp"

namespace carenav::planning {
namespace {

OccupancyGrid cluttered_map(std::uint64_t seed) {
  auto map = test::corridor_map(8.0, 6.0, 0.05, 0.1);
  Rng rng(seed);
  for (int i = 0; i < 25; ++i) {
    const double x = rng.uniform(0.5, 7.5), y = rng.uniform(0.5, 5.5);
    test::fill_rect(map, x, y, x + rng.uniform(0.1, 0.8), y + rng.uniform(0.1, 0.8));
  }
  return map;
}

Eigen::Vector2d random_traversable(const NavigationFunction& nf, Rng& rng) {
  for (;;) {
    const Eigen::Vector2d p(rng.uniform(0.2, 8.0), rng.uniform(0.2, 6.0));
    const Eigen::Vector2i c = nf.geometry().cell(p.x(), p.y());
    if (nf.traversable(c.x(), c.y())) return p;
  }
}

TEST(AStar, CostEqualsNavigationFunctionValueAtStart) {
  const auto map = cluttered_map(7);
  NavigationFunction nf(map, NavigationFunctionConfig{});
  AStar astar(nf);
  Rng rng(11);
  std::vector<Eigen::Vector2d> path(20000);
  int compared = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector2d start = random_traversable(nf, rng), goal = random_traversable(nf, rng);
    ASSERT_TRUE(nf.compute(goal));
    const Eigen::Vector2i sc = nf.geometry().cell(start.x(), start.y());
    const double nf_cost = nf.value(sc.x(), sc.y());
    const std::size_t n = astar.plan(start, goal, path);
    if (!std::isfinite(nf_cost)) {
      EXPECT_EQ(n, 0u);
      EXPECT_TRUE(std::isinf(astar.last_cost()));
      continue;
    }
    ASSERT_GE(n, 2u);
    EXPECT_NEAR(astar.last_cost(), nf_cost, 1e-9 * (1.0 + nf_cost)) << "trial " << trial;
    EXPECT_EQ(path[0], start);
    EXPECT_EQ(path[n - 1], goal);
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const Eigen::Vector2i c = nf.geometry().cell(path[i].x(), path[i].y());
      ASSERT_TRUE(nf.traversable(c.x(), c.y()));
    }
    ++compared;
  }
  EXPECT_GE(compared, 15);
}

TEST(AStar, EmptyGridCostIsOctileAndHeuristicPrunes) {
  const auto map = test::empty_map(100, 100, 0.1);
  NavigationFunctionConfig c;
  c.robot_radius = 0.0;
  c.clearance_weight = 0.0;
  c.unknown_is_free = true;
  NavigationFunction nf(map, c);
  AStar astar(nf);
  std::vector<Eigen::Vector2d> path(1000);
  const std::size_t n = astar.plan(map.geometry.centre(5, 5), map.geometry.centre(85, 35), path);
  EXPECT_EQ(n, 81u);  // one point per cell along the longer axis
  EXPECT_NEAR(astar.last_cost(), 0.1 * (50 + 30 * std::sqrt(2.0)), 1e-9);
  EXPECT_LT(astar.last_expanded(), 2000u);  // far fewer than the 10 000 cells
}

TEST(AStar, RefusesBlockedEndsAndReportsNoPath) {
  auto map = test::empty_map(40, 40, 0.05);
  test::fill_rect(map, 0.95, -1, 1.05, 5);
  NavigationFunctionConfig c;
  c.robot_radius = 0.0;
  c.unknown_is_free = true;
  NavigationFunction nf(map, c);
  AStar astar(nf);
  std::vector<Eigen::Vector2d> path(1000);
  EXPECT_EQ(astar.plan({0.5, 1.0}, {1.5, 1.0}, path), 0u);  // wall between
  EXPECT_EQ(astar.plan({1.0, 1.0}, {0.5, 1.0}, path), 0u);  // start in the wall
  EXPECT_EQ(astar.plan({0.5, 1.0}, {9.0, 1.0}, path), 0u);  // goal outside
  ASSERT_EQ(astar.plan({0.5, 1.0}, {0.51, 1.01}, path), 2u);  // same cell
  EXPECT_EQ(path[1], Eigen::Vector2d(0.51, 1.01));
  EXPECT_DOUBLE_EQ(astar.last_cost(), 0.0);
}

TEST(AStar, ConfigValidation) {
  AStarConfig c;
  c.heuristic_weight = 0.5;
  Validator v;
  c.validate(v);
  ASSERT_EQ(v.issues().size(), 1u);
  EXPECT_EQ(v.issues()[0].key, "heuristic_weight");
  EXPECT_EQ(v.issues()[0].rule, "must be finite and >= 1");
}

}  // namespace
}  // namespace carenav::planning
