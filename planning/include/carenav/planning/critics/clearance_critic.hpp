#pragma once
#include "carenav/planning/critics/critic.hpp"

namespace carenav::planning {

/// Keeps away from obstacles: (s − min(c, s)) / s in [0, 1], where c ≥ 0 is the
/// trajectory's minimum clearance (batch.min_clearance, from the distance fields) and s the
/// saturation distance: touching costs 1, c ≥ s costs 0, linear between (bounded, unlike 1/c).
class ClearanceCritic final : public Critic {
 public:
  static constexpr const char* kName = "clearance";
  ClearanceCritic(double weight, double saturation) : Critic(kName, weight), saturation_(saturation) {}
  void score(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<double> cost) const override;
  bool pure_cost() const override { return true; }

 private:
  double saturation_;
};

}  // namespace carenav::planning
