#include "carenav/planning/critics/heading_critic.hpp"

#include <cmath>
#include <numbers>

#include "carenav/core/angle.hpp"

namespace carenav::planning {

void HeadingCritic::score(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<double> cost) const {
  constexpr double kInvPi = 1.0 / std::numbers::pi;
  for (int i = 0; i < batch.count; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (!batch.valid[ui]) continue;
    const double err = wrap_angle(batch.yaw[batch.last(i)] - ctx.heading_to_local_goal);
    cost[ui] = std::abs(err) * kInvPi;
  }
}

}  // namespace carenav::planning
