#pragma once
// The rolling local costmap the estimation stage publishes and the planner reads.
// Plain data: the updater (obstacle_layer.hpp) owns how it is filled.
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "carenav/core/grid.hpp"

namespace carenav::estimation {

inline constexpr std::uint8_t kCostFree = 0;
inline constexpr std::uint8_t kCostInscribed = 253;  ///< robot centre here → footprint touches an obstacle
inline constexpr std::uint8_t kCostLethal = 254;     ///< an obstacle cell
inline constexpr std::uint8_t kCostUnknown = 255;    ///< never observed

/// Axis-aligned window in the map frame that follows the robot. Cells are
/// addressed like any GridGeometry; the origin moves in whole cells so that
/// marked obstacles stay registered to the world.
struct LocalCostmap {
  GridGeometry geometry;
  std::vector<std::uint8_t> cost;  ///< inflated cost per cell, geometry.size()
  std::vector<float> distance;     ///< m, cell centre → nearest lethal cell (capped at max_distance)
  float max_distance = 2.0f;       ///< m, the cap used in `distance`

  /// Distance to the nearest obstacle at a world point; +max outside the window.
  float distance_at(double wx, double wy) const {
    const Eigen::Vector2i c = geometry.cell(wx, wy);
    if (!geometry.contains(c.x(), c.y())) return max_distance;
    return distance[geometry.index(c.x(), c.y())];
  }
  std::uint8_t cost_at(double wx, double wy) const {
    const Eigen::Vector2i c = geometry.cell(wx, wy);
    if (!geometry.contains(c.x(), c.y())) return kCostUnknown;
    return cost[geometry.index(c.x(), c.y())];
  }
};

}  // namespace carenav::estimation
