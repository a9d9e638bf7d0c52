// Checks the coordinates documented in config/maps/ward.md against the shipped map:
// start and goal poses are clear of walls and connected for the robot's disc, and
// every walker route is walkable.
#include <cmath>
#include <deque>
#include <vector>

#include <gtest/gtest.h>

#include "carenav/hal/map/map_file.hpp"
#include "carenav/hal/sim/contact.hpp"

namespace carenav::hal::sim {
namespace {

OccupancyGrid ward() {
  return load_map_server(std::filesystem::path(CARENAV_SOURCE_DIR) / "config/maps/ward.yaml");
}

Footprint disc(double r) {
  Footprint f;
  f.radius = r;
  return f;
}

/// True when a disc of radius r can move from a to b (8-connected cells whose
/// centres keep the disc off the walls).
bool connected(const OccupancyGrid& g, const WallContact& walls, double r, Eigen::Vector2d a, Eigen::Vector2d b) {
  const GridGeometry& geo = g.geometry;
  std::vector<std::uint8_t> seen(geo.size(), 0);
  const Eigen::Vector2i s = geo.cell(a.x(), a.y()), t = geo.cell(b.x(), b.y());
  std::deque<Eigen::Vector2i> queue{s};
  seen[geo.index(s.x(), s.y())] = 1;
  while (!queue.empty()) {
    const Eigen::Vector2i c = queue.front();
    queue.pop_front();
    if (c == t) return true;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const Eigen::Vector2i n(c.x() + dx, c.y() + dy);
        if (!geo.contains(n.x(), n.y()) || seen[geo.index(n.x(), n.y())]) continue;
        seen[geo.index(n.x(), n.y())] = 1;
        const Eigen::Vector2d p = geo.centre(n.x(), n.y());
        if (!walls.in_contact(disc(r), {p.x(), p.y(), 0.0})) queue.push_back(n);
      }
    }
  }
  return false;
}

bool segment_clear(const WallContact& walls, double r, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const int n = static_cast<int>(std::ceil((b - a).norm() / 0.01)) + 1;
  for (int i = 0; i <= n; ++i) {
    const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / n);
    if (walls.in_contact(disc(r), {p.x(), p.y(), 0.0})) return false;
  }
  return true;
}

TEST(WardMap, DocumentedStartsAndGoalsAreConnected) {
  const OccupancyGrid g = ward();
  const WallContact walls(g);
  struct Task {
    Eigen::Vector2d start, goal;
    double min_distance;
  };
  const std::vector<Task> tasks = {
      {{1.5, 10.0}, {38.0, 11.0}, 25.0},  // corridor end → day room
      {{6.0, 14.0}, {10.0, 10.0}, 4.0},   // inside north room 2 → corridor, through a 1 m doorway
      {{1.0, 10.0}, {13.5, 10.0}, 12.0},  // the empty straight corridor segment
      {{15.2, 2.0}, {15.2, 18.0}, 15.0},  // along the cross corridor
  };
  for (const Task& t : tasks) {
    EXPECT_FALSE(walls.in_contact(disc(0.35), {t.start.x(), t.start.y(), 0.0})) << t.start.transpose();
    EXPECT_FALSE(walls.in_contact(disc(0.35), {t.goal.x(), t.goal.y(), 0.0})) << t.goal.transpose();
    EXPECT_GE((t.goal - t.start).norm(), t.min_distance);
    EXPECT_TRUE(connected(g, walls, 0.30, t.start, t.goal)) << t.start.transpose() << " → " << t.goal.transpose();
  }
  EXPECT_TRUE(segment_clear(walls, 0.45, {1.0, 10.0}, {13.5, 10.0}));  // straight and empty
  // The robot cannot leave the room except through the doorway: too big for a 0.3 m gap.
  EXPECT_FALSE(connected(g, walls, 0.55, {6.0, 14.0}, {10.0, 10.0}));
}

TEST(WardMap, DocumentedWalkerRoutesAreWalkable) {
  const WallContact walls(ward());
  const std::vector<std::vector<Eigen::Vector2d>> routes = {
      {{2.0, 9.5}, {28.0, 9.5}},                                           // eastbound along the corridor
      {{29.0, 10.5}, {2.0, 10.5}},                                         // westbound, oncoming
      {{15.2, 2.0}, {15.2, 18.0}},                                         // crossing at the cross corridor
      {{10.1, 12.8}, {10.1, 10.0}, {4.0, 10.0}},                           // sudden start out of north room 3
      {{18.0, 9.4}, {20.0, 10.6}, {22.0, 9.4}, {24.0, 10.6}, {26.0, 9.4}},  // zig-zag
      {{31.5, 8.8}, {36.2, 8.8}, {36.2, 10.5}, {31.5, 10.5}, {31.5, 8.8}},  // loop in the day room
      {{15.2, 18.0}, {15.2, 10.3}, {31.0, 10.3}, {34.0, 9.6}},             // cross corridor → day room
      {{32.5, 12.3}},                                                      // standing pair by the bench
      {{33.2, 12.7}},
  };
  for (std::size_t k = 0; k < routes.size(); ++k) {
    const auto& r = routes[k];
    EXPECT_FALSE(walls.in_contact(disc(0.25), {r[0].x(), r[0].y(), 0.0})) << "route " << k;
    for (std::size_t i = 1; i < r.size(); ++i) EXPECT_TRUE(segment_clear(walls, 0.25, r[i - 1], r[i])) << "route " << k << " leg " << i;
  }
}

}  // namespace
}  // namespace carenav::hal::sim
