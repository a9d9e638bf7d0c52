#pragma once
// Footprint collision tests against the local costmap and the static map, built for the
// DWA inner loop: a disc costs two distance-field lookups per pose; a polygon adds
// boundary samples only when the nearest obstacle lies between its inscribed and
// circumscribed radii.
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/footprint.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/estimation/local_costmap.hpp"
#include "carenav/planning/cost_grid.hpp"

namespace carenav::planning {

/// Checks a footprint description (used by PlannerConfig::validate).
void validate_footprint(const Footprint& fp, Validator& v);

/// Per-cycle view of the local costmap and the static grid with the lookups precomputed.
/// Distances are cell centre → nearest obstacle cell centre (m). Real-time safe.
class ObstacleView {
 public:
  /// A costmap whose cost/distance arrays do not match its geometry is ignored and
  /// reported by costmap_ok() = false.
  ObstacleView(const estimation::LocalCostmap& costmap, const CostGrid& static_grid);

  bool costmap_ok() const { return costmap_ok_; }
  /// Costmap distance; max_distance outside the window (as LocalCostmap::distance_at).
  double costmap_distance(double x, double y) const {
    const std::int64_t i = costmap_index(x, y);
    return i < 0 ? max_distance_ : static_cast<double>(dist_[i]);
  }
  bool costmap_lethal(double x, double y) const {
    const std::int64_t i = costmap_index(x, y);
    return i >= 0 && cost_[i] == estimation::kCostLethal;
  }
  double static_distance(double x, double y) const { return grid_.static_distance({x, y}); }
  /// Half the cell diagonal of the coarser grid: how far a cell-centre distance can
  /// underestimate the distance to the obstacle cell's nearest point.
  double cell_margin() const { return cell_margin_; }

 private:
  std::int64_t costmap_index(double x, double y) const {
    const double fx = (x - ox_) * inv_res_, fy = (y - oy_) * inv_res_;
    if (!(fx >= 0.0 && fy >= 0.0 && fx < w_ && fy < h_)) return -1;
    return static_cast<std::int64_t>(fy) * width_ + static_cast<std::int64_t>(fx);
  }

  const CostGrid& grid_;
  const float* dist_ = nullptr;
  const std::uint8_t* cost_ = nullptr;
  double ox_ = 0, oy_ = 0, inv_res_ = 0, w_ = 0, h_ = 0;  // w_ = h_ = 0 → nothing inside
  std::int64_t width_ = 0;
  double max_distance_ = 0;
  double cell_margin_ = 0;
  bool costmap_ok_ = true;
};

class FootprintChecker {
 public:
  /// A point of the footprint (base_link) tested against the obstacle fields.
  struct Probe {
    Eigen::Vector2d q = Eigen::Vector2d::Zero();  ///< m, base_link
    double depth = 0.0;  ///< m: boundary samples 0; interior probes their distance to the boundary
    double reach = 0.0;  ///< m, |q| + depth: farthest point from base_link the probe can see
  };

  /// Copies the footprint (recomputing the circumscribed radius of a polygon). A polygon
  /// gets boundary samples every `sample_spacing` m and interior probes on a grid of
  /// 4·sample_spacing, both sorted by reach. Not real-time safe.
  FootprintChecker(const Footprint& fp, double sample_spacing);

  bool is_disc() const { return disc_; }
  double inscribed_radius() const { return inscribed_; }
  double circumscribed_radius() const { return circumscribed_; }
  std::span<const Probe> boundary_samples() const { return boundary_; }
  std::span<const Probe> interior_probes() const { return interior_; }

  /// True if the footprint at (x, y, yaw) overlaps an obstacle (a NaN distance counts as
  /// one). A disc: the centre's distance to the nearest lethal costmap cell or blocked
  /// static cell is below the radius. A polygon: that, or a boundary sample lies in a
  /// lethal/blocked cell, or an interior probe's distance is below its depth (an obstacle
  /// cell centre inside the polygon). Only probes whose reach exceeds the centre distance
  /// are looked at, so poses with no obstacle between the inscribed and circumscribed
  /// radii cost two lookups. An obstacle that crosses the boundary between two poses
  /// and ends up shallower than the interior probes see (~6 sample spacings) can be
  /// missed, as with any sampled check. `clearance` receives the centre distance minus the
  /// inscribed radius (exact for a disc, optimistic for a polygon). Real-time safe.
  bool collides(double x, double y, double yaw, const ObstacleView& obs, double& clearance) const {
    const double dc = obs.costmap_distance(x, y);
    const double ds = obs.static_distance(x, y);
    const double d = dc < ds ? dc : ds;
    clearance = d - inscribed_;
    if (!(dc >= inscribed_) || !(ds >= inscribed_)) return true;
    if (disc_ || d >= circumscribed_ + obs.cell_margin()) return false;
    return polygon_hits(x, y, yaw, d, obs);
  }

 private:
  bool polygon_hits(double x, double y, double yaw, double centre_distance, const ObstacleView& obs) const;

  bool disc_ = true;
  double inscribed_ = 0.0;
  double circumscribed_ = 0.0;
  std::vector<Probe> boundary_;  // sorted by reach, farthest first
  std::vector<Probe> interior_;
};

}  // namespace carenav::planning
