#pragma once
#include "carenav/planning/critics/critic.hpp"

namespace carenav::planning {

/// Oscillation guard: 1 for a command whose ω has the opposite sign of the last
/// significant ω commanded within the oscillation window (ctx.recent_w_sign), plus 1 for
/// the same with v; 0 otherwise. |ω| ≤ w_epsilon and |v| ≤ v_epsilon have no sign.
class OscillationCritic final : public Critic {
 public:
  static constexpr const char* kName = "oscillation";
  OscillationCritic(double weight, double v_epsilon, double w_epsilon)
      : Critic(kName, weight), v_eps_(v_epsilon), w_eps_(w_epsilon) {}
  void score(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<double> cost) const override;
  bool pure_cost() const override { return true; }

 private:
  double v_eps_;
  double w_eps_;
};

}  // namespace carenav::planning
