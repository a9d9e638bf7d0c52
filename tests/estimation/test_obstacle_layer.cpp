#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "carenav/core/random.hpp"
#include "carenav/estimation/obstacles/obstacle_layer.hpp"

namespace carenav::estimation {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// A 270° scan of n beams, all at `range`.
LaserScan make_scan(int n, float range) {
  LaserScan s;
  s.angle_min = static_cast<float>(-0.75 * kPi);
  s.angle_increment = static_cast<float>(1.5 * kPi / (n - 1));
  s.range_min = 0.05f;
  s.range_max = 20.0f;
  s.ranges.assign(static_cast<std::size_t>(n), range);
  return s;
}

/// Index of the beam closest to `bearing` (laser frame).
std::size_t beam_at(const LaserScan& s, double bearing) {
  return static_cast<std::size_t>(
      std::lround((bearing - static_cast<double>(s.angle_min)) / static_cast<double>(s.angle_increment)));
}

LocalCostmapConfig config() {
  LocalCostmapConfig c;  // 8 m × 8 m at 5 cm, centred on the map origin
  c.scans_to_clear = 1;
  return c;
}

/// Exact distance (m) from a cell centre to the nearest occupied cell centre, capped.
double brute_distance(const ObstacleLayer& layer, int cx, int cy) {
  const GridGeometry& g = layer.geometry();
  double best = std::numeric_limits<double>::infinity();
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      if (layer.occupancy(x, y) != Occupancy::kOccupied) continue;
      best = std::min(best, std::hypot(x - cx, y - cy) * g.resolution);
    }
  }
  return std::min(best, layer.config().max_distance);
}

TEST(ObstacleLayer, StartsUnknownAndCentredOnTheOrigin) {
  ObstacleLayer layer(config());
  const GridGeometry& g = layer.geometry();
  EXPECT_EQ(g.width, 160);
  EXPECT_EQ(g.height, 160);
  EXPECT_DOUBLE_EQ(g.origin_x, -4.0);
  EXPECT_DOUBLE_EQ(g.origin_y, -4.0);
  layer.finalise();
  EXPECT_EQ(layer.costmap().cost_at(0.3, 0.3), kCostUnknown);
  EXPECT_FLOAT_EQ(layer.costmap().distance_at(0.3, 0.3), 2.0f);
}

TEST(ObstacleLayer, WallAtKnownRangeIsMarkedAtTheRightCells) {
  ObstacleLayer layer(config());
  // Laser at the centre of cell (80, 80) facing +x; a wall at x = 2.02 m.
  const Pose2 X_map_laser{0.025, 0.025, 0.0};
  LaserScan s = make_scan(1081, kInf);
  for (std::size_t i = 0; i < s.ranges.size(); ++i) {
    const double a = s.angle(i);
    if (std::abs(a) < 0.5) s.ranges[i] = static_cast<float>((2.02 - 0.025) / std::cos(a));
  }
  layer.update(s, X_map_laser);
  const GridGeometry& g = layer.geometry();
  const int wall_cx = g.cell(2.02, 0.0).x();
  EXPECT_EQ(wall_cx, 120);
  int marked = 0;
  for (int cy = 0; cy < g.height; ++cy) {
    for (int cx = 0; cx < g.width; ++cx) {
      if (layer.occupancy(cx, cy) != Occupancy::kOccupied) continue;
      ++marked;
      EXPECT_EQ(cx, wall_cx) << "cell (" << cx << ", " << cy << ")";
    }
  }
  // The wall spans |y| ≤ 1.995 tan(0.5) ≈ 1.09 m: about 44 cells.
  EXPECT_GE(marked, 40);
  EXPECT_EQ(layer.occupancy_at(2.02, 0.0), Occupancy::kOccupied);
  EXPECT_EQ(layer.occupancy_at(2.02, 1.0), Occupancy::kOccupied);
  EXPECT_EQ(layer.occupancy_at(2.02, -1.0), Occupancy::kOccupied);
  // In front of the wall: free; behind it: never seen.
  EXPECT_EQ(layer.occupancy_at(1.97, 0.0), Occupancy::kFree);
  EXPECT_EQ(layer.occupancy_at(1.0, 0.5), Occupancy::kFree);
  EXPECT_EQ(layer.occupancy_at(2.2, 0.0), Occupancy::kUnknown);
  EXPECT_EQ(layer.stats().cells_marked, static_cast<std::uint64_t>(marked));
  layer.finalise();
  EXPECT_EQ(layer.costmap().cost_at(2.02, 0.0), kCostLethal);
  EXPECT_EQ(layer.costmap().cost_at(2.2, 0.0), kCostInscribed);  // unknown, but 0.18 m from the wall
  EXPECT_EQ(layer.costmap().cost_at(2.5, 0.0), kCostUnknown);
}

