#include "carenav/estimation/localisation/wheel_odometry.hpp"

#include <cmath>

namespace carenav::estimation {

void WheelOdometryConfig::validate(Validator& v) const {
  v.check(std::isfinite(wheels.wheel_radius) && wheels.wheel_radius > 0.0, "wheels.wheel_radius", wheels.wheel_radius,
          "must be > 0");
  v.check(std::isfinite(wheels.track_width) && wheels.track_width > 0.0, "wheels.track_width", wheels.track_width,
          "must be > 0");
  v.check(std::isfinite(alpha_trans) && alpha_trans >= 0.0, "alpha_trans", alpha_trans, "must be >= 0");
  v.check(std::isfinite(alpha_rot) && alpha_rot >= 0.0, "alpha_rot", alpha_rot, "must be >= 0");
  v.check(std::isfinite(alpha_trans_to_rot) && alpha_trans_to_rot >= 0.0, "alpha_trans_to_rot", alpha_trans_to_rot,
          "must be >= 0");
  v.check(std::isfinite(max_wheel_speed) && max_wheel_speed > 0.0, "max_wheel_speed", max_wheel_speed, "must be > 0");
}

WheelOdometry::WheelOdometry(const WheelOdometryConfig& config) : config_(config) {
  Validator v;
  config_.validate(v);
  throw_if_invalid(v, "WheelOdometryConfig");
}

namespace {
bool finite(const WheelState& s) {
  return std::isfinite(s.left_position) && std::isfinite(s.right_position) && std::isfinite(s.left_velocity) &&
         std::isfinite(s.right_velocity);
}
}  // namespace

bool WheelOdometry::update(const WheelState& s) {
  if (!finite(s)) {
    ++rejected_nonfinite_;
    return false;
  }
  const DiffDriveGeometry& g = config_.wheels;
  if (!initialised_) {
    initialised_ = true;
    last_ = s;
    velocity_ = wheels_to_twist({s.left_velocity, s.right_velocity}, g);
    increment_ = {};
    return true;
  }
  if (s.stamp <= last_.stamp) {
    ++rejected_stamp_;
    return false;
  }
  const double dt = to_seconds(s.stamp - last_.stamp);
  const double dl = s.left_position - last_.left_position;
  const double dr = s.right_position - last_.right_position;
  const double limit = 2.0 * config_.max_wheel_speed * dt;
  if (std::abs(dl) > limit || std::abs(dr) > limit) {
    ++rejected_jump_;
    if (previous_was_jump_) {
      // Two implausible steps in a row: the encoders were reset or wrapped. Re-anchor
      // so that odometry resumes; the motion over this step is lost.
      last_ = s;
      previous_was_jump_ = false;
    } else {
      previous_was_jump_ = true;
    }
    return false;
  }
  previous_was_jump_ = false;

  const double sl = g.wheel_radius * dl, sr = g.wheel_radius * dr;
  increment_.ds = 0.5 * (sl + sr);
  increment_.dyaw = (sr - sl) / g.track_width;
  // Both wheels turn at constant speed over the step, so the base follows an exact arc.
  increment_.delta = integrate_twist(Pose2{}, Twist2{increment_.ds, increment_.dyaw}, 1.0);
  X_odom_base_ = X_odom_base_.compose(increment_.delta);
  velocity_ = wheels_to_twist({s.left_velocity, s.right_velocity}, g);
  last_ = s;
  return true;
}

Eigen::Matrix2d WheelOdometry::increment_covariance(double ds, double dyaw) const {
  Eigen::Matrix2d q = Eigen::Matrix2d::Zero();
  q(0, 0) = config_.alpha_trans * std::abs(ds);
  q(1, 1) = config_.alpha_rot * std::abs(dyaw) + config_.alpha_trans_to_rot * std::abs(ds);
  return q;
}

}  // namespace carenav::estimation
