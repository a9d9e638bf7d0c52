// People tracker benchmarks (issue 5): one full PeopleTracker::update per
// iteration on simulated scans of a 24 m × 24 m hall (walls in a registered map)
// with N people in view walking on small loops (legs swinging, 1 cm range
// noise), the robot at the centre. Scans are cast beforehand (80 of them, one
// loop of every walker, so the sequence repeats seamlessly); only the tracker
// is timed. Counters: p50_us / p99_us per scan (thread CPU time), and the mean
// numbers of tracks, leg detections and clusters per scan.
//   build/bench/estimation/bench_people --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <time.h>
#include <vector>

#include "carenav/estimation/people/people_tracker.hpp"
#include "synthetic_scan.hpp"

namespace carenav::estimation::people {
namespace {

constexpr int kScans = 80;

double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}
constexpr TimeNs kPeriod = 66'666'667;  // 15 Hz

struct Sequence {
  std::vector<LaserScan> scans;
  OccupancyGrid map;
};

Sequence make_sequence(std::size_t beams, double fov, int people) {
  carenav::testing::Scene hall;
  hall.add_box(-12.0, -12.0, 12.0, 12.0);
  hall.walls.push_back({{3.0, 9.0}, {6.0, 9.0}});  // furniture
  hall.walls.push_back({{-9.0, -4.0}, {-9.0, 2.0}});
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ur(1.2, 9.5), ua(-0.5 * fov + 0.1, 0.5 * fov - 0.1), uphase(0.0, 6.283);
  struct Loop { Eigen::Vector2d c; double radius, phase, dir; };
  std::vector<Loop> loops;
  // Loop centres at least 1.1 m apart and loops of 0.25 m: people stay 0.6 m apart.
  for (int attempt = 0; static_cast<int>(loops.size()) < people && attempt < 1000000; ++attempt) {
    const double r = ur(rng), a = ua(rng);
    const Eigen::Vector2d c(r * std::cos(a), r * std::sin(a));
    bool ok = true;
    for (const auto& l : loops) ok = ok && (l.c - c).norm() > 1.1;
    if (ok) loops.push_back({c, 0.25, uphase(rng), loops.size() % 2 ? 1.0 : -1.0});
  }
  if (static_cast<int>(loops.size()) < people) std::abort();  // cannot place them: fix the layout
  Sequence s;
  s.map = carenav::testing::wall_map(hall, -13.0, -13.0, 13.0, 13.0);
  const double period = kScans * to_seconds(kPeriod);
  for (int k = 0; k < kScans; ++k) {
    const double t = k * to_seconds(kPeriod);
    carenav::testing::Scene scene = hall;
    for (const auto& l : loops) {
      const double th = l.phase + l.dir * 2.0 * M_PI * t / period;  // ~0.3 m/s
      const Eigen::Vector2d p = l.c + l.radius * Eigen::Vector2d(std::cos(th), std::sin(th));
      const double heading = th + l.dir * 0.5 * M_PI;
      scene.add_person(p, heading, 0.2, 0.35 * std::sin(9.0 * t + l.phase));
    }
    LaserScan scan = carenav::testing::make_scan(beams, fov);
    carenav::testing::cast(scene, {}, scan, 0.01, &rng);
    s.scans.push_back(std::move(scan));
  }
  return s;
}

void run(benchmark::State& state, TrackerMode mode, bool with_map) {
  const auto beams = static_cast<std::size_t>(state.range(0));
  const int people = static_cast<int>(state.range(1));
  // 1081 beams: 270° (Hokuyo UTM-30LX); 768 beams: 240° (the recording's URG).
  const double fov = (beams == 1081 ? 270.0 : 240.0) * M_PI / 180.0;
  const Sequence seq = make_sequence(beams, fov, people);
  PeopleTrackerConfig cfg;
  cfg.mode = mode;
  cfg.beams = static_cast<int>(beams);
  PeopleTracker tracker(cfg);
  if (with_map) tracker.set_map(seq.map);
  TimeNs t = 0;
  int k = 0;
  for (int warm = 0; warm < kScans; ++warm) tracker.update(seq.scans[static_cast<std::size_t>(warm)], {}, t += kPeriod);
  std::vector<double> us;
  us.reserve(1 << 20);
  double tracks = 0.0, legs = 0.0, clusters = 0.0;
  for (auto _ : state) {
    // Thread CPU time: the machine is shared, and wall time would measure the others' load.
    const double t0 = thread_cpu_us();
    const auto out = tracker.update(seq.scans[static_cast<std::size_t>(k)], {}, t += kPeriod);
    const double t1 = thread_cpu_us();
    benchmark::DoNotOptimize(out.data());
    tracks += static_cast<double>(out.size());
    legs += static_cast<double>(tracker.detections().size());
    clusters += static_cast<double>(tracker.clusters().size());
    if (us.size() < us.capacity()) us.push_back(t1 - t0);
    k = (k + 1) % kScans;
  }
  std::sort(us.begin(), us.end());
  if (!us.empty()) {
    state.counters["p50_us"] = us[us.size() / 2];
    state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
    state.counters["tracks"] = tracks / static_cast<double>(us.size());
    state.counters["legs"] = legs / static_cast<double>(us.size());
    state.counters["clusters"] = clusters / static_cast<double>(us.size());
  }
  state.counters["people"] = static_cast<double>(people);
}

void BM_PhdLegsClustersMap(benchmark::State& s) { run(s, TrackerMode::kPhdLegsClusters, true); }
void BM_PhdLegsClustersOnlineGrid(benchmark::State& s) { run(s, TrackerMode::kPhdLegsClusters, false); }
void BM_PhdLegs(benchmark::State& s) { run(s, TrackerMode::kPhdLegs, false); }
void BM_NnKalman(benchmark::State& s) { run(s, TrackerMode::kNnKalman, false); }

BENCHMARK(BM_PhdLegsClustersMap)
    ->ArgsProduct({{1081, 768}, {0, 10, 30, 60, 100}})
    ->ArgNames({"beams", "people"})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PhdLegsClustersOnlineGrid)->Args({1081, 30})->Args({768, 30})->ArgNames({"beams", "people"})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PhdLegs)->Args({1081, 30})->ArgNames({"beams", "people"})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NnKalman)->Args({1081, 30})->ArgNames({"beams", "people"})->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace carenav::estimation::people

BENCHMARK_MAIN();
