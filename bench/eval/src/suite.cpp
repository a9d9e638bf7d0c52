#include "carenav/eval/suite.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <set>
#include <thread>

#include "carenav/core/validation.hpp"
#include "carenav/rt/controller.hpp"

namespace carenav::eval {
namespace fs = std::filesystem;

namespace {

double mean_of(const std::vector<const EpisodeMetrics*>& eps, double EpisodeMetrics::*field) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const auto* e : eps) {
    const double v = e->*field;
    if (std::isfinite(v)) {
      sum += v;
      ++n;
    }
  }
  return n == 0 ? std::numeric_limits<double>::quiet_NaN() : sum / static_cast<double>(n);
}

}  // namespace

Aggregate aggregate(const std::vector<const EpisodeMetrics*>& eps) {
  Aggregate a;
  a.n = eps.size();
  std::vector<double> ttg;
  for (const auto* e : eps) {
    ++a.counts[static_cast<std::size_t>(e->outcome)];
    if (e->outcome == EpisodeOutcome::CollisionPerson && e->contact_speed_mps < kStandingContactSpeed) {
      ++a.person_contacts_standing;
    }
    if (e->outcome == EpisodeOutcome::Success && std::isfinite(e->time_to_goal_s)) ttg.push_back(e->time_to_goal_s);
  }
  for (std::size_t i = 0; i < a.counts.size(); ++i) a.wilson[i] = wilson_interval(a.counts[i], a.n);
  a.ttg_median = quantile(ttg, 0.5);
  a.ttg_q1 = quantile(ttg, 0.25);
  a.ttg_q3 = quantile(ttg, 0.75);
  a.path_length_m = mean_of(eps, &EpisodeMetrics::path_length_m);
  a.path_ratio = mean_of(eps, &EpisodeMetrics::path_ratio);
  a.min_person_distance_m = mean_of(eps, &EpisodeMetrics::min_person_distance_m);
  a.share_within_045 = mean_of(eps, &EpisodeMetrics::share_within_045);
  a.share_within_12 = mean_of(eps, &EpisodeMetrics::share_within_12);
  a.jerk_mean = mean_of(eps, &EpisodeMetrics::jerk_mean);
  a.jerk_max = mean_of(eps, &EpisodeMetrics::jerk_max);
  a.stalled_s = mean_of(eps, &EpisodeMetrics::stalled_s);
  return a;
}

std::vector<fs::path> expand_suite(const std::vector<fs::path>& suite) {
  std::vector<fs::path> files;
  for (const auto& p : suite) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      std::vector<fs::path> here;
      for (const auto& e : fs::directory_iterator(p)) {
        if (e.is_regular_file() && e.path().extension() == ".yaml") here.push_back(e.path());
      }
      if (here.empty()) throw ConfigError("--suite " + p.string() + ": the folder holds no *.yaml scenario file");
      std::sort(here.begin(), here.end());
      files.insert(files.end(), here.begin(), here.end());
    } else if (fs::is_regular_file(p, ec)) {
      files.push_back(p);
    } else {
      throw ConfigError("--suite " + p.string() + ": no such file or folder");
    }
  }
  return files;
}

EpisodeSpec suite_episode_spec(const SuiteOptions& options, std::size_t episode, const PlannerSpec* planner) {
  return EpisodeSpec{options.seed, episode, options.data_dir, planner, options.perception};
}

std::string skip_reason(const Scenario& s, const fs::path& data_dir) {
  const auto missing = missing_requirements(s, data_dir);
  if (missing.empty()) return {};
  return "missing data file " + missing.front().string() + " (set --data DIR or CARENAV_DATA_DIR)";
}

