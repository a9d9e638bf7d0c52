#include "carenav/hal/sim/robot_model.hpp"

#include <algorithm>
#include <cmath>

namespace carenav::hal::sim {
namespace {

bool finite(double x) { return std::isfinite(x); }

/// Signed area test: true when the polygon is convex and counter-clockwise.
bool convex_ccw(const std::vector<Eigen::Vector2d>& p) {
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d e0 = p[(i + 1) % n] - p[i];
    const Eigen::Vector2d e1 = p[(i + 2) % n] - p[(i + 1) % n];
    if (e0.x() * e1.y() - e0.y() * e1.x() <= 0.0) return false;
  }
  return true;
}

}  // namespace

void RobotConfig::validate(Validator& v) const {
  v.check(wheels.wheel_radius > 0.0 && finite(wheels.wheel_radius), "wheels.wheel_radius", wheels.wheel_radius,
          "must be > 0 (m)");
  v.check(wheels.track_width > 0.0 && finite(wheels.track_width), "wheels.track_width", wheels.track_width,
          "must be > 0 (m)");
  v.check(max_wheel_speed > 0.0 && finite(max_wheel_speed), "max_wheel_speed", max_wheel_speed,
          "must be > 0 (rad/s)");
  v.check(max_wheel_accel > 0.0 && finite(max_wheel_accel), "max_wheel_accel", max_wheel_accel,
          "must be > 0 (rad/s^2)");
  v.check(footprint.radius > 0.0 && finite(footprint.radius), "footprint.radius", footprint.radius,
          "must be > 0 (m)");
  if (!footprint.is_disc()) {
    const std::size_t n = footprint.polygon.size();
    v.check(n >= 3 && n <= 64, "footprint.polygon.size()", n, "must be in [3, 64] vertices");
    bool all_finite = true;
    double r = 0.0;
    for (const auto& p : footprint.polygon) {
      all_finite = all_finite && finite(p.x()) && finite(p.y());
      r = std::max(r, p.norm());
    }
    v.check(all_finite, "footprint.polygon", "(non-finite vertex)", "vertices must be finite");
    if (n >= 3) v.check(convex_ccw(footprint.polygon), "footprint.polygon", n, "must be convex and counter-clockwise");
    v.check(footprint.radius >= r - 1e-12, "footprint.radius", footprint.radius,
            "must be >= the polygon's circumscribed radius (call update_circumscribed())");
  }
  v.check(encoder_noise >= 0.0 && encoder_noise < 1.0, "encoder_noise", encoder_noise,
          "must be in [0, 1) (relative sigma)");
}

DiffDriveRobot::DiffDriveRobot(const RobotConfig& cfg, const Pose2& X_map_base)
    : cfg_(cfg), X_map_base_(X_map_base) {
  X_map_base_.yaw = wrap_angle(X_map_base_.yaw);
}

void DiffDriveRobot::set_wheel_command(const WheelSpeeds& cmd) {
  auto clamp = [&](double s) {
    if (!std::isfinite(s)) {
      ++rejected_commands_;
      return 0.0;
    }
    return std::clamp(s, -cfg_.max_wheel_speed, cfg_.max_wheel_speed);
  };
  target_ = {clamp(cmd.left), clamp(cmd.right)};
}

void DiffDriveRobot::advance(double dt, double accel_left, double accel_right) {
  const WheelSpeeds s0 = speed_;
  const WheelSpeeds s1{s0.left + accel_left * dt, s0.right + accel_right * dt};
  // Mean wheel speeds over the piece: exact for linearly changing speeds.
  const WheelSpeeds mean{0.5 * (s0.left + s1.left), 0.5 * (s0.right + s1.right)};
  X_map_base_ = integrate_twist(X_map_base_, wheels_to_twist(mean, cfg_.wheels), dt);
  angle_left_ += mean.left * dt;
  angle_right_ += mean.right * dt;
  speed_ = s1;
}

void DiffDriveRobot::step(double dt) {
  if (!(dt > 0.0)) return;
  const double a = cfg_.max_wheel_accel;
  // Time for each wheel to reach its target, and the sign of its acceleration.
  const double dl = target_.left - speed_.left, dr = target_.right - speed_.right;
  const double tl = std::abs(dl) / a, tr = std::abs(dr) / a;
  const double al = dl > 0.0 ? a : (dl < 0.0 ? -a : 0.0);
  const double ar = dr > 0.0 ? a : (dr < 0.0 ? -a : 0.0);
  // Pieces end where a wheel reaches its target; within a piece accelerations are constant.
  const double breaks[3] = {std::min({tl, tr, dt}), std::min(std::max(tl, tr), dt), dt};
  double t = 0.0;
  for (const double b : breaks) {
    if (b > t) {
      advance(b - t, tl > t ? al : 0.0, tr > t ? ar : 0.0);
      t = b;
    }
    if (tl <= t) speed_.left = target_.left;  // snap away rounding
    if (tr <= t) speed_.right = target_.right;
  }
}

WheelState WheelEncoders::read(const DiffDriveRobot& robot, TimeNs stamp, const ZigguratNormal& normal) {
  double scale_left = 1.0, scale_right = 1.0;
  if (sigma_ > 0.0) {
    scale_left += sigma_ * normal(rng_);
    scale_right += sigma_ * normal(rng_);
  }
  const double dl = robot.left_angle() - last_left_, dr = robot.right_angle() - last_right_;
  last_left_ = robot.left_angle();
  last_right_ = robot.right_angle();
  reported_left_ += dl * scale_left;
  reported_right_ += dr * scale_right;
  const WheelSpeeds s = robot.wheel_speeds();
  return {stamp, reported_left_, reported_right_, s.left * scale_left, s.right * scale_right};
}

}  // namespace carenav::hal::sim
