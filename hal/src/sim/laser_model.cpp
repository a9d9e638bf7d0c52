#include "carenav/hal/sim/laser_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace carenav::hal::sim {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInfF = std::numeric_limits<float>::infinity();

/// atan2 to within 1e-5 rad (Abramowitz & Stegun 4.4.49 on [0, 1], then octants).
/// Only bounds beam intervals, which are widened by a beam; hits are computed exactly.
double approx_atan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double hi = std::max(ax, ay), lo = std::min(ax, ay);
  if (hi == 0.0) return 0.0;
  const double z = lo / hi, z2 = z * z;
  double a = z * (0.9998660 + z2 * (-0.3302995 + z2 * (0.1801410 + z2 * (-0.0851330 + z2 * 0.0208351))));
  if (ay > ax) a = 0.5 * std::numbers::pi - a;
  if (x < 0.0) a = std::numbers::pi - a;
  return y < 0.0 ? -a : a;
}

/// An upper bound of asin(x) for x in [0, 1] (tight for small x).
double asin_upper(double x) { return x <= 0.5 ? x + 0.2 * x * x * x : std::asin(std::min(x, 1.0)); }

}  // namespace

void LaserModelConfig::validate(Validator& v) const {
  v.check(beams >= 1 && beams <= 100000, "beams", beams, "must be in [1, 100000]");
  v.check(fov_deg > 0.0 && fov_deg <= 360.0, "fov_deg", fov_deg, "must be in (0, 360] deg");
  v.check(range_min >= 0.0 && std::isfinite(range_min), "range_min", range_min, "must be >= 0 (m)");
  v.check(range_max > range_min && std::isfinite(range_max), "range_max", range_max,
          "must be finite and > range_min");
  v.check(rate_hz > 0.0 && std::isfinite(rate_hz), "rate_hz", rate_hz, "must be > 0 (Hz)");
  v.check(noise_sigma >= 0.0 && std::isfinite(noise_sigma), "noise_sigma", noise_sigma, "must be >= 0 (m)");
  v.check(dropout_probability >= 0.0 && dropout_probability <= 1.0, "dropout_probability", dropout_probability,
          "must be in [0, 1]");
  v.check(std::isfinite(X_base_laser.x) && std::isfinite(X_base_laser.y) && std::isfinite(X_base_laser.yaw),
          "X_base_laser", "(non-finite)", "must be finite");
}

LaserModel::LaserModel(const LaserModelConfig& cfg, const PersonBodyConfig& body, const OccupancyGrid& map)
    : cfg_(cfg), body_(body), caster_(map) {
  const std::size_t n = static_cast<std::size_t>(std::max(cfg_.beams, 1));
  const double fov = cfg_.fov_deg * std::numbers::pi / 180.0;
  if (n == 1) {
    angle_min_ = 0.0;
    angle_increment_ = 0.0;
  } else {
    angle_min_ = -0.5 * fov;
    angle_increment_ = cfg_.fov_deg >= 360.0 ? fov / static_cast<double>(n) : fov / static_cast<double>(n - 1);
  }
  cos_.resize(n);
  sin_.resize(n);
  dir_x_.resize(n);
  dir_y_.resize(n);
  inv_x_.resize(n);
  inv_y_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    // Same float angle as LaserScan::angle(i), so consumers see the directions cast here.
    const double a = static_cast<double>(static_cast<float>(angle_min_)) +
                     static_cast<double>(static_cast<float>(angle_increment_)) * static_cast<double>(i);
    cos_[i] = std::cos(a);
    sin_[i] = std::sin(a);
  }
  angle_min_ = static_cast<double>(static_cast<float>(angle_min_));
  angle_increment_ = static_cast<double>(static_cast<float>(angle_increment_));
  true_range_.assign(n, kInfF);
  const double p = cfg_.dropout_probability;
  inv_log_keep_ = p > 0.0 && p < 1.0 ? 1.0 / std::log1p(-p) : 0.0;
}

std::size_t LaserModel::next_dropout(Rng& rng, std::size_t from) const {
  const double p = cfg_.dropout_probability;
  if (p <= 0.0) return std::numeric_limits<std::size_t>::max();
  if (p >= 1.0) return from;
  // Beams kept before the next dropout ~ Geometric(p): floor(ln(1 − u) / ln(1 − p)).
  const double gap = std::floor(std::log1p(-rng.uniform()) * inv_log_keep_);
  return gap >= static_cast<double>(cos_.size()) ? std::numeric_limits<std::size_t>::max()
                                                 : from + static_cast<std::size_t>(gap);
}

LaserScan LaserModel::make_scan_prototype() const {
  LaserScan s;
  s.angle_min = static_cast<float>(angle_min_);
  s.angle_increment = static_cast<float>(angle_increment_);
  s.range_min = static_cast<float>(cfg_.range_min);
  s.range_max = static_cast<float>(cfg_.range_max);
  s.ranges.assign(cos_.size(), kInfF);
  return s;
}

