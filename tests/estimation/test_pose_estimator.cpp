#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include <Eigen/LU>

#include "carenav/estimation/localisation/pose_estimator.hpp"

namespace carenav::estimation {
namespace {

constexpr double kPi = std::numbers::pi;

WheelOdometryConfig odometry_config() {
  WheelOdometryConfig c;
  c.wheels = {0.1, 0.5};
  c.alpha_trans = 0.01;
  c.alpha_rot = 0.01;
  c.alpha_trans_to_rot = 0.001;
  return c;
}

/// Feeds constant wheel speeds at 100 Hz.
class Fixture : public ::testing::Test {
 protected:
  Fixture() : est_(PoseEstimatorConfig{}, odometry_config()) {}

  void start() {
    s_.stamp = from_seconds(1.0);
    ASSERT_TRUE(est_.on_wheel_state(s_));
  }
  void drive(double left, double right, int steps) {
    for (int i = 0; i < steps; ++i) {
      s_.stamp += from_millis(10);
      s_.left_position += left * 0.01;
      s_.right_position += right * 0.01;
      s_.left_velocity = left;
      s_.right_velocity = right;
      ASSERT_TRUE(est_.on_wheel_state(s_));
    }
  }
  LocalisationFix fix_at(const Pose2& p, double sigma_xy, double sigma_yaw, TimeNs stamp) const {
    LocalisationFix f;
    f.stamp = stamp;
    f.X_map_base = p;
    f.cov = PoseCovariance::Zero();
    f.cov(0, 0) = f.cov(1, 1) = sigma_xy * sigma_xy;
    f.cov(2, 2) = sigma_yaw * sigma_yaw;
    return f;
  }

