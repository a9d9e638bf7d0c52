// Estimation microbenchmarks: the laser costmap step (update + finalise) for a
// 1081-beam scan on the default 8 m × 8 m, 5 cm window, in a synthetic 7 m × 5 m
// room with a pillar and four walkers' legs (1 cm range noise), standing or
// driving; the distance transform alone; the pipeline step and the snapshot copy.
//   build/<dir>/bench/estimation/bench_estimation --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "carenav/core/random.hpp"
#include "carenav/estimation/estimation_pipeline.hpp"
#include "carenav/estimation/obstacles/obstacle_layer.hpp"

namespace carenav::estimation {
namespace {

constexpr int kBeams = 1081;
constexpr double kLegRadius = 0.06;

struct Circle {
  double x, y, r;
};

/// A 7 m × 5 m room with walls centred on the origin, a pillar, and leg pairs.
struct Room {
  double half_x = 3.5, half_y = 2.5;
  std::vector<Circle> circles;

  /// Range along the ray from (ox, oy) in direction (ux, uy); +inf beyond range_max.
  double cast(double ox, double oy, double ux, double uy) const {
    double t = std::numeric_limits<double>::infinity();
    if (ux > 0) t = std::min(t, (half_x - ox) / ux);
    if (ux < 0) t = std::min(t, (-half_x - ox) / ux);
    if (uy > 0) t = std::min(t, (half_y - oy) / uy);
    if (uy < 0) t = std::min(t, (-half_y - oy) / uy);
    for (const Circle& c : circles) {
      const double px = c.x - ox, py = c.y - oy;
      const double b = px * ux + py * uy;
      const double d2 = px * px + py * py - b * b;
      if (b <= 0 || d2 > c.r * c.r) continue;
      t = std::min(t, b - std::sqrt(c.r * c.r - d2));
    }
    return t;
  }
};

LaserScan make_scan(const Room& room, const Pose2& X_map_laser, Rng& rng, TimeNs stamp) {
  LaserScan s;
  s.stamp = stamp;
  s.angle_min = static_cast<float>(-0.75 * std::numbers::pi);
  s.angle_increment = static_cast<float>(1.5 * std::numbers::pi / (kBeams - 1));
  s.range_min = 0.05f;
  s.range_max = 30.0f;
  s.ranges.resize(kBeams);
  for (int i = 0; i < kBeams; ++i) {
    const double a = X_map_laser.yaw + s.angle(static_cast<std::size_t>(i));
    const double r = room.cast(X_map_laser.x, X_map_laser.y, std::cos(a), std::sin(a)) + rng.normal(0.0, 0.01);
    s.ranges[static_cast<std::size_t>(i)] = r > static_cast<double>(s.range_max) ? std::numeric_limits<float>::infinity() : static_cast<float>(r);
  }
  return s;
}

/// Legs of four walkers at time t (two circles each, swinging), and a pillar.
std::vector<Circle> legs_at(double t) {
  std::vector<Circle> out;
  const double walkers[4][4] = {{-2.5, 1.5, 0.8, -0.2}, {2.5, -1.8, -0.6, 0.5}, {0.5, 2.0, 0.4, -0.9}, {-1.5, -1.5, 1.0, 0.3}};
  for (const auto& w : walkers) {
    const double x = w[0] + w[2] * t, y = w[1] + w[3] * t;
    const double swing = 0.15 * std::sin(2.0 * std::numbers::pi * 1.8 * t);
    const double n = std::hypot(w[2], w[3]);
    const double fx = w[2] / n, fy = w[3] / n;
    out.push_back({x + swing * fx - 0.1 * fy, y + swing * fy + 0.1 * fx, kLegRadius});
    out.push_back({x - swing * fx + 0.1 * fy, y - swing * fy - 0.1 * fx, kLegRadius});
  }
  out.push_back({1.2, -0.8, 0.15});  // a pillar
  return out;
}

struct Sequence {
  std::vector<LaserScan> scans;
  std::vector<Pose2> X_map_base;
};

/// 2 s at 40 Hz: the robot drives at 0.8 m/s turning 0.3 rad/s; walkers move; 1 cm range noise.
Sequence make_sequence(const Pose2& X_base_laser) {
  Sequence q;
  Rng rng(7);
  Pose2 X{-0.8, -0.3, 0.2};
  for (int k = 0; k < 80; ++k) {
    const double t = k / 40.0;
    Room room;
    room.circles = legs_at(t);
    q.X_map_base.push_back(X);
    q.scans.push_back(make_scan(room, X.compose(X_base_laser), rng, from_seconds(t)));
    X = integrate_twist(X, Twist2{0.8, 0.3}, 1.0 / 40.0);
  }
  return q;
}

LocalCostmapConfig bench_costmap_config(bool incremental, double max_distance = 2.0) {
  LocalCostmapConfig c;
  c.incremental = incremental;
  c.max_distance = max_distance;
  return c;
}

const Pose2 kBaseLaser{0.2, 0.0, 0.0};

/// The robot stands still: the same scene every scan (with fresh noise).
void BM_LayerUpdateFinalise_Static(benchmark::State& state) {
  ObstacleLayer layer(bench_costmap_config(state.range(0) != 0));
  Room room;
  room.circles = legs_at(0.0);
  Rng rng(3);
  const Pose2 X{0.3, -0.2, 0.3};
  std::vector<LaserScan> scans;
  for (int k = 0; k < 16; ++k) scans.push_back(make_scan(room, X.compose(kBaseLaser), rng, k));
  layer.recentre(X.x, X.y);
  std::size_t k = 0;
  for (auto _ : state) {
    layer.update(scans[k++ % scans.size()], X.compose(kBaseLaser));
    layer.finalise();
    benchmark::DoNotOptimize(layer.costmap().cost.data());
  }
  state.counters["recomputed_cells"] = static_cast<double>(layer.cells_recomputed());
}
BENCHMARK(BM_LayerUpdateFinalise_Static)->Arg(1)->Arg(0)->ArgName("incremental")->Unit(benchmark::kMicrosecond);

/// The robot drives and people walk: recentre + update + finalise per scan, as the pipeline does.
void BM_LayerUpdateFinalise_Moving(benchmark::State& state) {
  ObstacleLayer layer(bench_costmap_config(state.range(0) != 0, static_cast<double>(state.range(1)) / 100.0));
  const Sequence q = make_sequence(kBaseLaser);
  std::uint64_t recomputed = 0, changed = 0, steps = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % q.scans.size();
    layer.recentre(q.X_map_base[i].x, q.X_map_base[i].y);
    layer.update(q.scans[i], q.X_map_base[i].compose(kBaseLaser));
    layer.finalise();
    recomputed += layer.cells_recomputed();
    changed += layer.distance_transform().columns_changed();
    ++steps;
    benchmark::DoNotOptimize(layer.costmap().cost.data());
  }
  const auto per_step = [&](std::uint64_t v) { return static_cast<double>(v) / static_cast<double>(steps); };
  state.counters["recomputed_cells"] = per_step(recomputed);
  state.counters["g_changes"] = per_step(changed);
}
BENCHMARK(BM_LayerUpdateFinalise_Moving)
    ->Args({1, 200})
    ->Args({0, 200})
    ->Args({1, 100})
    ->ArgNames({"incremental", "max_distance_cm"})
    ->Unit(benchmark::kMicrosecond);

/// update() alone (ray casting and marking), moving.
void BM_LayerUpdateOnly_Moving(benchmark::State& state) {
  ObstacleLayer layer(bench_costmap_config(true));
  const Sequence q = make_sequence(kBaseLaser);
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % q.scans.size();
    layer.recentre(q.X_map_base[i].x, q.X_map_base[i].y);
    layer.update(q.scans[i], q.X_map_base[i].compose(kBaseLaser));
    benchmark::DoNotOptimize(layer.stats().cells_marked);
  }
  state.counters["ray_steps"] = static_cast<double>(layer.stats().ray_steps) / static_cast<double>(layer.stats().scans);
}
BENCHMARK(BM_LayerUpdateOnly_Moving)->Unit(benchmark::kMicrosecond);