TEST(ObstacleLayer, ClearingLeavesNoHolesNearTheLaser) {
  // Every beam returns at the same range: the multi-resolution clearing must free
  // every cell of the disc inside the ring of hits, for any pose and beam density.
  Rng rng(3);
  for (int trial = 0; trial < 12; ++trial) {
    ObstacleLayer layer(config());
    const int beams = trial % 3 == 0 ? 1081 : trial % 3 == 1 ? 360 : 1800;
    const auto range = static_cast<float>(rng.uniform(1.0, 3.5));
    LaserScan s = make_scan(beams, range);
    s.angle_min = static_cast<float>(-kPi);
    s.angle_increment = static_cast<float>(2.0 * kPi / beams);
    const Pose2 X{rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-kPi, kPi)};
    layer.update(s, X);
    const GridGeometry& g = layer.geometry();
    int holes = 0;
    for (int cy = 0; cy < g.height; ++cy) {
      for (int cx = 0; cx < g.width; ++cx) {
        const Eigen::Vector2d c = g.centre(cx, cy);
        if (std::hypot(c.x() - X.x, c.y() - X.y) > static_cast<double>(range) - 0.1) continue;
        if (layer.occupancy(cx, cy) != Occupancy::kFree) ++holes;
      }
    }
    EXPECT_EQ(holes, 0) << "trial " << trial << ": " << beams << " beams at " << range << " m";
    const double a = X.yaw + s.angle(7);  // the end of beam 7 is marked
    const auto r = static_cast<double>(range);
    EXPECT_EQ(layer.occupancy_at(X.x + r * std::cos(a), X.y + r * std::sin(a)),
              Occupancy::kOccupied);
  }
}

TEST(ObstacleLayer, CellSeenThroughIsClearedAfterScansToClear) {
  for (int scans_to_clear : {1, 3}) {
    LocalCostmapConfig c = config();
    c.scans_to_clear = scans_to_clear;
    ObstacleLayer layer(c);
    const Pose2 X{0.025, 0.025, 0.0};  // a cell centre, so the beam runs along row 80
    LaserScan s = make_scan(541, kNaN);
    const std::size_t ahead = beam_at(s, 0.0);
    s.ranges[ahead] = 1.0f;  // an object 1 m ahead, at x = 1.025
    layer.update(s, X);
    ASSERT_EQ(layer.occupancy_at(1.025, 0.025), Occupancy::kOccupied);
    s.ranges[ahead] = 3.0f;  // it went away: the beam now passes through
    for (int k = 1; k < scans_to_clear; ++k) {
      layer.update(s, X);
      EXPECT_EQ(layer.occupancy_at(1.025, 0.025), Occupancy::kOccupied) << "scan " << k;
    }
    layer.update(s, X);
    EXPECT_EQ(layer.occupancy_at(1.025, 0.025), Occupancy::kFree) << "scans_to_clear " << scans_to_clear;
    EXPECT_EQ(layer.stats().cells_cleared, 1u);
    EXPECT_EQ(layer.occupancy_at(3.025, 0.025), Occupancy::kOccupied);
  }
}

TEST(ObstacleLayer, AHitKeepsItsCellAgainstNeighbouringRays) {
  // Two neighbouring beams: one hits at 1.5 m, the next passes just beside it to 4 m.
  // Clearing runs before marking, so the hit cell stays occupied.
  ObstacleLayer layer(config());
  LaserScan s = make_scan(1081, kNaN);
  const std::size_t i = beam_at(s, 0.0);
  s.ranges[i] = 1.5f;
  s.ranges[i + 1] = 3.9f;
  s.ranges[i - 1] = 3.9f;
  for (int k = 0; k < 3; ++k) layer.update(s, {0.025, 0.025, 0.0});
  EXPECT_EQ(layer.occupancy_at(1.525, 0.025), Occupancy::kOccupied);
  EXPECT_EQ(layer.occupancy_at(1.475, 0.025), Occupancy::kFree);
}

