#include "carenav/planning/critics/speed_critic.hpp"

namespace carenav::planning {

void SpeedCritic::score(const TrajectoryBatch& batch, const CriticContext& /*ctx*/, std::span<double> cost) const {
  for (int i = 0; i < batch.count; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (batch.valid[ui]) cost[ui] = (v_max_ - batch.v[ui]) * inv_v_max_;
  }
}

}  // namespace carenav::planning
