// The per-step methods of SimWorld must not allocate (DESIGN §1): counts global
// operator new calls around a simulated stretch with people, scans and sensors.
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "carenav/hal/map/map_file.hpp"
#include "carenav/hal/sim/sim_world.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// Replacement allocation functions are built on malloc/free by design; GCC's
// new/delete pairing check cannot see that.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { operator delete(p); }
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }
void operator delete[](void* p, std::size_t) noexcept { operator delete(p); }
#pragma GCC diagnostic pop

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
  SimWorld world(map, cfg, {1.5, 10.0, 0.0}, 7);
  LaserScan scan = world.make_scan_prototype();
  world.set_wheel_command(twist_to_wheels({0.8, 0.1}, cfg.robot.wheels));
  const long before = g_allocations.load();
  ASSERT_GT(before, 0) << "the counting operator new is not in use";
  for (int ms = 1; ms <= 20000; ++ms) {  // 20 s: reaches walls and people, so contacts are recorded too
    world.step(kNsPerMillisecond);
    if (ms % 25 == 0) world.scan(scan);
    if (ms % 10 == 0) (void)world.wheel_state();
    if (ms % 100 == 0) (void)world.localisation_fix();
    (void)world.people();
  }
  const long during = g_allocations.load() - before;
  EXPECT_EQ(during, 0);
  EXPECT_GT(world.collision_count(), 0u);  // the capped collision store was exercised
}

}  // namespace
}  // namespace carenav::hal::sim