TEST(ObstacleLayer, NanBeamsAreCountedAndSkipped) {
  ObstacleLayer layer(config());
  LaserScan s = make_scan(1081, 2.0f);
  int nans = 0;
  for (std::size_t i = 0; i < s.ranges.size(); i += 3) {
    s.ranges[i] = kNaN;
    ++nans;
  }
  layer.update(s, {0.025, 0.025, 0.0});
  EXPECT_EQ(layer.stats().beams_nan, static_cast<std::uint64_t>(nans));
  EXPECT_EQ(layer.stats().scans, 1u);
  // The remaining beams still mark the 2 m circle and clear inside it.
  EXPECT_EQ(layer.occupancy_at(2.025, 0.025), Occupancy::kOccupied);
  EXPECT_EQ(layer.occupancy_at(1.0, 0.025), Occupancy::kFree);
  // An all-NaN scan changes nothing.
  ObstacleLayer blank(config());
  blank.update(make_scan(1081, kNaN), {});
  EXPECT_EQ(blank.stats().beams_nan, 1081u);
  EXPECT_EQ(blank.occupancy_at(1.0, 0.0), Occupancy::kUnknown);
  EXPECT_EQ(blank.stats().cells_marked, 0u);
}

TEST(ObstacleLayer, NoReturnBeamsClearUpToRaytraceRange) {
  LocalCostmapConfig c = config();
  c.raytrace_range = 2.5;
  ObstacleLayer layer(c);
  for (double x : {1.025, 2.025, 3.025}) layer.mark_point(x, 0.025);
  LaserScan s = make_scan(1081, kNaN);
  s.ranges[beam_at(s, 0.0)] = kInf;
  layer.update(s, {0.025, 0.025, 0.0});
  EXPECT_EQ(layer.occupancy_at(1.025, 0.025), Occupancy::kFree);
  EXPECT_EQ(layer.occupancy_at(2.025, 0.025), Occupancy::kFree);
  EXPECT_EQ(layer.occupancy_at(3.025, 0.025), Occupancy::kOccupied);  // beyond raytrace_range
  EXPECT_EQ(layer.stats().beams_no_return, 1u);
  EXPECT_EQ(layer.stats().cells_cleared, 2u);
  // range_max counts as no return too; and with clearing disabled nothing is freed.
  c.clear_on_no_return = false;
  ObstacleLayer keep(c);
  keep.mark_point(1.025, 0.025);
  s.ranges[beam_at(s, 0.0)] = s.range_max;
  keep.update(s, {0.025, 0.025, 0.0});
  EXPECT_EQ(keep.occupancy_at(1.025, 0.025), Occupancy::kOccupied);
  EXPECT_EQ(keep.stats().beams_no_return, 1u);
}

TEST(ObstacleLayer, RangesBelowMinimumAreIgnored) {
  ObstacleLayer layer(config());
  LaserScan s = make_scan(1081, 0.01f);  // below range_min = 0.05
  s.ranges[0] = -1.0f;
  s.ranges[1] = -kInf;
  layer.update(s, {});
  EXPECT_EQ(layer.stats().beams_out_of_range, 1081u);
  EXPECT_EQ(layer.stats().cells_marked, 0u);
  EXPECT_EQ(layer.occupancy_at(0.3, 0.0), Occupancy::kUnknown);
}

TEST(ObstacleLayer, RejectsNonFiniteGeometryOrPose) {
  ObstacleLayer layer(config());
  LaserScan s = make_scan(100, 1.0f);
  s.angle_increment = 0.0f;
  layer.update(s, {});
  s = make_scan(100, 1.0f);
  layer.update(s, {0.0, std::numeric_limits<double>::quiet_NaN(), 0.0});
  EXPECT_EQ(layer.stats().scans_rejected, 2u);
  EXPECT_EQ(layer.stats().cells_marked, 0u);
}

TEST(ObstacleLayer, BeamsBeyondCapacityAreCounted) {
  LocalCostmapConfig c = config();
  c.max_beams = 100;
  ObstacleLayer layer(c);
  layer.update(make_scan(150, 1.0f), {});
  EXPECT_EQ(layer.stats().beams_over_capacity, 50u);
  EXPECT_GT(layer.stats().cells_marked, 0u);
}

