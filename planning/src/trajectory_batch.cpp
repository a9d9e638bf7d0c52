#include "carenav/planning/trajectory_batch.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace carenav::planning {

TrajectoryBatch::TrajectoryBatch(int count_, int steps_, double dt_) : count(count_), steps(steps_), dt(dt_) {
  if (count_ <= 0 || steps_ <= 0 || !(dt_ > 0.0)) {
    throw std::invalid_argument("TrajectoryBatch: count and steps must be >= 1 and dt > 0");
  }
  const auto n = static_cast<std::size_t>(count_);
  const std::size_t np = n * static_cast<std::size_t>(steps_);
  v.assign(n, 0.0);
  w.assign(n, 0.0);
  x.assign(np, 0.0);
  y.assign(np, 0.0);
  yaw.assign(np, 0.0);
  valid.assign(n, 0);
  collision_step.assign(n, -1);
  min_clearance.assign(n, 0.0);
  cost.assign(n, 0.0);
}

void TrajectoryBatch::set_arc(int i, const Pose2& start, double v_cmd, double w_cmd) {
  const auto ui = static_cast<std::size_t>(i);
  v[ui] = v_cmd;
  w[ui] = w_cmd;
  valid[ui] = 1;
  collision_step[ui] = -1;
  min_clearance[ui] = std::numeric_limits<double>::infinity();
  cost[ui] = 0.0;
  double* px = x.data() + at(i, 0);
  double* py = y.data() + at(i, 0);
  double* pth = yaw.data() + at(i, 0);
  const double c0 = std::cos(start.yaw), s0 = std::sin(start.yaw);
  const double dth = w_cmd * dt;
  if (std::abs(dth) < 1e-9) {
    const double step_x = v_cmd * dt * c0, step_y = v_cmd * dt * s0;
    for (int k = 0; k < steps; ++k) {
      const double n = static_cast<double>(k + 1);
      px[k] = start.x + n * step_x;
      py[k] = start.y + n * step_y;
      pth[k] = start.yaw;
    }
    return;
  }
  // Closed form x(t) = x0 + r (sin θ(t) − sin θ0), y(t) = y0 − r (cos θ(t) − cos θ0) with
  // r = v / w; sin/cos of θ0 + (k+1)·dθ by rotating by dθ each step.
  const double r = v_cmd / w_cmd;
  const double cd = std::cos(dth), sd = std::sin(dth);
  double c = c0, s = s0;
  for (int k = 0; k < steps; ++k) {
    const double cn = c * cd - s * sd;
    s = s * cd + c * sd;
    c = cn;
    px[k] = start.x + r * (s - s0);
    py[k] = start.y - r * (c - c0);
    pth[k] = start.yaw + static_cast<double>(k + 1) * dth;
  }
}

}  // namespace carenav::planning
