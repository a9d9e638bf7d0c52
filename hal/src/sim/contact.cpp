#include "carenav/hal/sim/contact.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace carenav::hal::sim {
namespace {

constexpr double kSqrt2 = 1.4142135623730951;
constexpr std::size_t kMaxPolygon = 64;  // validated in RobotConfig

double distance_to_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

}  // namespace

WallContact::WallContact(const OccupancyGrid& grid) : geometry_(grid.geometry) {
  occupied_.assign(geometry_.size(), 0);
  for (std::size_t i = 0; i < occupied_.size(); ++i) {
    if (grid.cells[i] == kCellOccupied) {
      occupied_[i] = 1;
      any_occupied_ = true;
    }
  }
  distance_.assign(geometry_.size(), std::numeric_limits<float>::infinity());
  if (!any_occupied_ || geometry_.size() == 0) return;
  cv::Mat src(geometry_.height, geometry_.width, CV_8UC1);
  for (int y = 0; y < geometry_.height; ++y) {
    for (int x = 0; x < geometry_.width; ++x) {
      src.at<std::uint8_t>(y, x) = occupied(x, y) ? 0 : 255;
    }
  }
  cv::Mat dist;
  cv::distanceTransform(src, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  for (int y = 0; y < geometry_.height; ++y) {
    for (int x = 0; x < geometry_.width; ++x) distance_[geometry_.index(x, y)] = dist.at<float>(y, x);
  }
}

double WallContact::clearance_lower_bound(const Eigen::Vector2d& p_map) const {
  if (!any_occupied_) return std::numeric_limits<double>::infinity();
  const Eigen::Vector2i c = geometry_.cell(p_map.x(), p_map.y());
  if (!geometry_.contains(c.x(), c.y())) {
    // Outside the grid: the distance to the grid's box is a valid lower bound.
    const double x0 = geometry_.origin_x, y0 = geometry_.origin_y;
    const double dx = std::max({x0 - p_map.x(), 0.0, p_map.x() - (x0 + geometry_.size_x())});
    const double dy = std::max({y0 - p_map.y(), 0.0, p_map.y() - (y0 + geometry_.size_y())});
    return std::hypot(dx, dy);
  }
  if (occupied(c.x(), c.y())) return 0.0;
  // |p - o| >= |centre - o| - half diagonal, and the square reaches half a diagonal further.
  const double d = static_cast<double>(distance_[geometry_.index(c.x(), c.y())]);
  return std::max(0.0, (d - kSqrt2) * geometry_.resolution);
}

bool WallContact::disc_hits_cells(const Eigen::Vector2d& c, double radius) const {
  const Eigen::Vector2i lo = geometry_.cell(c.x() - radius, c.y() - radius);
  const Eigen::Vector2i hi = geometry_.cell(c.x() + radius, c.y() + radius);
  const double res = geometry_.resolution, r2 = radius * radius;
  for (int cy = std::max(lo.y(), 0); cy <= std::min(hi.y(), geometry_.height - 1); ++cy) {
    for (int cx = std::max(lo.x(), 0); cx <= std::min(hi.x(), geometry_.width - 1); ++cx) {
      if (!occupied_[geometry_.index(cx, cy)]) continue;
      const double x0 = geometry_.origin_x + cx * res, y0 = geometry_.origin_y + cy * res;
      const double dx = std::clamp(c.x(), x0, x0 + res) - c.x();
      const double dy = std::clamp(c.y(), y0, y0 + res) - c.y();
      if (dx * dx + dy * dy < r2) return true;
    }
  }
  return false;
}

bool WallContact::polygon_hits_cells(const Eigen::Vector2d* v, std::size_t n) const {
  Eigen::Vector2d lo = v[0], hi = v[0];
  for (std::size_t i = 1; i < n; ++i) {
    lo = lo.cwiseMin(v[i]);
    hi = hi.cwiseMax(v[i]);
  }
  const Eigen::Vector2i clo = geometry_.cell(lo.x(), lo.y());
  const Eigen::Vector2i chi = geometry_.cell(hi.x(), hi.y());
  const double res = geometry_.resolution;
  for (int cy = std::max(clo.y(), 0); cy <= std::min(chi.y(), geometry_.height - 1); ++cy) {
    for (int cx = std::max(clo.x(), 0); cx <= std::min(chi.x(), geometry_.width - 1); ++cx) {
      if (!occupied_[geometry_.index(cx, cy)]) continue;
      const double x0 = geometry_.origin_x + cx * res, y0 = geometry_.origin_y + cy * res;
      // Separating axes: the square's axes (bounding boxes) and the polygon's edge normals.
      if (hi.x() <= x0 || lo.x() >= x0 + res || hi.y() <= y0 || lo.y() >= y0 + res) continue;
      bool separated = false;
      for (std::size_t i = 0; i < n && !separated; ++i) {
        const Eigen::Vector2d a = v[i], b = v[(i + 1) % n];
        const Eigen::Vector2d normal(b.y() - a.y(), a.x() - b.x());  // outward for counter-clockwise
        double min_proj = std::numeric_limits<double>::infinity();
        for (int corner = 0; corner < 4; ++corner) {
          const Eigen::Vector2d q(x0 + ((corner & 1) ? res : 0.0), y0 + ((corner & 2) ? res : 0.0));
          min_proj = std::min(min_proj, normal.dot(q - a));
        }
        separated = min_proj >= 0.0;
      }
      if (!separated) return true;
    }
  }
  return false;
}

bool WallContact::in_contact(const Footprint& footprint, const Pose2& X_map_base) const {
  if (!any_occupied_) return false;
  const Eigen::Vector2d centre = X_map_base.translation();
  if (clearance_lower_bound(centre) > footprint.radius) return false;
  if (footprint.is_disc()) return disc_hits_cells(centre, footprint.radius);
  std::array<Eigen::Vector2d, kMaxPolygon> v;
  const std::size_t n = std::min(footprint.polygon.size(), kMaxPolygon);
  for (std::size_t i = 0; i < n; ++i) v[i] = X_map_base.transform(footprint.polygon[i]);
  return polygon_hits_cells(v.data(), n);
}

bool footprint_overlaps_disc(const Footprint& footprint, const Pose2& X_map_base, const Eigen::Vector2d& p_map,
                             double radius) {
  const double centre_distance = (p_map - X_map_base.translation()).norm();
  if (centre_distance >= footprint.radius + radius) return false;
  if (footprint.is_disc()) return true;
  const Eigen::Vector2d p = X_map_base.inverse_transform(p_map);
  const auto& poly = footprint.polygon;
  const std::size_t n = poly.size();
  bool inside = true;
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[(i + 1) % n];
    const Eigen::Vector2d e = b - a;
    if (e.x() * (p.y() - a.y()) - e.y() * (p.x() - a.x()) < 0.0) inside = false;
    d = std::min(d, distance_to_segment(p, a, b));
  }
  return inside || d < radius;
}

}  // namespace carenav::hal::sim
