#pragma once
// Fuses wheel odometry with absolute pose fixes (LocalisationFix: the simulator's
// stand-in for Monte Carlo localisation) into X_map_base and its covariance.
//
// Model: odometry is trusted over short times and X_map_odom absorbs the
// corrections, as in ROS (map → odom → base_link). The estimator keeps the 3-DoF
// covariance of X_map_base in the map frame (x, y, yaw):
//  - every odometry step propagates it with the odometry noise model
//    (WheelOdometryConfig::alpha_*), linearised at the step's mid-heading;
//  - a fix is a Kalman update with H = I on the full pose, weighted by the fix
//    covariance, at the time it was taken: a ring of the recent odometry samples
//    keeps each one's pose, step and covariance, the update is made at the last
//    sample not after the fix's stamp, and the covariance is then propagated again
//    through the steps since (a fixed-lag smoother of the covariance, so late fixes
//    are neither over- nor under-weighted). X_map_odom = X_map_base⁺ ∘ X_odom_base⁻¹ at
//    that sample, so the correction holds for the odometry since and after.
#include <cstdint>
#include <vector>

#include "carenav/core/gaussian.hpp"
#include "carenav/core/pose.hpp"
#include "carenav/core/samples.hpp"
#include "carenav/core/time.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/estimation/localisation/wheel_odometry.hpp"

namespace carenav::estimation {

struct PoseEstimatorConfig {
  double initial_sigma_xy = 0.05;   ///< m, set_initial_pose() covariance, per axis
  double initial_sigma_yaw = 0.05;  ///< rad
  double max_fix_age_s = 0.5;       ///< s, fixes older than the newest input by more than this are rejected
  int history_size = 256;           ///< odometry samples kept to carry late fixes forward (cover max_fix_age_s)
  void validate(Validator& v) const;
};

class PoseEstimator {
 public:
  /// Not real-time safe: validates (throws ConfigError) and allocates the history.
  PoseEstimator(const PoseEstimatorConfig& config, const WheelOdometryConfig& odometry);

  /// Sets X_map_base now with the initial covariance and makes the estimate valid. Real-time safe.
  void set_initial_pose(const Pose2& X_map_base);
  /// Integrates odometry and propagates the covariance. False (and counted) when the
  /// sample is rejected by WheelOdometry::update. Real-time safe.
  [[nodiscard]] bool on_wheel_state(const WheelState& s);
  /// Kalman update with an absolute fix; the first accepted fix initialises an invalid
  /// estimate. Rejects and counts: NaN/inf pose or covariance, a covariance that is not
  /// symmetric positive definite, a stamp not after the previous accepted fix, or older
  /// than the newest input by more than max_fix_age_s. Real-time safe.
  [[nodiscard]] bool on_fix(const LocalisationFix& fix);

  Pose2 X_map_base() const { return X_map_odom_.compose(odometry_.X_odom_base()); }  ///< real-time safe
  const Pose2& X_map_odom() const { return X_map_odom_; }                            ///< real-time safe
  const PoseCovariance& covariance() const { return cov_; }  ///< of X_map_base, (x, y, yaw); real-time safe
  Twist2 velocity() const { return odometry_.velocity(); }   ///< base frame; real-time safe
  /// True once set_initial_pose() was called or a fix was accepted. Real-time safe.
  bool valid() const { return valid_; }
  /// Newest stamp folded in (wheel state or fix). Real-time safe.
  TimeNs stamp() const { return stamp_; }
  const WheelOdometry& odometry() const { return odometry_; }

  std::uint64_t rejected_fixes() const {
    return rejected_fix_nonfinite_ + rejected_fix_covariance_ + rejected_fix_stamp_;
  }
  std::uint64_t rejected_fix_nonfinite() const { return rejected_fix_nonfinite_; }
  std::uint64_t rejected_fix_covariance() const { return rejected_fix_covariance_; }
  std::uint64_t rejected_fix_stamp() const { return rejected_fix_stamp_; }
  /// Accepted fixes older than the odometry history: applied at its oldest entry.
  std::uint64_t fixes_beyond_history() const { return fixes_beyond_history_; }
  std::uint64_t accepted_fixes() const { return accepted_fixes_; }
  std::uint64_t rejected_wheel_states() const { return odometry_.rejected(); }

 private:
  struct HistoryEntry {
    TimeNs stamp = 0;
    Pose2 X_odom_base;
    OdometryIncrement step;  ///< that led to this sample
    PoseCovariance cov;      ///< of X_map_base at this sample
  };
  void propagate(PoseCovariance& cov, double yaw_map_before, const OdometryIncrement& inc) const;
  void record_history();
  HistoryEntry& history(std::size_t back) {  // back = 0 is the newest
    return history_[(history_head_ + history_.size() - 1 - back) % history_.size()];
  }

  PoseEstimatorConfig config_;
  WheelOdometry odometry_;
  Pose2 X_map_odom_;
  PoseCovariance cov_;
  bool valid_ = false;
  TimeNs stamp_ = 0;
  bool have_stamp_ = false;
  TimeNs last_fix_stamp_ = 0;
  bool have_fix_ = false;
  std::vector<HistoryEntry> history_;  ///< ring, capacity fixed at construction
  std::size_t history_head_ = 0;       ///< next slot to write
  std::size_t history_count_ = 0;
  std::uint64_t rejected_fix_nonfinite_ = 0, rejected_fix_covariance_ = 0, rejected_fix_stamp_ = 0;
  std::uint64_t fixes_beyond_history_ = 0, accepted_fixes_ = 0;
};

}  // namespace carenav::estimation
