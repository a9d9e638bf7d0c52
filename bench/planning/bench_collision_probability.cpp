// Cost of the probabilistic planner's people term (DESIGN §4.3–4.4): prediction
// of every person at every step, then the collision probability of every
// trajectory, 15 × 21 commands × 30 steps, K = 20 β samples, as people grow.
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "carenav/planning/collision/gaussian_disc.hpp"
#include "carenav/planning/collision/people_collision.hpp"

namespace carenav::planning {
namespace {

TrajectoryBatch fan() {
  TrajectoryBatch b(15 * 21, 30, 0.1);
  int i = 0;
  for (int a = 0; a < 15; ++a) {
    for (int c = 0; c < 21; ++c) b.set_arc(i++, {0.0, 0.0, 0.0}, 0.8 * a / 14.0, -1.2 + 2.4 * c / 20.0);
  }
  return b;
}

/// People scattered 0.5–8 m around the robot, walking at up to 1.5 m/s, as a
/// crowd in a hall: the people "in view" of the benchmark's specification.
std::vector<PersonEstimate> crowd(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> r(0.5, 8.0), a(-3.14159, 3.14159), s(0.0, 1.5);
  std::vector<PersonEstimate> people;
  for (int j = 0; j < n; ++j) {
    PersonEstimate p;
    const double rr = r(rng), aa = a(rng), ss = s(rng), hh = a(rng);
    p.p_map = {rr * std::cos(aa), rr * std::sin(aa)};
    p.v_map = {ss * std::cos(hh), ss * std::sin(hh)};
    p.cov = Eigen::Matrix4d::Identity() * 0.01;
    p.radius = 0.25;
    people.push_back(p);
  }
  return people;
}

void BM_PeopleCollisionCycle(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  PeopleCollisionConfig cfg;
  cfg.negligible_probability = static_cast<double>(state.range(1)) * 1e-6;
  cfg.mixture = state.range(2) != 0;  // the K = 20 components kept as a mixture
  PeopleCollisionModel m(cfg, 30, 0.1, 128);
  const TrajectoryBatch b = fan();
  const auto people = crowd(n, 7);
  std::vector<double> step(static_cast<std::size_t>(b.count * b.steps)), beyond(static_cast<std::size_t>(b.count));
  PoseCovariance P0 = PoseCovariance::Zero();
  P0.diagonal() << 0.03 * 0.03, 0.03 * 0.03, 0.02 * 0.02;
  for (auto _ : state) {
    m.predict(people, 0.1);
    m.evaluate(b, {0.0, 0.0, 0.0}, P0, 0.4, true, step, beyond);
    benchmark::DoNotOptimize(step.data());
  }
  state.counters["integrals"] = static_cast<double>(m.last_integrals());
  state.counters["quadratures"] = static_cast<double>(m.last_quadratures());
  state.counters["table"] = static_cast<double>(m.last_table_lookups());
}
BENCHMARK(BM_PeopleCollisionCycle)
    ->ArgsProduct({{0, 10, 30, 60, 100}, {1}, {0}})
    ->Args({30, 10, 0})
    ->Args({30, 100, 0})
    ->Args({30, 1, 1})
    ->Unit(benchmark::kMillisecond);

void BM_GaussianDisc(benchmark::State& state) {
  const double sigma = static_cast<double>(state.range(0)) / 100.0;
  Eigen::Matrix2d S;
  S << sigma * sigma, 0.3 * sigma * sigma, 0.3 * sigma * sigma, 0.5 * sigma * sigma;
  double x = 0.3;
  for (auto _ : state) {
    benchmark::DoNotOptimize(gaussian_disc_probability({x, 0.2}, S, 0.6));
    x = x > 0.8 ? 0.3 : x + 1e-4;
  }
}
BENCHMARK(BM_GaussianDisc)->Arg(5)->Arg(20)->Arg(50);

}  // namespace
}  // namespace carenav::planning
BENCHMARK_MAIN();
