#pragma once
// Samples that cross threads (DESIGN §1). Variable-length members are sized once
// from the configuration; copying into an already-sized sample does not allocate.
#include <cstdint>
#include <vector>

#include "carenav/core/gaussian.hpp"
#include "carenav/core/pose.hpp"
#include "carenav/core/time.hpp"

namespace carenav {

/// One planar laser sweep in the laser frame. Invalid beams are NaN or +inf.
struct LaserScan {
  TimeNs stamp = 0;               ///< time of the first beam
  std::uint64_t seq = 0;
  float angle_min = 0.0f;         ///< rad
  float angle_increment = 0.0f;   ///< rad
  float range_min = 0.0f;         ///< m
  float range_max = 0.0f;         ///< m
  std::vector<float> ranges;      ///< m, one per beam

  double angle(std::size_t i) const {
    return static_cast<double>(angle_min) + static_cast<double>(angle_increment) * static_cast<double>(i);
  }
  bool valid(std::size_t i) const {
    const float r = ranges[i];
    return r >= range_min && r <= range_max;  // false for NaN
  }
};

/// Wheel encoder feedback: accumulated angle and speed of each wheel.
struct WheelState {
  TimeNs stamp = 0;
  double left_position = 0.0;   ///< rad, accumulated
  double right_position = 0.0;  ///< rad, accumulated
  double left_velocity = 0.0;   ///< rad/s
  double right_velocity = 0.0;  ///< rad/s
};

/// An absolute pose measurement in the map frame (the simulator's stand-in for
/// Monte Carlo localisation until it lands).
struct LocalisationFix {
  TimeNs stamp = 0;
  Pose2 X_map_base;
  PoseCovariance cov = PoseCovariance::Identity() * 1e-4;
};

/// A velocity command from the planner.
struct VelocityCommand {
  TimeNs stamp = 0;     ///< when the planner issued it
  Twist2 twist;
  std::uint64_t cycle = 0;  ///< planner cycle that issued it
};

/// A person as known to the controller: the simulator's (oracle perception) or a
/// track of the laser people tracker (pipeline perception).
struct PersonEstimate {
  std::uint32_t id = 0;  ///< the oracle's person id, or the track's label
  Eigen::Vector2d p_map = Eigen::Vector2d::Zero();  ///< m
  Eigen::Vector2d v_map = Eigen::Vector2d::Zero();  ///< m/s
  Eigen::Matrix4d cov = Eigen::Matrix4d::Identity() * 1e-4;  ///< [x, y, vx, vy]
  double radius = 0.3;  ///< m
  double weight = 1.0;  ///< existence weight in [0, 1] (a track's PHD mass; 1 for the oracle)
  double p_standing = 0.0;  ///< the track's standing share (the tracker's standing mode; else 0)
};

}  // namespace carenav
