#include "carenav/hal/sim/grid_raycaster.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "carenav/core/random.hpp"
#include "carenav/hal/map/map_file.hpp"
#include "test_helpers.hpp"

namespace carenav::hal::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Reference: plain cell-by-cell traversal (Amanatides & Woo), the entry distance
/// of the first occupied cell, in metres.
double reference_cast(const OccupancyGrid& g, const Eigen::Vector2d& o_map, double dx, double dy, double max_range) {
  const GridGeometry& geo = g.geometry;
  const double res = geo.resolution;
  const double ox = (o_map.x() - geo.origin_x) / res, oy = (o_map.y() - geo.origin_y) / res;
  int cx = static_cast<int>(std::floor(ox)), cy = static_cast<int>(std::floor(oy));
  if (!geo.contains(cx, cy)) return kInf;  // tests start inside the grid
  const int step_x = dx > 0 ? 1 : -1, step_y = dy > 0 ? 1 : -1;
  double t_max_x = dx != 0 ? ((dx > 0 ? cx + 1 : cx) - ox) / dx : kInf;
  double t_max_y = dy != 0 ? ((dy > 0 ? cy + 1 : cy) - oy) / dy : kInf;
  const double t_dx = dx != 0 ? std::abs(1.0 / dx) : kInf, t_dy = dy != 0 ? std::abs(1.0 / dy) : kInf;
  double t = 0.0;
  while (t * res < max_range) {
    if (!geo.contains(cx, cy)) return kInf;
    if (g.at(cx, cy) == kCellOccupied) return t * res;
    if (t_max_x < t_max_y) {
      t = t_max_x;
      t_max_x += t_dx;
      cx += step_x;
    } else {
      t = t_max_y;
      t_max_y += t_dy;
      cy += step_y;
    }
  }
  return kInf;
}

TEST(GridRaycaster, AxisAlignedDistancesInABox) {
  // 20 x 10 cells of 0.1 m; walls are the border cells, inner free area [0.1, 1.9] x [0.1, 0.9].
  const OccupancyGrid g = test::box_grid(20, 10, 0.1);
  const GridRaycaster caster(g);
  const Eigen::Vector2d o(0.55, 0.42);
  EXPECT_NEAR(caster.cast(o, 1.0, 0.0, 30.0), 1.9 - 0.55, 1e-9);
  EXPECT_NEAR(caster.cast(o, -1.0, 0.0, 30.0), 0.55 - 0.1, 1e-9);
  EXPECT_NEAR(caster.cast(o, 0.0, 1.0, 30.0), 0.9 - 0.42, 1e-9);
  EXPECT_NEAR(caster.cast(o, 0.0, -1.0, 30.0), 0.42 - 0.1, 1e-9);
  const double d = std::sqrt(0.5);
  EXPECT_NEAR(caster.cast(o, d, d, 30.0), (0.9 - 0.42) * std::sqrt(2.0), 1e-9);
  // Beyond max_range → +inf.
  EXPECT_EQ(caster.cast(o, 1.0, 0.0, 1.0), kInf);
  // Origin inside a wall → 0.
  EXPECT_EQ(caster.cast({0.05, 0.5}, 1.0, 0.0, 30.0), 0.0);
}

TEST(GridRaycaster, OpenGridAndOutsideOrigins) {
  OccupancyGrid g;
  g.geometry = {0.1, -1.0, -1.0, 20, 20};
  g.cells.assign(g.geometry.size(), kCellFree);
  g.cells[g.geometry.index(15, 10)] = kCellOccupied;  // cell [0.5, 0.6) x [0.0, 0.1)
  const GridRaycaster caster(g);
  EXPECT_NEAR(caster.cast({0.0, 0.05}, 1.0, 0.0, 30.0), 0.5, 1e-9);
  EXPECT_EQ(caster.cast({0.0, 0.05}, -1.0, 0.0, 30.0), kInf);  // leaves the grid
  EXPECT_NEAR(caster.cast({-5.0, 0.05}, 1.0, 0.0, 30.0), 5.5, 1e-9);  // enters the grid from outside
  EXPECT_EQ(caster.cast({-5.0, 5.0}, 1.0, 0.0, 30.0), kInf);  // misses the grid
  EXPECT_EQ(caster.clearance(15, 10), 0);
  EXPECT_EQ(caster.clearance(17, 12), 2);
}

