#include "carenav/estimation/people/cluster_extractor.hpp"

#include <cmath>

namespace carenav::estimation::people {
namespace {
ClusterConfig validated(const ClusterConfig& c) {
  Validator v;
  c.validate(v);
  throw_if_invalid(v, "people.clusters");
  return c;
}
}  // namespace

void ClusterConfig::validate(Validator& v) const {
  v.check(std::isfinite(static_margin) && static_margin >= 0.0, "static_margin", static_margin, "must be >= 0");
  v.check(std::isfinite(tolerance) && tolerance > 0.0, "tolerance", tolerance, "must be > 0");
  v.check(min_points >= 1, "min_points", min_points, "must be >= 1");
  v.check(max_points >= min_points, "max_points", max_points, "must be >= min_points");
  v.check(std::isfinite(min_width) && min_width >= 0.0, "min_width", min_width, "must be >= 0");
  v.check(std::isfinite(max_width) && max_width >= min_width, "max_width", max_width, "must be >= min_width");
  v.check(std::isfinite(max_range) && max_range > 0.0, "max_range", max_range, "must be > 0");
  v.check(std::isfinite(centre_offset) && centre_offset >= 0.0 && centre_offset < 0.5, "centre_offset",
          centre_offset, "must be in [0, 0.5)");
  v.check(std::isfinite(sigma) && sigma > 0.0, "sigma", sigma, "must be > 0");
  v.check(std::isfinite(free_log_odds) && free_log_odds > 0.0, "free_log_odds", free_log_odds, "must be > 0");
  v.check(max_clusters >= 1 && max_clusters <= 65536, "max_clusters", max_clusters, "must be in [1, 65536]");
}

ClusterExtractor::ClusterExtractor(const ClusterConfig& config, std::size_t max_beams)
    : config_(validated(config)),
      static_(max_beams, 0),
      members_(max_beams),
      clusters_(static_cast<std::size_t>(config.max_clusters)) {}

void ClusterExtractor::close(const ScanPoints& pts, std::uint32_t first, std::uint32_t last, std::uint32_t n,
                             const OnlineStaticGrid* grid) {
  if (n == 0) return;
  const auto& a = pts[first];
  const auto& b = pts[last];
  const double width = std::hypot(a.fx - b.fx, a.fy - b.fy);
  if (n < static_cast<std::uint32_t>(config_.min_points) || n > static_cast<std::uint32_t>(config_.max_points) ||
      width < config_.min_width || width > config_.max_width) {
    ++stats_.rejected_size;
    return;
  }
  if (count_ >= clusters_.size()) {
    ++stats_.dropped_over_capacity;
    return;
  }
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  std::uint32_t free = 0;
  for (std::uint32_t k = 0; k < n; ++k) {
    const auto& p = pts[members_[k]];
    mean += Eigen::Vector2d(p.fx, p.fy);
    if (grid != nullptr && grid->is_free(p.fx, p.fy, config_.free_log_odds)) ++free;
  }
  mean /= static_cast<double>(n);
  Eigen::Matrix2d spread = Eigen::Matrix2d::Zero();
  for (std::uint32_t k = 0; k < n; ++k) {
    const auto& p = pts[members_[k]];
    const Eigen::Vector2d d = Eigen::Vector2d(p.fx, p.fy) - mean;
    spread += d * d.transpose();
  }
  spread /= static_cast<double>(n);
  const Eigen::Vector2d o = pts.X_frame_laser().translation();
  const Eigen::Vector2d ray = mean - o;
  const double r = ray.norm();
  if (r > 1e-9) mean += config_.centre_offset * ray / r;
  Cluster& c = clusters_[count_++];
  c.m.z = mean;
  c.m.R = Eigen::Matrix2d::Identity() * (config_.sigma * config_.sigma) + 0.25 * spread;
  c.first_beam = first;
  c.last_beam = last;
  c.points = n;
  c.width = width;
  c.free_fraction = static_cast<double>(free) / static_cast<double>(n);
  ++stats_.clusters;
}

std::span<const Cluster> ClusterExtractor::extract(const ScanPoints& pts, const StaticMapField* map,
                                                   const OnlineStaticGrid* grid, bool free_fraction) {
  count_ = 0;
  const bool use_map = map != nullptr && map->has_map();
  const OnlineStaticGrid* free_grid = free_fraction && !use_map ? grid : nullptr;
  const double tol2 = config_.tolerance * config_.tolerance;
  std::uint32_t n = 0, first = 0, last = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto& b = pts[i];
    static_[i] = 0;
    if (!b.valid || b.range > config_.max_range) continue;
    bool is_static = false;
    if (use_map) {
      is_static = map->distance({b.fx, b.fy}) < config_.static_margin;
    } else if (grid != nullptr) {
      is_static = grid->is_static(b.fx, b.fy);
    }
    if (is_static) {
      static_[i] = 1;
      ++stats_.points_static;
      continue;
    }
    ++stats_.points_kept;
    const auto idx = static_cast<std::uint32_t>(i);
    if (n > 0) {
      const auto& p = pts[last];
      const double dx = b.fx - p.fx, dy = b.fy - p.fy;
      if (dx * dx + dy * dy > tol2) {
        close(pts, first, last, n, free_grid);
        n = 0;
      }
    }
    if (n == 0) first = idx;
    members_[n++] = idx;
    last = idx;
  }
  close(pts, first, last, n, free_grid);
  return clusters();
}

}  // namespace carenav::estimation::people