  PoseEstimator est_;
  WheelState s_;
};

TEST_F(Fixture, InvalidUntilInitialPoseThenOdometryMovesIt) {
  start();
  EXPECT_FALSE(est_.valid());
  est_.set_initial_pose({1.0, 2.0, kPi / 2});
  EXPECT_TRUE(est_.valid());
  EXPECT_NEAR(est_.covariance()(0, 0), 0.05 * 0.05, 1e-15);
  EXPECT_NEAR(est_.covariance()(2, 2), 0.05 * 0.05, 1e-15);
  drive(5.0, 5.0, 200);  // 1 m forward, i.e. +y in the map
  EXPECT_NEAR(est_.X_map_base().x, 1.0, 1e-9);
  EXPECT_NEAR(est_.X_map_base().y, 3.0, 1e-9);
  EXPECT_NEAR(est_.X_map_base().yaw, kPi / 2, 1e-9);
  EXPECT_NEAR(est_.velocity().v, 0.5, 1e-12);
  EXPECT_EQ(est_.stamp(), s_.stamp);
}

TEST_F(Fixture, CovarianceGrowsWithTravelAndTurning) {
  start();
  est_.set_initial_pose({});
  const PoseCovariance p0 = est_.covariance();
  drive(5.0, 5.0, 100);  // 0.5 m straight
  const PoseCovariance p1 = est_.covariance();
  drive(5.0, 5.0, 100);
  const PoseCovariance p2 = est_.covariance();
  EXPECT_GT(p1(0, 0), p0(0, 0));
  EXPECT_GT(p2(0, 0), p1(0, 0));
  // Along-track variance: initial + alpha_trans · distance.
  EXPECT_NEAR(p2(0, 0), 0.05 * 0.05 + 0.01 * 1.0, 1e-9);
  // Heading uncertainty turns into lateral uncertainty as the robot drives.
  EXPECT_GT(p2(1, 1), p1(1, 1));
  EXPECT_GT(p2(1, 1), p0(1, 1) + 0.05 * 0.05 * 0.9);  // ≈ σ_yaw² · d²
  const double yaw_before = p2(2, 2);
  drive(-2.0, 2.0, 100);  // turn on the spot
  EXPECT_GT(est_.covariance()(2, 2), yaw_before);
  // Symmetric positive definite throughout.
  const PoseCovariance p = est_.covariance();
  EXPECT_TRUE(p.isApprox(p.transpose(), 1e-12));
  EXPECT_GT(p.determinant(), 0.0);
}

TEST_F(Fixture, FixPullsPoseByKalmanGainAndShrinksCovariance) {
  start();
  est_.set_initial_pose({0.0, 0.0, 0.0});
  // Equal covariances on every axis: the posterior lies half way.
  ASSERT_TRUE(est_.on_fix(fix_at({0.1, -0.2, 0.04}, 0.05, 0.05, s_.stamp)));
  EXPECT_NEAR(est_.X_map_base().x, 0.05, 1e-9);
  EXPECT_NEAR(est_.X_map_base().y, -0.1, 1e-9);
  EXPECT_NEAR(est_.X_map_base().yaw, 0.02, 1e-9);
  EXPECT_NEAR(est_.covariance()(0, 0), 0.5 * 0.05 * 0.05, 1e-12);
  EXPECT_NEAR(est_.covariance()(2, 2), 0.5 * 0.05 * 0.05, 1e-12);
  EXPECT_EQ(est_.accepted_fixes(), 1u);
  // A much more certain fix wins almost outright.
  ASSERT_TRUE(est_.on_fix(fix_at({1.0, 1.0, 0.5}, 1e-4, 1e-4, s_.stamp + 1)));
  EXPECT_NEAR(est_.X_map_base().x, 1.0, 1e-5);
  EXPECT_NEAR(est_.X_map_base().yaw, 0.5, 1e-5);
  EXPECT_LT(est_.covariance()(0, 0), 2e-8);
}

TEST_F(Fixture, CorrectionPersistsThroughLaterOdometry) {
  start();
  est_.set_initial_pose({});
  drive(5.0, 5.0, 100);  // believes (0.5, 0, 0)
  ASSERT_TRUE(est_.on_fix(fix_at({0.5, 1.0, kPi / 2}, 1e-5, 1e-5, s_.stamp)));
  drive(5.0, 5.0, 100);  // 0.5 m forward, now along +y
  EXPECT_NEAR(est_.X_map_base().x, 0.5, 1e-4);
  EXPECT_NEAR(est_.X_map_base().y, 1.5, 1e-4);
  // X_map_odom holds the correction.
  EXPECT_NEAR(est_.X_map_odom().yaw, kPi / 2, 1e-4);
}

TEST_F(Fixture, LateFixIsCarriedForwardThroughOdometry) {
  start();
  est_.set_initial_pose({});
  drive(5.0, 5.0, 20);  // 0.1 m
  const TimeNs t_fix = s_.stamp;
  drive(5.0, 5.0, 30);  // 0.15 m more after the fix was taken
  // The fix says: at t_fix the robot was at (2, 0) facing +y.
  ASSERT_TRUE(est_.on_fix(fix_at({2.0, 0.0, kPi / 2}, 1e-5, 1e-5, t_fix)));
  EXPECT_NEAR(est_.X_map_base().x, 2.0, 1e-4);
  EXPECT_NEAR(est_.X_map_base().y, 0.15, 1e-4);
  // Between history samples the odometry is interpolated: 55 ms ago lies half way
  // between two 10 ms samples. (A fresh prior, so that the fix dominates.)
  est_.set_initial_pose({});
  drive(5.0, 5.0, 10);
  ASSERT_TRUE(est_.on_fix(fix_at({3.0, 0.0, kPi / 2}, 1e-5, 1e-5, s_.stamp - from_millis(55))));
  EXPECT_NEAR(est_.X_map_base().x, 3.0, 1e-6);
  EXPECT_NEAR(est_.X_map_base().y, 0.5 * 0.055, 1e-6);
  EXPECT_EQ(est_.fixes_beyond_history(), 0u);
}

TEST(PoseEstimator, LateFixGivesTheSameResultAsAnOnTimeOne) {
  // A: the fix arrives when it is taken. B: the same fix arrives 200 ms later.
  auto run = [](bool late) {
    PoseEstimator est(PoseEstimatorConfig{}, odometry_config());
    WheelState s;
    s.stamp = from_seconds(1.0);
    EXPECT_TRUE(est.on_wheel_state(s));
    est.set_initial_pose({0.3, -0.2, 0.4});
    auto drive = [&](int steps) {
      for (int i = 0; i < steps; ++i) {
        s.stamp += from_millis(10);
        s.left_position += 0.03;
        s.right_position += 0.05;  // an arc
        EXPECT_TRUE(est.on_wheel_state(s));
      }
    };
    LocalisationFix f;
    f.X_map_base = {0.9, 0.2, 0.7};
    f.cov = PoseCovariance::Identity() * 1e-3;
    f.cov(0, 1) = f.cov(1, 0) = 2e-4;
    drive(30);
    f.stamp = s.stamp;
    if (!late) {
      EXPECT_TRUE(est.on_fix(f));
    }
    drive(20);
    if (late) {
      EXPECT_TRUE(est.on_fix(f));
    }
    drive(10);
    return std::make_pair(est.X_map_base(), est.covariance());
  };
  const auto [pose_a, cov_a] = run(false);
  const auto [pose_b, cov_b] = run(true);
  EXPECT_NEAR(pose_a.x, pose_b.x, 1e-12);
  EXPECT_NEAR(pose_a.y, pose_b.y, 1e-12);
  EXPECT_NEAR(pose_a.yaw, pose_b.yaw, 1e-12);
  EXPECT_TRUE(cov_a.isApprox(cov_b, 1e-9)) << cov_a << "\n---\n" << cov_b;
}

TEST_F(Fixture, FirstFixInitialisesAnInvalidEstimate) {
  start();
  ASSERT_FALSE(est_.valid());
  ASSERT_TRUE(est_.on_fix(fix_at({4.0, 5.0, -1.0}, 0.1, 0.2, s_.stamp)));
  EXPECT_TRUE(est_.valid());
  EXPECT_NEAR(est_.X_map_base().x, 4.0, 1e-12);
  EXPECT_NEAR(est_.X_map_base().yaw, -1.0, 1e-12);
  EXPECT_NEAR(est_.covariance()(1, 1), 0.01, 1e-12);
  EXPECT_NEAR(est_.covariance()(2, 2), 0.04, 1e-12);
}

TEST_F(Fixture, YawInnovationWrapsAroundPi) {
  start();
  est_.set_initial_pose({0.0, 0.0, kPi - 0.01});
  ASSERT_TRUE(est_.on_fix(fix_at({0.0, 0.0, -kPi + 0.01}, 0.05, 0.05, s_.stamp)));
  // Half way between the two across ±π is ±π, not 0.
  EXPECT_NEAR(std::abs(est_.X_map_base().yaw), kPi, 1e-9);
}

TEST_F(Fixture, RejectsBadFixesAndCountsThem) {
  start();
  est_.set_initial_pose({});
  drive(5.0, 5.0, 100);  // 1 s of odometry
  const Pose2 before = est_.X_map_base();
  const PoseCovariance cov_before = est_.covariance();
  const double nan = std::numeric_limits<double>::quiet_NaN();

  EXPECT_FALSE(est_.on_fix(fix_at({nan, 0.0, 0.0}, 0.05, 0.05, s_.stamp)));
  LocalisationFix f = fix_at({0.5, 0.0, 0.0}, 0.05, 0.05, s_.stamp);
  f.cov(1, 2) = nan;
  EXPECT_FALSE(est_.on_fix(f));
  EXPECT_EQ(est_.rejected_fix_nonfinite(), 2u);

  f = fix_at({0.5, 0.0, 0.0}, 0.05, 0.05, s_.stamp);
  f.cov(1, 1) = -1e-4;  // not positive definite
  EXPECT_FALSE(est_.on_fix(f));
  f = fix_at({0.5, 0.0, 0.0}, 0.05, 0.05, s_.stamp);
  f.cov(0, 1) = 1e-3;  // not symmetric
  EXPECT_FALSE(est_.on_fix(f));
  f = fix_at({0.5, 0.0, 0.0}, 0.05, 0.05, s_.stamp);
  f.cov(0, 1) = f.cov(1, 0) = 0.0025;  // symmetric, but singular
  EXPECT_FALSE(est_.on_fix(f));
  EXPECT_EQ(est_.rejected_fix_covariance(), 3u);

  // Older than max_fix_age_s (0.5 s) behind the newest odometry.
  EXPECT_FALSE(est_.on_fix(fix_at({0.5, 0.0, 0.0}, 0.05, 0.05, s_.stamp - from_millis(600))));
  EXPECT_EQ(est_.rejected_fix_stamp(), 1u);
  EXPECT_EQ(est_.rejected_fixes(), 6u);
  EXPECT_EQ(est_.accepted_fixes(), 0u);
  EXPECT_DOUBLE_EQ(est_.X_map_base().x, before.x);
  EXPECT_TRUE(est_.covariance() == cov_before);

  // A fix not newer than the previous accepted one.
  ASSERT_TRUE(est_.on_fix(fix_at({0.5, 0.0, 0.0}, 0.05, 0.05, s_.stamp - from_millis(100))));
  EXPECT_FALSE(est_.on_fix(fix_at({0.5, 0.0, 0.0}, 0.05, 0.05, s_.stamp - from_millis(100))));
  EXPECT_FALSE(est_.on_fix(fix_at({0.5, 0.0, 0.0}, 0.05, 0.05, s_.stamp - from_millis(150))));
  EXPECT_EQ(est_.rejected_fix_stamp(), 3u);
}

TEST_F(Fixture, WheelRejectionsAreCounted) {
  start();
  WheelState bad = s_;
  bad.stamp -= 1;
  EXPECT_FALSE(est_.on_wheel_state(bad));
  EXPECT_EQ(est_.rejected_wheel_states(), 1u);
}

TEST(PoseEstimatorConfig, ValidationNamesTheField) {
  PoseEstimatorConfig c;
  c.initial_sigma_xy = 0.0;
  c.max_fix_age_s = -1.0;
  Validator v("pose");
  c.validate(v);
  ASSERT_EQ(v.issues().size(), 2u);
  EXPECT_EQ(v.issues()[0].key, "pose.initial_sigma_xy");
  EXPECT_EQ(v.issues()[1].key, "pose.max_fix_age_s");
  EXPECT_THROW(PoseEstimator(c, WheelOdometryConfig{}), ConfigError);
}

}  // namespace
}  // namespace carenav::estimation
