#include "carenav/planning/critics/clearance_critic.hpp"

#include <algorithm>

namespace carenav::planning {

void ClearanceCritic::score(const TrajectoryBatch& batch, const CriticContext& /*ctx*/, std::span<double> cost) const {
  const double inv = 1.0 / saturation_;
  for (int i = 0; i < batch.count; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (!batch.valid[ui]) continue;
    const double c = std::clamp(batch.min_clearance[ui], 0.0, saturation_);  // +inf → saturation
    cost[ui] = (saturation_ - c) * inv;
  }
}

}  // namespace carenav::planning
