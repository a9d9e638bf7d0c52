#pragma once
// The dynamic window: velocities reachable within one control period under the
// acceleration limits, intersected with the velocity limits (thesis Algorithm 2).
#include <span>

#include "carenav/core/pose.hpp"
#include "carenav/planning/dwa_config.hpp"

namespace carenav::planning {

struct DynamicWindow {
  double v_lo = 0.0, v_hi = 0.0;  ///< m/s
  double w_lo = 0.0, w_hi = 0.0;  ///< rad/s
};

/// Window around the current velocity. When the current velocity is so far outside the
/// limits that the intersection is empty, the window collapses to the nearest limit (the
/// drive cannot do better than that). Real-time safe.
DynamicWindow dynamic_window(const Twist2& current, const DwaConfig& cfg);

/// out.size() evenly spaced samples over [lo, hi] (both ends included; the midpoint if
/// out.size() == 1). If 0 lies inside, the sample nearest 0 is set to exactly 0 so that
/// driving straight and stopping are always candidates. Real-time safe.
void sample_interval(double lo, double hi, std::span<double> out);

}  // namespace carenav::planning
