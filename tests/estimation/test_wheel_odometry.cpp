#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "carenav/estimation/localisation/wheel_odometry.hpp"

namespace carenav::estimation {
namespace {

constexpr double kPi = std::numbers::pi;

/// Drives wheel encoders at constant wheel speeds (rad/s) and feeds the odometry.
class WheelDriver {
 public:
  explicit WheelDriver(WheelOdometry& odo) : odo_(odo) {}
  /// `steps` samples of `dt` seconds each at the given wheel speeds; all must be accepted.
  void drive(double left, double right, double dt, int steps) {
    for (int i = 0; i < steps; ++i) {
      s_.stamp += from_seconds(dt);
      s_.left_position += left * dt;
      s_.right_position += right * dt;
      s_.left_velocity = left;
      s_.right_velocity = right;
      ASSERT_TRUE(odo_.update(s_)) << "sample " << i;
    }
  }
  WheelState& state() { return s_; }
  bool start() { return odo_.update(s_); }

 private:
  WheelOdometry& odo_;
  WheelState s_;
};

WheelOdometryConfig config() {
  WheelOdometryConfig c;
  c.wheels = {0.1, 0.5};  // r = 0.1 m, track 0.5 m
  return c;
}

TEST(WheelOdometry, FirstSampleInitialisesAtOrigin) {
  WheelOdometry odo(config());
  WheelState s;
  s.stamp = 123;
  s.left_position = 7.0;  // arbitrary encoder offsets
  s.right_position = -3.0;
  EXPECT_FALSE(odo.initialised());
  EXPECT_TRUE(odo.update(s));
  EXPECT_TRUE(odo.initialised());
  EXPECT_EQ(odo.stamp(), 123);
  EXPECT_DOUBLE_EQ(odo.X_odom_base().x, 0.0);
  EXPECT_DOUBLE_EQ(odo.X_odom_base().yaw, 0.0);
}

TEST(WheelOdometry, StraightLine) {
  WheelOdometry odo(config());
  WheelDriver d(odo);
  ASSERT_TRUE(d.start());
  d.drive(5.0, 5.0, 0.01, 200);  // 0.5 m/s for 2 s
  EXPECT_NEAR(odo.X_odom_base().x, 1.0, 1e-12);
  EXPECT_NEAR(odo.X_odom_base().y, 0.0, 1e-12);
  EXPECT_NEAR(odo.X_odom_base().yaw, 0.0, 1e-12);
  EXPECT_NEAR(odo.velocity().v, 0.5, 1e-12);
  EXPECT_NEAR(odo.velocity().w, 0.0, 1e-12);
  EXPECT_NEAR(odo.last_increment().ds, 0.005, 1e-12);
}

TEST(WheelOdometry, PureRotation) {
  WheelOdometry odo(config());
  WheelDriver d(odo);
  ASSERT_TRUE(d.start());
  // w = r (ωr − ωl) / b = 0.1 · 4 / 0.5 = 0.8 rad/s, for 1.25 s: 1 rad.
  d.drive(-2.0, 2.0, 0.01, 125);
  EXPECT_NEAR(odo.X_odom_base().x, 0.0, 1e-12);
  EXPECT_NEAR(odo.X_odom_base().y, 0.0, 1e-12);
  EXPECT_NEAR(odo.X_odom_base().yaw, 1.0, 1e-9);
  EXPECT_NEAR(odo.velocity().w, 0.8, 1e-12);
  EXPECT_NEAR(odo.velocity().v, 0.0, 1e-12);
}

TEST(WheelOdometry, ArcMatchesAnalyticCircle) {
  WheelOdometry odo(config());
  WheelDriver d(odo);
  ASSERT_TRUE(d.start());
  // v = 0.1 (2 + 4) / 2 = 0.3 m/s, w = 0.1 (4 − 2) / 0.5 = 0.4 rad/s: radius 0.75 m.
  // Half a turn (π / 0.4 s) ends at (0, 1.5) facing backwards.
  const double T = kPi / 0.4;
  const int steps = 1000;
  d.drive(2.0, 4.0, T / steps, steps);
  EXPECT_NEAR(odo.X_odom_base().x, 0.0, 1e-6);
  EXPECT_NEAR(odo.X_odom_base().y, 1.5, 1e-6);
  EXPECT_NEAR(std::abs(odo.X_odom_base().yaw), kPi, 1e-6);
  // And any intermediate point lies on the circle of radius 0.75 about (0, 0.75).
  WheelOdometry odo2(config());
  WheelDriver d2(odo2);
  ASSERT_TRUE(d2.start());
  d2.drive(2.0, 4.0, 0.013, 77);
  const double t = 0.013 * 77;
  EXPECT_NEAR(odo2.X_odom_base().x, 0.75 * std::sin(0.4 * t), 1e-9);
  EXPECT_NEAR(odo2.X_odom_base().y, 0.75 * (1.0 - std::cos(0.4 * t)), 1e-9);
}

TEST(WheelOdometry, RejectsNonFiniteSamples) {
  WheelOdometry odo(config());
  WheelDriver d(odo);
  ASSERT_TRUE(d.start());
  d.drive(1.0, 1.0, 0.01, 10);
  const Pose2 before = odo.X_odom_base();
  WheelState bad = d.state();
  bad.stamp += from_millis(10);
  bad.left_position = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(odo.update(bad));
  bad.left_position = d.state().left_position;
  bad.right_velocity = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(odo.update(bad));
  EXPECT_EQ(odo.rejected_nonfinite(), 2u);
  EXPECT_EQ(odo.rejected(), 2u);
  EXPECT_DOUBLE_EQ(odo.X_odom_base().x, before.x);
  // A NaN very first sample does not initialise.
  WheelOdometry fresh(config());
  EXPECT_FALSE(fresh.update(bad));
  EXPECT_FALSE(fresh.initialised());
}

TEST(WheelOdometry, RejectsStampNotAfterPrevious) {
  WheelOdometry odo(config());
  WheelDriver d(odo);
  ASSERT_TRUE(d.start());
  d.drive(1.0, 1.0, 0.01, 10);
  WheelState s = d.state();
  EXPECT_FALSE(odo.update(s));  // same stamp
  s.stamp -= from_millis(5);
  s.left_position += 0.01;
  EXPECT_FALSE(odo.update(s));  // backwards
  EXPECT_EQ(odo.rejected_stamp(), 2u);
  EXPECT_EQ(odo.rejected(), 2u);
}

TEST(WheelOdometry, SingleJumpIsAGlitchAndDoesNotLoseMotion) {
  WheelOdometryConfig c = config();
  c.max_wheel_speed = 10.0;
  WheelOdometry odo(c);
  WheelDriver d(odo);
  ASSERT_TRUE(d.start());
  d.drive(5.0, 5.0, 0.01, 10);  // 0.05 m
  WheelState glitch = d.state();
  glitch.stamp += from_millis(10);
  glitch.left_position += 5.0;  // 5 rad in 10 ms: > 2 × 10 rad/s × 0.01 s
  EXPECT_FALSE(odo.update(glitch));
  EXPECT_EQ(odo.rejected_jump(), 1u);
  // The next good sample (two periods after the last good one) integrates both periods.
  d.state().stamp += from_millis(10);
  d.state().left_position += 0.05;
  d.state().right_position += 0.05;
  d.drive(5.0, 5.0, 0.01, 1);
  EXPECT_NEAR(odo.X_odom_base().x, 0.05 + 0.01, 1e-12);  // 0.1 rad more on each wheel
}

TEST(WheelOdometry, TwoJumpsInARowReanchorAfterEncoderReset) {
  WheelOdometryConfig c = config();
  c.max_wheel_speed = 10.0;
  WheelOdometry odo(c);
  WheelDriver d(odo);
  ASSERT_TRUE(d.start());
  d.drive(5.0, 5.0, 0.01, 10);  // 0.05 m
  // The drive resets its encoders to zero.
  d.state().left_position = d.state().right_position = 0.0;
  d.state().stamp += from_millis(10);
  EXPECT_FALSE(odo.update(d.state()));
  d.state().stamp += from_millis(10);
  d.state().left_position = d.state().right_position = 0.05;
  EXPECT_FALSE(odo.update(d.state()));  // second jump: re-anchors here
  EXPECT_EQ(odo.rejected_jump(), 2u);
  d.drive(5.0, 5.0, 0.01, 10);  // resumes from the new anchor
  EXPECT_NEAR(odo.X_odom_base().x, 0.05 + 0.05, 1e-12);
}

TEST(WheelOdometry, IncrementCovarianceGrowsWithDistanceAndRotation) {
  WheelOdometryConfig c = config();
  c.alpha_trans = 0.02;
  c.alpha_rot = 0.1;
  c.alpha_trans_to_rot = 0.01;
  const WheelOdometry odo(c);
  const Eigen::Matrix2d q1 = odo.increment_covariance(0.5, 0.0);
  const Eigen::Matrix2d q2 = odo.increment_covariance(-1.0, 0.3);
  EXPECT_DOUBLE_EQ(q1(0, 0), 0.01);
  EXPECT_DOUBLE_EQ(q1(1, 1), 0.005);
  EXPECT_DOUBLE_EQ(q2(0, 0), 0.02);
  EXPECT_DOUBLE_EQ(q2(1, 1), 0.03 + 0.01);
  EXPECT_DOUBLE_EQ(q2(0, 1), 0.0);
}

TEST(WheelOdometry, ConfigValidationNamesTheField) {
  WheelOdometryConfig c = config();
  c.wheels.wheel_radius = -0.1;
  c.alpha_rot = std::numeric_limits<double>::quiet_NaN();
  Validator v("odometry");
  c.validate(v);
  ASSERT_EQ(v.issues().size(), 2u);
  EXPECT_EQ(v.issues()[0].key, "odometry.wheels.wheel_radius");
  EXPECT_EQ(v.issues()[0].rule, "must be > 0");
  EXPECT_EQ(v.issues()[1].key, "odometry.alpha_rot");
  EXPECT_THROW(WheelOdometry{c}, ConfigError);
}

}  // namespace
}  // namespace carenav::estimation
