#include "carenav/planning/cost_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "carenav/planning/distance_transform.hpp"

namespace carenav::planning {

void NavigationFunctionConfig::validate(Validator& v) const {
  v.check(std::isfinite(robot_radius) && robot_radius >= 0.0, "robot_radius", robot_radius, "must be finite and >= 0 (m)");
  v.check(std::isfinite(clearance_distance) && clearance_distance > 0.0, "clearance_distance", clearance_distance,
          "must be finite and > 0 (m)");
  v.check(std::isfinite(clearance_weight) && clearance_weight >= 0.0 && clearance_weight <= 100.0, "clearance_weight",
          clearance_weight, "must be in [0, 100]");
}

namespace {

void check_map(const OccupancyGrid& map) {
  const GridGeometry& g = map.geometry;
  std::ostringstream os;
  if (!(std::isfinite(g.resolution) && g.resolution > 0.0)) {
    os << "occupancy grid: resolution = " << g.resolution << ": must be finite and > 0 (m)";
  } else if (!std::isfinite(g.origin_x) || !std::isfinite(g.origin_y)) {
    os << "occupancy grid: origin = (" << g.origin_x << ", " << g.origin_y << "): must be finite";
  } else if (g.width <= 0 || g.height <= 0) {
    os << "occupancy grid: size = " << g.width << " x " << g.height << ": must be at least 1 x 1 cells";
  } else if (static_cast<long long>(g.width + 2) * static_cast<long long>(g.height + 2) >
             std::numeric_limits<std::int32_t>::max() / 2) {
    os << "occupancy grid: size = " << g.width << " x " << g.height << ": too large for 32-bit cell indices";
  } else if (map.cells.size() != g.size()) {
    os << "occupancy grid: cells = " << map.cells.size() << ": must equal width*height = " << g.size();
  }
  const std::string msg = os.str();
  if (!msg.empty()) throw ConfigError(msg);
}

}  // namespace

CostGrid::CostGrid(const OccupancyGrid& map, const NavigationFunctionConfig& cfg) : geometry_(map.geometry), cfg_(cfg) {
  check_map(map);
  Validator v("navigation_function");
  cfg.validate(v);
  throw_if_invalid(v, "NavigationFunctionConfig");

  const int w = geometry_.width, h = geometry_.height;
  pw_ = w + 2;
  ph_ = h + 2;
  inv_res_ = 1.0 / geometry_.resolution;
  width_d_ = static_cast<double>(w);
  height_d_ = static_cast<double>(h);
  const std::size_t n = static_cast<std::size_t>(pw_) * static_cast<std::size_t>(ph_);

  // Blocked mask on the padded grid; the ring stands for the outside of the map, which is
  // unknown space.
  std::vector<std::uint8_t> blocked(n, cfg.unknown_is_free ? 0 : 1);
  for (int cy = 0; cy < h; ++cy) {
    for (int cx = 0; cx < w; ++cx) {
      const std::int8_t c = map.at(cx, cy);
      bool b = false;
      if (c == kCellUnknown) {
        b = !cfg.unknown_is_free;
      } else if (c < kCellUnknown || c > kCellOccupied) {
        ++invalid_cells_;
        b = true;
      } else {
        b = c != kCellFree;
      }
      blocked[static_cast<std::size_t>(index(cx, cy))] = b ? 1 : 0;
    }
  }
  dist_.assign(n, 0.0f);
  euclidean_distance_transform(blocked, pw_, ph_, dist_);
  const auto res = static_cast<float>(geometry_.resolution);
  for (auto& d : dist_) d *= res;  // +inf stays +inf

  mult_.assign(n, static_cast<float>(1.0 + cfg.clearance_weight));
  trav_.assign(n, 0);
  for (int cy = 0; cy < h; ++cy) {
    for (int cx = 0; cx < w; ++cx) {
      const auto i = static_cast<std::size_t>(index(cx, cy));
      const double d = static_cast<double>(dist_[i]);
      // d ≤ robot_radius is blocked, as the local costmap's kCostInscribed rule; the
      // tolerance absorbs float rounding of cell multiples (6 × 0.05f ≠ 0.30).
      if (blocked[i] || !(d > cfg.robot_radius + 1e-6)) continue;
      trav_[i] = 1;
      ++traversable_cells_;
      const double deficit = std::max(0.0, cfg.clearance_distance - d) / cfg.clearance_distance;
      mult_[i] = static_cast<float>(1.0 + cfg.clearance_weight * deficit);
    }
  }
  outside_distance_ = cfg.unknown_is_free ? std::numeric_limits<double>::infinity() : 0.0;

  const double half = 0.5 * geometry_.resolution;
  const double half_diag = half * std::numbers::sqrt2;
  // 0..3 straight (+x, -x, +y, -y), 4..7 diagonals with their two straight corners.
  nbr_[0] = {1, half, -1, -1};
  nbr_[1] = {-1, half, -1, -1};
  nbr_[2] = {pw_, half, -1, -1};
  nbr_[3] = {-pw_, half, -1, -1};
  nbr_[4] = {pw_ + 1, half_diag, 0, 2};
  nbr_[5] = {pw_ - 1, half_diag, 1, 2};
  nbr_[6] = {-pw_ + 1, half_diag, 0, 3};
  nbr_[7] = {-pw_ - 1, half_diag, 1, 3};
}

double CostGrid::max_edge_cost() const {
  return std::numbers::sqrt2 * geometry_.resolution * (1.0 + cfg_.clearance_weight);
}

double CostGrid::octile(int dx, int dy) const {
  const int ax = dx < 0 ? -dx : dx, ay = dy < 0 ? -dy : dy;
  const int lo = std::min(ax, ay), hi = std::max(ax, ay);
  return geometry_.resolution * (static_cast<double>(hi - lo) + std::numbers::sqrt2 * static_cast<double>(lo));
}

}  // namespace carenav::planning
