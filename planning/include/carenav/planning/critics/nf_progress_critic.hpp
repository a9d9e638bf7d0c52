#pragma once
#include "carenav/planning/critics/critic.hpp"

namespace carenav::planning {

/// Progress along the navigation function: (NF(end) − NF(robot)) / scale, with NF read by
/// bilinear interpolation and scale = v_max·horizon (the most a trajectory can gain), so
/// driving straight down the gradient at full speed costs about −1. An end with no finite
/// NF nearby costs `unreachable_cost`, which must exceed any finite cost.
class NfProgressCritic final : public Critic {
 public:
  static constexpr const char* kName = "nf_progress";
  NfProgressCritic(double weight, double scale, double unreachable_cost)
      : Critic(kName, weight), inv_scale_(1.0 / scale), unreachable_cost_(unreachable_cost) {}
  void score(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<double> cost) const override;
  bool pure_cost() const override { return true; }

 private:
  double inv_scale_;
  double unreachable_cost_;
};

}  // namespace carenav::planning
