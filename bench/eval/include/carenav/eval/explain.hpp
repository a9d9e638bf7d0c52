#pragma once
// `carenav-eval explain` (issue 6): re-runs one episode of the scenario suite
// exactly as `carenav-eval scenarios` runs it (suite_episode_spec, instantiate,
// run_episode), with the controller's MCAP log on, and writes what is needed to see
// why it failed: episode.mcap, config.yaml (reproduces the run with `carenav
// --config`), frames/frame_NNNN.png and explain.md. Deterministic: the same
// options give byte-identical explain.md and frames.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "carenav/eval/episode.hpp"
#include "carenav/eval/suite.hpp"

namespace carenav::eval {

struct ExplainOptions {
  std::filesystem::path scenario;  ///< one scenario file
  std::string planner;             ///< a planner spec, as --planners takes it ("pa:policy=step")
  std::size_t episode = 0;         ///< --episode N
  bool first_failure = false;      ///< search episodes 0..episodes-1 for the first that did not succeed
  std::size_t episodes = 50;       ///< the suite's size: --episode's range, or how many to search
  std::uint64_t seed = 1;          ///< suite seed
  std::string perception;          ///< "", "oracle" or "pipeline" (as `scenarios`)
  std::filesystem::path out = "out/explain";
  std::filesystem::path data_dir;
  std::string command_line;        ///< how it was called, for explain.md
  // Frames (sim time):
  double frame_period_s = 0.5;     ///< one frame every this many seconds
  double end_window_s = 3.0;       ///< and over the last this many seconds ...
  double end_period_s = 0.1;       ///< ... one every this many
};

/// The planner's output at one cycle, read back from the log (/cmd_vel, /plan/local).
struct PlannerCycle {
  double t_s = 0.0;
  double v = 0.0, w = 0.0;  ///< commanded
  std::string status;       ///< planning::to_string(PlanStatus), e.g. "ok", "min_risk"
  std::vector<Eigen::Vector2d> best;  ///< the chosen trajectory (map), empty if none
};

/// What the log holds, checked by the repository's MCAP reader.
struct LogCheck {
  bool ok = false;          ///< complete, no issue, CRCs verified
  std::uint64_t messages = 0;
  std::uint64_t undecodable = 0;  ///< /cmd_vel or /plan/local messages that did not decode (counted, skipped)
  std::string issues;       ///< McapReadReport::describe, empty when ok
  std::string config_yaml;  ///< the `carenav.config` metadata's configuration text
};

struct ExplainResult {
  bool found = false;          ///< --first-failure: a failing episode was found (always true otherwise)
  std::size_t episode = 0;     ///< the explained episode
  std::uint64_t episode_seed = 0;
  std::vector<std::pair<std::size_t, EpisodeOutcome>> searched;  ///< --first-failure: outcomes in order
  EpisodeMetrics metrics;
  bool ran = false;            ///< the controller ran (false: its configuration failed; no log, no frames)
  std::size_t frames = 0;
  LogCheck log;
  std::string reading;         ///< one factual sentence on how the episode ended
};

/// Runs the command. Throws ConfigError (bad scenario, planner, perception, episode
/// out of range, missing data, an episode whose configuration cannot be drawn) before
/// writing anything; std::runtime_error for output failures. `progress` gets one
/// line per episode run; may be empty. Not real-time safe.
ExplainResult explain(const ExplainOptions& options, const std::function<void(const std::string&)>& progress);

/// The planner cycles of an episode log (in log-time order) and its check.
std::vector<PlannerCycle> read_planner_cycles(const std::filesystem::path& mcap, LogCheck& check);

/// Frame times (s) for an episode that ended at end_s: every frame_period_s from 0,
/// and every end_period_s over the last end_window_s, ascending, the end included.
std::vector<double> frame_times(double end_s, const ExplainOptions& o);

}  // namespace carenav::eval
