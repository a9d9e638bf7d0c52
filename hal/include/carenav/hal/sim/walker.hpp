#pragma once
// A scripted walker: waypoint to waypoint at constant speed, with pauses;
// optionally shifted by an offset and started by the robot's approach.
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/validation.hpp"
#include "carenav/hal/sim/person.hpp"

namespace carenav::hal::sim {

struct WalkerConfig {
  std::vector<Eigen::Vector2d> waypoints;  ///< m, map frame; the walker stands at the first until start_delay_s
  double speed = 1.2;                      ///< m/s between waypoints
  double start_delay_s = 0.0;              ///< s standing at the first waypoint, then it starts at full speed
  /// s paused on arrival at each waypoint: empty = none, one value = every
  /// waypoint, else one per waypoint. pause_s[0] applies when a loop returns to
  /// the first waypoint (the initial wait there is start_delay_s).
  std::vector<double> pause_s;
  bool loop = false;    ///< after the last waypoint walk back to the first and repeat; else stand at the last
  double radius = 0.25;  ///< m, body disc
  /// m, added to every waypoint, so a scenario can shift a whole path (e.g. its
  /// lateral offset in a corridor) with one value.
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  /// m; > 0: the walker stands at its first waypoint until the robot's centre first
  /// comes within this distance of that (offset) waypoint, and its timeline
  /// (start_delay_s, then the walk) starts at that instant. 0 = off: the timeline
  /// starts at time 0.
  double trigger_distance = 0.0;

  void validate(Validator& v) const;
};

/// The walker's motion as a precomputed timeline, so positions are exact functions
/// of time (no integration drift, independent of the step size).
class Walker {
 public:
  /// Not real-time safe (builds the timeline). Expects a validated config.
  explicit Walker(const WalkerConfig& cfg);

  /// Motion at `t_s` seconds since the start of the simulation. O(1) when called
  /// with non-decreasing times (a cursor follows the timeline); real-time safe.
  /// A walker with a trigger that has not fired stands at its first waypoint.
  MotionSample at(double t_s);

  /// Fires the trigger (once) when the robot's centre `p_robot` is within
  /// trigger_distance of the first waypoint at time `t_s`; the timeline then
  /// starts at t_s. No effect without a trigger or once fired. The caller checks
  /// at each step, after the robot moved. Real-time safe.
  void observe_robot(const Eigen::Vector2d& p_robot, double t_s);
  /// True once the timeline has started (always true without a trigger).
  bool started() const { return started_; }
  /// s of sim time at which the timeline started (0 without a trigger); meaningful once started().
  double start_time_s() const { return t0_; }

  /// Time (s) of the first arrival at waypoint `i` (i ≥ 1) on lap 0, counted from
  /// the start of the timeline (start_time_s()). For tests and reports.
  double first_arrival_s(std::size_t i) const;
  const WalkerConfig& config() const { return cfg_; }
  /// The waypoints with the offset applied (m, map).
  const std::vector<Eigen::Vector2d>& waypoints() const { return w_; }

 private:
  struct Phase {
    double t0 = 0.0, t1 = 0.0;        ///< s; for loop phases relative to the lap start
    Eigen::Vector2d a, b;             ///< m, start and end (equal when standing)
    Eigen::Vector2d heading;          ///< unit
    double d0 = 0.0;                  ///< m walked at t0 (within the lap for loop phases)
    double speed = 0.0;               ///< m/s, 0 when standing
  };
  MotionSample sample(const Phase& ph, double t, double distance_base) const;
  /// Motion at `t_s` seconds since the start of the timeline.
  MotionSample timeline_at(double t_s);

  WalkerConfig cfg_;
  std::vector<Eigen::Vector2d> w_;   ///< m, waypoints + offset
  Eigen::Vector2d initial_heading_ = Eigen::Vector2d::UnitX();
  bool started_ = true;
  double t0_ = 0.0;                  ///< s, sim time at which the timeline starts
  std::vector<Phase> phases_;   ///< prefix (before the loop) then one lap
  std::size_t lap_begin_ = 0;   ///< first phase of the lap, == phases_.size() without loop
  double lap_start_s_ = 0.0, lap_period_s_ = 0.0, lap_distance_ = 0.0;
  std::vector<double> arrivals_;
  std::size_t cursor_ = 0;
  double lap_ = -1.0;  ///< cached lap index of the last loop query (as a double, like the times)
};

}  // namespace carenav::hal::sim
