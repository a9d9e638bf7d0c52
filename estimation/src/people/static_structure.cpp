#include "carenav/estimation/people/static_structure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace carenav::estimation::people {

void StaticMapField::set_map(const OccupancyGrid& map, int occupied_threshold) {
  geometry_ = map.geometry;
  distance_.clear();
  if (geometry_.width <= 0 || geometry_.height <= 0 || map.cells.size() != geometry_.size()) return;
  // distanceTransform measures to the nearest zero pixel: structure is 0.
  cv::Mat src(geometry_.height, geometry_.width, CV_8UC1);
  for (int y = 0; y < geometry_.height; ++y) {
    auto* row = src.ptr<std::uint8_t>(y);
    for (int x = 0; x < geometry_.width; ++x) row[x] = map.at(x, y) >= occupied_threshold ? 0 : 255;
  }
  cv::Mat dist;
  cv::distanceTransform(src, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  distance_.resize(geometry_.size());
  const auto res = static_cast<float>(geometry_.resolution);
  for (int y = 0; y < geometry_.height; ++y) {
    const float* row = dist.ptr<float>(y);
    for (int x = 0; x < geometry_.width; ++x) distance_[geometry_.index(x, y)] = row[x] * res;
  }
}

void StaticMapField::clear() {
  distance_.clear();
  distance_.shrink_to_fit();
}

double StaticMapField::distance(const Eigen::Vector2d& p_map) const {
  if (distance_.empty() || !std::isfinite(p_map.x()) || !std::isfinite(p_map.y()))
    return std::numeric_limits<double>::infinity();
  const Eigen::Vector2i c = geometry_.cell(p_map.x(), p_map.y());
  if (!geometry_.contains(c.x(), c.y())) return std::numeric_limits<double>::infinity();
  return static_cast<double>(distance_[geometry_.index(c.x(), c.y())]);
}

void OnlineStaticGridConfig::validate(Validator& v) const {
  const bool res_ok = std::isfinite(resolution) && resolution > 0.0;
  v.check(res_ok, "resolution", resolution, "must be > 0");
  v.check(std::isfinite(size) && size > 0.0 && (!res_ok || (size / resolution >= 8.0 && size / resolution <= 4096.0)),
          "size", size, "must be > 0 and span 8 to 4096 cells");
  v.check(std::isfinite(log_odds_hit) && log_odds_hit > 0.0, "log_odds_hit", log_odds_hit, "must be > 0");
  v.check(std::isfinite(log_odds_miss) && log_odds_miss >= 0.0, "log_odds_miss", log_odds_miss, "must be >= 0");
  v.check(std::isfinite(log_odds_max) && log_odds_max > 0.0, "log_odds_max", log_odds_max, "must be > 0");
  v.check(std::isfinite(log_odds_min) && log_odds_min <= 0.0, "log_odds_min", log_odds_min, "must be <= 0");
  v.check(std::isfinite(decay_rate) && decay_rate >= 0.0, "decay_rate", decay_rate, "must be >= 0");
  v.check(std::isfinite(static_threshold) && static_threshold > 0.0 && static_threshold <= log_odds_max,
          "static_threshold", static_threshold, "must be in (0, log_odds_max]");
  v.check(neighbourhood >= 0 && neighbourhood <= 3, "neighbourhood", neighbourhood, "must be in [0, 3]");
  v.check(std::isfinite(raytrace_range) && raytrace_range >= 0.0, "raytrace_range", raytrace_range, "must be >= 0");
  v.check(raytrace_beam_stride >= 1, "raytrace_beam_stride", raytrace_beam_stride, "must be >= 1");
}

namespace {
OnlineStaticGridConfig validated(const OnlineStaticGridConfig& c) {
  Validator v;
  c.validate(v);
  throw_if_invalid(v, "people.static_grid");
  return c;
}
}  // namespace

OnlineStaticGrid::OnlineStaticGrid(const OnlineStaticGridConfig& config) : config_(validated(config)) {
  const int n = static_cast<int>(std::lround(config_.size / config_.resolution));
  geometry_.resolution = config_.resolution;
  geometry_.width = n;
  geometry_.height = n;
  cells_.resize(geometry_.size());
  scratch_.resize(geometry_.size());
}

void OnlineStaticGrid::reset() {
  std::fill(cells_.begin(), cells_.end(), Cell{});
  started_ = false;
  scan_id_ = 0;
}

float OnlineStaticGrid::decayed(const Cell& c) const {
  const float d = static_cast<float>(config_.decay_rate) * (now_ - c.t);
  if (c.l > 0.0f) return std::max(0.0f, c.l - d);
  return std::min(0.0f, c.l + d);
}

double OnlineStaticGrid::log_odds(double fx, double fy) const {
  const Eigen::Vector2i c = geometry_.cell(fx, fy);
  if (!started_ || !geometry_.contains(c.x(), c.y())) return 0.0;
  return static_cast<double>(decayed(cells_[geometry_.index(c.x(), c.y())]));
}

bool OnlineStaticGrid::is_static(double fx, double fy) const {
  if (!started_) return false;
  const Eigen::Vector2i c = geometry_.cell(fx, fy);
  const int k = config_.neighbourhood;
  const auto threshold = static_cast<float>(config_.static_threshold);
  for (int dy = -k; dy <= k; ++dy) {
    for (int dx = -k; dx <= k; ++dx) {
      const int x = c.x() + dx, y = c.y() + dy;
      if (!geometry_.contains(x, y)) continue;
      if (decayed(cells_[geometry_.index(x, y)]) >= threshold) return true;
    }
  }
  return false;
}

bool OnlineStaticGrid::is_free(double fx, double fy, double threshold) const {
  return started_ && log_odds(fx, fy) <= -threshold;
}

void OnlineStaticGrid::recentre(double fx, double fy) {
  const double half = 0.5 * geometry_.size_x();
  const double ox = std::floor((fx - half) / geometry_.resolution) * geometry_.resolution;
  const double oy = std::floor((fy - half) / geometry_.resolution) * geometry_.resolution;
  if (!started_) {
    geometry_.origin_x = ox;
    geometry_.origin_y = oy;
    return;
  }
  const int sx = static_cast<int>(std::lround((ox - geometry_.origin_x) / geometry_.resolution));
  const int sy = static_cast<int>(std::lround((oy - geometry_.origin_y) / geometry_.resolution));
  if (sx == 0 && sy == 0) return;
  for (int y = 0; y < geometry_.height; ++y) {
    for (int x = 0; x < geometry_.width; ++x) {
      const int ox_c = x + sx, oy_c = y + sy;
      scratch_[geometry_.index(x, y)] =
          geometry_.contains(ox_c, oy_c) ? cells_[geometry_.index(ox_c, oy_c)] : Cell{0.0f, now_, 0, 0};
    }
  }
  cells_.swap(scratch_);
  geometry_.origin_x += sx * geometry_.resolution;
  geometry_.origin_y += sy * geometry_.resolution;
  ++recentres_;
}

void OnlineStaticGrid::integrate(const ScanPoints& pts, TimeNs t, std::span<const std::uint8_t> no_hit) {
  const Pose2& X = pts.X_frame_laser();
  if (!started_) {
    epoch_ = t;
    now_ = 0.0f;
    recentre(X.x, X.y);
    started_ = true;
  }
  now_ = static_cast<float>(to_seconds(t - epoch_));
  const double quarter = 0.25 * geometry_.size_x();
  const double cx = geometry_.origin_x + 0.5 * geometry_.size_x();
  const double cy = geometry_.origin_y + 0.5 * geometry_.size_y();
  if (std::abs(X.x - cx) > quarter || std::abs(X.y - cy) > quarter) recentre(X.x, X.y);
  ++scan_id_;
  if (scan_id_ == 0) scan_id_ = 1;  // 0 means "never"
  const float hit = static_cast<float>(config_.log_odds_hit);
  const float miss = static_cast<float>(config_.log_odds_miss);
  const float lmax = static_cast<float>(config_.log_odds_max);
  const float lmin = static_cast<float>(config_.log_odds_min);
  // Hits first, so a cell with a return in this scan is never also cleared by it.
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto& b = pts[i];
    if (!b.valid || (i < no_hit.size() && no_hit[i] != 0)) continue;
    const Eigen::Vector2i c = geometry_.cell(b.fx, b.fy);
    if (!geometry_.contains(c.x(), c.y())) continue;
    Cell& cell = cells_[geometry_.index(c.x(), c.y())];
    if (cell.hit_scan == scan_id_) continue;
    cell.l = std::min(lmax, decayed(cell) + hit);
    cell.t = now_;
    cell.hit_scan = scan_id_;
  }
  if (miss <= 0.0f) return;
  const double res = geometry_.resolution;
  const auto stride = static_cast<std::size_t>(config_.raytrace_beam_stride);
  for (std::size_t i = 0; i < pts.size(); i += stride) {
    const auto& b = pts[i];
    if (!b.valid) continue;
    const double r = b.range;
    const double reach = std::min(r - 1.5 * res, config_.raytrace_range);
    if (reach <= 0.0) continue;
    // Stepping one cell length at a time in cell coordinates (no division per cell).
    const double ux = (b.fx - X.x) / r, uy = (b.fy - X.y) / r;
    const int steps = static_cast<int>(reach / res);
    const double gx0 = (X.x - geometry_.origin_x) / res, gy0 = (X.y - geometry_.origin_y) / res;
    for (int s = 0; s <= steps; ++s) {
      const double gx = gx0 + ux * s, gy = gy0 + uy * s;
      if (gx < 0.0 || gy < 0.0) break;
      const int gcx = static_cast<int>(gx), gcy = static_cast<int>(gy);
      if (gcx >= geometry_.width || gcy >= geometry_.height) break;
      Cell& cell = cells_[geometry_.index(gcx, gcy)];
      if (cell.hit_scan == scan_id_ || cell.miss_scan == scan_id_) continue;
      cell.l = std::max(lmin, decayed(cell) - miss);
      cell.t = now_;
      cell.miss_scan = scan_id_;
    }
  }
}

}  // namespace carenav::estimation::people
