#include "carenav/planning/critics/oscillation_critic.hpp"

namespace carenav::planning {
namespace {

int sign_beyond(double x, double eps) { return x > eps ? 1 : (x < -eps ? -1 : 0); }

}  // namespace

void OscillationCritic::score(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<double> cost) const {
  for (int i = 0; i < batch.count; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (!batch.valid[ui]) continue;
    const int sw = sign_beyond(batch.w[ui], w_eps_);
    const int sv = sign_beyond(batch.v[ui], v_eps_);
    double c = 0.0;
    if (ctx.recent_w_sign != 0 && sw == -ctx.recent_w_sign) c += 1.0;
    if (ctx.recent_v_sign != 0 && sv == -ctx.recent_v_sign) c += 1.0;
    cost[ui] = c;
  }
}

}  // namespace carenav::planning
