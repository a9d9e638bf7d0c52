// The per-step methods of SimWorld must not allocate (DESIGN §1): counts global
// operator new calls around a simulated stretch with people, scans and sensors.
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "carenav/hal/map/map_file.hpp"
#include "carenav/hal/sim/sim_world.hpp"
#include "allocation_counter.hpp"


namespace carenav::hal::sim {
namespace {

TEST(SimWorldAllocation, StepsScansAndSensorsDoNotAllocate) {
  const OccupancyGrid map = load_map_server(std::filesystem::path(CARENAV_SOURCE_DIR) / "config/maps/ward.yaml");
  WorldConfig cfg;
  cfg.max_collision_events = 4;
  for (int i = 0; i < 10; ++i) {
    WalkerConfig w;
    w.waypoints = {{2.0 + i, 9.5}, {28.0, 9.5 + 0.1 * i}, {2.0, 10.5}};
    w.loop = true;
    cfg.walkers.push_back(w);
  }
  WalkerConfig triggered;  // starts when the robot passes, mid-run
  triggered.waypoints = {{3.5, 9.0}, {3.5, 11.0}};
  triggered.offset = {0.5, 0.0};
  triggered.trigger_distance = 2.0;
  cfg.walkers.push_back(triggered);
  for (int i = 0; i < 6; ++i) {  // social-force agents in the corridor, seeing the robot
    hal::sim::CrowdAgentConfig a;
    a.start = {4.0 + 3.0 * i, 9.4 + 0.2 * (i % 3)};
    a.goal = {28.0 - 3.0 * i, 10.6 - 0.2 * (i % 2)};
    a.then = CrowdGoalAction::Loop;
    cfg.crowd.agents.push_back(a);
  }
  cfg.crowd.sees_robot = true;
  SimWorld world(map, cfg, {1.5, 10.0, 0.0}, 7);
  LaserScan scan = world.make_scan_prototype();
  world.set_wheel_command(twist_to_wheels({0.8, 0.1}, cfg.robot.wheels));
  const long before = static_cast<long>(carenav::testing::thread_allocations());
  ASSERT_GT(before, 0) << "the counting operator new is not in use";
  for (int ms = 1; ms <= 20000; ++ms) {  // 20 s: reaches walls and people, so contacts are recorded too
    world.step(kNsPerMillisecond);
    if (ms % 25 == 0) world.scan(scan);
    if (ms % 10 == 0) (void)world.wheel_state();
    if (ms % 100 == 0) (void)world.localisation_fix();
    (void)world.people();
  }
  const long during = static_cast<long>(carenav::testing::thread_allocations()) - before;
  EXPECT_EQ(during, 0);
  EXPECT_GT(world.collision_count(), 0u);  // the capped collision store was exercised
  EXPECT_TRUE(world.people()[10].p_map.isApprox(Eigen::Vector2d(4.0, 11.0)));  // the trigger fired: it walked
  EXPECT_TRUE(world.people()[11].crowd);
}

}  // namespace
}  // namespace carenav::hal::sim
