#include "carenav/hal/sim/robot_model.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "test_helpers.hpp"

namespace carenav::hal::sim {
namespace {

RobotConfig quiet() {
  RobotConfig c;
  c.encoder_noise = 0.0;
  return c;  // wheel radius 0.08 m, track 0.40 m, 15 rad/s, 20 rad/s²
}

/// Wheel angle after T seconds from rest toward a constant target w under accel a.
double ramp_angle(double w, double a, double T) {
  const double tr = std::abs(w) / a;
  if (T <= tr) return std::copysign(0.5 * a * T * T, w);
  return std::copysign(0.5 * a * tr * tr, w) + w * (T - tr);
}

TEST(DiffDriveRobot, AccelerationLimitIsRespected) {
  DiffDriveRobot r(quiet(), {});
  r.set_wheel_command({10.0, -6.0});
  double prev_l = 0.0, prev_r = 0.0;
  for (int i = 0; i < 100; ++i) {
    r.step(0.01);
    const WheelSpeeds s = r.wheel_speeds();
    EXPECT_LE(std::abs(s.left - prev_l), 20.0 * 0.01 + 1e-12);
    EXPECT_LE(std::abs(s.right - prev_r), 20.0 * 0.01 + 1e-12);
    prev_l = s.left;
    prev_r = s.right;
  }
  EXPECT_EQ(r.wheel_speeds().left, 10.0);  // reached after 0.5 s
  EXPECT_EQ(r.wheel_speeds().right, -6.0);
  r.set_wheel_command({0.0, 0.0});
  r.step(0.1);
  EXPECT_NEAR(r.wheel_speeds().left, 8.0, 1e-12);
}

TEST(DiffDriveRobot, CommandsAreClampedAndNonFiniteRejected) {
  DiffDriveRobot r(quiet(), {});
  r.set_wheel_command({40.0, -40.0});
  EXPECT_EQ(r.wheel_targets().left, 15.0);
  EXPECT_EQ(r.wheel_targets().right, -15.0);
  r.set_wheel_command({std::nan(""), 3.0});
  EXPECT_EQ(r.wheel_targets().left, 0.0);
  EXPECT_EQ(r.wheel_targets().right, 3.0);
  EXPECT_EQ(r.rejected_commands(), 1u);
}

TEST(DiffDriveRobot, StraightLineMatchesTheRampAnalytically) {
  DiffDriveRobot r(quiet(), {1.0, 2.0, 0.5});
  r.set_wheel_command({12.5, 12.5});
  for (int i = 0; i < 2000; ++i) r.step(0.001);  // 2 s
  const double d = 0.08 * ramp_angle(12.5, 20.0, 2.0);
  EXPECT_NEAR(r.pose().x, 1.0 + d * std::cos(0.5), 1e-9);
  EXPECT_NEAR(r.pose().y, 2.0 + d * std::sin(0.5), 1e-9);
  EXPECT_NEAR(r.pose().yaw, 0.5, 1e-12);
  EXPECT_NEAR(r.left_angle(), ramp_angle(12.5, 20.0, 2.0), 1e-9);
  EXPECT_NEAR(r.twist().v, 1.0, 1e-12);
}

TEST(DiffDriveRobot, ArcMotionIsExactOnceTheSpeedsAreConstant) {
  DiffDriveRobot r(quiet(), {});
  r.set_wheel_command({5.0, 10.0});
  r.step(0.5);  // both wheels reach their targets within this step (0.25 s and 0.5 s)
  // Yaw and wheel angles are exact through the ramp, whatever the step.
  const double yaw_ramp = 0.08 / 0.4 * (ramp_angle(10.0, 20.0, 0.5) - ramp_angle(5.0, 20.0, 0.5));
  EXPECT_NEAR(r.pose().yaw, yaw_ramp, 1e-12);
  const Pose2 start = r.pose();
  const Twist2 tw = r.twist();
  EXPECT_NEAR(tw.v, 0.6, 1e-12);
  EXPECT_NEAR(tw.w, 1.0, 1e-12);
  for (int i = 0; i < 300; ++i) r.step(0.01);
  const Pose2 expected = integrate_twist(start, tw, 3.0);
  EXPECT_NEAR(r.pose().x, expected.x, 1e-9);
  EXPECT_NEAR(r.pose().y, expected.y, 1e-9);
  EXPECT_NEAR(wrap_angle(r.pose().yaw - expected.yaw), 0.0, 1e-9);
  // A circle of radius 0.6 m about the centre to the left of the start pose.
  const Eigen::Vector2d centre = start.transform({0.0, 0.6});
  EXPECT_NEAR((r.pose().translation() - centre).norm(), 0.6, 1e-9);
}

TEST(DiffDriveRobot, StepSizeDoesNotChangeWheelAnglesOrYaw) {
  DiffDriveRobot fine(quiet(), {}), coarse(quiet(), {});
  fine.set_wheel_command({-3.0, 9.0});
  coarse.set_wheel_command({-3.0, 9.0});
  for (int i = 0; i < 1000; ++i) fine.step(0.001);
  for (int i = 0; i < 10; ++i) coarse.step(0.1);
  EXPECT_NEAR(fine.left_angle(), coarse.left_angle(), 1e-9);
  EXPECT_NEAR(fine.right_angle(), coarse.right_angle(), 1e-9);
  EXPECT_NEAR(fine.pose().yaw, coarse.pose().yaw, 1e-9);
  EXPECT_NEAR(fine.pose().x, coarse.pose().x, 1e-3);  // the ramp's arc approximation, second order
}

TEST(WheelEncoders, ZeroNoiseReportsExactWheelAngles) {
  DiffDriveRobot r(quiet(), {});
  const ZigguratNormal normal;
  WheelEncoders enc(0.0, Rng(3));
  r.set_wheel_command({4.0, -8.0});
  WheelState s;
  for (int i = 0; i < 100; ++i) {
    r.step(0.01);
    s = enc.read(r, i, normal);
  }
  EXPECT_DOUBLE_EQ(s.left_position, r.left_angle());
  EXPECT_NEAR(s.left_position, ramp_angle(4.0, 20.0, 1.0), 1e-9);
  EXPECT_NEAR(s.right_position, ramp_angle(-8.0, 20.0, 1.0), 1e-9);
  EXPECT_EQ(s.left_velocity, 4.0);
  EXPECT_EQ(s.right_velocity, -8.0);
}

TEST(WheelEncoders, SlipNoiseDriftsWithTheConfiguredSigma) {
  DiffDriveRobot r(quiet(), {});
  const ZigguratNormal normal;
  WheelEncoders enc(0.05, Rng(3));
  r.set_wheel_command({10.0, 10.0});
  r.step(1.0);
  enc.read(r, 0, normal);
  const double a0 = r.left_angle();
  double sum2 = 0.0;
  double last = enc.read(r, 0, normal).left_position;
  constexpr int kN = 4000;
  for (int i = 0; i < kN; ++i) {
    r.step(0.01);  // 0.1 rad per reading
    const double pos = enc.read(r, 0, normal).left_position;
    const double rel = (pos - last) / 0.1 - 1.0;
    sum2 += rel * rel;
    last = pos;
  }
  EXPECT_NEAR(std::sqrt(sum2 / kN), 0.05, 0.003);
  EXPECT_GT(r.left_angle(), a0);
}

TEST(RobotConfig, ValidationRules) {
  RobotConfig c;
  c.max_wheel_accel = 0.0;
  c.footprint.polygon = {{0.3, 0.2}, {0.3, -0.2}, {-0.3, -0.2}, {-0.3, 0.2}};  // clockwise
  Validator v("robot");
  c.validate(v);
  test::expect_config_error([&] { throw_if_invalid(v, "sim.yaml"); },
                            {"robot.max_wheel_accel = 0: must be > 0", "robot.footprint.polygon",
                             "convex and counter-clockwise", "robot.footprint.radius = 0.3",
                             "circumscribed radius"});
  RobotConfig ok;
  ok.footprint.polygon = {{0.3, -0.2}, {0.3, 0.2}, {-0.3, 0.2}, {-0.3, -0.2}};
  ok.footprint.update_circumscribed();
  Validator v2;
  ok.validate(v2);
  EXPECT_TRUE(v2.ok());
}

}  // namespace
}  // namespace carenav::hal::sim
