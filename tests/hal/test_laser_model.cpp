#include "carenav/hal/sim/laser_model.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "test_helpers.hpp"

namespace carenav::hal::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Distance from o along d to the boundary of the box [x0,x1] x [y0,y1] (o inside).
double box_exit(const Eigen::Vector2d& o, const Eigen::Vector2d& d, double x0, double x1, double y0, double y1) {
  double t = kInf;
  if (d.x() > 0) t = std::min(t, (x1 - o.x()) / d.x());
  if (d.x() < 0) t = std::min(t, (x0 - o.x()) / d.x());
  if (d.y() > 0) t = std::min(t, (y1 - o.y()) / d.y());
  if (d.y() < 0) t = std::min(t, (y0 - o.y()) / d.y());
  return t;
}

double circle_hit(const Eigen::Vector2d& o, const Eigen::Vector2d& d, const Eigen::Vector2d& c, double r) {
  const Eigen::Vector2d q = c - o;
  const double b = d.dot(q), disc = b * b - (q.squaredNorm() - r * r);
  if (disc < 0.0 || b <= 0.0) return kInf;
  return b - std::sqrt(disc);
}

LaserModelConfig exact_config() {
  LaserModelConfig c;
  c.noise_sigma = 0.0;
  c.dropout_probability = 0.0;
  return c;
}

PersonState standing_person(const Eigen::Vector2d& p, const PersonBodyConfig& body) {
  PersonState s;
  s.active = true;
  s.p_map = p;
  MotionSample m;
  m.p = p;
  m.heading = Eigen::Vector2d::UnitX();
  place_legs(body, m, 0.0, 1.0, s);
  return s;
}

class LaserModelTest : public ::testing::Test {
 protected:
  // 10 m x 6 m box of 0.05 m cells; free inside [0.05, 9.95] x [0.05, 5.95].
  OccupancyGrid map_ = test::box_grid(200, 120, 0.05);
  PersonBodyConfig body_;
  ZigguratNormal normal_;
};

TEST_F(LaserModelTest, PrototypeGeometry) {
  const LaserModel laser(exact_config(), body_, map_);
  const LaserScan s = laser.make_scan_prototype();
  ASSERT_EQ(s.ranges.size(), 1081u);
  EXPECT_NEAR(s.angle_min, -0.75 * std::numbers::pi, 1e-6);
  EXPECT_NEAR(s.angle(1080), 0.75 * std::numbers::pi, 1e-5);
  EXPECT_FLOAT_EQ(s.range_min, 0.05f);
  EXPECT_FLOAT_EQ(s.range_max, 30.0f);
}

TEST_F(LaserModelTest, RangesEqualAnalyticDistancesInABox) {
  LaserModel laser(exact_config(), body_, map_);
  LaserScan scan = laser.make_scan_prototype();
  Rng rng(1);
  for (const Pose2 base : {Pose2{3.0, 2.0, 0.3}, Pose2{8.7, 4.1, -2.5}, Pose2{1.0, 1.0, 1.5707963}}) {
    laser.scan(base, {}, rng, normal_, scan);
    const Pose2 X_map_laser = base.compose(laser.config().X_base_laser);
    for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
      const double a = X_map_laser.yaw + scan.angle(i);
      const Eigen::Vector2d d(std::cos(a), std::sin(a));
      const double expected = box_exit(X_map_laser.translation(), d, 0.05, 9.95, 0.05, 5.95);
      ASSERT_NEAR(scan.ranges[i], expected, 2e-5) << "beam " << i;
    }
  }
}

TEST_F(LaserModelTest, LegsAppearAtTheirAnalyticRange) {
  LaserModel laser(exact_config(), body_, map_);
  LaserScan scan = laser.make_scan_prototype();
  Rng rng(1);
  const Pose2 base{2.0, 3.0, 0.0};
  const std::vector<PersonState> people = {standing_person({5.0, 3.0}, body_), standing_person({3.5, 4.2}, body_)};
  laser.scan(base, people, rng, normal_, scan);
  const Pose2 X_map_laser = base.compose(laser.config().X_base_laser);
  const Eigen::Vector2d o = X_map_laser.translation();
  int leg_beams = 0;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double a = X_map_laser.yaw + scan.angle(i);
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    double expected = box_exit(o, d, 0.05, 9.95, 0.05, 5.95);
    double leg = kInf;
    for (const auto& p : people) {
      leg = std::min({leg, circle_hit(o, d, p.left_leg, body_.leg_radius), circle_hit(o, d, p.right_leg, body_.leg_radius)});
    }
    if (leg < expected) ++leg_beams;
    expected = std::min(expected, leg);
    ASSERT_NEAR(scan.ranges[i], expected, 2e-5) << "beam " << i;
  }
  // Each leg of 0.12 m at ~2.8 m spans about 2.4° ≈ 9 beams; closer legs more.
  EXPECT_GT(leg_beams, 30);
  // The person straight ahead stands with legs side by side at y = 3 ± 0.1:
  // beam 540 (0°) passes between them to the far wall, the leg centre is at 2.8 m.
  EXPECT_NEAR(scan.ranges[540], 9.95 - 2.2, 2e-5);
  const std::size_t left_leg_beam = 540 + static_cast<std::size_t>(std::lround(std::atan2(0.1, 2.8) / static_cast<double>(scan.angle_increment)));
  EXPECT_NEAR(scan.ranges[left_leg_beam], std::hypot(2.8, 0.1) - 0.06, 0.01);
}

