#pragma once
// Exact ray casting against the occupied cells of an occupancy grid.
//
// At construction every free cell stores its Chebyshev distance k to the nearest
// occupied cell, so the square of (2k−1)² cells centred on it is empty, and how far
// that square's band of rows (columns) stays empty toward ±x (±y). A ray standing
// in the cell jumps to the boundary of whichever of the two elongated empty boxes
// it leaves last: one jump down a corridor, one jump along a wall, and a plain
// cell-by-cell DDA only in clutter. The reported range is the exact distance to
// the first occupied cell's boundary (no sphere-tracing tolerance).
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/grid.hpp"

namespace carenav::hal::sim {

class GridRaycaster {
 public:
  /// Occupied (100) cells are solid; free and unknown cells are not, and outside the
  /// grid nothing is. Not real-time safe (allocates and computes the fields;
  /// O(cells · log(height + width))).
  explicit GridRaycaster(const OccupancyGrid& grid);

  /// Distance (m) from `origin_map` along the unit direction (`dir_x`, `dir_y`) to
  /// the first occupied cell, or +inf when there is none closer than `max_range`.
  /// An origin inside an occupied cell gives 0; a non-finite origin or direction
  /// gives +inf. Real-time safe.
  double cast(const Eigen::Vector2d& origin_map, double dir_x, double dir_y, double max_range) const;

  /// Casts n rays from one origin (a laser's beams). `nearest` is in/out: on input
  /// the nearest hit found so far per ray (m; +inf for none, e.g. a leg), on output
  /// the map hit when that is closer (and < max_range), else unchanged. Same
  /// results as cast(); several rays are marched interleaved so that their
  /// dependency chains overlap. Rays with a non-finite origin or direction are left
  /// unchanged. Real-time safe.
  void cast_fan(const Eigen::Vector2d& origin_map, const double* dir_x, const double* dir_y, std::size_t n,
                double max_range, float* nearest) const;
  /// As above with the reciprocals 1/dir (±inf for 0) supplied, e.g. from a
  /// vectorised loop, so the lanes do no division. Real-time safe.
  void cast_fan(const Eigen::Vector2d& origin_map, const double* dir_x, const double* dir_y, const double* inv_x,
                const double* inv_y, std::size_t n, double max_range, float* nearest) const;

  const GridGeometry& geometry() const { return geometry_; }
  /// Chebyshev distance (cells) of a cell to the nearest occupied cell, capped at 255
  /// and at 1 + the distance to the grid's edge; 0 when occupied.
  int clearance(int cx, int cy) const { return cells_[geometry_.index(cx, cy)].k; }

  /// Per-cell skip data. With m = k − 1 and run = {xp, xm, yp, ym} the boxes
  /// [x−m, x+xp] × [y−m, y+m], [x−xm, x+m] × [y−m, y+m], [x−m, x+m] × [y−m, y+yp] and
  /// [x−m, x+m] × [y−ym, y+m] hold no occupied cell (clipped to the grid). All
  /// values capped at 255.
  struct SkipCell {
    std::uint8_t k = 0;
    std::uint8_t run[4] = {0, 0, 0, 0};
  };
  enum Run : std::size_t { kRunXPlus = 0, kRunXMinus = 1, kRunYPlus = 2, kRunYMinus = 3 };
  const SkipCell& skip_cell(int cx, int cy) const { return cells_[geometry_.index(cx, cy)]; }

 private:
  GridGeometry geometry_;
  std::vector<SkipCell> cells_;
};

}  // namespace carenav::hal::sim
