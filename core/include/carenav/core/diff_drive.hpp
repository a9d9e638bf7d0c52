#pragma once
// Differential-drive kinematics shared by the simulator, odometry and actuation.
#include "carenav/core/pose.hpp"

namespace carenav {

struct DiffDriveGeometry {
  double wheel_radius = 0.08;  ///< m
  double track_width = 0.40;   ///< m, distance between the wheel contact points
};

struct WheelSpeeds {
  double left = 0.0;   ///< rad/s
  double right = 0.0;  ///< rad/s
};

inline WheelSpeeds twist_to_wheels(const Twist2& t, const DiffDriveGeometry& g) {
  const double half = 0.5 * g.track_width;
  return {(t.v - t.w * half) / g.wheel_radius, (t.v + t.w * half) / g.wheel_radius};
}

inline Twist2 wheels_to_twist(const WheelSpeeds& s, const DiffDriveGeometry& g) {
  return {0.5 * g.wheel_radius * (s.left + s.right), g.wheel_radius * (s.right - s.left) / g.track_width};
}

}  // namespace carenav
