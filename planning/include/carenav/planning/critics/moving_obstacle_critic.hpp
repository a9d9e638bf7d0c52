#pragma once
// The "MO" of the thesis's GDWA+MO: people as moving obstacles. Each person of the
// snapshot is predicted at constant velocity, p_j + v_j·t; a trajectory whose pose k
// (at time t_k) comes closer to a predicted person than footprint radius + person
// radius + margin is rejected (a hard constraint, Critic::reject), so the DWA cannot
// choose it; among the rest, as the DWA's clearance term does for static obstacles,
// less room to the predicted people costs more (score), so the robot commits to a
// clear way past rather than to the trajectory that only just escapes rejection.
// People still appear in the costmap as laser marks, as in plain GDWA.
#include <cstdint>
#include <span>
#include <vector>

#include "carenav/core/validation.hpp"
#include "carenav/planning/critics/critic.hpp"

namespace carenav::planning {

struct MovingObstaclesConfig {
  double margin = 0.1;              ///< m kept beyond footprint radius + person radius
  double horizon_s = 3.0;           ///< s of each trajectory checked (≤ dwa.horizon_s)
  double max_age_s = 1.0;           ///< s, people observed longer ago than this are not predicted (counted)
  double max_position_sigma = 1.0;  ///< m, a person whose position σ is larger (or NaN) is ignored (counted)
  double max_velocity_sigma = 1.0;  ///< m/s, a larger (or NaN) velocity σ: the person is checked as standing (counted)
  double weight = 0.5;              ///< of the soft cost (s − min(gap, s)) / s, gap = predicted room beyond the threshold
  double clearance_saturation = 1.0;  ///< m, s above: more room than this costs nothing
  void validate(Validator& v) const;
};

class MovingObstacleCritic final : public Critic {
 public:
  static constexpr const char* kName = "moving_obstacles";

  /// robot_radius: m, the planning footprint's circumscribed radius (a polygon robot
  /// is checked as its enclosing disc). max_trajectories, max_steps: the largest batch
  /// it will see (scratch size). Throws ConfigError on a bad config. Allocates: not
  /// real-time safe.
  MovingObstacleCritic(const MovingObstaclesConfig& cfg, double robot_radius, int max_trajectories, int max_steps);

  /// (s − min(gap, s)) / s in [0, 1] for every valid trajectory, gap being its least
  /// room (m) beyond the threshold to any predicted person, as reject() found it for
  /// this same batch (the planner calls reject() first); 0 without people or when
  /// reject() last saw another batch. Real-time safe.
  void score(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<double> cost) const override;

  /// Rejects every valid trajectory that meets a person of ctx.world->people, predicted
  /// from world->people_stamp, within the first min(horizon_s, batch horizon) seconds.
  /// A person already closer than the threshold at the rollout start (a person who
  /// stepped up to the robot) only forbids getting closer still, so the robot is
  /// never frozen by someone standing next to it. Bad people are counted, never
  /// propagate NaN: non-finite position or position σ > max_position_sigma → ignored;
  /// non-finite velocity or velocity σ > max_velocity_sigma → checked as standing;
  /// non-finite or negative radius → radius 0. Real-time safe; O(people × count ×
  /// steps) in the worst case, people whose predicted path cannot reach the batch's
  /// bounding box are skipped.
  int reject(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<std::uint8_t> valid) override;

  struct Stats {
    std::uint64_t calls = 0;
    std::uint64_t people_seen = 0;          ///< people offered, summed over calls
    std::uint64_t people_checked = 0;       ///< people whose predicted path reached the batch's bounding box
    std::uint64_t rejected = 0;             ///< trajectories rejected, summed over calls
    std::uint64_t ignored_position = 0;     ///< non-finite position
    std::uint64_t ignored_uncertain = 0;    ///< position σ above max_position_sigma, or NaN covariance
    std::uint64_t ignored_stale = 0;        ///< people in observations older than max_age_s
    std::uint64_t velocity_untrusted = 0;   ///< checked as standing: non-finite velocity or σ above max_velocity_sigma
    std::uint64_t bad_radius = 0;           ///< non-finite or negative radius, taken as 0
  };
  const Stats& stats() const { return stats_; }
  const MovingObstaclesConfig& config() const { return cfg_; }
  double robot_radius() const { return robot_radius_; }

 private:
  MovingObstaclesConfig cfg_;
  double robot_radius_;
  std::vector<double> qx_, qy_;  ///< predicted position of the current person at each step
  std::vector<double> gap_;      ///< per trajectory, least room beyond the threshold (m), +inf if none
  const TrajectoryBatch* gap_batch_ = nullptr;  ///< the batch gap_ belongs to
  Stats stats_;
};

}  // namespace carenav::planning
