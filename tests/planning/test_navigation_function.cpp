#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "carenav/planning/navigation_function.hpp"
#include "planning_test_worlds.hpp"

namespace carenav::planning {
namespace {

using test::corridor_map;
using test::empty_map;
using test::fill_rect;

NavigationFunctionConfig plain_config() {
  NavigationFunctionConfig c;
  c.robot_radius = 0.0;
  c.clearance_weight = 0.0;
  c.unknown_is_free = true;  // no virtual wall around the map
  return c;
}

double octile(int dx, int dy, double res) {
  const int ax = std::abs(dx), ay = std::abs(dy);
  return res * (std::max(ax, ay) - std::min(ax, ay) + std::numbers::sqrt2 * std::min(ax, ay));
}

TEST(NavigationFunction, EmptyGridValuesAreOctileDistances) {
  const auto map = empty_map(50, 40, 0.1);
  NavigationFunction nf(map, plain_config());
  ASSERT_TRUE(nf.compute(map.geometry.centre(12, 7)));
  for (int cy = 0; cy < 40; ++cy) {
    for (int cx = 0; cx < 50; ++cx) {
      ASSERT_NEAR(nf.value(cx, cy), octile(cx - 12, cy - 7, 0.1), 1e-9) << cx << "," << cy;
    }
  }
  EXPECT_EQ(nf.reached_cells(), 50u * 40u);
  EXPECT_TRUE(std::isinf(nf.value(-1, 0)));
  EXPECT_TRUE(std::isinf(nf.value(50, 0)));
}

TEST(NavigationFunction, UnknownOutsideActsAsWallWithClearanceCost) {
  const auto map = empty_map(40, 40, 0.1);
  NavigationFunctionConfig c = plain_config();
  c.unknown_is_free = false;
  c.clearance_weight = 1.0;
  c.clearance_distance = 0.5;
  NavigationFunction nf(map, c);
  EXPECT_NEAR(nf.static_distance(map.geometry.centre(0, 20)), 0.1, 1e-6);  // one cell from the outside
  EXPECT_DOUBLE_EQ(nf.static_distance({-1.0, 1.0}), 0.0);
  ASSERT_TRUE(nf.compute(map.geometry.centre(20, 20)));
  // Away from the border the clearance multiplier is 1: straight-line values are exact.
  EXPECT_NEAR(nf.value(25, 20), 0.5, 1e-9);
  // Along the border every step pays extra.
  EXPECT_GT(nf.value(20, 0), octile(0, 20, 0.1) + 1e-6);
}

TEST(NavigationFunction, NoPathThroughWalls) {
  auto map = empty_map(60, 40, 0.05);
  fill_rect(map, 1.45, -1, 1.55, 10);  // full-height wall at x = 1.5 m
  NavigationFunction nf(map, plain_config());
  ASSERT_TRUE(nf.compute({0.5, 1.0}));
  EXPECT_TRUE(std::isfinite(nf.value(10, 20)));
  for (int cy = 0; cy < 40; ++cy) EXPECT_TRUE(std::isinf(nf.value(40, cy)));
  std::vector<Eigen::Vector2d> path(1000);
  EXPECT_EQ(nf.extract_path({2.5, 1.0}, path), 0u);
}

TEST(NavigationFunction, PathGoesThroughTheGapAndNeverCutsCorners) {
  auto map = empty_map(60, 40, 0.05);
  fill_rect(map, 1.45, -1, 1.55, 1.6);  // wall with a gap at the top: y in (1.6, 2.0)
  NavigationFunctionConfig c = plain_config();
  NavigationFunction nf(map, c);
  ASSERT_TRUE(nf.compute({0.5, 0.5}));
  std::vector<Eigen::Vector2d> path(1000);
  const std::size_t n = nf.extract_path({2.5, 0.5}, path);
  ASSERT_GT(n, 2u);
  EXPECT_EQ(path[0], Eigen::Vector2d(2.5, 0.5));
  EXPECT_EQ(path[n - 1], Eigen::Vector2d(0.5, 0.5));
  bool through_gap = false;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2i ci = map.geometry.cell(path[i].x(), path[i].y());
    ASSERT_FALSE(map.blocked(ci.x(), ci.y())) << "point " << i;
    if (std::abs(path[i].x() - 1.5) < 0.05) through_gap = through_gap || path[i].y() > 1.6;
    if (i >= 2 && i + 1 < n) {  // interior steps are 8-neighbour moves without corner cutting
      const Eigen::Vector2i cp = map.geometry.cell(path[i - 1].x(), path[i - 1].y());
      const Eigen::Vector2i d = ci - cp;
      ASSERT_LE(std::abs(d.x()), 1);
      ASSERT_LE(std::abs(d.y()), 1);
      if (d.x() != 0 && d.y() != 0) {
        EXPECT_FALSE(map.blocked(cp.x() + d.x(), cp.y()));
        EXPECT_FALSE(map.blocked(cp.x(), cp.y() + d.y()));
      }
    }
  }
  EXPECT_TRUE(through_gap);
}

TEST(NavigationFunction, CellsWithinRobotRadiusOfWallsAreBlocked) {
  auto map = corridor_map(4.0, 2.0, 0.05, 0.1);  // free y in [0.1, 2.1]
  NavigationFunctionConfig c;
  c.robot_radius = 0.3;
  NavigationFunction nf(map, c);
  ASSERT_TRUE(nf.compute({2.0, 1.1}));
  // Cell centre 0.275 m from the wall face → 0.3 m from the wall cell centre: blocked (≤ r).
  const Eigen::Vector2i near = map.geometry.cell(2.0, 0.1 + 0.275);
  EXPECT_FALSE(nf.traversable(near.x(), near.y()));
  EXPECT_TRUE(std::isinf(nf.value(near.x(), near.y())));
  const Eigen::Vector2i ok = map.geometry.cell(2.0, 0.1 + 0.325);
  EXPECT_TRUE(nf.traversable(ok.x(), ok.y()));
  EXPECT_TRUE(std::isfinite(nf.value(ok.x(), ok.y())));
  // A goal inside the inflation band is refused.
  EXPECT_FALSE(nf.compute({2.0, 0.2}));
  EXPECT_FALSE(nf.has_goal());
}

TEST(NavigationFunction, ClearanceCostKeepsThePathCentred) {
  auto map = corridor_map(10.0, 2.0, 0.05, 0.1);  // free y in [0.1, 2.1], centre line y = 1.1
  // Start and goal both 0.4 m from the lower wall face: the shortest path hugs that wall.
  const Eigen::Vector2d start(0.6, 0.5), goal(9.5, 0.5);
  NavigationFunctionConfig c;  // defaults: r = 0.3, clearance 0.8 m, weight 2
  NavigationFunction nf(map, c);
  ASSERT_TRUE(nf.compute(goal));
  std::vector<Eigen::Vector2d> path(2000);
  const std::size_t n = nf.extract_path(start, path);
  ASSERT_GT(n, 10u);
  // Mid-corridor the path lies in the zero-penalty band (≥ 0.8 m from both wall cells:
  // |y − 1.1| ≤ 0.225).
  int checked = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (path[i].x() > 3.0 && path[i].x() < 7.0) {
      EXPECT_NEAR(path[i].y(), 1.1, 0.226) << "x=" << path[i].x();
      ++checked;
    }
  }
  EXPECT_GT(checked, 50);
  // Without the clearance cost the path stays on the straight line near the wall.
  NavigationFunctionConfig flat = c;
  flat.clearance_weight = 0.0;
  NavigationFunction nf0(map, flat);
  ASSERT_TRUE(nf0.compute(goal));
  const std::size_t n0 = nf0.extract_path(start, path);
  ASSERT_GT(n0, 10u);
  for (std::size_t i = 0; i < n0; ++i) EXPECT_NEAR(path[i].y(), 0.5, 0.026);
}

