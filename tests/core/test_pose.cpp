#include <gtest/gtest.h>

#include <numbers>

#include "carenav/core/diff_drive.hpp"
#include "carenav/core/footprint.hpp"
#include "carenav/core/grid.hpp"
#include "carenav/core/pose.hpp"

namespace carenav {
namespace {

TEST(Pose2, ComposeWithInverseIsIdentity) {
  const Pose2 a{1.0, -2.0, 0.7};
  const Pose2 id = a.compose(a.inverse());
  EXPECT_NEAR(id.x, 0.0, 1e-12);
  EXPECT_NEAR(id.y, 0.0, 1e-12);
  EXPECT_NEAR(id.yaw, 0.0, 1e-12);
}

TEST(Pose2, TransformRoundTrip) {
  const Pose2 a{3.0, 1.0, -2.5};
  const Eigen::Vector2d p{0.4, -1.2};
  EXPECT_TRUE(a.inverse_transform(a.transform(p)).isApprox(p, 1e-12));
}

TEST(Angle, WrapsIntoHalfOpenInterval) {
  EXPECT_NEAR(wrap_angle(3.0 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(-std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(0.25), 0.25, 1e-15);
}

TEST(IntegrateTwist, QuarterCircle) {
  // v = 1, w = pi/2 for 1 s: a quarter circle of radius 2/pi.
  const Pose2 p = integrate_twist({}, {1.0, std::numbers::pi / 2}, 1.0);
  const double r = 2.0 / std::numbers::pi;
  EXPECT_NEAR(p.x, r, 1e-12);
  EXPECT_NEAR(p.y, r, 1e-12);
  EXPECT_NEAR(p.yaw, std::numbers::pi / 2, 1e-12);
}

TEST(DiffDrive, WheelsAndTwistAreInverse) {
  const DiffDriveGeometry g{0.1, 0.5};
  const Twist2 t{0.6, -0.9};
  const Twist2 back = wheels_to_twist(twist_to_wheels(t, g), g);
  EXPECT_NEAR(back.v, t.v, 1e-12);
  EXPECT_NEAR(back.w, t.w, 1e-12);
}

TEST(Grid, CellAndCentreAgree) {
  GridGeometry g{0.05, -1.0, 2.0, 100, 50};
  const auto c = g.cell(0.0, 3.0);
  EXPECT_EQ(c.x(), 20);
  EXPECT_EQ(c.y(), 20);
  const auto w = g.centre(c.x(), c.y());
  EXPECT_NEAR(w.x(), 0.025, 1e-12);
  EXPECT_NEAR(w.y(), 3.025, 1e-12);
  EXPECT_FALSE(g.contains(100, 0));
}

TEST(Footprint, SquareRadii) {
  Footprint f;
  f.polygon = {{0.3, 0.3}, {-0.3, 0.3}, {-0.3, -0.3}, {0.3, -0.3}};
  f.update_circumscribed();
  EXPECT_NEAR(f.radius, 0.3 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(f.inscribed_radius(), 0.3, 1e-12);
}

}  // namespace
}  // namespace carenav
