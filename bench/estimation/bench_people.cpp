// People tracker benchmarks (issue 5): one full PeopleTracker::update per
// iteration on simulated scans of a 24 m × 24 m hall (walls in a registered map)
// with N people in view walking on small loops (legs swinging, 1 cm range
// noise), the robot at the centre. Scans are cast beforehand (80 of them, one
// loop of every walker, so the sequence repeats seamlessly); only the tracker
// is timed. Counters: p50_us / p99_us per scan (thread CPU time), and the mean
// numbers of tracks, leg detections and clusters per scan, and cap_hit (the
// fraction of scans in which the GM-PHD hit max_components).
// The sweep: the three trackers on 1081 beams with 0–100 people in view. The
// real recording: the 768-beam scans of general_tracking_moving_1 (shared data
// README §3a) with its odometry and laser mount, in a loop (skipped when missing).
//   build/bench/estimation/bench_people --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <time.h>
#include <vector>

#include "carenav/estimation/people/people_tracker.hpp"
#include "carenav/hal/laser/recorded_scans.hpp"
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

void run(benchmark::State& state, TrackerMode mode, bool with_map, bool standing = false) {
  const auto beams = static_cast<std::size_t>(state.range(0));
  const int people = static_cast<int>(state.range(1));
  // 1081 beams: 270° (Hokuyo UTM-30LX); 768 beams: 240° (the recording's URG).
  const double fov = (beams == 1081 ? 270.0 : 240.0) * M_PI / 180.0;
  const Sequence seq = make_sequence(beams, fov, people);
  PeopleTrackerConfig cfg;
  cfg.mode = mode;
  cfg.beams = static_cast<int>(beams);
  if (standing) {  // the controller's configuration (config/sim.yaml): two motion modes per person
    cfg.phd.stop_rate = 0.2;
    cfg.phd.start_rate = 0.5;
    cfg.phd.max_components = 512;  // about six components per person
  }
  PeopleTracker tracker(cfg);
  if (with_map) tracker.set_map(seq.map);
  TimeNs t = 0;
  int k = 0;
  for (int warm = 0; warm < kScans; ++warm) tracker.update(seq.scans[static_cast<std::size_t>(warm)], {}, t += kPeriod);
  std::vector<double> us;
  us.reserve(1 << 20);
  double tracks = 0.0, legs = 0.0, clusters = 0.0, cap_hits = 0.0, components = 0.0;
  for (auto _ : state) {
    // Thread CPU time: the machine is shared, and wall time would measure the others' load.
    const double t0 = thread_cpu_us();
    const auto out = tracker.update(seq.scans[static_cast<std::size_t>(k)], {}, t += kPeriod);
    const double t1 = thread_cpu_us();
    benchmark::DoNotOptimize(out.data());
    tracks += static_cast<double>(out.size());
    legs += static_cast<double>(tracker.detections().size());
    clusters += static_cast<double>(tracker.clusters().size());
    cap_hits += tracker.phd_stats().cap_active ? 1.0 : 0.0;
    components += static_cast<double>(tracker.components().size());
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
    state.counters["cap_hit"] = cap_hits / static_cast<double>(us.size());
    state.counters["components"] = components / static_cast<double>(us.size());
  }
  state.counters["people"] = static_cast<double>(people);
}

// The real recording, read once (empty when the shared data is missing).
struct Recording {
  std::vector<LaserScan> scans;
  std::vector<Pose2> X_odom_base;  ///< odometry nearest in record time to each scan
  std::vector<TimeNs> t;           ///< from the first scan
  std::string error;
};

const Recording& recording() {
  static const Recording rec = [] {
    Recording r;
    const std::string dir = std::string(CARENAV_SHARED_DATA_DIR) + "/laser/general_tracking_moving_1/";
    std::ifstream odom(dir + "odom.csv");
    if (!odom) {
      r.error = dir + "odom.csv missing";
      return r;
    }
    hal::laser::RecordedScans rs;
    try {
      rs = hal::laser::load_recorded_scans(dir + "scans.csv");
    } catch (const std::exception& e) {
      r.error = e.what();
      return r;
    }
    std::vector<double> ot;
    std::vector<Pose2> op;
    for (std::string line; std::getline(odom, line);) {
      if (line.empty() || line[0] == '#' || line[0] == 't') continue;
      std::stringstream ss(line);
      double v[7];
      char comma;
      ss >> v[0];
      for (int i = 1; i < 7; ++i) ss >> comma >> v[i];
      if (!ss) continue;
      ot.push_back(v[0]);
      op.push_back({v[2], v[3], v[4]});
    }
    std::size_t j = 0;
    for (std::size_t i = 0; i < rs.size(); ++i) {
      LaserScan s;
      s.angle_min = static_cast<float>(rs.angle_min);
      s.angle_increment = static_cast<float>(rs.angle_increment);
      s.range_min = static_cast<float>(rs.range_min);
      s.range_max = static_cast<float>(rs.range_max);
      const auto ranges = rs.scan(i);
      s.ranges.assign(ranges.begin(), ranges.end());
      while (j + 1 < ot.size() && std::abs(ot[j + 1] - rs.t_s[i]) <= std::abs(ot[j] - rs.t_s[i])) ++j;
      r.scans.push_back(std::move(s));
      r.X_odom_base.push_back(op.empty() ? Pose2{} : op[j]);
      r.t.push_back(from_seconds(rs.t_s[i] - rs.t_s[0]));
    }
    return r;
  }();
  return rec;
}

