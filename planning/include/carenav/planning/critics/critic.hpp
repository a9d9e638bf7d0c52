#pragma once
// DWA critics (DESIGN §4.2): small objects with a name, a weight and an enable flag that
// score a whole trajectory batch at once (one virtual call per critic per cycle). A
// critic may also be a hard constraint (reject()): it then removes trajectories from
// the choice instead of, or besides, scoring them.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/pose.hpp"
#include "carenav/core/time.hpp"
#include "carenav/estimation/world_snapshot.hpp"
#include "carenav/planning/trajectory_batch.hpp"

namespace carenav::planning {

class NavigationFunction;

/// What a critic may read besides the batch. Pointers are non-owning and valid for the
/// duration of score().
struct CriticContext {
  const estimation::WorldSnapshot* world = nullptr;  ///< the snapshot being planned on (people, covariance)
  const NavigationFunction* nf = nullptr;
  Pose2 X_map_base;
  Twist2 velocity;                                   ///< measured, base frame
  Eigen::Vector2d local_goal_map = Eigen::Vector2d::Zero();
  Eigen::Vector2d goal_map = Eigen::Vector2d::Zero();
  double goal_tolerance = 0.0;          ///< m: the planner stops within this of goal_map (0: no goal)
  double nf_start = 0.0;                ///< m, NF value at the robot
  double heading_to_local_goal = 0.0;   ///< rad, map-frame direction robot → local goal
  int recent_v_sign = 0;                ///< sign of the last |v| > ε command within the oscillation window, 0 if none
  int recent_w_sign = 0;                ///< same for ω
  double footprint_inscribed_radius = 0.0;  ///< m
  TimeNs now = 0;
  /// Time of the batch's start pose (X_map_base): pose k of a trajectory is at
  /// rollout_start + (k+1)·dt. The planner rolls out from where the robot will be
  /// when the command takes effect, so this is later than `now`.
  TimeNs rollout_start = 0;
  /// Per candidate, the weighted sum of every other enabled critic's cost, known
  /// before the constraints when all of those are pure costs (Critic::pure_cost());
  /// else empty. Lets the one constraint left stop evaluating a candidate once it
  /// provably costs more than another (CollisionProbabilityCritic's score bound).
  std::span<const double> base_cost;
};

class Critic {
 public:
  Critic(std::string name, double weight) : name_(std::move(name)), weight_(weight) {}
  virtual ~Critic() = default;
  Critic(const Critic&) = delete;
  Critic& operator=(const Critic&) = delete;

  /// Writes the raw cost (lower is better, fixed scale of about [0, 1] unless the critic
  /// says otherwise) of every valid trajectory i into cost[i]; cost.size() == batch.count.
  /// Entries of invalid trajectories are left as they are. Real-time safe.
  virtual void score(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<double> cost) const = 0;

  /// Hard constraint: clears valid[i] (the batch's validity flags, valid.size() ==
  /// batch.count) of each valid trajectory this critic forbids, and returns how many
  /// it cleared. The planner calls it for every enabled critic, whatever its weight,
  /// before any critic scores, so a forbidden trajectory can never be chosen. The
  /// default forbids nothing. Not const: a constraint may keep counters and scratch.
  /// Real-time safe in every override.
  virtual int reject(const TrajectoryBatch& /*batch*/, const CriticContext& /*ctx*/, std::span<std::uint8_t> /*valid*/) {
    return 0;
  }

  /// True when the last reject() applied a safety rule (e.g. every candidate too
  /// risky: one of the least risky kept); the planner then reports
  /// PlanStatus::MinRisk. Real-time safe.
  virtual bool safety_fallback() const { return false; }

  /// True when reject() forbids nothing and score() depends on the batch and the
  /// context only, so the planner may score it before the constraints. Real-time safe.
  virtual bool pure_cost() const { return false; }

  const std::string& name() const { return name_; }
  double weight() const { return weight_; }
  void set_weight(double w) { weight_ = w; }
  bool enabled() const { return enabled_; }
  void set_enabled(bool e) { enabled_ = e; }

 private:
  std::string name_;
  double weight_;
  bool enabled_ = true;
};

/// The critics of one planner, found by name. Adding is configuration-time only.
class CriticRegistry {
 public:
  /// Takes ownership; ConfigError on a null critic, an empty or a duplicate name. Not real-time safe.
  Critic& add(std::unique_ptr<Critic> critic);
  /// nullptr if absent. Real-time safe.
  Critic* find(std::string_view name);
  const Critic* find(std::string_view name) const;
  std::size_t size() const { return critics_.size(); }
  Critic& operator[](std::size_t i) { return *critics_[i]; }
  const Critic& operator[](std::size_t i) const { return *critics_[i]; }

 private:
  std::vector<std::unique_ptr<Critic>> critics_;
};

}  // namespace carenav::planning
