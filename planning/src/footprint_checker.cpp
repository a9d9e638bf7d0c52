#include "carenav/planning/footprint_checker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace carenav::planning {

void validate_footprint(const Footprint& fp, Validator& v) {
  if (fp.is_disc()) {
    v.check(std::isfinite(fp.radius) && fp.radius > 0.0, "radius", fp.radius, "must be finite and > 0 (m)");
    return;
  }
  const std::size_t n = fp.polygon.size();
  v.check(n >= 3, "polygon", n, "must have at least 3 vertices (or none for a disc)");
  if (n < 3) return;
  bool finite = true;
  for (const auto& p : fp.polygon) finite = finite && std::isfinite(p.x()) && std::isfinite(p.y());
  v.check(finite, "polygon", "non-finite vertex", "every vertex must be finite (m)");
  if (!finite) return;
  // Convex and counter-clockwise with base_link strictly inside: every edge turns left
  // and the origin lies left of every edge.
  bool convex_ccw = true, contains_origin = true;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = fp.polygon[i], b = fp.polygon[(i + 1) % n], c = fp.polygon[(i + 2) % n];
    const Eigen::Vector2d ab = b - a, bc = c - b;
    if (ab.x() * bc.y() - ab.y() * bc.x() <= 0.0) convex_ccw = false;
    if (ab.x() * (-a.y()) - ab.y() * (-a.x()) <= 0.0) contains_origin = false;
  }
  v.check(convex_ccw, "polygon", n, "must be convex and counter-clockwise");
  v.check(contains_origin, "polygon", n, "must contain base_link (0, 0) strictly inside");
}

ObstacleView::ObstacleView(const estimation::LocalCostmap& costmap, const CostGrid& static_grid)
    : grid_(static_grid), max_distance_(static_cast<double>(costmap.max_distance)) {
  const GridGeometry& g = costmap.geometry;
  double coarsest = static_grid.geometry().resolution;
  const bool sized = costmap.cost.size() == g.size() && costmap.distance.size() == g.size();
  costmap_ok_ = sized && (g.size() == 0 || (std::isfinite(g.resolution) && g.resolution > 0.0));
  if (costmap_ok_ && g.size() > 0) {
    dist_ = costmap.distance.data();
    cost_ = costmap.cost.data();
    ox_ = g.origin_x;
    oy_ = g.origin_y;
    inv_res_ = 1.0 / g.resolution;
    w_ = static_cast<double>(g.width);
    h_ = static_cast<double>(g.height);
    width_ = g.width;
    coarsest = std::max(coarsest, g.resolution);
  }
  cell_margin_ = 0.5 * std::numbers::sqrt2 * coarsest;
}

FootprintChecker::FootprintChecker(const Footprint& fp, double sample_spacing) {
  Footprint copy = fp;
  copy.update_circumscribed();
  disc_ = copy.is_disc();
  inscribed_ = copy.inscribed_radius();
  circumscribed_ = copy.radius;
  if (disc_) return;
  const double spacing = sample_spacing > 0.0 ? sample_spacing : 0.025;
  const std::vector<Eigen::Vector2d>& poly = copy.polygon;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % n];
    const int parts = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
    for (int j = 0; j < parts; ++j) {
      const Eigen::Vector2d q = a + (b - a) * (static_cast<double>(j) / parts);
      boundary_.push_back({q, 0.0, q.norm()});
    }
  }
  // Depth of an interior point: distance to the nearest edge (convex polygon).
  const auto depth = [&](const Eigen::Vector2d& q) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % n];
      const Eigen::Vector2d ab = b - a;
      const double cross = ab.x() * (q.y() - a.y()) - ab.y() * (q.x() - a.x());
      if (cross <= 0.0) return -1.0;  // outside (edges are counter-clockwise)
      best = std::min(best, cross / ab.norm());
    }
    return best;
  };
  Eigen::Vector2d lo = poly[0], hi = poly[0];
  for (const auto& p : poly) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double grid = 4.0 * spacing;
  for (double qx = lo.x() + 0.5 * grid; qx < hi.x(); qx += grid) {
    for (double qy = lo.y() + 0.5 * grid; qy < hi.y(); qy += grid) {
      const Eigen::Vector2d q(qx, qy);
      const double dq = depth(q);
      if (dq > 0.0) interior_.push_back({q, dq, q.norm() + dq});
    }
  }
  const auto by_reach = [](const Probe& a, const Probe& b) { return a.reach > b.reach; };
  std::sort(boundary_.begin(), boundary_.end(), by_reach);
  std::sort(interior_.begin(), interior_.end(), by_reach);
}

bool FootprintChecker::polygon_hits(double x, double y, double yaw, double centre_distance,
                                    const ObstacleView& obs) const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  // A boundary sample inside an obstacle cell is within cell_margin of that cell's centre,
  // which is at least centre_distance from base_link.
  const double boundary_min_reach = centre_distance - obs.cell_margin();
  for (const Probe& p : boundary_) {
    if (p.reach < boundary_min_reach) break;
    const double px = x + c * p.q.x() - s * p.q.y();
    const double py = y + s * p.q.x() + c * p.q.y();
    if (obs.costmap_lethal(px, py) || !(obs.static_distance(px, py) > 0.0)) return true;
  }
  for (const Probe& p : interior_) {
    if (p.reach <= centre_distance) break;
    const double px = x + c * p.q.x() - s * p.q.y();
    const double py = y + s * p.q.x() + c * p.q.y();
    if (!(obs.costmap_distance(px, py) >= p.depth) || !(obs.static_distance(px, py) >= p.depth)) return true;
  }
  return false;
}

}  // namespace carenav::planning
