#pragma once
// Dead reckoning from differential-drive wheel encoders (frame odom → base_link).
#include <cstdint>

#include <Eigen/Core>

#include "carenav/core/diff_drive.hpp"
#include "carenav/core/pose.hpp"
#include "carenav/core/samples.hpp"
#include "carenav/core/time.hpp"
#include "carenav/core/validation.hpp"

namespace carenav::estimation {

/// Odometry noise is a random walk: the variance of the travelled distance and of
/// the heading grows linearly with what was travelled, so it does not depend on the
/// encoder sample rate.
struct WheelOdometryConfig {
  DiffDriveGeometry wheels;
  double alpha_trans = 0.05;          ///< m²/m: distance variance per metre travelled
  double alpha_rot = 0.05;            ///< rad²/rad: heading variance per radian turned
  double alpha_trans_to_rot = 0.01;   ///< rad²/m: heading variance per metre travelled (slip on straight runs)
  double max_wheel_speed = 30.0;      ///< rad/s: a wheel step above 2 × this × dt is an implausible jump
  void validate(Validator& v) const;
};

/// One accepted encoder step, in the base frame at its start.
struct OdometryIncrement {
  double ds = 0.0;    ///< m, arc length travelled by the base centre
  double dyaw = 0.0;  ///< rad
  Pose2 delta;        ///< X_prev_new: the new base pose in the previous base frame
};

class WheelOdometry {
 public:
  explicit WheelOdometry(const WheelOdometryConfig& config);  // not real-time safe (validates, throws ConfigError)

  /// Integrates one WheelState (the first accepted sample only initialises).
  /// Rejects and counts: NaN/inf fields, a stamp not after the previous one, an
  /// implausible jump (|Δwheel| > 2 × max_wheel_speed × dt). A single jump is
  /// treated as a glitch (the next sample is compared with the last good one); a
  /// second jump in a row re-anchors on the new encoder values (an encoder reset)
  /// without integrating the step. Real-time safe.
  [[nodiscard]] bool update(const WheelState& s);

  const Pose2& X_odom_base() const { return X_odom_base_; }  ///< real-time safe
  /// Base-frame twist from the drives' reported wheel speeds. Real-time safe.
  Twist2 velocity() const { return velocity_; }
  TimeNs stamp() const { return last_.stamp; }  ///< stamp of the last accepted sample; real-time safe
  bool initialised() const { return initialised_; }  ///< real-time safe
  /// The step integrated by the last successful update() (zero after the first). Real-time safe.
  const OdometryIncrement& last_increment() const { return increment_; }
  /// Covariance of (ds, dyaw) for a step under the configured noise model. Real-time safe.
  Eigen::Matrix2d increment_covariance(double ds, double dyaw) const;

  std::uint64_t rejected() const { return rejected_nonfinite_ + rejected_stamp_ + rejected_jump_; }
  std::uint64_t rejected_nonfinite() const { return rejected_nonfinite_; }
  std::uint64_t rejected_stamp() const { return rejected_stamp_; }
  std::uint64_t rejected_jump() const { return rejected_jump_; }
  const WheelOdometryConfig& config() const { return config_; }

 private:
  WheelOdometryConfig config_;
  bool initialised_ = false;
  bool previous_was_jump_ = false;
  WheelState last_;  ///< last accepted (or re-anchored) sample
  Pose2 X_odom_base_;
  Twist2 velocity_;
  OdometryIncrement increment_;
  std::uint64_t rejected_nonfinite_ = 0, rejected_stamp_ = 0, rejected_jump_ = 0;
};

}  // namespace carenav::estimation
