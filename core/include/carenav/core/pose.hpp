#pragma once
// SE(2) poses and planar twists (REP-103: x forward, y left, yaw counter-clockwise).
// Names carry frames where frames mix: X_map_base is the pose of base in map.
#include <cmath>

#include <Eigen/Core>

#include "carenav/core/angle.hpp"

namespace carenav {

struct Pose2 {
  double x = 0.0;    ///< m
  double y = 0.0;    ///< m
  double yaw = 0.0;  ///< rad, wrapped to (-pi, pi]

  Eigen::Vector2d translation() const { return {x, y}; }

  /// this ∘ other: other expressed in this frame, returned in this frame's parent.
  Pose2 compose(const Pose2& o) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {x + c * o.x - s * o.y, y + s * o.x + c * o.y, wrap_angle(yaw + o.yaw)};
  }
  Pose2 inverse() const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {-c * x - s * y, s * x - c * y, wrap_angle(-yaw)};
  }
  /// Maps a point from this pose's frame to its parent frame.
  Eigen::Vector2d transform(const Eigen::Vector2d& p) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {x + c * p.x() - s * p.y(), y + s * p.x() + c * p.y()};
  }
  /// Maps a point from the parent frame into this pose's frame.
  Eigen::Vector2d inverse_transform(const Eigen::Vector2d& p) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    const double dx = p.x() - x, dy = p.y() - y;
    return {c * dx + s * dy, -s * dx + c * dy};
  }
};

/// Planar body twist of a differential-drive base.
struct Twist2 {
  double v = 0.0;  ///< m/s along base x
  double w = 0.0;  ///< rad/s about base z
};

/// Exact pose after holding twist for dt seconds (arc, or line when w≈0).
inline Pose2 integrate_twist(const Pose2& p, const Twist2& t, double dt) {
  const double dyaw = t.w * dt;
  if (std::abs(dyaw) < 1e-9) {
    return {p.x + t.v * dt * std::cos(p.yaw), p.y + t.v * dt * std::sin(p.yaw), p.yaw};
  }
  const double r = t.v / t.w;
  const double yaw1 = p.yaw + dyaw;
  return {p.x + r * (std::sin(yaw1) - std::sin(p.yaw)), p.y - r * (std::cos(yaw1) - std::cos(p.yaw)),
          wrap_angle(yaw1)};
}

}  // namespace carenav