void run_recording(benchmark::State& state, TrackerMode mode) {
  const Recording& rec = recording();
  if (!rec.error.empty() || rec.scans.empty()) {
    state.SkipWithError(("real recording unavailable: " + rec.error).c_str());
    return;
  }
  PeopleTrackerConfig cfg;
  cfg.mode = mode;
  cfg.beams = static_cast<int>(rec.scans[0].ranges.size());
  cfg.laser_x = 0.850326;  // frames.txt: base_link -> left_laser
  cfg.laser_y = 0.235214;
  cfg.laser_yaw = 0.734808;
  PeopleTracker tracker(cfg);
  std::vector<double> us;
  us.reserve(1 << 20);
  double tracks = 0.0, legs = 0.0, clusters = 0.0;
  std::size_t k = 0;
  TimeNs lap = 0;
  for (auto _ : state) {
    if (k == rec.scans.size()) {  // next lap: a fresh tracker state, later times
      state.PauseTiming();
      tracker.reset();
      lap += rec.t.back() + kPeriod;
      k = 0;
      state.ResumeTiming();
    }
    const double t0 = thread_cpu_us();
    const auto out = tracker.update(rec.scans[k], rec.X_odom_base[k], lap + rec.t[k]);
    const double t1 = thread_cpu_us();
    benchmark::DoNotOptimize(out.data());
    tracks += static_cast<double>(out.size());
    legs += static_cast<double>(tracker.detections().size());
    clusters += static_cast<double>(tracker.clusters().size());
    if (us.size() < us.capacity()) us.push_back(t1 - t0);
    ++k;
  }
  std::sort(us.begin(), us.end());
  if (!us.empty()) {
    state.counters["p50_us"] = us[us.size() / 2];
    state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
    state.counters["tracks"] = tracks / static_cast<double>(us.size());
    state.counters["legs"] = legs / static_cast<double>(us.size());
    state.counters["clusters"] = clusters / static_cast<double>(us.size());
  }
  state.counters["rejected"] = static_cast<double>(tracker.stats().rejected_beam_count +
                                                   tracker.stats().rejected_time_backwards +
                                                   tracker.stats().rejected_time_repeated);
}

void BM_PhdLegsClustersMap(benchmark::State& s) { run(s, TrackerMode::kPhdLegsClusters, true); }
void BM_PhdLegsClustersMapStanding(benchmark::State& s) { run(s, TrackerMode::kPhdLegsClusters, true, true); }
void BM_PhdLegsClustersOnlineGrid(benchmark::State& s) { run(s, TrackerMode::kPhdLegsClusters, false); }
void BM_PhdLegs(benchmark::State& s) { run(s, TrackerMode::kPhdLegs, false); }
void BM_NnKalman(benchmark::State& s) { run(s, TrackerMode::kNnKalman, false); }

void BM_RecordingPhdLegsClusters(benchmark::State& s) { run_recording(s, TrackerMode::kPhdLegsClusters); }
void BM_RecordingPhdLegs(benchmark::State& s) { run_recording(s, TrackerMode::kPhdLegs); }
void BM_RecordingNnKalman(benchmark::State& s) { run_recording(s, TrackerMode::kNnKalman); }

// The people sweep (issue 5: per-scan cost from 0 to 100 people), 1081 beams.
void sweep(benchmark::internal::Benchmark* b) {
  b->ArgsProduct({{1081}, {0, 5, 10, 20, 30, 50, 75, 100}})
      ->ArgNames({"beams", "people"})
      ->Unit(benchmark::kMicrosecond);
}
BENCHMARK(BM_PhdLegsClustersMap)->Apply(sweep)->Args({768, 30});
BENCHMARK(BM_PhdLegsClustersMapStanding)->Apply(sweep)->Args({768, 30});
BENCHMARK(BM_PhdLegsClustersOnlineGrid)->Apply(sweep)->Args({768, 30});
BENCHMARK(BM_PhdLegs)->Apply(sweep);
BENCHMARK(BM_NnKalman)->Apply(sweep);
BENCHMARK(BM_RecordingPhdLegsClusters)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RecordingPhdLegs)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RecordingNnKalman)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace carenav::estimation::people

BENCHMARK_MAIN();