/// The whole pipeline step per scan, plus the snapshot the planner reads.
void BM_PipelineScanAndSnapshot(benchmark::State& state) {
  EstimationConfig c;
  EstimationPipeline p(c);
  const Sequence q = make_sequence(c.X_base_laser);
  p.set_initial_pose(q.X_map_base[0]);
  WorldSnapshot snap = p.make_snapshot_prototype();
  std::size_t k = 0;
  TimeNs stamp = 0;
  LaserScan s = q.scans[0];
  for (auto _ : state) {
    const std::size_t i = k++ % q.scans.size();
    s.ranges = q.scans[i].ranges;  // same size: no allocation
    stamp += hz_to_period(40.0);
    s.stamp = stamp;
    p.set_initial_pose(q.X_map_base[i]);  // stands in for odometry + fixes
    if (!p.on_scan(s)) state.SkipWithError("scan rejected");
    p.snapshot(snap);
    benchmark::DoNotOptimize(snap.costmap.cost.data());
  }
}
BENCHMARK(BM_PipelineScanAndSnapshot)->Unit(benchmark::kMicrosecond);

/// The exact distance transform alone, every cell recomputed: the room's walls and legs on 160 × 160.
void BM_DistanceTransformFull(benchmark::State& state) {
  ObstacleLayer layer(bench_costmap_config(true));
  const Sequence q = make_sequence(kBaseLaser);
  layer.recentre(q.X_map_base[0].x, q.X_map_base[0].y);
  for (int k = 0; k < 8; ++k) layer.update(q.scans[static_cast<std::size_t>(k)], q.X_map_base[0].compose(kBaseLaser));
  const GridGeometry& g = layer.geometry();
  std::vector<std::uint8_t> cells(g.size());
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) cells[g.index(x, y)] = static_cast<std::uint8_t>(layer.occupancy(x, y));
  }
  DistanceTransform dt(g.width, g.height, 40);
  for (auto _ : state) {
    dt.invalidate();
    dt.compute(cells.data(), static_cast<std::uint8_t>(Occupancy::kOccupied));
    benchmark::DoNotOptimize(dt.d2_data());
  }
  state.counters["ns_per_cell"] = benchmark::Counter(static_cast<double>(g.size()) * static_cast<double>(state.iterations()),
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_DistanceTransformFull)->Unit(benchmark::kMicrosecond);

void BM_SnapshotCopy(benchmark::State& state) {
  EstimationConfig c;
  EstimationPipeline p(c);
  p.set_initial_pose({});
  WorldSnapshot snap = p.make_snapshot_prototype();
  for (auto _ : state) {
    p.snapshot(snap);
    benchmark::DoNotOptimize(snap.costmap.distance.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(snap.costmap.cost.size() * (1 + sizeof(float))));
}
BENCHMARK(BM_SnapshotCopy)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace carenav::estimation
BENCHMARK_MAIN();
