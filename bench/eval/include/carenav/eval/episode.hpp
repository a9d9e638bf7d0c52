#pragma once
// One episode of the suite: run the controller deterministically on an
// instantiated configuration and turn its ground truth into metrics.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "carenav/eval/metrics.hpp"
#include "carenav/rt/controller_config.hpp"
#include "carenav/rt/run_result.hpp"

namespace carenav::eval {

/// Episode outcomes, as the tables name them.
enum class EpisodeOutcome { Success, CollisionPerson, CollisionWall, Timeout, Stuck, Error };
const char* to_string(EpisodeOutcome o);
inline constexpr int kOutcomeCount = 6;

/// The metrics of one episode (NaN where a metric does not apply, e.g. time to goal
/// of a failed episode, or min distance when nobody was there).
struct EpisodeMetrics {
  EpisodeOutcome outcome = EpisodeOutcome::Error;
  std::string detail;               ///< the error, the safe-stop reason, or empty
  double sim_time_s = 0.0;          ///< when the episode ended
  double time_to_goal_s = 0.0;      ///< NaN unless success
  double path_length_m = 0.0;       ///< true pose, integrated at the physics rate
  double shortest_path_m = 0.0;     ///< geometric shortest path, start → goal region's edge (+inf: none)
  double path_ratio = 0.0;          ///< path_length / shortest_path; NaN unless success
  double min_person_distance_m = 0.0;  ///< edge to edge, at the record period; NaN if nobody
  double share_within_045 = 0.0;    ///< share of the time with someone inside 0.45 m
  double share_within_12 = 0.0;     ///< inside 1.2 m
  double jerk_mean = 0.0;           ///< m/s³
  double jerk_max = 0.0;            ///< m/s³
  double stalled_s = 0.0;
  /// The robot's true speed when it first touched a person (NaN unless the outcome
  /// is CollisionPerson). In scenarios where people ignore the robot, contact at a
  /// standstill means someone walked into a stopped robot.
  double contact_speed_mps = 0.0;
};

/// Below this speed (m/s) at contact the robot counts as standing (README).
inline constexpr double kStandingContactSpeed = 0.05;

/// Ground truth kept for the pictures (first few episodes only).
struct EpisodeTrace {
  std::vector<Eigen::Vector2d> robot;
  std::vector<std::vector<Eigen::Vector2d>> people;  ///< NaN while inactive
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();
  EpisodeOutcome outcome = EpisodeOutcome::Error;
};

/// Outcome of a finished run (first collision's kind decides person or wall).
EpisodeOutcome classify(const rt::RunResult& r);

/// The radius whose inflated map the shortest path is measured on: the bare
/// footprint's inscribed radius (any collision-free path of the robot lies there).
double shortest_path_radius(const rt::ControllerConfig& cfg);

/// Metrics of a finished run of configuration `cfg` on `map`. `paths`, if given,
/// must be built on this map with shortest_path_radius(cfg); else one is built.
EpisodeMetrics compute_metrics(const rt::ControllerConfig& cfg, const OccupancyGrid& map, const rt::RunResult& r,
                               const ShortestPath* paths = nullptr);

/// What `carenav-eval explain` keeps of an episode besides its metrics.
struct EpisodeRecording {
  std::filesystem::path log_file;  ///< in: the controller's MCAP log to write (empty: none)
  rt::RunResult result;            ///< out: the controller's whole result (default if it could not be built)
  bool ran = false;                ///< out: the controller was built and ran
};

/// Builds and runs the controller (deterministic, single-threaded). A configuration
/// error (e.g. a drawn start inside a wall) gives outcome Error with the message.
/// `trace`, `paths` (as for compute_metrics) and `recording` may be null; the log
/// does not change the run. Not real-time safe.
EpisodeMetrics run_episode(const rt::ControllerConfig& cfg, EpisodeTrace* trace, const ShortestPath* paths = nullptr,
                           EpisodeRecording* recording = nullptr);

}  // namespace carenav::eval
