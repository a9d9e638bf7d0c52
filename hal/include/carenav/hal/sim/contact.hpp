#pragma once
// Contact tests of the robot footprint against walls (occupied cells) and people
// (discs). Exact for the footprint's geometry: a disc against cell squares, a
// convex polygon against cell squares by separating axes.
#include <vector>

#include <Eigen/Core>

#include "carenav/core/footprint.hpp"
#include "carenav/core/grid.hpp"
#include "carenav/core/pose.hpp"

namespace carenav::hal::sim {

class WallContact {
 public:
  /// Precomputes the Euclidean distance field of the occupied cells (OpenCV
  /// distanceTransform). Free and unknown cells are not solid. Not real-time safe.
  explicit WallContact(const OccupancyGrid& grid);

  /// True when `footprint` placed at X_map_base overlaps an occupied cell. Far from
  /// walls this is one distance-field lookup; near them the cells under the
  /// footprint's bounding box are tested exactly. Real-time safe.
  bool in_contact(const Footprint& footprint, const Pose2& X_map_base) const;

  /// A lower bound (m) on the distance from `p_map` to the nearest occupied cell
  /// (0 inside one; +inf when the map has none). Real-time safe.
  double clearance_lower_bound(const Eigen::Vector2d& p_map) const;

 private:
  bool occupied(int cx, int cy) const {
    return geometry_.contains(cx, cy) && occupied_[geometry_.index(cx, cy)] != 0;
  }
  bool disc_hits_cells(const Eigen::Vector2d& c, double radius) const;
  bool polygon_hits_cells(const Eigen::Vector2d* v, std::size_t n) const;

  GridGeometry geometry_;
  std::vector<std::uint8_t> occupied_;  ///< 1 for an occupied cell
  std::vector<float> distance_;         ///< cells, centre to nearest occupied centre
  bool any_occupied_ = false;
};

/// True when the footprint at X_map_base overlaps the disc (p_map, radius).
/// Real-time safe.
bool footprint_overlaps_disc(const Footprint& footprint, const Pose2& X_map_base, const Eigen::Vector2d& p_map,
                             double radius);

}  // namespace carenav::hal::sim