void compare_with_reference(const OccupancyGrid& g, int rays, std::uint64_t seed, double max_range) {
  const GridRaycaster caster(g);
  Rng rng(seed);
  const GridGeometry& geo = g.geometry;
  int compared = 0, hits = 0;
  while (compared < rays) {
    const Eigen::Vector2d o(geo.origin_x + rng.uniform(0.0, geo.size_x()), geo.origin_y + rng.uniform(0.0, geo.size_y()));
    const Eigen::Vector2i c = geo.cell(o.x(), o.y());
    if (!geo.contains(c.x(), c.y()) || g.at(c.x(), c.y()) == kCellOccupied) continue;
    const double a = rng.uniform(-std::numbers::pi, std::numbers::pi);
    const double dx = std::cos(a), dy = std::sin(a);
    const double fast = caster.cast(o, dx, dy, max_range);
    const double ref = reference_cast(g, o, dx, dy, max_range);
    if (std::isinf(ref)) {
      EXPECT_TRUE(std::isinf(fast)) << "o=" << o.transpose() << " a=" << a << " fast=" << fast;
    } else {
      ++hits;
      EXPECT_NEAR(fast, ref, 1e-6) << "o=" << o.transpose() << " a=" << a;
    }
    ++compared;
  }
  EXPECT_GT(hits, rays / 2);
}

TEST(GridRaycaster, MatchesCellByCellTraversalOnTheWardMap) {
  const OccupancyGrid g = load_map_server(std::filesystem::path(CARENAV_SOURCE_DIR) / "config/maps/ward.yaml");
  compare_with_reference(g, 20000, 42, 30.0);
}

TEST(GridRaycaster, MatchesCellByCellTraversalOnRandomClutter) {
  OccupancyGrid g;
  g.geometry = {0.05, 3.0, -2.0, 157, 93};
  g.cells.assign(g.geometry.size(), kCellFree);
  Rng rng(7);
  for (auto& c : g.cells) {
    const double u = rng.uniform();
    c = u < 0.03 ? kCellOccupied : (u < 0.06 ? kCellUnknown : kCellFree);
  }
  compare_with_reference(g, 20000, 43, 6.0);
}

TEST(GridRaycaster, MatchesCellByCellTraversalOnWillow) {
  const std::filesystem::path yaml = std::filesystem::path(CARENAV_SHARED_DATA_DIR) / "maps/willow-full.yaml";
  if (!std::filesystem::exists(yaml)) GTEST_SKIP() << "shared data not found: " << yaml;
  compare_with_reference(load_map_server(yaml), 20000, 44, 30.0);
}

