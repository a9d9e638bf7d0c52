#pragma once
#include "carenav/planning/critics/critic.hpp"

namespace carenav::planning {

/// Prefers fast forward motion: (v_max − v) / v_max, 0 at full speed, 1 standing still
/// (above 1 when reversing).
class SpeedCritic final : public Critic {
 public:
  static constexpr const char* kName = "speed";
  SpeedCritic(double weight, double v_max) : Critic(kName, weight), v_max_(v_max), inv_v_max_(1.0 / v_max) {}
  void score(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<double> cost) const override;
  bool pure_cost() const override { return true; }

 private:
  double v_max_;
  double inv_v_max_;
};

}  // namespace carenav::planning
