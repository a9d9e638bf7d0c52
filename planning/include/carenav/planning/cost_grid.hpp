#pragma once
// The static map as the navigation function and A* see it: traversability (the map
// inflated by the robot radius), the clearance cost multiplier and the distance to the
// nearest blocked cell, on a grid padded by one never-traversable cell on each side so
// that neighbour loops need no bounds checks.
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/grid.hpp"
#include "carenav/planning/navigation_function_config.hpp"

namespace carenav::planning {

class CostGrid {
 public:
  /// One of the 8 moves. Edge cost between cells a and b is half_length·(m_a + m_b), i.e.
  /// the step length times the mean clearance multiplier of its two cells (symmetric, so
  /// a search from the goal and one from the start agree).
  struct Neighbour {
    std::int32_t offset = 0;  ///< padded-index offset
    double half_length = 0;   ///< m, half the step length (res/2 or res·√2/2)
    int corner_a = -1;        ///< for diagonals: the two 4-neighbour moves that must both be
    int corner_b = -1;        ///< traversable (no corner cutting); -1 for straight moves
  };

  /// Checks the map (throws ConfigError naming the problem: bad resolution, size, cell count)
  /// and builds every field. Cells whose value is not -1 or 0..100 are treated as occupied
  /// and counted in invalid_cells(). Not real-time safe.
  CostGrid(const OccupancyGrid& map, const NavigationFunctionConfig& cfg);

  const GridGeometry& geometry() const { return geometry_; }
  const NavigationFunctionConfig& config() const { return cfg_; }
  int padded_width() const { return pw_; }
  int padded_height() const { return ph_; }
  std::size_t padded_size() const { return dist_.size(); }
  /// Padded index of map cell (cx, cy); valid for cx in [-1, width], cy in [-1, height].
  std::int32_t index(int cx, int cy) const { return (cy + 1) * pw_ + (cx + 1); }
  Eigen::Vector2i cell_of(std::int32_t i) const { return {i % pw_ - 1, i / pw_ - 1}; }
  /// Centre of the cell with padded index i (m, map frame).
  Eigen::Vector2d centre_of(std::int32_t i) const {
    const Eigen::Vector2i c = cell_of(i);
    return geometry_.centre(c.x(), c.y());
  }
  /// Padded index of the cell containing p, or -1 outside the map (NaN included).
  std::int32_t index_at(const Eigen::Vector2d& p) const {
    const double fx = (p.x() - geometry_.origin_x) * inv_res_;
    const double fy = (p.y() - geometry_.origin_y) * inv_res_;
    if (!(fx >= 0.0 && fy >= 0.0 && fx < width_d_ && fy < height_d_)) return -1;
    return index(static_cast<int>(fx), static_cast<int>(fy));
  }

  bool traversable(std::int32_t i) const { return trav_[static_cast<std::size_t>(i)] != 0; }
  float multiplier(std::int32_t i) const { return mult_[static_cast<std::size_t>(i)]; }
  /// m, from the cell centre to the nearest blocked cell centre (0 on blocked cells).
  float distance(std::int32_t i) const { return dist_[static_cast<std::size_t>(i)]; }
  /// Nearest-cell lookup of the distance to the nearest blocked cell (m); outside the map
  /// 0, or +inf when unknown_is_free. Real-time safe.
  double static_distance(const Eigen::Vector2d& p) const {
    const std::int32_t i = index_at(p);
    return i < 0 ? outside_distance_ : static_cast<double>(dist_[static_cast<std::size_t>(i)]);
  }

  const std::array<Neighbour, 8>& neighbours() const { return nbr_; }
  /// Smallest and largest possible edge cost (m).
  double min_edge_cost() const { return geometry_.resolution; }
  double max_edge_cost() const;
  /// Octile distance (m) between cells dx, dy apart: an admissible heuristic because every
  /// clearance multiplier is ≥ 1.
  double octile(int dx, int dy) const;
  std::size_t invalid_cells() const { return invalid_cells_; }
  std::size_t traversable_cells() const { return traversable_cells_; }

 private:
  GridGeometry geometry_;
  NavigationFunctionConfig cfg_;
  int pw_ = 0, ph_ = 0;
  double inv_res_ = 0.0, width_d_ = 0.0, height_d_ = 0.0;
  double outside_distance_ = 0.0;
  std::vector<float> dist_;
  std::vector<float> mult_;
  std::vector<std::uint8_t> trav_;
  std::array<Neighbour, 8> nbr_{};
  std::size_t invalid_cells_ = 0;
  std::size_t traversable_cells_ = 0;
};

}  // namespace carenav::planning