TEST(NavigationFunction, UnreachableAndBlockedGoals) {
  auto map = empty_map(40, 40, 0.05);
  fill_rect(map, 0.5, 0.5, 1.5, 0.55);  // a closed box from (0.5,0.5) to (1.5,1.5)
  fill_rect(map, 0.5, 1.45, 1.5, 1.5);
  fill_rect(map, 0.5, 0.5, 0.55, 1.5);
  fill_rect(map, 1.45, 0.5, 1.5, 1.5);
  NavigationFunction nf(map, plain_config());
  EXPECT_FALSE(nf.compute({0.52, 1.0}));   // occupied cell
  EXPECT_FALSE(nf.compute({-0.1, 1.0}));   // outside
  EXPECT_FALSE(nf.compute({NAN, 1.0}));    // not a position
  ASSERT_TRUE(nf.compute({1.0, 1.0}));     // inside the box: fine, but nothing outside reaches it
  EXPECT_TRUE(std::isinf(nf.value_at({0.2, 0.2})));
  std::vector<Eigen::Vector2d> path(100);
  EXPECT_EQ(nf.extract_path({0.2, 0.2}, path), 0u);
  EXPECT_GT(nf.extract_path({1.2, 1.2}, path), 1u);
}

TEST(NavigationFunction, UnknownCellsFollowTheConfig) {
  auto map = empty_map(40, 10, 0.05);
  fill_rect(map, 0.95, -1, 1.05, 10, kCellUnknown);
  NavigationFunctionConfig c = plain_config();
  c.unknown_is_free = false;
  NavigationFunction blocked(map, c);
  ASSERT_TRUE(blocked.compute({0.2, 0.2}));
  EXPECT_TRUE(std::isinf(blocked.value_at({1.8, 0.2})));
  c.unknown_is_free = true;
  NavigationFunction open(map, c);
  ASSERT_TRUE(open.compute({0.2, 0.2}));
  EXPECT_TRUE(std::isfinite(open.value_at({1.8, 0.2})));
}

