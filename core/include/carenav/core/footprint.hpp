#pragma once
#include <vector>

#include <Eigen/Core>

namespace carenav {

/// Robot footprint in base_link: a disc, or a convex polygon when `polygon` is set.
/// `radius` is always the radius of the circumscribed disc for quick rejection.
struct Footprint {
  double radius = 0.3;                    ///< m
  std::vector<Eigen::Vector2d> polygon;   ///< m, counter-clockwise; empty → disc

  bool is_disc() const { return polygon.empty(); }
  /// Radius of the largest disc centred on base_link inside the footprint.
  double inscribed_radius() const;
  /// Recomputes `radius` from the polygon vertices (no-op for a disc).
  void update_circumscribed();
};

}  // namespace carenav
