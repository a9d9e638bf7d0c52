#include "carenav/hal/sim/contact.hpp"

#include <numbers>

#include <gtest/gtest.h>

#include "test_helpers.hpp"

namespace carenav::hal::sim {
namespace {

Footprint disc(double r) {
  Footprint f;
  f.radius = r;
  return f;
}

Footprint rectangle() {  // 0.6 m long, 0.4 m wide
  Footprint f;
  f.polygon = {{0.3, -0.2}, {0.3, 0.2}, {-0.3, 0.2}, {-0.3, -0.2}};
  f.update_circumscribed();
  return f;
}

/// Open 4 m x 3 m grid of 0.1 m cells with one occupied column x in [2.0, 2.1).
OccupancyGrid wall_column() {
  OccupancyGrid g;
  g.geometry = {0.1, 0.0, 0.0, 40, 30};
  g.cells.assign(g.geometry.size(), kCellFree);
  for (int y = 0; y < 30; ++y) g.cells[g.geometry.index(20, y)] = kCellOccupied;
  return g;
}

TEST(WallContact, DiscAgainstAWallAndACorner) {
  const WallContact walls(test::box_grid(40, 30, 0.1));  // free inside [0.1, 3.9] x [0.1, 2.9]
  EXPECT_FALSE(walls.in_contact(disc(0.3), {0.41, 1.5, 0.0}));
  EXPECT_TRUE(walls.in_contact(disc(0.3), {0.39, 1.5, 0.0}));
  EXPECT_FALSE(walls.in_contact(disc(0.3), {2.0, 1.5, 0.0}));

  OccupancyGrid g;
  g.geometry = {0.1, 0.0, 0.0, 20, 20};
  g.cells.assign(g.geometry.size(), kCellFree);
  g.cells[g.geometry.index(10, 10)] = kCellOccupied;  // [1.0, 1.1]²
  const WallContact one(g);
  // Corner (1, 1) is 0.2828 m from (0.8, 0.8).
  EXPECT_FALSE(one.in_contact(disc(0.28), {0.8, 0.8, 0.0}));
  EXPECT_TRUE(one.in_contact(disc(0.29), {0.8, 0.8, 0.0}));
}

TEST(WallContact, PolygonUsesItsTrueShape) {
  const WallContact walls(wall_column());
  const Footprint f = rectangle();
  EXPECT_FALSE(walls.in_contact(f, {1.69, 1.5, 0.0}));
  EXPECT_TRUE(walls.in_contact(f, {1.71, 1.5, 0.0}));
  const double quarter = std::numbers::pi / 2;
  EXPECT_FALSE(walls.in_contact(f, {1.79, 1.5, quarter}));  // turned: only 0.2 m reach
  EXPECT_TRUE(walls.in_contact(f, {1.81, 1.5, quarter}));
  const double reach45 = (0.3 + 0.2) * std::sqrt(0.5);  // a corner leads
  EXPECT_FALSE(walls.in_contact(f, {2.0 - reach45 - 0.005, 1.5, quarter / 2}));
  EXPECT_TRUE(walls.in_contact(f, {2.0 - reach45 + 0.005, 1.5, quarter / 2}));
  // The circumscribed disc (0.36 m) would touch here, the rectangle does not.
  EXPECT_TRUE(walls.in_contact(disc(f.radius), {1.75, 1.5, quarter}));
}

TEST(WallContact, FootprintPartlyOutsideTheGridAndEmptyMaps) {
  const WallContact walls(test::box_grid(40, 30, 0.1));
  EXPECT_TRUE(walls.in_contact(disc(0.3), {-0.1, 1.5, 0.0}));
  EXPECT_FALSE(walls.in_contact(disc(0.3), {-5.0, 1.5, 0.0}));
  OccupancyGrid empty;
  empty.geometry = {0.1, 0.0, 0.0, 10, 10};
  empty.cells.assign(100, kCellFree);
  const WallContact none(empty);
  EXPECT_FALSE(none.in_contact(disc(0.3), {0.5, 0.5, 0.0}));
  EXPECT_EQ(none.clearance_lower_bound({0.5, 0.5}), std::numeric_limits<double>::infinity());
}

TEST(WallContact, ClearanceLowerBoundNeverExceedsTheTrueDistance) {
  const WallContact walls(wall_column());
  for (double x = 0.0; x < 1.95; x += 0.0137) {
    const double truth = 2.0 - x;
    EXPECT_LE(walls.clearance_lower_bound({x, 1.5}), truth + 1e-12);
    EXPECT_GE(walls.clearance_lower_bound({x, 1.5}), truth - 0.15);
  }
}

TEST(FootprintOverlapsDisc, DiscAndPolygon) {
  const Pose2 X{1.0, 1.0, 0.0};
  EXPECT_TRUE(footprint_overlaps_disc(disc(0.3), X, {1.5, 1.0}, 0.25));
  EXPECT_FALSE(footprint_overlaps_disc(disc(0.3), X, {1.56, 1.0}, 0.25));
  const Footprint f = rectangle();
  EXPECT_TRUE(footprint_overlaps_disc(f, X, {1.5, 1.0}, 0.25));    // 0.2 m from the front edge
  EXPECT_FALSE(footprint_overlaps_disc(f, X, {1.0, 1.46}, 0.25));  // 0.26 m from the side
  EXPECT_TRUE(footprint_overlaps_disc(f, X, {1.0, 1.0}, 0.01));    // inside
  EXPECT_FALSE(footprint_overlaps_disc(f, X, {1.3 + 0.18, 1.2 + 0.18}, 0.25));  // off the corner by 0.255
}

}  // namespace
}  // namespace carenav::hal::sim