TEST(NavigationFunction, BadMapsAndConfigsAreRejectedWithClearMessages) {
  auto map = empty_map(10, 10, 0.05);
  map.cells.pop_back();
  try {
    NavigationFunction nf(map, {});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "occupancy grid: cells = 99: must equal width*height = 100");
  }
  auto bad_res = empty_map(10, 10, 0.0);
  EXPECT_THROW(NavigationFunction(bad_res, {}), ConfigError);
  NavigationFunctionConfig c;
  c.clearance_distance = -1.0;
  c.robot_radius = NAN;
  Validator v;
  c.validate(v);
  ASSERT_EQ(v.issues().size(), 2u);
  EXPECT_EQ(v.issues()[0].key, "robot_radius");
  EXPECT_EQ(v.issues()[1].key, "clearance_distance");
  EXPECT_EQ(v.issues()[1].rule, "must be finite and > 0 (m)");
  EXPECT_THROW(NavigationFunction(empty_map(10, 10), c), ConfigError);
}

TEST(NavigationFunction, OutOfRangeCellValuesCountAsOccupied) {
  auto map = empty_map(10, 10, 0.1);
  map.cells[map.geometry.index(5, 5)] = 101;
  map.cells[map.geometry.index(6, 5)] = -7;
  NavigationFunction nf(map, plain_config());
  EXPECT_EQ(nf.grid().invalid_cells(), 2u);
  EXPECT_FALSE(nf.traversable(5, 5));
  EXPECT_FALSE(nf.traversable(6, 5));
  EXPECT_DOUBLE_EQ(nf.static_distance(map.geometry.centre(5, 5)), 0.0);
}

TEST(NavigationFunction, BilinearLookup) {
  const auto map = empty_map(30, 30, 0.1);
  NavigationFunction nf(map, plain_config());
  ASSERT_TRUE(nf.compute(map.geometry.centre(3, 4)));
  const GridGeometry& g = map.geometry;
  // At cell centres: the cell values.
  for (int cy = 2; cy < 28; cy += 5) {
    for (int cx = 2; cx < 28; cx += 5) EXPECT_NEAR(nf.value_at(g.centre(cx, cy)), nf.value(cx, cy), 1e-12);
  }
  // Between centres: the bilinear blend.
  const Eigen::Vector2d p = g.centre(10, 12) + Eigen::Vector2d(0.025, 0.05);  // fx = 0.25, fy = 0.5
  const double expect = 0.75 * 0.5 * nf.value(10, 12) + 0.25 * 0.5 * nf.value(11, 12) + 0.75 * 0.5 * nf.value(10, 13) +
                        0.25 * 0.5 * nf.value(11, 13);
  EXPECT_NEAR(nf.value_at(p), expect, 1e-12);
  // Midpoint of two horizontal neighbours: their mean.
  EXPECT_NEAR(nf.value_at(0.5 * (g.centre(15, 15) + g.centre(16, 15))), 0.5 * (nf.value(15, 15) + nf.value(16, 15)), 1e-12);
  EXPECT_TRUE(std::isinf(nf.value_at({-1.0, 1.0})));
}

TEST(NavigationFunction, BilinearLookupUsesOnlyFiniteNeighbours) {
  auto map = empty_map(20, 20, 0.1);
  map.cells[map.geometry.index(10, 10)] = kCellOccupied;
  NavigationFunction nf(map, plain_config());
  ASSERT_TRUE(nf.compute(map.geometry.centre(2, 2)));
  const GridGeometry& g = map.geometry;
  ASSERT_TRUE(std::isinf(nf.value(10, 10)));
  // Halfway between (9,10) and (10,10): only (9,10) has weight.
  EXPECT_NEAR(nf.value_at(0.5 * (g.centre(9, 10) + g.centre(10, 10))), nf.value(9, 10), 1e-12);
  // Quarter of the way from (10,10) to (11,11): renormalised weights of the three finite cells.
  const Eigen::Vector2d p = g.centre(10, 10) + Eigen::Vector2d(0.025, 0.025);
  const double w10 = 0.25 * 0.75, w01 = 0.75 * 0.25, w11 = 0.25 * 0.25;
  EXPECT_NEAR(nf.value_at(p), (w10 * nf.value(11, 10) + w01 * nf.value(10, 11) + w11 * nf.value(11, 11)) / (w10 + w01 + w11),
              1e-12);
  // Exactly on the blocked cell's centre: no finite weight.
  EXPECT_TRUE(std::isinf(nf.value_at(g.centre(10, 10))));
}