TEST(ObstacleLayer, RecentreKeepsObstaclesAtTheirWorldPosition) {
  ObstacleLayer layer(config());
  layer.mark_point(1.03, 0.52);
  layer.mark_point(-3.9, -3.9);  // will scroll out
  layer.finalise();
  layer.recentre(0.31, -0.27);
  const GridGeometry& g = layer.geometry();
  // Origin snapped to whole cells; the robot's cell is the centre cell.
  EXPECT_NEAR(g.origin_x / g.resolution, std::round(g.origin_x / g.resolution), 1e-9);
  EXPECT_NEAR(g.origin_x, -4.0 + 0.30, 1e-9);
  EXPECT_NEAR(g.origin_y, -4.0 - 0.30, 1e-9);
  EXPECT_EQ(g.cell(0.31, -0.27), Eigen::Vector2i(80, 80));
  EXPECT_EQ(layer.occupancy_at(1.03, 0.52), Occupancy::kOccupied);
  EXPECT_EQ(layer.occupancy_at(-3.9, -3.9), Occupancy::kUnknown);  // now outside the window
  // Cells scrolled in are unknown.
  EXPECT_EQ(layer.occupancy_at(4.2, 0.0), Occupancy::kUnknown);
  layer.finalise();
  EXPECT_EQ(layer.costmap().cost_at(1.03, 0.52), kCostLethal);
  EXPECT_NEAR(layer.costmap().distance_at(1.03 + 0.25, 0.52), 0.25, 1e-6);
  // A jump larger than the window forgets everything.
  layer.recentre(50.0, 50.0);
  layer.finalise();
  EXPECT_EQ(layer.occupancy_at(50.0, 50.0), Occupancy::kUnknown);
  EXPECT_EQ(layer.costmap().cost_at(50.0, 50.0), kCostUnknown);
}

TEST(ObstacleLayer, InflationFollowsNav2AtKnownDistances) {
  LocalCostmapConfig c = config();  // inscribed 0.3, inflation 0.6, scaling 5
  ObstacleLayer layer(c);
  layer.clear_disc(0.0, 0.0, 1.5);          // known free around
  layer.mark_point(0.025, 0.025);           // centre of cell (80, 80)
  layer.finalise();
  const LocalCostmap& m = layer.costmap();
  auto cost_at_cells = [&](int dx, int dy) { return m.cost[m.geometry.index(80 + dx, 80 + dy)]; };
  auto expected = [&](double d) {
    if (d == 0.0) return kCostLethal;
    if (d <= c.inscribed_radius) return kCostInscribed;
    if (d > c.inflation_radius + 1e-9) return kCostFree;
    return static_cast<std::uint8_t>(252.0 * std::exp(-c.cost_scaling * (d - c.inscribed_radius)));
  };
  EXPECT_EQ(cost_at_cells(0, 0), kCostLethal);
  EXPECT_EQ(cost_at_cells(6, 0), kCostInscribed);  // 0.30 m
  EXPECT_EQ(cost_at_cells(7, 0), expected(0.35));  // 252·e^−0.25 = 196
  EXPECT_EQ(cost_at_cells(7, 0), 196);
  EXPECT_EQ(cost_at_cells(0, -10), expected(0.5));
  EXPECT_EQ(cost_at_cells(12, 0), expected(0.6));  // at the radius: 252·e^−1.5 = 56
  EXPECT_EQ(cost_at_cells(12, 0), 56);
  EXPECT_EQ(cost_at_cells(13, 0), kCostFree);
  EXPECT_EQ(cost_at_cells(5, 5), expected(std::hypot(5, 5) * 0.05));
  EXPECT_NEAR(m.distance[m.geometry.index(83, 84)], 0.25, 1e-6);
  // Unknown cells stay unknown unless the robot would touch the obstacle there.
  layer.mark_point(1.825, 0.025);  // outside the free disc, a cell centre
  layer.finalise();
  EXPECT_EQ(m.cost_at(1.825 + 0.2, 0.025), kCostInscribed);
  EXPECT_EQ(m.cost_at(1.825 + 0.45, 0.025), kCostUnknown);
  EXPECT_NEAR(m.distance_at(1.825 + 0.45, 0.025), 0.45, 1e-6);
}