TEST(GridRaycaster, SkipBoxesAreEmptyAndMaximal) {
  OccupancyGrid g;
  g.geometry = {0.05, 0.0, 0.0, 61, 47};
  g.cells.assign(g.geometry.size(), kCellFree);
  Rng rng(11);
  for (auto& c : g.cells) c = rng.uniform() < 0.02 ? kCellOccupied : kCellFree;
  const GridRaycaster caster(g);
  const int w = g.geometry.width, h = g.geometry.height;
  auto empty = [&](int x0, int x1, int y0, int y1) {  // inclusive box, must lie in the grid
    if (x0 < 0 || y0 < 0 || x1 >= w || y1 >= h) return false;
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        if (g.at(x, y) == kCellOccupied) return false;
      }
    }
    return true;
  };
  int checked = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const auto& c = caster.skip_cell(x, y);
      if (g.at(x, y) == kCellOccupied) {
        EXPECT_EQ(c.k, 0);
        continue;
      }
      ASSERT_GE(c.k, 1);
      const int m = c.k - 1;
      EXPECT_TRUE(empty(x - m, x + m, y - m, y + m)) << x << "," << y;
      const int xp = c.run[GridRaycaster::kRunXPlus], xm = c.run[GridRaycaster::kRunXMinus];
      const int yp = c.run[GridRaycaster::kRunYPlus], ym = c.run[GridRaycaster::kRunYMinus];
      EXPECT_TRUE(empty(x - m, x + xp, y - m, y + m)) << x << "," << y;
      EXPECT_TRUE(empty(x - xm, x + m, y - m, y + m)) << x << "," << y;
      EXPECT_TRUE(empty(x - m, x + m, y - m, y + yp)) << x << "," << y;
      EXPECT_TRUE(empty(x - m, x + m, y - ym, y + m)) << x << "," << y;
      // Maximal: one more column or row would hold an obstacle or leave the grid.
      EXPECT_FALSE(empty(x - m, x + xp + 1, y - m, y + m)) << x << "," << y;
      EXPECT_FALSE(empty(x - m, x + m, y - ym - 1, y + m)) << x << "," << y;
      EXPECT_FALSE(empty(x - m - 1, x + m + 1, y - m - 1, y + m + 1)) << x << "," << y;
      ++checked;
    }
  }
  EXPECT_GT(checked, 2500);
}

TEST(GridRaycaster, FanEqualsSingleRaysAndKeepsNearerHits) {
  const OccupancyGrid g = load_map_server(std::filesystem::path(CARENAV_SOURCE_DIR) / "config/maps/ward.yaml");
  const GridRaycaster caster(g);
  Rng rng(5);
  constexpr std::size_t kN = 1081;
  std::vector<double> dx(kN), dy(kN);
  std::vector<float> nearest(kN);
  for (int trial = 0; trial < 50; ++trial) {
    // Origins anywhere, including outside the map and inside walls.
    const Eigen::Vector2d o(rng.uniform(-5.0, 45.0), rng.uniform(-3.0, 23.0));
    for (std::size_t i = 0; i < kN; ++i) {
      const double a = rng.uniform(-std::numbers::pi, std::numbers::pi);
      dx[i] = std::cos(a);
      dy[i] = std::sin(a);
      if (i % 7 == 0) dx[i] = 0.0, dy[i] = i % 2 ? 1.0 : -1.0;
      if (i % 11 == 0) dy[i] = 0.0, dx[i] = i % 2 ? 1.0 : -1.0;
      nearest[i] = rng.uniform() < 0.2 ? static_cast<float>(rng.uniform(0.0, 10.0)) : std::numeric_limits<float>::infinity();
    }
    const std::vector<float> before = nearest;
    std::vector<float> with_inverses = nearest;
    std::vector<double> ix(kN), iy(kN);
    for (std::size_t i = 0; i < kN; ++i) {
      ix[i] = dx[i] != 0.0 ? 1.0 / dx[i] : std::numeric_limits<double>::infinity();
      iy[i] = dy[i] != 0.0 ? 1.0 / dy[i] : std::numeric_limits<double>::infinity();
    }
    caster.cast_fan(o, dx.data(), dy.data(), kN, 30.0, nearest.data());
    caster.cast_fan(o, dx.data(), dy.data(), ix.data(), iy.data(), kN, 30.0, with_inverses.data());
    ASSERT_EQ(nearest, with_inverses);
    for (std::size_t i = 0; i < kN; ++i) {
      const double single = caster.cast(o, dx[i], dy[i], std::min(30.0, static_cast<double>(before[i])));
      const float expected = std::isinf(single) ? before[i] : static_cast<float>(single);
      ASSERT_EQ(nearest[i], expected) << "trial " << trial << " ray " << i;
    }
  }
}

}  // namespace
}  // namespace carenav::hal::sim
