#pragma once
// The hindsight bound (issue 6): could a planner with this robot's velocity and
// acceleration limits have reached the goal without touching anyone, had it known
// where everybody would walk? Where the people ignore the robot (no walker waits
// for it, the crowd does not see it), their paths do not depend on what the robot
// does: they are recorded once, with the robot standing, and a kinodynamic
// space-time A* over (x, y, yaw, v, ω, t) is run against them. A path it finds is
// replayed in the simulator (its contact rules, at the physics rate, from the
// episode's own world): one that reaches the goal untouched certifies the episode
// as avoidable. Not finding one within the budget is not a proof that none exists.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/grid.hpp"
#include "carenav/core/pose.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/rt/controller_config.hpp"

namespace carenav::eval {

/// Everyone's position every `period_s` from time 0 to the episode's duration.
struct PeopleFuture {
  double period_s = 0.1;
  int people = 0;
  int samples = 0;
  std::vector<double> radius;              ///< [person], m
  std::vector<Eigen::Vector2d> position;   ///< [sample · people + person], map
  std::vector<std::uint8_t> active;        ///< [sample · people + person]
  /// Why the people's paths depend on the robot (a robot-triggered walker, a crowd
  /// that sees the robot), so that no future can be recorded; empty otherwise.
  std::string robot_dependent;

  const Eigen::Vector2d& at(int sample, int person) const {
    return position[static_cast<std::size_t>(sample * people + person)];
  }
  bool is_active(int sample, int person) const { return active[static_cast<std::size_t>(sample * people + person)] != 0; }
};

/// Steps the episode's world (same map, people, seed) with the robot standing and
/// records the people every `period_s` up to cfg.duration_s. When they depend on the
/// robot, only `robot_dependent` is set. Not real-time safe.
PeopleFuture record_people_future(const rt::ControllerConfig& cfg, const OccupancyGrid& map, double period_s);

/// The search's lattice and budget. Velocity and acceleration limits, the goal
/// tolerance and the footprint come from the episode's configuration.
struct HindsightConfig {
  double primitive_s = 0.4;      ///< s per motion primitive: v and ω ramp linearly to new levels
  double check_period_s = 0.1;   ///< s between contact checks (= the people's record period)
  double v_step = 0.1;           ///< m/s between speed levels
  double w_step = 0.2;           ///< rad/s between turn-rate levels
  double margin = 0.05;          ///< m kept from people and walls in the search (the replay checks bare contact)
  double xy_resolution = 0.1;    ///< m, states closer than this (same yaw bin, levels and time) are one
  int yaw_bins = 32;
  double heuristic_weight = 1.5; ///< f = t + w · (distance to the goal region) / v_max; 1 = plain A*
  std::size_t max_expansions = 300000;
  /// Out of budget: one more search with this weight (greedier; 0 = no retry).
  double retry_heuristic_weight = 3.0;

  void validate(Validator& v) const;
};

enum class HindsightStatus {
  Avoidable,      ///< a path was found and its replay reached the goal untouched
  ReplayFailed,   ///< a path was found but its replay touched someone or a wall, or missed the goal
  NotFound,       ///< the lattice was exhausted before the deadline: no lattice path exists
  Budget,         ///< max_expansions reached first: undecided
  NotApplicable,  ///< the people depend on the robot, or the episode has no single goal
};
const char* to_string(HindsightStatus s);

/// One command of the found path: v and ω ramp from the previous levels to these over `primitive_s`.
struct HindsightCommand {
  double v = 0.0, w = 0.0;
};

struct HindsightResult {
  HindsightStatus status = HindsightStatus::NotApplicable;
  std::string detail;                     ///< NotApplicable's reason, ReplayFailed's contact or miss
  double arrival_s = 0.0;                 ///< s, found paths: when the replay (else the search) reached the goal
  double min_gap_m = 0.0;                 ///< found paths: replay's minimum footprint-to-body gap (+inf: nobody)
  std::size_t expansions = 0;             ///< both searches' when the retry ran
  std::vector<HindsightCommand> commands; ///< found paths
  std::vector<Pose2> path;                ///< found paths: the search's poses every check period
};

/// Searches a path from cfg.start to the (single) goal against `future` and replays
/// it. Throws ConfigError for an invalid `hc`. Not real-time safe.
HindsightResult search_hindsight(const rt::ControllerConfig& cfg, const OccupancyGrid& map, const PeopleFuture& future,
                                 const HindsightConfig& hc);

/// Replays `commands` (ramped as the search drives them) in the episode's world at
/// the physics rate; fills arrival_s, min_gap_m and whether it reached the goal
/// untouched (`detail` names the first contact otherwise). Not real-time safe.
bool replay_hindsight(const rt::ControllerConfig& cfg, const OccupancyGrid& map, const HindsightConfig& hc,
                      const std::vector<HindsightCommand>& commands, HindsightResult& out);

}  // namespace carenav::eval