SuiteResult run_suite(const SuiteOptions& options,
                      const std::function<void(std::size_t, std::size_t, double)>& progress) {
  SuiteResult result;
  result.options = options;
  if (options.episodes == 0) throw ConfigError("--episodes 0: must be at least 1");
  std::vector<PlannerSpec> specs;  // "name[:key=value]..." (parse_planner)
  for (const auto& name : options.planners) specs.push_back(parse_planner(name));
  std::vector<const PlannerSpec*> planners;
  for (const auto& s : specs) planners.push_back(&s);
  if (planners.empty()) throw ConfigError("--planners: needs at least one planner");

  // Load and validate everything before the first episode runs.
  std::set<std::string> names;
  for (const auto& file : expand_suite(options.suite)) {
    ScenarioRun run;
    run.scenario = load_scenario(file);
    if (!names.insert(run.scenario.name).second) {
      throw ConfigError(file.string() + ": scenario.name = " + run.scenario.name + ": must be unique in the suite");
    }
    run.skipped = skip_reason(run.scenario, options.data_dir);
    result.scenarios.push_back(std::move(run));
  }
  if (result.scenarios.empty()) throw ConfigError("--suite: no scenario files");

  // Episode 0 must be valid with every planner (checked here, before anything
  // runs); a later draw that is invalid is reported as that episode's error. The
  // workers draw each episode's configuration from their own fresh load of the
  // scenario: yaml-cpp trees that share nodes are not thread-safe, and a tree
  // shared by thousands of drawn episodes keeps their nodes alive and slows every
  // later draw (the memory of nodes assigned from another tree is merged).
  struct Job {
    std::size_t scenario = 0, planner = 0, episode = 0;
  };
  std::vector<Job> jobs;
  std::vector<std::unique_ptr<ShortestPath>> paths(result.scenarios.size());
  for (std::size_t s = 0; s < result.scenarios.size(); ++s) {
    ScenarioRun& run = result.scenarios[s];
    if (!run.skipped.empty()) continue;
    run.episodes.assign(planners.size(), std::vector<EpisodeMetrics>(options.episodes));
    run.traces.assign(planners.size(), std::vector<EpisodeTrace>(std::min(options.plot_episodes, options.episodes)));
    for (std::size_t e = 0; e < options.episodes; ++e) {
      run.seeds.push_back(episode_seed(options.seed, run.scenario.name, e));
      for (std::size_t p = 0; p < planners.size(); ++p) {
        if (e == 0) {
          const EpisodeSpec spec = suite_episode_spec(options, e, planners[p]);
          const rt::ControllerConfig cfg = instantiate(run.scenario, spec);  // throws: a bad scenario stops the suite
          if (p == 0) {
            run.map = cfg.map;
            try {
              const rt::Controller check(cfg);  // start/goal in free space, goal reachable, map readable
              paths[s] = std::make_unique<ShortestPath>(check.map(), shortest_path_radius(cfg));
            } catch (const ConfigError& ex) {
              throw ConfigError(run.scenario.file.string() + " (episode 0): " + ex.what());
            }
          }
        }
        jobs.push_back({s, p, e});
      }
    }
  }

  const auto t0 = std::chrono::steady_clock::now();
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  auto worker = [&] {
    for (std::size_t i = next.fetch_add(1); i < jobs.size(); i = next.fetch_add(1)) {
      const Job& job = jobs[i];
      ScenarioRun& run = result.scenarios[job.scenario];
      EpisodeMetrics& m = run.episodes[job.planner][job.episode];
      rt::ControllerConfig cfg;
      std::string error;
      try {
        const Scenario own = load_scenario(run.scenario.file);
        cfg = instantiate(own, suite_episode_spec(options, job.episode, planners[job.planner]));
      } catch (const ConfigError& ex) {
        error = ex.what();
      }
      if (!error.empty()) {
        m.outcome = EpisodeOutcome::Error;
        m.detail = error;
        m.time_to_goal_s = m.path_ratio = m.min_person_distance_m = std::numeric_limits<double>::quiet_NaN();
      } else {
        // The scenario's shortest paths, when map and footprint match episode 0's.
        const ShortestPath* sp = paths[job.scenario].get();
        if (sp != nullptr && !(cfg.map == run.map && shortest_path_radius(cfg) == sp->radius())) sp = nullptr;
        auto& traces = run.traces[job.planner];
        m = run_episode(cfg, job.episode < traces.size() ? &traces[job.episode] : nullptr, sp);
      }
      // Each slot is written by exactly one worker; the joins publish them.
      done.fetch_add(1, std::memory_order_release);
    }
  };
  const unsigned n_threads = std::max(1u, std::min<unsigned>(options.jobs, static_cast<unsigned>(jobs.size())));
  // Workers on their own threads; this one reports progress.
  std::vector<std::thread> threads;
  for (unsigned k = 0; k < n_threads; ++k) threads.emplace_back(worker);
  while (done.load(std::memory_order_acquire) < jobs.size()) {
    if (progress) progress(done.load(std::memory_order_acquire), jobs.size(), wall());
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  for (auto& t : threads) t.join();
  result.wall_s = wall();
  result.episodes_run = jobs.size();
  if (progress) progress(jobs.size(), jobs.size(), result.wall_s);

  result.overall.resize(planners.size());
  for (std::size_t p = 0; p < planners.size(); ++p) {
    std::vector<const EpisodeMetrics*> all;
    for (auto& run : result.scenarios) {
      if (!run.skipped.empty()) continue;
      std::vector<const EpisodeMetrics*> here;
      for (const auto& m : run.episodes[p]) here.push_back(&m);
      run.aggregates.push_back(aggregate(here));
      all.insert(all.end(), here.begin(), here.end());
    }
    result.overall[p] = aggregate(all);
  }
  return result;
}

}  // namespace carenav::eval
