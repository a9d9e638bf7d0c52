#include "carenav/planning/critics/nf_progress_critic.hpp"

#include <cmath>

#include "carenav/planning/navigation_function.hpp"

namespace carenav::planning {

void NfProgressCritic::score(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<double> cost) const {
  // Without a finite NF at the robot the absolute end value still ranks the trajectories.
  const double base = std::isfinite(ctx.nf_start) ? ctx.nf_start : 0.0;
  for (int i = 0; i < batch.count; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (!batch.valid[ui]) continue;
    const std::size_t e = batch.last(i);
    const double nf_end = ctx.nf->value_at({batch.x[e], batch.y[e]});
    cost[ui] = std::isfinite(nf_end) ? (nf_end - base) * inv_scale_ : unreachable_cost_;
  }
}

}  // namespace carenav::planning
