#pragma once
// Occupancy grid vocabulary (ROS conventions: row 0 is the smallest y, cell (0,0)'s
// corner is the origin, values 0 free, 100 occupied, -1 unknown).
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace carenav {

struct GridGeometry {
  double resolution = 0.05;  ///< m per cell
  double origin_x = 0.0;     ///< m, world position of cell (0,0)'s lower-left corner
  double origin_y = 0.0;     ///< m
  int width = 0;             ///< cells along x
  int height = 0;            ///< cells along y

  std::size_t size() const { return static_cast<std::size_t>(width) * static_cast<std::size_t>(height); }
  bool contains(int cx, int cy) const { return cx >= 0 && cy >= 0 && cx < width && cy < height; }
  std::size_t index(int cx, int cy) const {
    return static_cast<std::size_t>(cy) * static_cast<std::size_t>(width) + static_cast<std::size_t>(cx);
  }
  /// Cell containing a world point (may be outside the grid).
  Eigen::Vector2i cell(double wx, double wy) const {
    return {static_cast<int>(std::floor((wx - origin_x) / resolution)),
            static_cast<int>(std::floor((wy - origin_y) / resolution))};
  }
  /// World position of a cell centre.
  Eigen::Vector2d centre(int cx, int cy) const {
    return {origin_x + (cx + 0.5) * resolution, origin_y + (cy + 0.5) * resolution};
  }
  double size_x() const { return width * resolution; }
  double size_y() const { return height * resolution; }
};

inline constexpr std::int8_t kCellFree = 0;
inline constexpr std::int8_t kCellOccupied = 100;
inline constexpr std::int8_t kCellUnknown = -1;

struct OccupancyGrid {
  GridGeometry geometry;
  std::vector<std::int8_t> cells;  ///< row-major, geometry.size() entries

  std::int8_t at(int cx, int cy) const { return cells[geometry.index(cx, cy)]; }
  /// Occupied or unknown counts as blocked for a robot that must not guess.
  bool blocked(int cx, int cy) const {
    if (!geometry.contains(cx, cy)) return true;
    return at(cx, cy) != kCellFree;
  }
};

}  // namespace carenav