TEST(NavigationFunction, PathDescendsMonotonicallyToTheGoal) {
  auto map = corridor_map(12.0, 6.0, 0.05, 0.1);
  fill_rect(map, 4.0, 0.0, 4.3, 4.5);   // baffles
  fill_rect(map, 8.0, 1.6, 8.3, 7.0);
  NavigationFunction nf(map, NavigationFunctionConfig{});
  const Eigen::Vector2d goal(11.5, 1.0);
  ASSERT_TRUE(nf.compute(goal));
  std::vector<Eigen::Vector2d> path(5000);
  const std::size_t n = nf.extract_path({1.0, 1.0}, path);
  ASSERT_GT(n, 100u);
  EXPECT_EQ(path[n - 1], goal);
  double prev = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < n; ++i) {
    const Eigen::Vector2i c = map.geometry.cell(path[i].x(), path[i].y());
    const double v = nf.value(c.x(), c.y());
    ASSERT_LT(v, prev) << "point " << i;
    prev = v;
    EXPECT_TRUE(nf.traversable(c.x(), c.y()));
  }
  EXPECT_EQ(prev, 0.0);
  // Truncation: a short buffer keeps the first points.
  std::vector<Eigen::Vector2d> shorter(10);
  EXPECT_EQ(nf.extract_path({1.0, 1.0}, shorter), 10u);
  EXPECT_EQ(shorter[5], path[5]);
}

TEST(NavigationFunction, StartInsideTheInflationBandEntersTheNearestReachableCell) {
  auto map = corridor_map(6.0, 2.0, 0.05, 0.1);
  NavigationFunction nf(map, NavigationFunctionConfig{});
  ASSERT_TRUE(nf.compute({5.0, 1.1}));
  std::vector<Eigen::Vector2d> path(1000);
  const Eigen::Vector2d start(1.0, 0.3);  // 0.2 m from the wall face: in the band
  const std::size_t n = nf.extract_path(start, path);
  ASSERT_GT(n, 2u);
  const Eigen::Vector2i entry = map.geometry.cell(path[1].x(), path[1].y());
  EXPECT_TRUE(nf.traversable(entry.x(), entry.y()));
  EXPECT_LT((path[1] - start).norm(), 0.2);
}

TEST(NavigationFunction, OverlayBlocksCostmapCellsForOneCompute) {
  auto map = corridor_map(10.0, 3.0, 0.05, 0.1);  // free y in [0.1, 3.1]
  NavigationFunction nf(map, NavigationFunctionConfig{});
  const Eigen::Vector2d goal(9.5, 1.6), start(0.8, 1.6);
  ASSERT_TRUE(nf.compute(goal));
  const double free_value = nf.value_at(start);
  // A blob across the middle with its inflation, leaving a passage near the top wall.
  auto cm = test::make_costmap({5.0, 1.6}, 4.0);
  test::add_lethal_rect(cm, 4.9, 0.0, 5.1, 2.2);
  test::finalise(cm, 0.3);
  ASSERT_TRUE(nf.compute(goal, cm));
  EXPECT_GT(nf.overlay_cells(), 0u);
  EXPECT_GT(nf.value_at(start), free_value + 0.5);
  std::vector<Eigen::Vector2d> path(4000);
  const std::size_t n = nf.extract_path(start, path);
  ASSERT_GT(n, 2u);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t cost = cm.cost_at(path[i].x(), path[i].y());
    EXPECT_TRUE(cost != estimation::kCostLethal && cost != estimation::kCostInscribed) << "point " << i;
  }
  // Stale once part of it clears in a later costmap; not while it stands.
  EXPECT_FALSE(nf.overlay_stale(cm));
  auto narrower = test::make_costmap({5.0, 1.6}, 4.0);
  test::add_lethal_rect(narrower, 4.9, 0.0, 5.1, 1.6);
  test::finalise(narrower, 0.3);
  EXPECT_TRUE(nf.overlay_stale(narrower));
  EXPECT_TRUE(nf.overlay_stale(test::make_costmap({5.0, 1.6}, 4.0)));
  EXPECT_FALSE(nf.overlay_stale(test::make_costmap({-5.0, 1.6}, 4.0)));  // window elsewhere: nothing to tell
  // The overlay does not persist.
  ASSERT_TRUE(nf.compute(goal));
  EXPECT_NEAR(nf.value_at(start), free_value, 1e-12);
  EXPECT_EQ(nf.overlay_cells(), 0u);
  EXPECT_FALSE(nf.overlay_stale(test::make_costmap({5.0, 1.6}, 4.0)));
}

}  // namespace
}  // namespace carenav::planning
