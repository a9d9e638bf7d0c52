#include "carenav/hal/sim/walker.hpp"

#include <cmath>
#include <limits>
#include <string>

namespace carenav::hal::sim {
namespace {

std::string point_text(const Eigen::Vector2d& p) {
  return "[" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + "]";
}

}  // namespace

void WalkerConfig::validate(Validator& v) const {
  v.check(!waypoints.empty(), "waypoints", "[]", "needs at least one waypoint");
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    v.check(std::isfinite(waypoints[i].x()) && std::isfinite(waypoints[i].y()), "waypoints[" + std::to_string(i) + "]",
            point_text(waypoints[i]), "must be finite");
  }
  v.check(speed > 0.0 && speed < 10.0, "speed", speed, "must be in (0, 10) m/s");
  v.check(start_delay_s >= 0.0 && std::isfinite(start_delay_s), "start_delay_s", start_delay_s, "must be >= 0 (s)");
  v.check(pause_s.size() <= 1 || pause_s.size() == waypoints.size(), "pause_s.size()", pause_s.size(),
          "must be 0, 1 or the number of waypoints (" + std::to_string(waypoints.size()) + ")");
  for (std::size_t i = 0; i < pause_s.size(); ++i) {
    v.check(pause_s[i] >= 0.0 && std::isfinite(pause_s[i]), "pause_s[" + std::to_string(i) + "]", pause_s[i],
            "must be >= 0 (s)");
  }
  v.check(radius > 0.0 && radius < 2.0, "radius", radius, "must be in (0, 2) m");
  v.check(std::isfinite(offset.x()) && std::isfinite(offset.y()), "offset", point_text(offset), "must be finite");
  v.check(trigger_distance >= 0.0 && std::isfinite(trigger_distance), "trigger_distance", trigger_distance,
          "must be >= 0 (m; 0 = no trigger)");
  if (loop) {
    double length = 0.0;
    for (std::size_t i = 0; i < waypoints.size(); ++i) length += (waypoints[(i + 1) % waypoints.size()] - waypoints[i]).norm();
    v.check(waypoints.size() >= 2 && length > 0.0, "loop", "true", "a loop needs at least two distinct waypoints");
  }
}

Walker::Walker(const WalkerConfig& cfg) : cfg_(cfg), started_(cfg.trigger_distance <= 0.0) {
  w_ = cfg_.waypoints;
  for (Eigen::Vector2d& p : w_) p += cfg_.offset;
  const auto& w = w_;
  const std::size_t n = w.size();
  auto pause = [&](std::size_t i) {
    if (cfg_.pause_s.empty()) return 0.0;
    return cfg_.pause_s.size() == 1 ? cfg_.pause_s[0] : cfg_.pause_s[i];
  };
  // Facing direction while standing at waypoint i before leaving it: toward the next distinct waypoint.
  Eigen::Vector2d heading = Eigen::Vector2d::UnitX();
  for (std::size_t i = 1; i < n; ++i) {
    if ((w[i] - w[0]).norm() > 0.0) {
      heading = (w[i] - w[0]).normalized();
      break;
    }
  }
  initial_heading_ = heading;
  double t = 0.0, d = 0.0;
  auto stand = [&](const Eigen::Vector2d& p, double duration) {
    if (duration <= 0.0) return;
    phases_.push_back({t, t + duration, p, p, heading, d, 0.0});
    t += duration;
  };
  auto walk = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const double len = (b - a).norm();
    if (len <= 0.0) return;
    heading = (b - a) / len;
    phases_.push_back({t, t + len / cfg_.speed, a, b, heading, d, cfg_.speed});
    t += len / cfg_.speed;
    d += len;
  };

  stand(w[0], cfg_.start_delay_s);
  arrivals_.assign(n, 0.0);
  arrivals_[0] = t;
  if (!cfg_.loop) {
    for (std::size_t i = 1; i < n; ++i) {
      walk(w[i - 1], w[i]);
      arrivals_[i] = t;
      stand(w[i], pause(i));
    }
    phases_.push_back({t, std::numeric_limits<double>::infinity(), w[n - 1], w[n - 1], heading, d, 0.0});
    lap_begin_ = phases_.size();
    return;
  }
  lap_begin_ = phases_.size();
  lap_start_s_ = t;
  t = 0.0;  // lap phases are timed from the lap start
  for (std::size_t i = 1; i <= n; ++i) {
    walk(w[i - 1], w[i % n]);
    if (i < n) arrivals_[i] = lap_start_s_ + t;
    stand(w[i % n], pause(i % n));
  }
  lap_period_s_ = t;
  lap_distance_ = d;
}