TEST(ObstacleLayer, DistanceFieldEqualsBruteForce) {
  LocalCostmapConfig c = config();
  c.size_x = 3.0;
  c.size_y = 2.0;
  c.max_distance = 0.8;
  c.inflation_radius = 0.5;
  ObstacleLayer layer(c);
  Rng rng(42);
  auto check = [&](const char* when) {
    layer.finalise();
    const GridGeometry& g = layer.geometry();
    int bad = 0;
    for (int cy = 0; cy < g.height; ++cy) {
      for (int cx = 0; cx < g.width; ++cx) {
        const double want = brute_distance(layer, cx, cy);
        const float got = layer.costmap().distance[g.index(cx, cy)];
        if (std::abs(static_cast<double>(got) - want) > 1e-6 && ++bad <= 5) {
          ADD_FAILURE() << when << ": cell (" << cx << ", " << cy << ") " << got << " vs " << want;
        }
      }
    }
    EXPECT_EQ(bad, 0) << when;
  };
  for (int i = 0; i < 25; ++i) layer.mark_point(rng.uniform(-1.5, 1.5), rng.uniform(-1.0, 1.0));
  check("first");
  // Incremental: some cleared, some added, and the window scrolls.
  layer.clear_disc(0.2, 0.1, 0.4);
  for (int i = 0; i < 10; ++i) layer.mark_point(rng.uniform(-1.5, 1.5), rng.uniform(-1.0, 1.0));
  check("edited");
  layer.recentre(0.37, -0.22);
  for (int i = 0; i < 5; ++i) layer.mark_point(rng.uniform(-1.1, 1.8), rng.uniform(-1.2, 0.7));
  check("scrolled");
  layer.recentre(-0.3, 0.4);
  check("scrolled back");
}

TEST(ObstacleLayer, CopyToReusesTheCallersBuffers) {
  ObstacleLayer layer(config());
  layer.mark_point(1.0, 1.0);
  layer.finalise();
  LocalCostmap out = layer.make_prototype();
  const auto* cost = out.cost.data();
  const auto* dist = out.distance.data();
  layer.recentre(0.5, 0.5);
  layer.finalise();
  layer.copy_to(out);
  EXPECT_EQ(out.cost.data(), cost);
  EXPECT_EQ(out.distance.data(), dist);
  EXPECT_EQ(out.cost, layer.costmap().cost);
  EXPECT_EQ(out.distance, layer.costmap().distance);
  EXPECT_DOUBLE_EQ(out.geometry.origin_x, layer.geometry().origin_x);
}

TEST(ObstacleLayer, IncrementalAndFullFinaliseAgree) {
  LocalCostmapConfig inc = config(), full = config();
  full.incremental = false;
  ObstacleLayer a(inc), b(full);
  Rng rng(9);
  LaserScan s = make_scan(721, 3.0f);
  for (int k = 0; k < 30; ++k) {
    for (auto& r : s.ranges) r = static_cast<float>(rng.uniform(0.3, 4.5));
    const Pose2 X{0.02 * k, -0.013 * k, 0.05 * k};
    a.recentre(X.x, X.y);
    b.recentre(X.x, X.y);
    a.update(s, X);
    b.update(s, X);
    a.finalise();
    b.finalise();
    ASSERT_EQ(a.costmap().cost, b.costmap().cost) << "scan " << k;
    ASSERT_EQ(a.costmap().distance, b.costmap().distance) << "scan " << k;
  }
}

TEST(LocalCostmapConfig, ValidationNamesTheField) {
  LocalCostmapConfig c;
  c.inflation_radius = 0.2;  // below inscribed_radius 0.3
  c.max_distance = 20.0;     // 400 cells
  c.resolution = 0.05;
  Validator v("costmap");
  c.validate(v);
  ASSERT_EQ(v.issues().size(), 2u);
  EXPECT_EQ(v.issues()[0].key, "costmap.inflation_radius");
  EXPECT_EQ(v.issues()[0].rule, "must be >= inscribed_radius");
  EXPECT_EQ(v.issues()[1].key, "costmap.max_distance");
  EXPECT_THROW(ObstacleLayer{c}, ConfigError);
  LocalCostmapConfig r;
  r.resolution = 0.0;
  Validator w;
  r.validate(w);
  ASSERT_FALSE(w.ok());
  EXPECT_EQ(w.issues()[0].key, "resolution");
}

}  // namespace
}  // namespace carenav::estimation
