// Simulator costs on the shipped ward map: one laser scan (0 and 20 people), one
// physics step with 20 people, and a whole simulated minute at the controller's rates.
#include <cmath>
#include <filesystem>
#include <vector>

#include <benchmark/benchmark.h>

#include "carenav/hal/map/map_file.hpp"
#include "carenav/hal/sim/sim_world.hpp"

namespace {

using carenav::Pose2;
using carenav::TimeNs;
using namespace carenav::hal::sim;

const carenav::OccupancyGrid& ward() {
  static const carenav::OccupancyGrid map =
      carenav::hal::load_map_server(std::filesystem::path(CARENAV_SOURCE_DIR) / "config/maps/ward.yaml");
  return map;
}

/// 20 walkers on the documented ward routes (config/maps/ward.md), staggered.
WorldConfig config_with_people(int n) {
  const std::vector<std::vector<Eigen::Vector2d>> routes = {
      {{2.0, 9.5}, {28.0, 9.5}},
      {{29.0, 10.5}, {2.0, 10.5}},
      {{15.2, 2.0}, {15.2, 18.0}},
      {{10.1, 12.8}, {10.1, 10.0}, {4.0, 10.0}},
      {{18.0, 9.4}, {20.0, 10.6}, {22.0, 9.4}, {24.0, 10.6}, {26.0, 9.4}},
      {{31.5, 8.8}, {36.2, 8.8}, {36.2, 10.5}, {31.5, 10.5}},
      {{15.2, 18.0}, {15.2, 10.3}, {31.0, 10.3}, {34.0, 9.6}},
      {{32.5, 12.3}},
      {{33.2, 12.7}},
  };
  WorldConfig cfg;
  for (int i = 0; i < n; ++i) {
    WalkerConfig w;
    w.waypoints = routes[static_cast<std::size_t>(i) % routes.size()];
    w.loop = w.waypoints.size() > 1;
    if (w.loop && w.waypoints.size() == 2) w.waypoints.push_back(w.waypoints.front());
    w.start_delay_s = 1.5 * (i / static_cast<int>(routes.size()));
    w.speed = 1.0 + 0.05 * (i % 5);
    cfg.walkers.push_back(w);
  }
  return cfg;
}

const Pose2 kCorridorStart{1.5, 10.0, 0.0};

void BM_Scan(benchmark::State& state) {
  SimWorld world(ward(), config_with_people(static_cast<int>(state.range(0))), kCorridorStart, 1);
  for (int i = 0; i < 3000; ++i) world.step(carenav::kNsPerMillisecond);  // people spread out
  carenav::LaserScan scan = world.make_scan_prototype();
  for (auto _ : state) {
    world.scan(scan);
    benchmark::DoNotOptimize(scan.ranges.data());
  }
  state.SetLabel("robot at the corridor's west end, looking down it");
}
BENCHMARK(BM_Scan)->Arg(0)->Arg(20)->ArgName("people")->Unit(benchmark::kMicrosecond);

/// Scans from 2400 poses 1.5 cm apart along the route corridor → day room (a robot
/// at 0.6 m/s scanning at 40 Hz), a fairer average than one pose.
void BM_ScanAlongRoute(benchmark::State& state) {
  WorldConfig cfg = config_with_people(static_cast<int>(state.range(0)));
  SimWorld world(ward(), cfg, kCorridorStart, 1);
  for (int i = 0; i < 3000; ++i) world.step(carenav::kNsPerMillisecond);
  LaserModel laser(cfg.laser, cfg.body, ward());
  carenav::LaserScan scan = laser.make_scan_prototype();
  carenav::Rng rng(2);
  const ZigguratNormal normal;
  std::vector<Pose2> poses;
  for (int k = 0; k < 2400; ++k) {
    const double s = 0.015 * k;
    poses.push_back({1.5 + s, 10.0 + 0.3 * std::sin(0.2 * s), 0.3 * std::sin(0.13 * s)});
  }
  std::size_t k = 0;
  for (auto _ : state) {
    laser.scan(poses[k], world.people(), rng, normal, scan);
    k = (k + 1) % poses.size();
    benchmark::DoNotOptimize(scan.ranges.data());
  }
}
BENCHMARK(BM_ScanAlongRoute)->Arg(0)->Arg(20)->ArgName("people")->Unit(benchmark::kMicrosecond);

void BM_Step(benchmark::State& state) {
  const WorldConfig cfg = config_with_people(static_cast<int>(state.range(0)));
  // Circling in the corridor (radius 0.6 m about (6, 10)): never touches a wall.
  SimWorld world(ward(), cfg, {6.0, 9.4, 0.0}, 1);
  world.set_wheel_command(carenav::twist_to_wheels({0.3, 0.5}, cfg.robot.wheels));
  for (auto _ : state) {
    world.step(carenav::kNsPerMillisecond);
    benchmark::DoNotOptimize(world.robot_pose());
  }
}
BENCHMARK(BM_Step)->Arg(0)->Arg(20)->ArgName("people")->Unit(benchmark::kNanosecond);

/// Building a world on the ward map: distance fields and ray-casting skip fields.
void BM_Construct(benchmark::State& state) {
  const WorldConfig cfg = config_with_people(20);
  for (auto _ : state) {
    SimWorld world(ward(), cfg, kCorridorStart, 1);
    benchmark::DoNotOptimize(world.now());
  }
}
BENCHMARK(BM_Construct)->Unit(benchmark::kMillisecond);

/// 60 simulated seconds: physics at 1 kHz, laser at 40 Hz, encoders at 100 Hz,
/// localisation at 10 Hz; the robot drives the corridor toward the day room.
void BM_SimulatedMinute(benchmark::State& state) {
  const WorldConfig cfg = config_with_people(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    SimWorld world(ward(), cfg, kCorridorStart, 1);
    carenav::LaserScan scan = world.make_scan_prototype();
    world.set_wheel_command(carenav::twist_to_wheels({0.5, 0.0}, cfg.robot.wheels));
    for (int ms = 1; ms <= 60000; ++ms) {
      world.step(carenav::kNsPerMillisecond);
      if (ms % 25 == 0) world.scan(scan);
      if (ms % 10 == 0) benchmark::DoNotOptimize(world.wheel_state());
      if (ms % 100 == 0) benchmark::DoNotOptimize(world.localisation_fix());
    }
    benchmark::DoNotOptimize(scan.ranges.data());
  }
}
BENCHMARK(BM_SimulatedMinute)->Arg(20)->ArgName("people")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
