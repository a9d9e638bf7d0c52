#pragma once
#include "carenav/planning/critics/critic.hpp"

namespace carenav::planning {

/// Alignment of the trajectory's end heading with the direction from the robot to the
/// local goal: |wrap(yaw_end − heading_to_local_goal)| / π in [0, 1]. The direction is taken
/// from the robot, not from the trajectory end, because with a 3 s horizon fast
/// trajectories end beyond a 1.5 m local goal and would see it behind them.
class HeadingCritic final : public Critic {
 public:
  static constexpr const char* kName = "heading";
  explicit HeadingCritic(double weight) : Critic(kName, weight) {}
  void score(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<double> cost) const override;
  bool pure_cost() const override { return true; }
};

}  // namespace carenav::planning
