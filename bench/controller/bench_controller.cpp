// Full-stack simulation speed: the whole controller (simulated laser, drives and
// localisation → estimation → 10 Hz planner → drive) on the ward map with 20
// walking people, deterministic scheduler. Target: 60 simulated s in ≤ 0.3 s wall.
#include <benchmark/benchmark.h>

#include "carenav/rt/config_loader.hpp"
#include "carenav/rt/controller.hpp"

namespace {

carenav::rt::ControllerConfig crowd_config(int people) {
  auto cfg = carenav::rt::load_controller_config(std::string(CARENAV_SOURCE_DIR) + "/config/sim.yaml");
  cfg.duration_s = 60.0;
  cfg.stop_on_collision = false;  // measure a full minute whatever happens
  cfg.patrol = true;              // keep driving for the whole minute: ward → day room → back
  cfg.goals.push_back({cfg.start.x + 0.5, cfg.start.y});
  // Clone the configured walkers (with shifted timing) until `people` walk.
  const auto base = cfg.world.walkers;
  for (std::size_t i = 0; static_cast<int>(cfg.world.walkers.size()) < people; ++i) {
    auto w = base[i % base.size()];
    w.start_delay_s += 1.5 * static_cast<double>(i + 1);
    w.speed *= 0.8 + 0.05 * static_cast<double>(i % 8);
    cfg.world.walkers.push_back(w);
  }
  cfg.world.walkers.resize(static_cast<std::size_t>(people));
  cfg.world.max_people = std::max(cfg.world.max_people, people);
  return cfg;
}

void BM_Simulate60s(benchmark::State& state) {
  const int people = static_cast<int>(state.range(0));
  const auto cfg = crowd_config(people);
  double sim_s = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    auto c = std::make_unique<carenav::rt::Controller>(cfg);  // start-up is not part of the figure
    state.ResumeTiming();
    const auto r = c->run({});
    sim_s = r.sim_time_s;
    benchmark::DoNotOptimize(r.command_hash);
    state.PauseTiming();
    c.reset();
    state.ResumeTiming();
  }
  state.counters["sim_s"] = sim_s;
  state.counters["realtime_factor"] =
      benchmark::Counter(sim_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Simulate60s)->Arg(0)->Arg(6)->Arg(20)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
