#include "carenav/planning/dynamic_window.hpp"

#include <algorithm>
#include <cmath>

namespace carenav::planning {
namespace {

void window_1d(double current, double reach, double lo_limit, double hi_limit, double& lo, double& hi) {
  lo = std::max(lo_limit, current - reach);
  hi = std::min(hi_limit, current + reach);
  if (lo > hi) lo = hi = current > hi_limit ? hi_limit : lo_limit;
}

}  // namespace

DynamicWindow dynamic_window(const Twist2& current, const DwaConfig& cfg) {
  DynamicWindow dw;
  window_1d(current.v, cfg.acc_v * cfg.control_period_s, cfg.v_min, cfg.v_max, dw.v_lo, dw.v_hi);
  window_1d(current.w, cfg.acc_w * cfg.control_period_s, -cfg.w_max, cfg.w_max, dw.w_lo, dw.w_hi);
  return dw;
}

void sample_interval(double lo, double hi, std::span<double> out) {
  const std::size_t n = out.size();
  if (n == 0) return;
  if (n == 1) {
    out[0] = 0.5 * (lo + hi);
  } else {
    const double step = (hi - lo) / static_cast<double>(n - 1);
    for (std::size_t i = 0; i < n; ++i) out[i] = lo + step * static_cast<double>(i);
    out[n - 1] = hi;
  }
  if (lo <= 0.0 && hi >= 0.0) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < n; ++i) {
      if (std::abs(out[i]) < std::abs(out[best])) best = i;
    }
    out[best] = 0.0;
  }
}

}  // namespace carenav::planning