double Walker::first_arrival_s(std::size_t i) const { return i < arrivals_.size() ? arrivals_[i] : 0.0; }

MotionSample Walker::sample(const Phase& ph, double t, double distance_base) const {
  MotionSample m;
  const double dt = std::max(0.0, t - ph.t0);
  m.heading = ph.heading;
  if (ph.speed > 0.0) {
    const double frac = std::min(1.0, dt / (ph.t1 - ph.t0));
    m.p = ph.a + frac * (ph.b - ph.a);
    m.v = ph.speed * ph.heading;
    m.distance = distance_base + ph.d0 + frac * (ph.b - ph.a).norm();
  } else {
    m.p = ph.a;
    m.v.setZero();
    m.distance = distance_base + ph.d0;
  }
  m.active = true;
  return m;
}

void Walker::observe_robot(const Eigen::Vector2d& p_robot, double t_s) {
  if (started_) return;
  if ((p_robot - w_.front()).norm() <= cfg_.trigger_distance) {
    started_ = true;
    t0_ = t_s;
  }
}

MotionSample Walker::at(double t_s) {
  if (!started_) {
    MotionSample m;
    m.p = w_.front();
    m.heading = initial_heading_;
    return m;
  }
  return timeline_at(t_s - t0_);
}

MotionSample Walker::timeline_at(double t_s) {
  if (!cfg_.loop || t_s < lap_start_s_ || lap_begin_ == phases_.size()) {
    const std::size_t end = cfg_.loop ? lap_begin_ : phases_.size();
    if (end == 0) {  // looping walker without a start delay: t_s < lap_start_s_ == 0 only for t < 0
      MotionSample m;
      m.p = w_.front();
      m.heading = phases_.empty() ? Eigen::Vector2d::UnitX() : phases_.front().heading;
      return m;
    }
    if (cursor_ >= end || phases_[cursor_].t0 > t_s) cursor_ = 0;
    while (cursor_ + 1 < end && t_s >= phases_[cursor_].t1) ++cursor_;
    return sample(phases_[cursor_], t_s, 0.0);
  }
  // Lap l spans [lap_start + l·period, lap_start + (l+1)·period); the division is
  // needed only when t leaves the cached lap.
  auto lap_t0 = [&](double l) { return lap_start_s_ + l * lap_period_s_; };
  if (!(t_s >= lap_t0(lap_) && t_s < lap_t0(lap_ + 1.0))) {
    lap_ = std::floor((t_s - lap_start_s_) / lap_period_s_);
    if (t_s < lap_t0(lap_)) lap_ -= 1.0;        // rounding at a lap boundary
    if (t_s >= lap_t0(lap_ + 1.0)) lap_ += 1.0;
    cursor_ = lap_begin_;
  }
  const double tau = t_s - lap_t0(lap_);
  if (cursor_ < lap_begin_ || cursor_ >= phases_.size() || phases_[cursor_].t0 > tau) cursor_ = lap_begin_;
  while (cursor_ + 1 < phases_.size() && tau >= phases_[cursor_].t1) ++cursor_;
  return sample(phases_[cursor_], tau, lap_ * lap_distance_);
}

}  // namespace carenav::hal::sim
