// Planning benchmarks: (a) one planner cycle (15×21 DWA over 30 steps + NF lookups +
// global update) on a 40 m × 20 m corridor map with an 8 m × 8 m local costmap holding
// walls and people, with per-cycle median and p99; the same in a closed 60 s loop; (b) NF
// wavefront on a 1000 × 1000 map with obstacles; A* and each critic on their own.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <span>
#include <string>
#include <vector>

#include "carenav/core/random.hpp"
#include "carenav/planning/astar.hpp"
#include "carenav/planning/critics/clearance_critic.hpp"
#include "carenav/planning/critics/collision_probability_critic.hpp"
#include "carenav/planning/critics/heading_critic.hpp"
#include "carenav/planning/critics/moving_obstacle_critic.hpp"
#include "carenav/planning/critics/nf_progress_critic.hpp"
#include "carenav/planning/critics/oscillation_critic.hpp"
#include "carenav/planning/critics/speed_critic.hpp"
#include "carenav/planning/dwa.hpp"
#include "planning_test_worlds.hpp"

namespace carenav::planning {
namespace {

using Clock = std::chrono::steady_clock;

/// 40 m × 20 m hall with only its outer walls.
OccupancyGrid hall_map() {
  auto map = test::empty_map(800, 400, 0.05);
  test::fill_rect(map, -1, -1, 0.1, 100);
  test::fill_rect(map, 39.9, -1, 100, 100);
  test::fill_rect(map, -1, -1, 100, 0.1);
  test::fill_rect(map, -1, 19.9, 100, 100);
  return map;
}

/// The hall as a ward: a 3 m corridor along y = 10 with rooms on both sides, doors every 5 m.
OccupancyGrid ward_map() {
  auto map = hall_map();
  test::fill_rect(map, 0, 8.4, 40, 8.5);
  test::fill_rect(map, 0, 11.5, 40, 11.6);
  for (double x = 2.5; x < 40.0; x += 5.0) {
    test::fill_rect(map, x, 8.3, x + 1.0, 8.6, kCellFree);   // doors
    test::fill_rect(map, x, 11.4, x + 1.0, 11.7, kCellFree);
    test::fill_rect(map, x + 2.45, 0, x + 2.55, 8.5);         // room partitions
    test::fill_rect(map, x + 2.45, 11.5, x + 2.55, 20);
  }
  return map;
}

/// Local costmap around p: the corridor walls as sensed, plus people (world positions).
estimation::LocalCostmap ward_costmap(const Eigen::Vector2d& p, std::span<const Eigen::Vector2d> people) {
  auto cm = test::make_costmap(p, 8.0);
  test::add_lethal_rect(cm, -100, 8.4, 100, 8.5);
  test::add_lethal_rect(cm, -100, 11.5, 100, 11.6);
  for (const auto& q : people) test::add_lethal_disc(cm, q, 0.2);
  test::finalise(cm, 0.3);
  return cm;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

void report(benchmark::State& state, const std::vector<double>& us) {
  state.counters["median_us"] = percentile(us, 0.5);
  state.counters["p99_us"] = percentile(us, 0.99);
  state.counters["max_us"] = percentile(us, 1.0);
}

void BM_PlannerCycle(benchmark::State& state) {
  const auto map = ward_map();
  Planner planner(map, PlannerConfig{});
  if (!planner.set_goal({37.0, 10.0})) state.SkipWithError("goal refused");
  estimation::WorldSnapshot w;
  w.pose_valid = true;
  const Eigen::Vector2d base(10.0, 10.0);
  const std::vector<Eigen::Vector2d> people{{12.0, 9.5}, {13.5, 10.8}, {15.0, 9.8}};
  w.costmap = ward_costmap(base, people);
  w.velocity = {0.5, 0.1};
  std::vector<double> us;
  us.reserve(1 << 20);
  int i = 0, valid = 0;
  for (auto _ : state) {
    // Ten poses within the window so that the path and the lookups vary.
    w.X_map_base = {base.x() + 0.05 * (i % 10), base.y() - 0.2 + 0.04 * (i % 10), 0.02 * (i % 5)};
    const auto t0 = Clock::now();
    const PlanResult r = planner.plan(w, static_cast<TimeNs>(i) * 100 * kNsPerMillisecond);
    const auto t1 = Clock::now();
    benchmark::DoNotOptimize(r);
    valid = r.valid_trajectories;
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    ++i;
  }
  report(state, us);
  state.counters["valid_trajectories"] = valid;
  state.counters["trajectories"] = planner.trajectories().count;
}
BENCHMARK(BM_PlannerCycle)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

double thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

/// The whole cycle with people, for the people-aware variants side by side: arg 0
/// the variant (0 gdwa, 1 gdwa-mo, 2 pa, 3 pa step policy without unexplored times, 4–7 below),
/// arg 1 the people, scattered 1.2–8 m around the robot, walking at up to 1.5 m/s
/// (K = 20 β samples, 15 × 21 commands, 30 steps), arg 2 the scene. Thread CPU time
/// per cycle: median and p99.
/// Scene 0: the ward corridor, people also in the
/// costmap as the laser sees them, so the footprint check removes the trajectories
/// that run into someone before the people critics score the rest. Scene 1: an open
/// hall, people not in the costmap: every one of the 315 trajectories is scored
/// against every person (the critics' worst case).
void BM_PlannerCyclePeople(benchmark::State& state) {
  // 3: pa under the step policy without unexplored times; 4: pa without the early
  // exit (every candidate in full, the reference the early exit must match).
  // 5: pa with constant rollouts (the classic DWA's; pa's default is ramped).
  // 6: pa without the score bound (the early exit at reject_above only).
  // 7: pa with its defaults before 2026-12-25 (step policy, weight 2, braking rule, no history, q 0.12).
  // 8: pa without the β posterior (history_s 0, q 0.12: the defaults until the evening of 2026-12-25).
  // 9: pa without the β posterior at the current q (the history's own effect).
  // 10: pa whose safety rule keeps the latest expected contact (fallback_rule).
  static const char* kVariants[] = {"gdwa", "gdwa-mo", "pa", "pa", "pa", "pa", "pa", "pa", "pa", "pa", "pa"};
  const bool open = state.range(2) == 1;
  const auto map = open ? hall_map() : ward_map();
  PlannerConfig cfg;
  cfg.variant = kVariants[state.range(0)];
  if (state.range(0) == 3) {
    cfg.collision_probability.policy = "step";
    cfg.collision_probability.unexplored = false;
  }
  cfg.collision_probability.early_exit = state.range(0) != 4;
  if (state.range(0) == 5) cfg.dwa.rollout = "constant";
  cfg.collision_probability.score_bound = state.range(0) != 6;
  if (state.range(0) == 7) {
    cfg.collision_probability.policy = "step";
    cfg.collision_probability.weight = 2.0;
    cfg.collision_probability.fallback_margin = 0.1;
    cfg.collision_probability.people.history_s = 0.0;
    cfg.collision_probability.people.q = cfg.collision_probability.people.q_standing = 0.12;
  }
  if (state.range(0) == 8) {
    cfg.collision_probability.people.history_s = 0.0;
    cfg.collision_probability.people.q = cfg.collision_probability.people.q_standing = 0.12;
  }
  if (state.range(0) == 9) cfg.collision_probability.people.history_s = 0.0;
  if (state.range(0) == 10) cfg.collision_probability.fallback_rule = "latest_contact";
  Planner planner(map, cfg);
  if (!planner.set_goal({37.0, 10.0})) state.SkipWithError("goal refused");
  const Eigen::Vector2d base(10.0, 10.0);
  Rng rng(7);
  estimation::WorldSnapshot w;
  w.pose_valid = true;
  w.pose_cov = PoseCovariance::Zero();
  w.pose_cov.diagonal() << 0.03 * 0.03, 0.03 * 0.03, 0.02 * 0.02;
  std::vector<Eigen::Vector2d> marks;
  for (int j = 0; j < state.range(1); ++j) {
    // From 1.2 m: nobody within reach of the footprint at the start.
    const double r = rng.uniform(1.2, 8.0), a = rng.uniform(-3.14159, 3.14159);
    const double s = rng.uniform(0.0, 1.5), h = rng.uniform(-3.14159, 3.14159);
    PersonEstimate p;
    p.id = static_cast<std::uint32_t>(j + 1);
    p.p_map = base + Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
    p.v_map = {s * std::cos(h), s * std::sin(h)};
    p.cov = Eigen::Matrix4d::Identity() * 0.01;
    p.radius = 0.25;
    w.people.push_back(p);
    marks.push_back(p.p_map);
  }
  if (open) {
    w.costmap = test::make_costmap(base, 8.0);
    test::finalise(w.costmap, 0.3);
  } else {
    w.costmap = ward_costmap(base, marks);
  }
  w.velocity = {0.5, 0.1};
  std::vector<double> us;
  us.reserve(1 << 16);
  int i = 0;
  double valid = 0.0;
  for (auto _ : state) {
    w.X_map_base = {base.x() + 0.05 * (i % 10), base.y() - 0.2 + 0.04 * (i % 10), 0.02 * (i % 5)};
    const TimeNs now = static_cast<TimeNs>(i) * 100 * kNsPerMillisecond;
    w.stamp = w.laser_stamp = w.people_stamp = now;
    const double t0 = thread_cpu_us();
    const PlanResult r = planner.plan(w, now);
    us.push_back(thread_cpu_us() - t0);
    benchmark::DoNotOptimize(r);
    valid += r.valid_trajectories + r.rejected_by_critics;
    ++i;
  }
  report(state, us);
  // From the 11th cycle on, every person has a second of history (history_s):
  // the first ones predict everybody with the prior.
  if (us.size() > 10) state.counters["p99_from_1s_us"] = percentile({us.begin() + 10, us.end()}, 0.99);
  // Trajectories free of obstacles (the ones the people critics scored), per cycle.
  state.counters["scored"] = i > 0 ? valid / i : 0.0;
  if (const auto* c = static_cast<const CollisionProbabilityCritic*>(planner.critics().find(CollisionProbabilityCritic::kName));
      c != nullptr && i > 0) {
    // Cycles of the safety rule, and trajectories whose evaluation stopped early.
    state.counters["fallback"] = static_cast<double>(c->stats().fallbacks) / i;
    state.counters["cut"] = static_cast<double>(c->stats().cut) / i;
    state.counters["resumed"] = static_cast<double>(c->stats().resumed) / i;
    // Cycles where every candidate was within the margin: only the slowest in full.
    state.counters["slowest_only"] = static_cast<double>(c->stats().slowest_only) / i;
    // Cycles with a finite score bound (a probe within reject_above).
    state.counters["bounded"] = static_cast<double>(c->stats().bounded_cycles) / i;
    // People predicted with their β posterior, per cycle (history_s).
    state.counters["conditioned"] = static_cast<double>(c->stats().conditioned) / i;
  }
  static const char* kLabels[] = {"",  "", "", " step/no-unexplored", " full evaluation", " constant rollouts",
                                  " no score bound", " previous defaults", " no history, q 0.12", " no history", " latest contact"};
  state.SetLabel(std::string(cfg.variant) + kLabels[state.range(0)] + (open ? " open hall" : " corridor"));
}
BENCHMARK(BM_PlannerCyclePeople)
    ->ArgsProduct({{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, {0, 10, 30, 60, 100}, {0, 1}})
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(0.5);

// 600 cycles = 60 s of driving down the ward corridor, costmap re-windowed on the robot
// every cycle (built outside the timed region).
void BM_PlannerClosedLoop60s(benchmark::State& state) {
  const auto map = ward_map();
  // People standing in the corridor, to be passed on the way (fixed in the world).
  const std::vector<Eigen::Vector2d> people{{8.0, 9.4}, {14.0, 10.7}, {20.0, 9.9}, {27.0, 10.5}};
  std::vector<double> cycle_us;
  std::uint64_t replans = 0;
  for (auto _ : state) {
    state.PauseTiming();
    Planner planner(map, PlannerConfig{});
    (void)planner.set_goal({37.0, 10.0});
    estimation::WorldSnapshot w;
    w.pose_valid = true;
    w.X_map_base = {2.0, 10.0, 0.0};
    double total_us = 0.0;
    state.ResumeTiming();
    for (int k = 0; k < 600; ++k) {
      state.PauseTiming();
      w.costmap = ward_costmap(w.X_map_base.translation(), people);
      state.ResumeTiming();
      const auto t0 = Clock::now();
      const PlanResult r = planner.plan(w, static_cast<TimeNs>(k) * 100 * kNsPerMillisecond);
      total_us += std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
      w.X_map_base = integrate_twist(w.X_map_base, r.cmd, 0.1);
      w.velocity = r.cmd;
    }
    cycle_us.push_back(total_us / 600.0);
    state.counters["final_x_m"] = w.X_map_base.x;
    replans = planner.global().replans();
  }
  state.counters["mean_cycle_us"] = percentile(cycle_us, 0.5);
  state.counters["replans"] = static_cast<double>(replans);
}
BENCHMARK(BM_PlannerClosedLoop60s)->Unit(benchmark::kMillisecond)->Iterations(3);

/// 1000 × 1000 cells (50 m × 50 m) with 400 random boxes.
OccupancyGrid cluttered_1000() {
  auto map = test::empty_map(1000, 1000, 0.05);
  Rng rng(1);
  for (int i = 0; i < 400; ++i) {
    const double x = rng.uniform(0.0, 50.0), y = rng.uniform(0.0, 50.0);
    test::fill_rect(map, x, y, x + rng.uniform(0.2, 2.0), y + rng.uniform(0.2, 2.0));
  }
  test::fill_rect(map, 24.0, 24.0, 26.0, 26.0, kCellFree);
  test::fill_rect(map, 1.0, 1.0, 2.0, 2.0, kCellFree);
  return map;
}

void BM_NavigationFunctionCompute1000(benchmark::State& state) {
  const auto map = cluttered_1000();
  NavigationFunction nf(map, NavigationFunctionConfig{});
  std::vector<double> ms;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const bool ok = nf.compute({25.0, 25.0});
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    if (!ok) state.SkipWithError("goal refused");
  }
  state.counters["median_ms"] = percentile(ms, 0.5);
  state.counters["max_ms"] = percentile(ms, 1.0);
  state.counters["reached_cells"] = static_cast<double>(nf.reached_cells());
}
BENCHMARK(BM_NavigationFunctionCompute1000)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The replan the global planner does on the ward map: wavefront with a costmap overlay.
void BM_NavigationFunctionReplanWard(benchmark::State& state) {
  const auto map = ward_map();
  NavigationFunction nf(map, NavigationFunctionConfig{});
  const std::vector<Eigen::Vector2d> people{{12.0, 9.5}, {13.5, 10.8}, {15.0, 9.8}};
  const auto cm = ward_costmap({10.0, 10.0}, people);
  for (auto _ : state) {
    const bool ok = nf.compute({37.0, 10.0}, cm);
    benchmark::DoNotOptimize(ok);
  }
  state.counters["reached_cells"] = static_cast<double>(nf.reached_cells());
}
BENCHMARK(BM_NavigationFunctionReplanWard)->Unit(benchmark::kMillisecond);

void BM_NavigationFunctionConstruct1000(benchmark::State& state) {
  const auto map = cluttered_1000();
  for (auto _ : state) {
    NavigationFunction nf(map, NavigationFunctionConfig{});
    benchmark::DoNotOptimize(nf);
  }
}
BENCHMARK(BM_NavigationFunctionConstruct1000)->Unit(benchmark::kMillisecond);

void BM_AStar1000(benchmark::State& state) {
  const auto map = cluttered_1000();
  NavigationFunction nf(map, NavigationFunctionConfig{});
  AStar astar(nf);
  std::vector<Eigen::Vector2d> path(100000);
  std::size_t n = 0;
  for (auto _ : state) {
    n = astar.plan({1.5, 1.5}, {25.0, 25.0}, path);
    benchmark::DoNotOptimize(n);
  }
  state.counters["points"] = static_cast<double>(n);
  state.counters["expanded"] = static_cast<double>(astar.last_expanded());
}
BENCHMARK(BM_AStar1000)->Unit(benchmark::kMillisecond);

void BM_ExtractPath(benchmark::State& state) {
  const auto map = ward_map();
  NavigationFunction nf(map, NavigationFunctionConfig{});
  (void)nf.compute({37.0, 10.0});
  std::vector<Eigen::Vector2d> path(20000);
  std::size_t n = 0;
  for (auto _ : state) {
    n = nf.extract_path({2.0, 10.0}, path);
    benchmark::DoNotOptimize(n);
  }
  state.counters["points"] = static_cast<double>(n);
}
BENCHMARK(BM_ExtractPath)->Unit(benchmark::kMicrosecond);

// Each critic on a planner-sized batch (315 trajectories × 30 steps).
template <class MakeCritic>
void critic_bench(benchmark::State& state, MakeCritic make) {
  const auto map = ward_map();
  NavigationFunction nf(map, NavigationFunctionConfig{});
  (void)nf.compute({37.0, 10.0});
  TrajectoryBatch b(315, 30, 0.1);
  for (int i = 0; i < 315; ++i) b.set_arc(i, {10.0, 10.0, 0.0}, 0.05 * (i / 21), -0.5 + 0.05 * (i % 21));
  for (int i = 0; i < 315; ++i) b.min_clearance[static_cast<std::size_t>(i)] = 0.01 * i;
  CriticContext ctx;
  ctx.nf = &nf;
  ctx.nf_start = nf.value_at({10.0, 10.0});
  ctx.recent_w_sign = 1;
  const auto critic = make();
  std::vector<double> cost(315);
  for (auto _ : state) {
    critic->score(b, ctx, cost);
    benchmark::DoNotOptimize(cost.data());
  }
}
void BM_CriticNfProgress(benchmark::State& s) {
  critic_bench(s, [] { return std::make_unique<NfProgressCritic>(1.0, 2.4, 4.0); });
}
void BM_CriticSpeed(benchmark::State& s) { critic_bench(s, [] { return std::make_unique<SpeedCritic>(0.3, 0.8); }); }
void BM_CriticHeading(benchmark::State& s) { critic_bench(s, [] { return std::make_unique<HeadingCritic>(0.2); }); }
void BM_CriticClearance(benchmark::State& s) {
  critic_bench(s, [] { return std::make_unique<ClearanceCritic>(0.3, 1.0); });
}
void BM_CriticOscillation(benchmark::State& s) {
  critic_bench(s, [] { return std::make_unique<OscillationCritic>(0.5, 0.02, 0.05); });
}
BENCHMARK(BM_CriticNfProgress);
BENCHMARK(BM_CriticSpeed);
BENCHMARK(BM_CriticHeading);
BENCHMARK(BM_CriticClearance);
BENCHMARK(BM_CriticOscillation);

/// n people scattered within 5 m of (10, 10), walking at up to 1.4 m/s in any direction.
std::vector<PersonEstimate> random_people(int n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<PersonEstimate> people(static_cast<std::size_t>(n));
  for (auto& p : people) {
    p.p_map = {10.0 + rng.uniform(-5.0, 5.0), 10.0 + rng.uniform(-5.0, 5.0)};
    const double a = rng.uniform(-3.14159, 3.14159), v = rng.uniform(0.0, 1.4);
    p.v_map = {v * std::cos(a), v * std::sin(a)};
    p.cov = Eigen::Matrix4d::Identity() * 0.01;
    p.radius = 0.25;
  }
  return people;
}

// GDWA+MO's constraint on the planner's batch (15 × 21 commands × 30 steps) with
// state.range(0) people; the validity flags are reset each iteration (315 bytes).
void BM_CriticMovingObstacles(benchmark::State& state) {
  TrajectoryBatch b(315, 30, 0.1);
  for (int i = 0; i < 315; ++i) b.set_arc(i, {10.0, 10.0, 0.0}, 0.8 * (i / 21) / 14.0, -1.2 + 0.12 * (i % 21));
  estimation::WorldSnapshot w;
  w.people = random_people(static_cast<int>(state.range(0)), 11);
  CriticContext ctx;
  ctx.world = &w;
  ctx.X_map_base = {10.0, 10.0, 0.0};
  MovingObstacleCritic critic(MovingObstaclesConfig{}, 0.4, 315, 30);
  const std::vector<std::uint8_t> all_valid(315, 1);
  int rejected = 0;
  for (auto _ : state) {
    std::copy(all_valid.begin(), all_valid.end(), b.valid.begin());
    rejected = critic.reject(b, ctx, b.valid);
    benchmark::DoNotOptimize(b.valid.data());
  }
  state.counters["rejected"] = rejected;
  state.counters["people_checked"] =
      static_cast<double>(critic.stats().people_checked) / static_cast<double>(critic.stats().calls);
}
BENCHMARK(BM_CriticMovingObstacles)->Arg(0)->Arg(10)->Arg(30)->Arg(100)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace carenav::planning

BENCHMARK_MAIN();
