#pragma once
// The scenario suite (`carenav-eval scenarios`): every scenario × planner ×
// episode, run in parallel worker threads, aggregated into tables and plots.
// Results do not depend on the number of workers: each episode is a pure function
// of (suite seed, scenario, episode index, planner).
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "carenav/eval/episode.hpp"
#include "carenav/eval/metrics.hpp"
#include "carenav/eval/scenario.hpp"

namespace carenav::eval {

struct SuiteOptions {
  std::vector<std::filesystem::path> suite;  ///< scenario files or folders of *.yaml
  std::vector<std::string> planners{"gdwa", "gdwa-mo"};
  std::size_t episodes = 50;
  std::uint64_t seed = 1;
  unsigned jobs = 1;
  std::filesystem::path out = "out/eval";
  std::filesystem::path data_dir;
  std::string perception;        ///< "", "oracle" or "pipeline"
  bool quiet = false;
  std::size_t plot_episodes = 5; ///< trajectories drawn per scenario and planner
};

/// Rates and summaries of one group of episodes (a scenario × planner, or overall).
struct Aggregate {
  std::size_t n = 0;
  std::array<std::size_t, kOutcomeCount> counts{};  ///< by EpisodeOutcome
  std::array<Interval, kOutcomeCount> wilson{};     ///< 95 % score interval of each rate
  double ttg_median = 0.0, ttg_q1 = 0.0, ttg_q3 = 0.0;  ///< time to goal over successes (NaN if none)
  // Means over the episodes where the metric is defined (NaN if none):
  double path_length_m = 0.0, path_ratio = 0.0, min_person_distance_m = 0.0, share_within_045 = 0.0,
         share_within_12 = 0.0, jerk_mean = 0.0, jerk_max = 0.0, stalled_s = 0.0;
  /// Person collisions with the robot standing (contact_speed_mps < kStandingContactSpeed).
  std::size_t person_contacts_standing = 0;
  double rate(EpisodeOutcome o) const {
    return n == 0 ? 0.0 : static_cast<double>(counts[static_cast<std::size_t>(o)]) / static_cast<double>(n);
  }
};
Aggregate aggregate(const std::vector<const EpisodeMetrics*>& episodes);

struct ScenarioRun {
  Scenario scenario;
  std::string skipped;                     ///< why it did not run; empty if it ran
  std::filesystem::path map;               ///< episode 0's map (for the picture)
  std::vector<std::vector<EpisodeMetrics>> episodes;     ///< [planner][episode]
  std::vector<std::uint64_t> seeds;                      ///< [episode]
  std::vector<std::vector<EpisodeTrace>> traces;         ///< [planner][first plot_episodes]
  std::vector<Aggregate> aggregates;                     ///< [planner]
};

struct SuiteResult {
  SuiteOptions options;
  std::vector<ScenarioRun> scenarios;
  std::vector<Aggregate> overall;          ///< [planner], over every scenario that ran
  double wall_s = 0.0;                     ///< not part of summary.json
  std::size_t episodes_run = 0;
};

/// The scenario files of --suite, folders expanded to their *.yaml sorted by name.
/// ConfigError if a path does not exist or a folder holds none.
std::vector<std::filesystem::path> expand_suite(const std::vector<std::filesystem::path>& suite);

/// How the suite makes episode `episode` of a scenario with `planner`: the one place
/// `scenarios` and `explain` take the seed, data folder and perception from.
EpisodeSpec suite_episode_spec(const SuiteOptions& options, std::size_t episode, const PlannerSpec* planner);
/// Why the suite skips `s` (its `requires` data is missing), or empty if it can run.
std::string skip_reason(const Scenario& s, const std::filesystem::path& data_dir);

/// Loads and validates every scenario (episode 0 of each, with each planner,
/// including building the controller), then runs everything. Throws ConfigError
/// before running anything if a scenario or option is bad. `progress` receives
/// (done, total) from the calling thread about five times a second; may be empty.
SuiteResult run_suite(const SuiteOptions& options,
                      const std::function<void(std::size_t done, std::size_t total, double wall_s)>& progress);

/// summary.json: options, per-episode metrics and the aggregates. Deterministic:
/// no wall-clock time in it.
std::string summary_json(const SuiteResult& r);
/// summary.md: one table per scenario and an overall table.
std::string summary_markdown(const SuiteResult& r);
/// <out>/<scenario>_trajectories.png and <out>/outcomes.png. Returns false with `error`.
bool write_plots(const SuiteResult& r, const std::filesystem::path& out, std::string& error);

}  // namespace carenav::eval