void LaserModel::cast_legs(const Pose2& X_map_laser, std::span<const PersonState> people) {
  const double r = body_.leg_radius;
  const double rmax = cfg_.range_max;
  const long n = static_cast<long>(cos_.size());
  const double two_pi = 2.0 * std::numbers::pi;
  for (const PersonState& person : people) {
    if (!person.active) continue;
    for (const Eigen::Vector2d* leg : {&person.left_leg, &person.right_leg}) {
      const Eigen::Vector2d q = X_map_laser.inverse_transform(*leg);
      const double rho2 = q.squaredNorm();
      const double rho = std::sqrt(rho2);
      if (rho <= r || rho - r >= rmax) continue;  // inside the leg, or out of range
      long lo = 0, hi = n - 1;
      long lo2 = 1, hi2 = 0;  // a second, wrapped interval (only for fields of view near 360°)
      if (angle_increment_ > 0.0) {
        const double theta = approx_atan2(q.y(), q.x());
        const double half = asin_upper(r / rho) + angle_increment_;  // widened: theta is approximate
        auto range_of = [&](double centre, long& a, long& b) {
          a = std::max(0L, static_cast<long>(std::ceil((centre - half - angle_min_) / angle_increment_)));
          b = std::min(n - 1, static_cast<long>(std::floor((centre + half - angle_min_) / angle_increment_)));
        };
        range_of(theta, lo, hi);
        if (theta - half < angle_min_) {
          range_of(theta + two_pi, lo2, hi2);
        } else if (theta + half > angle_min_ + angle_increment_ * static_cast<double>(n - 1)) {
          range_of(theta - two_pi, lo2, hi2);
        }
      }
      const double c = rho2 - r * r;
      auto hit = [&](long first, long last) {
        for (long i = first; i <= last; ++i) {
          const std::size_t k = static_cast<std::size_t>(i);
          const double b = cos_[k] * q.x() + sin_[k] * q.y();
          const double disc = b * b - c;
          if (b <= 0.0 || disc < 0.0) continue;
          const float t = static_cast<float>(b - std::sqrt(disc));
          if (t < true_range_[k]) true_range_[k] = t;
        }
      };
      hit(lo, hi);
      hit(lo2, hi2);
    }
  }
}

void LaserModel::scan(const Pose2& X_map_base, std::span<const PersonState> people, Rng& rng,
                      const ZigguratNormal& normal, LaserScan& out) {
  const std::size_t n = cos_.size();
  if (out.ranges.size() != n) {  // only when the caller skipped make_scan_prototype(); allocates once
    const LaserScan proto = make_scan_prototype();
    out.angle_min = proto.angle_min;
    out.angle_increment = proto.angle_increment;
    out.ranges.assign(n, kInfF);
  }
  out.range_min = static_cast<float>(cfg_.range_min);
  out.range_max = static_cast<float>(cfg_.range_max);

  const Pose2 X_map_laser = X_map_base.compose(cfg_.X_base_laser);
  if (!std::isfinite(X_map_laser.x) || !std::isfinite(X_map_laser.y) || !std::isfinite(X_map_laser.yaw)) {
    std::fill(true_range_.begin(), true_range_.end(), kNaN);  // no pose, no measurement
    std::fill(out.ranges.begin(), out.ranges.end(), kNaN);
    return;
  }
  std::fill(true_range_.begin(), true_range_.end(), kInfF);
  cast_legs(X_map_laser, people);

  const double c = std::cos(X_map_laser.yaw), s = std::sin(X_map_laser.yaw);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {  // branch-free, so the compiler can vectorise it
    const double dx = c * cos_[i] - s * sin_[i], dy = s * cos_[i] + c * sin_[i];
    dir_x_[i] = dx;
    dir_y_[i] = dy;
    inv_x_[i] = dx != 0.0 ? 1.0 / dx : kInf;
    inv_y_[i] = dy != 0.0 ? 1.0 / dy : kInf;
  }
  // Legs are already in true_range_; the map hit replaces them where it is nearer.
  caster_.cast_fan(X_map_laser.translation(), dir_x_.data(), dir_y_.data(), inv_x_.data(), inv_y_.data(), n,
                   cfg_.range_max, true_range_.data());

  const double rmin = cfg_.range_min, rmax = cfg_.range_max;
  const double sigma = cfg_.noise_sigma;
  // Random draws happen in beam order whatever the beams hit, so the stream does not
  // depend on the scene: dropouts as geometric gaps (one draw per dropout), then
  // one normal per beam.
  Rng local = rng;  // in registers for the loop, written back after
  std::size_t next_drop = next_dropout(local, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = static_cast<double>(true_range_[i]);
    const bool dropped = i == next_drop;
    if (dropped) next_drop = next_dropout(local, i + 1);
    const double noise = sigma > 0.0 ? sigma * normal(local) : 0.0;
    float value;
    if (dropped) {
      value = kNaN;
    } else if (!(r <= rmax)) {
      value = kInfF;
    } else if (r < rmin) {
      value = kNaN;
    } else {
      value = static_cast<float>(std::clamp(r + noise, rmin, rmax));
    }
    out.ranges[i] = value;
  }
  rng = local;
}

}  // namespace carenav::hal::sim