TEST_F(LaserModelTest, InactivePeopleAreInvisible) {
  LaserModel laser(exact_config(), body_, map_);
  LaserScan with = laser.make_scan_prototype(), without = with;
  Rng rng(1);
  PersonState p = standing_person({5.0, 3.0}, body_);
  p.active = false;
  laser.scan({2.0, 3.0, 0.0}, {&p, 1}, rng, normal_, with);
  laser.scan({2.0, 3.0, 0.0}, {}, rng, normal_, without);
  EXPECT_EQ(with.ranges, without.ranges);
}

TEST_F(LaserModelTest, NothingInRangeIsInfinityAndTooCloseIsNaN) {
  LaserModelConfig c = exact_config();
  c.range_max = 0.5;
  LaserModel laser(c, body_, map_);
  LaserScan scan = laser.make_scan_prototype();
  Rng rng(1);
  laser.scan({5.0, 3.0, 0.0}, {}, rng, normal_, scan);
  for (float r : scan.ranges) EXPECT_EQ(r, std::numeric_limits<float>::infinity());

  c = exact_config();
  c.range_min = 1.0;
  LaserModel near(c, body_, map_);
  // Laser at x = 0.6: beam 0 (-135°) meets the west wall (x = 0.05) after 0.55 / cos 45° = 0.78 m < 1 m.
  near.scan({0.4, 3.0, 0.0}, {}, rng, normal_, scan);
  EXPECT_TRUE(std::isnan(scan.ranges[0]));
  EXPECT_FALSE(scan.valid(0));
  EXPECT_NEAR(near.true_range(0), 0.55 * std::sqrt(2.0), 1e-5);
  EXPECT_NEAR(scan.ranges[540], 9.95 - 0.6, 1e-5);  // straight ahead is valid
}

TEST_F(LaserModelTest, NonFinitePoseGivesNaNRanges) {
  LaserModel laser(exact_config(), body_, map_);
  LaserScan scan = laser.make_scan_prototype();
  Rng rng(1);
  laser.scan({std::nan(""), 3.0, 0.0}, {}, rng, normal_, scan);
  for (float r : scan.ranges) EXPECT_TRUE(std::isnan(r));
  EXPECT_EQ(laser.raycaster().cast({1.0, 1.0}, std::nan(""), 0.0, 30.0), kInf);
}

TEST_F(LaserModelTest, DropoutRateAndNoiseStatistics) {
  LaserModelConfig c;
  c.dropout_probability = 0.05;
  c.noise_sigma = 0.02;
  LaserModel laser(c, body_, map_);
  LaserScan scan = laser.make_scan_prototype();
  Rng rng(77);
  int nan = 0, total = 0, finite = 0;
  double sum = 0.0, sum2 = 0.0;
  for (int k = 0; k < 100; ++k) {
    laser.scan({5.0, 3.0, 0.01 * k}, {}, rng, normal_, scan);
    for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
      ++total;
      if (std::isnan(scan.ranges[i])) {
        ++nan;
        continue;
      }
      const double e = static_cast<double>(scan.ranges[i]) - static_cast<double>(laser.true_range(i));
      sum += e;
      sum2 += e * e;
      ++finite;
    }
  }
  const double p = static_cast<double>(nan) / total;
  EXPECT_NEAR(p, 0.05, 4.0 * std::sqrt(0.05 * 0.95 / total));
  EXPECT_NEAR(sum / finite, 0.0, 4.0 * 0.02 / std::sqrt(finite));
  EXPECT_NEAR(std::sqrt(sum2 / finite), 0.02, 0.0005);
}

TEST_F(LaserModelTest, NoiseStreamDoesNotDependOnTheScene) {
  LaserModelConfig c;
  c.dropout_probability = 0.01;
  LaserModel laser(c, body_, map_);
  LaserScan with = laser.make_scan_prototype(), without = with;
  Rng a(5), b(5);
  const PersonState p = standing_person({5.0, 3.0}, body_);
  laser.scan({2.0, 3.0, 0.0}, {&p, 1}, a, normal_, with);
  std::vector<float> leg_free(with.ranges.size());
  for (std::size_t i = 0; i < leg_free.size(); ++i) leg_free[i] = laser.true_range(i);
  laser.scan({2.0, 3.0, 0.0}, {}, b, normal_, without);
  int same = 0, differ = 0;
  for (std::size_t i = 0; i < with.ranges.size(); ++i) {
    if (leg_free[i] == laser.true_range(i)) {  // this beam misses the legs
      EXPECT_TRUE(with.ranges[i] == without.ranges[i] || (std::isnan(with.ranges[i]) && std::isnan(without.ranges[i])));
      ++same;
    } else {
      ++differ;
    }
  }
  EXPECT_GT(differ, 5);
  EXPECT_GT(same, 1000);
}

}  // namespace
}  // namespace carenav::hal::sim
