#pragma once
// The simulated differential-drive base: wheel-speed slew under an acceleration
// limit, exact pose integration, and wheel encoders with slip noise.
#include <cstdint>

#include "carenav/core/diff_drive.hpp"
#include "carenav/core/footprint.hpp"
#include "carenav/core/pose.hpp"
#include "carenav/core/random.hpp"
#include "carenav/core/samples.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/hal/sim/ziggurat.hpp"

namespace carenav::hal::sim {

struct RobotConfig {
  DiffDriveGeometry wheels;
  double max_wheel_speed = 15.0;  ///< rad/s, each wheel's target is clamped to ±this
  double max_wheel_accel = 20.0;  ///< rad/s², each wheel's speed slews at most this fast
  Footprint footprint;            ///< default: disc of radius 0.30 m
  /// Relative sigma of each encoder reading's increment (wheel slip): every
  /// wheel_state() reports Δangle · (1 + encoder_noise · n), n ~ N(0, 1).
  double encoder_noise = 0.005;

  void validate(Validator& v) const;
};

/// Rigid-body state of the base. The true motion follows the slewed wheel speeds
/// exactly; only the encoder readings are noisy.
class DiffDriveRobot {
 public:
  /// Not real-time safe only in that it copies the config.
  DiffDriveRobot(const RobotConfig& cfg, const Pose2& X_map_base);

  /// Per-wheel targets (rad/s), clamped to ±max_wheel_speed; a non-finite target
  /// becomes 0 and is counted in rejected_commands(). Real-time safe.
  void set_wheel_command(const WheelSpeeds& cmd);
  /// Advances by dt seconds (> 0): wheel speeds slew toward their targets; the pose
  /// is integrated piecewise between the instants a wheel reaches its target, each
  /// piece as an arc with its mean twist (exact yaw and wheel angles; exact pose
  /// when the speeds are constant). Real-time safe.
  void step(double dt);

  const Pose2& pose() const { return X_map_base_; }
  WheelSpeeds wheel_speeds() const { return speed_; }
  WheelSpeeds wheel_targets() const { return target_; }
  Twist2 twist() const { return wheels_to_twist(speed_, cfg_.wheels); }
  /// True accumulated wheel angles (rad).
  double left_angle() const { return angle_left_; }
  double right_angle() const { return angle_right_; }
  std::uint64_t rejected_commands() const { return rejected_commands_; }
  const RobotConfig& config() const { return cfg_; }

 private:
  void advance(double dt, double accel_left, double accel_right);

  RobotConfig cfg_;
  Pose2 X_map_base_;
  WheelSpeeds speed_{}, target_{};
  double angle_left_ = 0.0, angle_right_ = 0.0;
  std::uint64_t rejected_commands_ = 0;
};

/// Encoder readings: each reading adds the true angle increment since the previous
/// reading, scaled by (1 + sigma·n) per wheel, so odometry drifts like slipping
/// wheels while the true motion stays exact.
class WheelEncoders {
 public:
  WheelEncoders(double relative_sigma, Rng rng) : sigma_(relative_sigma), rng_(rng) {}
  /// Real-time safe.
  WheelState read(const DiffDriveRobot& robot, TimeNs stamp, const ZigguratNormal& normal);

 private:
  double sigma_;
  Rng rng_;
  double last_left_ = 0.0, last_right_ = 0.0;          ///< true angles at the previous reading
  double reported_left_ = 0.0, reported_right_ = 0.0;  ///< accumulated reported angles
};

}  // namespace carenav::hal::sim
