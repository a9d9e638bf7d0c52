#pragma once
// The local planner: Dynamic Window Approach (thesis Algorithm 2, DESIGN §4.2) on top of
// the global planner. Each cycle samples nv × nw commands in the dynamic window, rolls each
// out over the horizon by exact arc integration, discards those whose footprint hits a
// lethal costmap cell or the static map, scores the rest with the weighted critics and
// sends the cheapest. Fallbacks: rotate in place toward the path, else stop; an
// oscillation guard; a progress checker that reports Stuck.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/footprint.hpp"
#include "carenav/core/pose.hpp"
#include "carenav/core/time.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/estimation/world_snapshot.hpp"
#include "carenav/planning/critics/critic.hpp"
#include "carenav/planning/dwa_config.hpp"
#include "carenav/planning/dynamic_window.hpp"
#include "carenav/planning/footprint_checker.hpp"
#include "carenav/planning/global_planner.hpp"
#include "carenav/planning/critics/collision_probability_critic.hpp"
#include "carenav/planning/critics/moving_obstacle_critic.hpp"
#include "carenav/planning/progress_checker.hpp"
#include "carenav/planning/trajectory_batch.hpp"

namespace carenav::planning {

struct PlannerConfig {
  GlobalPlannerConfig global;
  DwaConfig dwa;
  Footprint footprint;
  /// Local planner variant by name (planner_registry.hpp): "gdwa" (people only as
  /// costmap obstacles) or "gdwa-mo" (also rejects trajectories that meet people
  /// predicted at constant velocity).
  std::string variant = "gdwa";
  MovingObstaclesConfig moving_obstacles;  ///< used by variants that need people (gdwa-mo)
  CollisionProbabilityConfig collision_probability;  ///< used by the probabilistic variants (pa, pa-beta)

  /// Also checks global.nf.robot_radius ≥ the footprint's inscribed radius (a global path
  /// the robot cannot fit through would leave the DWA nothing valid).
  void validate(Validator& v) const;
};

enum class PlanStatus {
  Ok,           ///< best valid trajectory's command
  Rotating,     ///< no valid trajectory: rotating in place toward the path
  Stopped,      ///< no valid trajectory and rotating is unsafe or pointless: zero command
  Stuck,        ///< progress checker: no progress for stuck_time (command as computed)
  GoalReached,  ///< within goal_tolerance of the final goal: zero command (latched until a new goal)
  NoPath,       ///< the global planner has no path from the robot: zero command
  NoPose,       ///< world.pose_valid is false: zero command
  // --- additions ---
  Idle,         ///< no goal has been set: zero command
  BadInput,     ///< malformed costmap (array sizes do not match its geometry): zero command
  MinRisk,      ///< safety rule: every candidate's collision probability exceeded the bound; the command is the slowest of the nearly least risky
};
const char* to_string(PlanStatus s);

struct PlanResult {
  Twist2 cmd;
  PlanStatus status = PlanStatus::Idle;
  int best_index = -1;             ///< index into trajectories(), -1 if none chosen
  double best_cost = 0.0;          ///< total weighted cost of the best, +inf if none
  int valid_trajectories = 0;
  Eigen::Vector2d local_goal = Eigen::Vector2d::Zero();  ///< m, map frame
  double distance_to_goal = 0.0;   ///< m, NF value at the robot (+inf if unknown)
  // --- additions ---
  bool stuck = false;              ///< progress checker verdict (status is Stuck when it overrides Ok/Rotating/Stopped)
  bool replanned = false;          ///< the global planner replanned with the costmap overlay this cycle
  int rejected_by_critics = 0;     ///< trajectories free of obstacles that a constraint critic rejected (e.g. moving people)
  bool min_risk = false;           ///< a critic's safety rule chose the command, every candidate being too risky (status MinRisk unless Stuck)
};

class Planner {
 public:
  /// Validates the config (ConfigError naming key, value and rule), builds the NF and
  /// allocates everything, including the built-in critics "nf_progress", "speed",
  /// "heading", "clearance" and "oscillation", then lets cfg.variant add its own
  /// (planner_registry.hpp). Not real-time safe.
  Planner(const OccupancyGrid& static_map, const PlannerConfig& cfg);

