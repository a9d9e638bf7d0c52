#include "carenav/estimation/obstacles/obstacle_layer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "grid_ops.hpp"

namespace carenav::estimation {

namespace {

constexpr std::uint8_t kUnknown = static_cast<std::uint8_t>(Occupancy::kUnknown);
constexpr std::uint8_t kOccupied = static_cast<std::uint8_t>(Occupancy::kOccupied);
/// Transient state inside update(): was occupied, a ray of this scan passed through.
/// Clearing is `state |= 1`: unknown → free, free → free, occupied → this, this → this.
constexpr std::uint8_t kClearedThisScan = 3;
constexpr std::uint8_t kPrevSentinel = 255;  ///< state_prev_ of scrolled-in cells: forces their cost update
/// Rays of a group may be this far apart (cells) at the outer edge of its band; below
/// 1/√2 every cell of a band lies on some ray's path of the DDA (one cell per column).
constexpr double kRaySpacingCells = 0.7;
constexpr int kMaxLevels = 12;
constexpr float kNoInformation = std::numeric_limits<float>::infinity();

int cells_along(double size, double resolution) { return static_cast<int>(std::lround(size / resolution)); }
int cap_cells(const LocalCostmapConfig& c) { return static_cast<int>(std::ceil(c.max_distance / c.resolution - 1e-9)); }

LocalCostmapConfig validated(const LocalCostmapConfig& c) {
  Validator v;
  c.validate(v);
  throw_if_invalid(v, "LocalCostmapConfig");
  return c;
}

}  // namespace

void LocalCostmapConfig::validate(Validator& v) const {
  const bool res_ok = std::isfinite(resolution) && resolution > 0.0;
  v.check(res_ok, "resolution", resolution, "must be > 0");
  v.check(std::isfinite(size_x) && size_x > 0.0 && (!res_ok || (size_x / resolution >= 3.0 && size_x / resolution <= 16384.0)),
          "size_x", size_x, "must be > 0 and span 3 to 16384 cells");
  v.check(std::isfinite(size_y) && size_y > 0.0 && (!res_ok || (size_y / resolution >= 3.0 && size_y / resolution <= 16384.0)),
          "size_y", size_y, "must be > 0 and span 3 to 16384 cells");
  v.check(std::isfinite(obstacle_range) && obstacle_range >= 0.0, "obstacle_range", obstacle_range, "must be >= 0");
  v.check(std::isfinite(raytrace_range) && raytrace_range >= 0.0, "raytrace_range", raytrace_range, "must be >= 0");
  v.check(std::isfinite(inscribed_radius) && inscribed_radius >= 0.0, "inscribed_radius", inscribed_radius,
          "must be >= 0");
  v.check(std::isfinite(inflation_radius) && inflation_radius >= inscribed_radius, "inflation_radius", inflation_radius,
          "must be >= inscribed_radius");
  v.check(std::isfinite(cost_scaling) && cost_scaling >= 0.0, "cost_scaling", cost_scaling, "must be >= 0");
  v.check(std::isfinite(max_distance) && max_distance > 0.0 && max_distance >= inflation_radius, "max_distance",
          max_distance, "must be > 0 and >= inflation_radius");
  v.check(!res_ok || !std::isfinite(max_distance) || max_distance / resolution <= 253.0, "max_distance", max_distance,
          "must be at most 253 cells (max_distance / resolution)");
  v.check(max_beams >= 1 && max_beams <= 1 << 20, "max_beams", max_beams, "must be in [1, 1048576]");
  v.check(scans_to_clear >= 1 && scans_to_clear <= 255, "scans_to_clear", scans_to_clear, "must be in [1, 255]");
}

ObstacleLayer::ObstacleLayer(const LocalCostmapConfig& config)
    : config_(validated(config)),
      width_(cells_along(config_.size_x, config_.resolution)),
      height_(cells_along(config_.size_y, config_.resolution)),
      dt_(width_, height_, cap_cells(config_)) {
  const std::size_t n = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  costmap_.geometry = GridGeometry{config_.resolution, 0.0, 0.0, width_, height_};
  costmap_.max_distance = static_cast<float>(config_.max_distance);
  costmap_.cost.assign(n, kCostUnknown);
  costmap_.distance.assign(n, costmap_.max_distance);
  state_.assign(n, kUnknown);
  state_prev_.assign(n, kPrevSentinel);
  hold_.assign(n, 0);
  hold_reset_ = static_cast<std::uint8_t>(config_.scans_to_clear - 1);

  // Cost and distance as functions of the squared cell distance d² ∈ [0, far].
  const std::size_t lut = static_cast<std::size_t>(dt_.far()) + 1;
  dist_lut_.resize(lut);
  cost_lut_.resize(lut);
  unknown_lut_.resize(lut);
  for (std::size_t d2 = 0; d2 < lut; ++d2) {
    const bool far = d2 == dt_.far();
    const double d = far ? std::numeric_limits<double>::infinity()
                         : std::sqrt(static_cast<double>(d2)) * config_.resolution;
    dist_lut_[d2] = static_cast<float>(std::min(d, config_.max_distance));
    std::uint8_t cost = kCostFree;
    if (d2 == 0) {
      cost = kCostLethal;
    } else if (d <= config_.inscribed_radius + 1e-9) {  // 6 × 0.05 is 0.30000000000000004
      cost = kCostInscribed;
    } else if (d <= config_.inflation_radius + 1e-9) {
      // Nav2's InflationLayer::computeCost, truncated like it.
      const double factor = std::exp(-config_.cost_scaling * (d - config_.inscribed_radius));
      cost = static_cast<std::uint8_t>(static_cast<double>(kCostInscribed - 1) * factor);
    }
    cost_lut_[d2] = cost;
    // An unknown cell stays unknown unless the robot would touch an obstacle there
    // (Nav2's default, inflate_unknown = false).
    unknown_lut_[d2] = cost >= kCostInscribed ? kCostInscribed : kCostUnknown;
  }

  const auto beams = static_cast<std::size_t>(config_.max_beams);
  clear_cells_.assign(2 * beams + kMaxLevels, kNoInformation);
  cleared_list_.assign(n, 0);
  origin_cx_ = -width_ / 2;
  origin_cy_ = -height_ / 2;
  costmap_.geometry.origin_x = static_cast<double>(origin_cx_) * config_.resolution;
  costmap_.geometry.origin_y = static_cast<double>(origin_cy_) * config_.resolution;
}

void ObstacleLayer::reset_window() {
  std::fill(state_.begin(), state_.end(), kUnknown);
  std::fill(state_prev_.begin(), state_prev_.end(), kPrevSentinel);
  std::fill(costmap_.cost.begin(), costmap_.cost.end(), kCostUnknown);
  std::fill(costmap_.distance.begin(), costmap_.distance.end(), costmap_.max_distance);
  dt_.invalidate();
}

void ObstacleLayer::recentre(double x_map, double y_map) {
  const double fx = std::floor(x_map / config_.resolution), fy = std::floor(y_map / config_.resolution);
  constexpr double kLimit = 1e15;  // beyond this a cell index would not fit; ignore such a request
  if (!(std::abs(fx) < kLimit) || !(std::abs(fy) < kLimit)) return;
  const std::int64_t cx = static_cast<std::int64_t>(fx) - width_ / 2;
  const std::int64_t cy = static_cast<std::int64_t>(fy) - height_ / 2;
  const std::int64_t dx = cx - origin_cx_, dy = cy - origin_cy_;
  if (dx == 0 && dy == 0) return;
  if (dx >= width_ || -dx >= width_ || dy >= height_ || -dy >= height_) {
    reset_window();
  } else {
    const int sx = static_cast<int>(dx), sy = static_cast<int>(dy);
    detail::shift_grid(state_.data(), width_, height_, sx, sy, kUnknown);
    detail::shift_grid(state_prev_.data(), width_, height_, sx, sy, kPrevSentinel);
    detail::shift_grid(hold_.data(), width_, height_, sx, sy, std::uint8_t{0});
    detail::shift_grid(costmap_.cost.data(), width_, height_, sx, sy, kCostUnknown);
    detail::shift_grid(costmap_.distance.data(), width_, height_, sx, sy, costmap_.max_distance);
    dt_.shift(sx, sy);
  }
  origin_cx_ = cx;
  origin_cy_ = cy;
  costmap_.geometry.origin_x = static_cast<double>(origin_cx_) * config_.resolution;
  costmap_.geometry.origin_y = static_cast<double>(origin_cy_) * config_.resolution;
}

int ObstacleLayer::cell_index(double x_map, double y_map) const {
  const double cx = std::floor((x_map - costmap_.geometry.origin_x) / config_.resolution);
  const double cy = std::floor((y_map - costmap_.geometry.origin_y) / config_.resolution);
  if (!(cx >= 0.0 && cy >= 0.0 && cx < width_ && cy < height_)) return -1;  // also rejects NaN
  return static_cast<int>(cy) * width_ + static_cast<int>(cx);
}

Occupancy ObstacleLayer::occupancy(int cx, int cy) const {
  if (!costmap_.geometry.contains(cx, cy)) return Occupancy::kUnknown;
  return static_cast<Occupancy>(state_[costmap_.geometry.index(cx, cy)]);
}

Occupancy ObstacleLayer::occupancy_at(double x_map, double y_map) const {
  const int i = cell_index(x_map, y_map);
  return i < 0 ? Occupancy::kUnknown : static_cast<Occupancy>(state_[static_cast<std::size_t>(i)]);
}

void ObstacleLayer::mark_point(double x_map, double y_map) {
  const int i = cell_index(x_map, y_map);
  if (i < 0) return;
  std::uint8_t& s = state_[static_cast<std::size_t>(i)];
  if (s != kOccupied) ++stats_.cells_marked;
  s = kOccupied;
  hold_[static_cast<std::size_t>(i)] = hold_reset_;
}

void ObstacleLayer::clear_disc(double x_map, double y_map, double radius) {
  if (!std::isfinite(x_map) || !std::isfinite(y_map) || !(radius >= 0.0)) return;
  const GridGeometry& g = costmap_.geometry;
  const Eigen::Vector2i lo = g.cell(x_map - radius, y_map - radius);
  const Eigen::Vector2i hi = g.cell(x_map + radius, y_map + radius);
  const double r2 = radius * radius;
  for (int cy = std::max(lo.y(), 0); cy <= std::min(hi.y(), height_ - 1); ++cy) {
    for (int cx = std::max(lo.x(), 0); cx <= std::min(hi.x(), width_ - 1); ++cx) {
      const Eigen::Vector2d c = g.centre(cx, cy);
      if ((c.x() - x_map) * (c.x() - x_map) + (c.y() - y_map) * (c.y() - y_map) > r2) continue;
      std::uint8_t& s = state_[g.index(cx, cy)];
      if (s == kOccupied) ++stats_.cells_cleared;
      s = static_cast<std::uint8_t>(Occupancy::kFree);
    }
  }
}

namespace {
/// ⌊v⌋ without a libm call (std::floor is one at -O2 on baseline x86-64); |v| < 2⁶³.
std::int64_t floor_to_int(double v) {
  const auto t = static_cast<std::int64_t>(v);
  return static_cast<double>(t) > v ? t - 1 : t;
}
}  // namespace

// Clears the cells of the ray O + t·u, t ∈ [t0, t1) (cell units), excluding the
// column (x-major) or row (y-major) where it ends: one cell per step along the
// major axis, the minor coordinate sampled at column centres in 16.16 fixed point.
// `inside` is how far the ray can go from O without leaving the window by at
// least a cell, so most segments skip the clipping.
int ObstacleLayer::clear_segment(double ox, double oy, double ux, double uy, double t0, double t1, double inside,
                                 int n_cleared) {
  const bool clipped = !(t1 <= inside);
  if (clipped) {
    constexpr double kInset = 1e-6;
    auto clip = [&](double o, double u, int size) {  // slab method
      if (u == 0.0) {
        if (o < kInset || o > size - kInset) t1 = t0;
        return;
      }
      double ta = (kInset - o) / u, tb = (size - kInset - o) / u;
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    };
    clip(ox, ux, width_);
    clip(oy, uy, height_);
    if (!(t1 > t0)) return n_cleared;
  }

  const bool x_major = std::abs(ux) >= std::abs(uy);
  const double om = x_major ? ox : oy, on = x_major ? oy : ox;
  const double um = x_major ? ux : uy, un = x_major ? uy : ux;
  const std::int64_t minor_size = x_major ? height_ : width_;
  const std::int64_t stride_major = x_major ? 1 : width_;
  const std::int64_t stride_minor = x_major ? width_ : 1;

  std::int64_t c0 = floor_to_int(om + t0 * um);
  const std::int64_t c1 = floor_to_int(om + t1 * um);
  const std::int64_t step = um > 0.0 ? 1 : -1;
  std::int64_t n = (c1 - c0) * step;
  if (n <= 0) return n_cleared;
  const double slope = un / um;  // minor per unit of major, |slope| ≤ 1
  constexpr double kOne = 65536.0;
  std::int64_t mf = floor_to_int((on + (static_cast<double>(c0) + 0.5 - om) * slope) * kOne);
  const auto dmf = static_cast<std::int64_t>(static_cast<double>(step) * slope * kOne);  // truncation is fine
  if (clipped) {
    // Sampling at column centres can put the first or last cell half a cell outside
    // the window; drop those steps.
    auto outside = [&](std::int64_t f) { return (f >> 16) < 0 || (f >> 16) >= minor_size; };
    while (n > 0 && outside(mf)) {
      c0 += step;
      mf += dmf;
      --n;
    }
    while (n > 0 && outside(mf + (n - 1) * dmf)) --n;
  }
  stats_.ray_steps += static_cast<std::uint64_t>(n);

  std::uint8_t* const st = state_.data();
  int* const list = cleared_list_.data();
  std::uint8_t* p = st + c0 * stride_major;  // the cell of this step along the major axis, minor row 0
  const std::ptrdiff_t dp = step * stride_major;
  const std::ptrdiff_t w = stride_minor;
  std::int64_t f = mf;
  for (std::int64_t k = 0; k < n; ++k) {
    std::uint8_t* cell = p + (f >> 16) * w;
    const std::uint8_t s = *cell;
    *cell = static_cast<std::uint8_t>(s | 1u);
    if (s == kOccupied) list[n_cleared++] = static_cast<int>(cell - st);  // first pass through it this scan
    p += dp;
    f += dmf;
  }
  return n_cleared;
}

void ObstacleLayer::update(const LaserScan& scan, const Pose2& X_map_laser) {
  ++stats_.scans;
  const double inc = static_cast<double>(scan.angle_increment);
  if (!std::isfinite(scan.angle_min) || !std::isfinite(scan.angle_increment) || inc == 0.0 ||
      !std::isfinite(scan.range_min) || !std::isfinite(scan.range_max) || !std::isfinite(X_map_laser.x) ||
      !std::isfinite(X_map_laser.y) || !std::isfinite(X_map_laser.yaw)) {
    ++stats_.scans_rejected;
    return;
  }
  std::size_t n = scan.ranges.size();
  const auto capacity = static_cast<std::size_t>(config_.max_beams);
  if (n > capacity) {
    stats_.beams_over_capacity += n - capacity;
    n = capacity;
  }
  if (n == 0) return;

  const double inv_res = 1.0 / config_.resolution;
  const double ox = (X_map_laser.x - costmap_.geometry.origin_x) * inv_res;
  const double oy = (X_map_laser.y - costmap_.geometry.origin_y) * inv_res;
  const double raytrace = config_.raytrace_range * inv_res;
  // Rays shorter than this stay a cell inside the window (negative: origin outside).
  const double inside = std::min(std::min(ox, width_ - ox), std::min(oy, height_ - oy)) - 1.5;
  const float range_min = scan.range_min, range_max = scan.range_max;
  const auto obstacle_range = static_cast<float>(config_.obstacle_range);

  // 1. What each beam says: clear up to clear_cells_[i]; mark its end if a hit.
  float* clear0 = clear_cells_.data();
  for (std::size_t i = 0; i < n; ++i) {
    const float r = scan.ranges[i];
    float c = kNoInformation;
    if (std::isnan(r)) {
      ++stats_.beams_nan;
    } else if (r < range_min) {
      ++stats_.beams_out_of_range;
    } else if (r >= range_max) {
      ++stats_.beams_no_return;
      if (config_.clear_on_no_return) c = static_cast<float>(raytrace);
    } else {
      c = static_cast<float>(std::min(static_cast<double>(r) * inv_res, raytrace));
    }
    clear0[i] = c;
  }

  // 2. Group minima per level: level L holds ceil(n / 2^L) groups of 2^L beams.
  const double abs_inc = std::abs(inc);
  std::size_t offsets[kMaxLevels + 1];
  std::size_t counts[kMaxLevels + 1];
  offsets[0] = 0;
  counts[0] = n;
  int top = 0;
  while (top + 1 < kMaxLevels && counts[top] > 1 &&
         kRaySpacingCells / (std::ldexp(abs_inc, top + 1)) >= 2.0) {
    const std::size_t prev = offsets[top], pc = counts[top];
    ++top;
    offsets[top] = prev + pc;
    counts[top] = (pc + 1) / 2;
    float* dst = clear_cells_.data() + offsets[top];
    const float* src = clear_cells_.data() + prev;
    for (std::size_t g = 0; g < counts[top]; ++g) {
      const std::size_t a = 2 * g, b = std::min(2 * g + 1, pc - 1);
      dst[g] = std::min(src[a], src[b]);
    }
  }

  // 3. Clear, coarse levels first (order does not matter: all clearing precedes marking).
  int n_cleared = 0;
  const double base_angle = X_map_laser.yaw + static_cast<double>(scan.angle_min);
  for (int level = top; level >= 0; --level) {
    const double stride = std::ldexp(1.0, level);
    const double lo = level == top ? 0.0 : kRaySpacingCells / (std::ldexp(abs_inc, level + 1));
    const double hi = level == 0 ? std::numeric_limits<double>::infinity()
                                 : kRaySpacingCells / (std::ldexp(abs_inc, level));
    if (lo >= raytrace) continue;
    const float* mins = clear_cells_.data() + offsets[level];
    const std::size_t groups = counts[level];
    const auto full = static_cast<std::size_t>(static_cast<double>(n) / stride);  // groups of 2^L beams
    // Direction of the middle of group 0, then rotate by one group per step.
    double ux = std::cos(base_angle + 0.5 * (stride - 1.0) * inc);
    double uy = std::sin(base_angle + 0.5 * (stride - 1.0) * inc);
    const double cr = std::cos(stride * inc), sr = std::sin(stride * inc);
    for (std::size_t g = 0; g < groups; ++g) {
      if (g == full) {  // the last, partial group: its middle beam directly
        const double first = static_cast<double>(g) * stride;
        const double mid = 0.5 * (first + static_cast<double>(n - 1));
        ux = std::cos(base_angle + mid * inc);
        uy = std::sin(base_angle + mid * inc);
      }
      // +inf: no beam of the group says anything (NaN, too short, or no return
      // without clearing). A segment excludes the column where it ends, so bands
      // overlap by a cell: otherwise near-diagonal rays of two levels can both miss
      // the boundary cell.
      const double end = std::min(hi + 1.0, static_cast<double>(mins[g]));
      if (mins[g] != kNoInformation && end > lo) n_cleared = clear_segment(ox, oy, ux, uy, lo, end, inside, n_cleared);
      const double nx = ux * cr - uy * sr;
      uy = ux * sr + uy * cr;
      ux = nx;
    }
  }

  // 4. Mark the hits of this scan.
  {
    double ux = std::cos(base_angle), uy = std::sin(base_angle);
    const double cr = std::cos(inc), sr = std::sin(inc);
    std::uint8_t* st = state_.data();
    for (std::size_t i = 0; i < n; ++i) {
      const float r = scan.ranges[i];
      if (r >= range_min && r < range_max && r < obstacle_range) {
        const double t = static_cast<double>(r) * inv_res;
        const double hx = ox + t * ux, hy = oy + t * uy;
        if (hx >= 0.0 && hy >= 0.0 && hx < width_ && hy < height_) {
          const std::size_t idx = static_cast<std::size_t>(hy) * static_cast<std::size_t>(width_) +
                                  static_cast<std::size_t>(hx);
          if (st[idx] < kOccupied) ++stats_.cells_marked;  // unknown or free before this scan
          st[idx] = kOccupied;
          hold_[idx] = hold_reset_;
        }
      }
      const double nx = ux * cr - uy * sr;
      uy = ux * sr + uy * cr;
      ux = nx;
    }
  }

  // 5. Occupied cells seen through and not re-marked: one scan less to hold, or free.
  for (int k = 0; k < n_cleared; ++k) {
    const auto idx = static_cast<std::size_t>(cleared_list_[static_cast<std::size_t>(k)]);
    std::uint8_t& s = state_[idx];
    if (s != kClearedThisScan) continue;  // re-marked by this scan
    if (hold_[idx] > 0) {
      --hold_[idx];
      s = kOccupied;
    } else {
      s = static_cast<std::uint8_t>(Occupancy::kFree);
      ++stats_.cells_cleared;
    }
  }
}

void ObstacleLayer::finalise() {
  if (!config_.incremental) {
    dt_.invalidate();
    std::fill(state_prev_.begin(), state_prev_.end(), kPrevSentinel);
  }
  dt_.compute(state_.data(), kOccupied);
  const std::uint16_t* d2 = dt_.d2_data();
  const std::uint8_t* st = state_.data();
  const float* dist_lut = dist_lut_.data();
  const std::uint8_t* cost_lut = cost_lut_.data();
  const std::uint8_t* unknown_lut = unknown_lut_.data();
  float* dist = costmap_.distance.data();
  std::uint8_t* cost = costmap_.cost.data();
  const auto w = static_cast<std::size_t>(width_);
  auto convert = [&](std::size_t i) {
    const std::uint16_t d = d2[i];
    dist[i] = dist_lut[d];
    cost[i] = st[i] == kUnknown ? unknown_lut[d] : cost_lut[d];
  };
  for (int y = 0; y < height_; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * w;
    // A cell's cost changes when its distance does (the transform's spans) or when
    // it becomes known (state differs from the last finalise).
    for (int i = 0; i < dt_.dirty_count(y); ++i) {
      const DistanceTransform::Span span = dt_.dirty_span(y, i);
      for (auto k = row + static_cast<std::size_t>(span.begin); k < row + static_cast<std::size_t>(span.end); ++k) {
        convert(k);
      }
    }
    int lo = 0, hi = 0;
    detail::differing_span(st + row, state_prev_.data() + row, width_, lo, hi);
    for (int x = lo; x < hi; ++x) {
      const std::size_t k = row + static_cast<std::size_t>(x);
      if (st[k] != state_prev_[k]) convert(k);
    }
  }
  std::memcpy(state_prev_.data(), state_.data(), state_.size());
}

void ObstacleLayer::copy_to(LocalCostmap& out) const {
  out.geometry = costmap_.geometry;
  out.max_distance = costmap_.max_distance;
  // assign() into a vector of sufficient capacity does not reallocate.
  out.cost.assign(costmap_.cost.begin(), costmap_.cost.end());
  out.distance.assign(costmap_.distance.begin(), costmap_.distance.end());
}

LocalCostmap ObstacleLayer::make_prototype() const { return costmap_; }

}  // namespace carenav::estimation
