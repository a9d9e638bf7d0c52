#pragma once
// Hand-made maps and local costmaps for the planning tests and benchmarks.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "carenav/core/grid.hpp"
#include "carenav/estimation/local_costmap.hpp"
#include "carenav/estimation/world_snapshot.hpp"
#include "carenav/planning/distance_transform.hpp"

namespace carenav::planning::test {

/// All-free map of w × h cells.
inline OccupancyGrid empty_map(int w, int h, double res = 0.05, double ox = 0.0, double oy = 0.0) {
  OccupancyGrid m;
  m.geometry = {res, ox, oy, w, h};
  m.cells.assign(m.geometry.size(), kCellFree);
  return m;
}

/// Sets every cell whose centre lies in [x0, x1] × [y0, y1] (m) to `value`.
inline void fill_rect(OccupancyGrid& m, double x0, double y0, double x1, double y1,
                      std::int8_t value = kCellOccupied) {
  const GridGeometry& g = m.geometry;
  for (int cy = 0; cy < g.height; ++cy) {
    for (int cx = 0; cx < g.width; ++cx) {
      const Eigen::Vector2d c = g.centre(cx, cy);
      if (c.x() >= x0 && c.x() <= x1 && c.y() >= y0 && c.y() <= y1) m.cells[g.index(cx, cy)] = value;
    }
  }
}

/// A length × width (m) free corridor along x, walled on all sides by `wall` m of
/// occupied cells; the free space is [wall, wall + length] × [wall, wall + width].
inline OccupancyGrid corridor_map(double length, double width, double res = 0.05, double wall = 0.1) {
  const int w = static_cast<int>(std::lround((length + 2 * wall) / res));
  const int h = static_cast<int>(std::lround((width + 2 * wall) / res));
  OccupancyGrid m = empty_map(w, h, res);
  fill_rect(m, -1, -1, wall, 1e9);
  fill_rect(m, wall + length, -1, 1e9, 1e9);
  fill_rect(m, -1, -1, 1e9, wall);
  fill_rect(m, -1, wall + width, 1e9, 1e9);
  return m;
}

/// Free local costmap of size × size m centred (to the cell) on `centre`.
inline estimation::LocalCostmap make_costmap(const Eigen::Vector2d& centre, double size, double res = 0.05,
                                             float max_distance = 2.0f) {
  estimation::LocalCostmap cm;
  const int n = static_cast<int>(std::lround(size / res));
  cm.geometry = {res, std::floor((centre.x() - 0.5 * size) / res) * res, std::floor((centre.y() - 0.5 * size) / res) * res, n, n};
  cm.cost.assign(cm.geometry.size(), estimation::kCostFree);
  cm.distance.assign(cm.geometry.size(), max_distance);
  cm.max_distance = max_distance;
  return cm;
}

/// Marks cells whose centre lies within `radius` of p (m) lethal (call finalise after).
inline void add_lethal_disc(estimation::LocalCostmap& cm, const Eigen::Vector2d& p, double radius) {
  const GridGeometry& g = cm.geometry;
  for (int cy = 0; cy < g.height; ++cy) {
    for (int cx = 0; cx < g.width; ++cx) {
      if ((g.centre(cx, cy) - p).norm() <= radius) cm.cost[g.index(cx, cy)] = estimation::kCostLethal;
    }
  }
}

inline void add_lethal_rect(estimation::LocalCostmap& cm, double x0, double y0, double x1, double y1) {
  const GridGeometry& g = cm.geometry;
  for (int cy = 0; cy < g.height; ++cy) {
    for (int cx = 0; cx < g.width; ++cx) {
      const Eigen::Vector2d c = g.centre(cx, cy);
      if (c.x() >= x0 && c.x() <= x1 && c.y() >= y0 && c.y() <= y1) cm.cost[g.index(cx, cy)] = estimation::kCostLethal;
    }
  }
}

/// Recomputes distance (exact EDT, capped) and inflation from the lethal cells, with the
/// estimation module's rule: d ≤ inscribed → kCostInscribed.
inline void finalise(estimation::LocalCostmap& cm, double inscribed = 0.3) {
  const GridGeometry& g = cm.geometry;
  std::vector<std::uint8_t> lethal(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) lethal[i] = cm.cost[i] == estimation::kCostLethal ? 1 : 0;
  std::vector<float> d(g.size());
  euclidean_distance_transform(lethal, g.width, g.height, d);
  for (std::size_t i = 0; i < g.size(); ++i) {
    const float dm = std::min(cm.max_distance, d[i] * static_cast<float>(g.resolution));
    cm.distance[i] = dm;
    if (lethal[i]) continue;
    cm.cost[i] = static_cast<double>(dm) <= inscribed + 1e-6 ? estimation::kCostInscribed : estimation::kCostFree;
  }
}

/// A snapshot at pose X with velocity v in free space: a valid pose with covariance
/// pose_var · I, a free 8 m costmap around X (no people).
inline estimation::WorldSnapshot open_world(const Pose2& X, const Twist2& v, double pose_var) {
  estimation::WorldSnapshot w;
  w.pose_valid = true;
  w.X_map_base = X;
  w.velocity = v;
  w.pose_cov = PoseCovariance::Identity() * pose_var;
  w.costmap = make_costmap(X.translation(), 8.0);
  finalise(w.costmap, 0.3);
  return w;
}

}  // namespace carenav::planning::test