  /// New goal (resets goal-reached, the progress checker and the oscillation history).
  /// False if the goal cell is not traversable. No allocation; a bounded wavefront over
  /// the map: not for every cycle.
  bool set_goal(const Eigen::Vector2d& goal_map);
  /// Drops the goal (status Idle). Real-time safe.
  void clear_goal();

  /// One 10 Hz cycle. Real-time safe: no allocation, no locks, no I/O (an overlay replan
  /// is a bounded wavefront).
  [[nodiscard]] PlanResult plan(const estimation::WorldSnapshot& world, TimeNs now);

  const TrajectoryBatch& trajectories() const { return batch_; }
  /// dwa.rollout as resolved: true for ramped rollouts.
  bool ramp_rollouts() const { return ramp_; }
  const GlobalPlanner& global() const { return global_; }

  // --- additions ---
  /// Adds a critic (e.g. collision probability, group intrusion). Not real-time safe.
  Critic& add_critic(std::unique_ptr<Critic> critic);
  CriticRegistry& critics() { return critics_; }
  const CriticRegistry& critics() const { return critics_; }
  /// Raw cost of critic c for every trajectory of the last cycle (valid ones meaningful).
  std::span<const double> critic_costs(std::size_t c) const;
  const DynamicWindow& window() const { return window_; }
  const PlannerConfig& config() const { return cfg_; }
  const FootprintChecker& footprint() const { return checker_; }
  std::uint64_t cycles() const { return cycles_; }
  std::uint64_t bad_costmaps() const { return bad_costmaps_; }
  std::uint64_t bad_velocities() const { return bad_velocities_; }

 private:
  void rollout(const Pose2& X_map_base, const Twist2& velocity, const ObstacleView& obs);
  /// Ramped rollouts from `velocity`: each v target's speed profile (v_profile_) and
  /// each ω target's unit-speed step displacements and headings (in unit_arcs_).
  void prepare_ramp(const Pose2& X_map_base, const Twist2& velocity);
  int score(const CriticContext& ctx);
  /// CriticContext::base_cost for the one enabled critic that is not a pure cost,
  /// when there is exactly one: the others' weighted costs (their raw costs kept for
  /// score()). Empty otherwise.
  std::span<const double> base_costs(const CriticContext& ctx);
  /// Runs every enabled critic's reject() on `batch`; returns the trajectories rejected.
  int apply_constraints(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<std::uint8_t> valid);
  /// The in-place rotation toward the path at rate w clears the obstacles and every
  /// constraint critic (a person predicted to reach the robot forbids turning).
  bool rotation_is_free(const Pose2& X_map_base, double yaw_error, double w, const ObstacleView& obs,
                        const CriticContext& ctx);
  void remember(const Twist2& cmd, TimeNs now);
  CriticContext context(const estimation::WorldSnapshot& world, const Pose2& X, const Twist2& velocity,
                        const GlobalPlanner::Status& gs, TimeNs now) const;

  PlannerConfig cfg_;
  GlobalPlanner global_;
  FootprintChecker checker_;
  TrajectoryBatch batch_;
  TrajectoryBatch unit_arcs_;  // one 1 m/s arc per ω sample, from the origin at the robot's yaw
  TrajectoryBatch rotation_;   // the fallback's rotation in place, checked by the constraint critics
  CriticRegistry critics_;
  std::vector<double> raw_costs_;  // critics × count
  std::vector<double> base_cost_;  // count: see base_costs()
  bool pure_scored_ = false;       // raw_costs_ of the pure-cost critics already hold this cycle's
  std::vector<double> v_samples_;
  std::vector<double> w_samples_;
  std::vector<double> v_profile_;  ///< ramped rollouts: nv × steps speeds
  ProgressChecker progress_;
  DynamicWindow window_;
  Twist2 last_cmd_;
  bool goal_active_ = false;
  bool goal_reached_ = false;
  bool ramp_ = false;  ///< ramped rollouts (dwa.rollout, "auto" resolved by the variant)
  bool progress_reset_pending_ = false;
  int last_v_sign_ = 0, last_w_sign_ = 0;
  TimeNs last_v_time_ = 0, last_w_time_ = 0;
  TimeNs oscillation_window_ = 0;
  std::uint64_t cycles_ = 0;
  std::uint64_t bad_costmaps_ = 0;
  std::uint64_t bad_velocities_ = 0;
};

}  // namespace carenav::planning
