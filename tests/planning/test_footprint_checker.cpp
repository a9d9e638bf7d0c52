#include <gtest/gtest.h>

#include <numbers>

#include "carenav/planning/footprint_checker.hpp"
#include "carenav/planning/navigation_function.hpp"
#include "planning_test_worlds.hpp"

namespace carenav::planning {
namespace {

class FootprintTest : public ::testing::Test {
 protected:
  FootprintTest() : map_(test::empty_map(200, 200, 0.05)), nf_(map_, config()) {}
  static NavigationFunctionConfig config() {
    NavigationFunctionConfig c;
    c.robot_radius = 0.0;
    c.unknown_is_free = true;
    return c;
  }
  /// Costmap around (5, 5) with a single lethal cell at `p`.
  static estimation::LocalCostmap with_obstacle(const Eigen::Vector2d& p) {
    auto cm = test::make_costmap({5.0, 5.0}, 4.0);
    test::add_lethal_disc(cm, p, 0.02);
    test::finalise(cm, 0.3);
    return cm;
  }
  OccupancyGrid map_;
  NavigationFunction nf_;
};

Footprint rectangle() {
  Footprint f;  // 0.8 m long, 0.5 m wide
  f.polygon = {{0.4, -0.25}, {0.4, 0.25}, {-0.4, 0.25}, {-0.4, -0.25}};
  f.update_circumscribed();
  return f;
}

TEST_F(FootprintTest, DiscUsesTheDistanceField) {
  Footprint disc;
  disc.radius = 0.3;
  FootprintChecker checker(disc, 0.025);
  const auto cm = with_obstacle({5.375, 5.025});  // cell centre 0.35 m ahead of (5.025, 5.025)
  const ObstacleView obs(cm, nf_.grid());
  double c = 0.0;
  EXPECT_FALSE(checker.collides(5.025, 5.025, 0.0, obs, c));
  EXPECT_NEAR(c, 0.05, 1e-6);
  EXPECT_TRUE(checker.collides(5.125, 5.025, 0.0, obs, c));
  EXPECT_LT(c, 0.0);
}

TEST_F(FootprintTest, PolygonSeesObstaclesInsideItsCornersButNotBesideItsSides) {
  FootprintChecker checker(rectangle(), 0.025);
  EXPECT_FALSE(checker.is_disc());
  EXPECT_NEAR(checker.inscribed_radius(), 0.25, 1e-12);
  EXPECT_NEAR(checker.circumscribed_radius(), std::hypot(0.4, 0.25), 1e-12);
  const Eigen::Vector2d base(5.025, 5.025);
  double c = 0.0;
  {
    // 0.35 m ahead: beyond the inscribed radius but inside the rectangle's front.
    const auto cm = with_obstacle(base + Eigen::Vector2d(0.35, 0.0));
    const ObstacleView obs(cm, nf_.grid());
    EXPECT_TRUE(checker.collides(base.x(), base.y(), 0.0, obs, c));
    // Turned by 90° the same obstacle is 0.1 m beside the long side.
    EXPECT_FALSE(checker.collides(base.x(), base.y(), std::numbers::pi / 2, obs, c));
  }
  {
    // Near the front-left corner, inside.
    const auto cm = with_obstacle(base + Eigen::Vector2d(0.35, 0.2));
    const ObstacleView obs(cm, nf_.grid());
    EXPECT_TRUE(checker.collides(base.x(), base.y(), 0.0, obs, c));
  }
  {
    // 0.35 m to the side: outside (the half width is 0.25).
    const auto cm = with_obstacle(base + Eigen::Vector2d(0.0, 0.35));
    const ObstacleView obs(cm, nf_.grid());
    EXPECT_FALSE(checker.collides(base.x(), base.y(), 0.0, obs, c));
    EXPECT_TRUE(checker.collides(base.x(), base.y(), std::numbers::pi / 2, obs, c));
  }
}

TEST_F(FootprintTest, PolygonSeesTheStaticMap) {
  auto map = test::empty_map(200, 200, 0.05);
  test::fill_rect(map, 5.35, 5.0, 5.40, 5.05);
  NavigationFunction nf(map, config());
  FootprintChecker checker(rectangle(), 0.025);
  const auto cm = test::make_costmap({5.0, 5.0}, 4.0);
  const ObstacleView obs(cm, nf.grid());
  double c = 0.0;
  EXPECT_TRUE(checker.collides(5.025, 5.025, 0.0, obs, c));
  EXPECT_FALSE(checker.collides(5.025, 5.025, std::numbers::pi / 2, obs, c));
}

TEST(FootprintValidation, NamesTheBrokenRule) {
  Validator v;
  Footprint cw;
  cw.polygon = {{0.4, 0.25}, {0.4, -0.25}, {-0.4, -0.25}, {-0.4, 0.25}};  // clockwise
  validate_footprint(cw, v);
  ASSERT_FALSE(v.ok());
  EXPECT_EQ(v.issues()[0].key, "polygon");
  EXPECT_EQ(v.issues()[0].rule, "must be convex and counter-clockwise");
  Validator v2;
  Footprint off;
  off.polygon = {{1.0, 0.0}, {2.0, 0.0}, {1.5, 1.0}};  // base_link outside
  validate_footprint(off, v2);
  ASSERT_EQ(v2.issues().size(), 1u);
  EXPECT_EQ(v2.issues()[0].rule, "must contain base_link (0, 0) strictly inside");
  Validator v3;
  Footprint disc;
  disc.radius = -0.1;
  validate_footprint(disc, v3);
  ASSERT_EQ(v3.issues().size(), 1u);
  EXPECT_EQ(v3.issues()[0].key, "radius");
  Validator ok;
  validate_footprint(rectangle(), ok);
  EXPECT_TRUE(ok.ok());
}

}  // namespace
}  // namespace carenav::planning
