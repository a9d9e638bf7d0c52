#include "carenav/planning/dwa_config.hpp"

#include <cmath>

namespace carenav::planning {
namespace {

bool positive(double x) { return std::isfinite(x) && x > 0.0; }
bool non_negative(double x) { return std::isfinite(x) && x >= 0.0; }

}  // namespace

int DwaConfig::steps() const {
  if (!positive(horizon_s) || !positive(dt_s)) return 0;
  return static_cast<int>(std::lround(horizon_s / dt_s));
}

void DwaConfig::validate(Validator& v) const {
  v.check(nv >= 1 && nv <= 1000, "nv", nv, "must be in [1, 1000]");
  v.check(nw >= 1 && nw <= 1000, "nw", nw, "must be in [1, 1000]");
  v.check(positive(horizon_s), "horizon_s", horizon_s, "must be finite and > 0 (s)");
  v.check(positive(dt_s), "dt_s", dt_s, "must be finite and > 0 (s)");
  if (positive(horizon_s) && positive(dt_s)) {
    const double ratio = horizon_s / dt_s;
    v.check(ratio >= 0.5 && std::abs(ratio - std::round(ratio)) < 1e-6, "horizon_s", horizon_s,
            "must be a whole multiple (>= 1) of dt_s");
    v.check(ratio <= 1000.5, "horizon_s", horizon_s, "must be at most 1000 steps of dt_s");
    if (nv >= 1 && nw >= 1 && ratio <= 1000.5) {
      const double poses = static_cast<double>(nv) * static_cast<double>(nw) * std::round(ratio);
      v.check(poses <= 1e7, "nv", nv, "nv * nw * horizon_s / dt_s must be at most 1e7 poses");
    }
  }
  v.check(rollout == "auto" || rollout == "constant" || rollout == "ramp", "rollout", rollout,
          "must be auto, constant or ramp");
  v.check(positive(control_period_s), "control_period_s", control_period_s, "must be finite and > 0 (s)");
  v.check(std::isfinite(v_min) && v_min <= 0.0, "v_min", v_min, "must be finite and <= 0 (m/s) so the robot can stop");
  v.check(positive(v_max), "v_max", v_max, "must be finite and > 0 (m/s)");
  v.check(positive(w_max), "w_max", w_max, "must be finite and > 0 (rad/s)");
  v.check(positive(acc_v), "acc_v", acc_v, "must be finite and > 0 (m/s^2)");
  v.check(positive(acc_w), "acc_w", acc_w, "must be finite and > 0 (rad/s^2)");
  v.check(std::isfinite(actuation_latency_s) && actuation_latency_s >= 0.0 && actuation_latency_s <= 0.5, "actuation_latency_s",
          actuation_latency_s, "must be in [0, 0.5] s");
  v.check(positive(goal_tolerance), "goal_tolerance", goal_tolerance, "must be finite and > 0 (m)");
  v.check(positive(stuck_distance), "stuck_distance", stuck_distance, "must be finite and > 0 (m)");
  v.check(positive(stuck_time_s), "stuck_time_s", stuck_time_s, "must be finite and > 0 (s)");
  v.check(non_negative(weight_progress), "weight_progress", weight_progress, "must be finite and >= 0");
  v.check(non_negative(weight_speed), "weight_speed", weight_speed, "must be finite and >= 0");
  v.check(non_negative(weight_heading), "weight_heading", weight_heading, "must be finite and >= 0");
  v.check(non_negative(weight_clearance), "weight_clearance", weight_clearance, "must be finite and >= 0");
  v.check(positive(clearance_saturation), "clearance_saturation", clearance_saturation, "must be finite and > 0 (m)");
  v.check(non_negative(weight_oscillation), "weight_oscillation", weight_oscillation, "must be finite and >= 0");
  v.check(non_negative(oscillation_window_s), "oscillation_window_s", oscillation_window_s, "must be finite and >= 0 (s)");
  v.check(non_negative(oscillation_w_epsilon), "oscillation_w_epsilon", oscillation_w_epsilon,
          "must be finite and >= 0 (rad/s)");
  v.check(non_negative(oscillation_v_epsilon), "oscillation_v_epsilon", oscillation_v_epsilon,
          "must be finite and >= 0 (m/s)");
  v.check(non_negative(rotate_tolerance), "rotate_tolerance", rotate_tolerance, "must be finite and >= 0 (rad)");
}

}  // namespace carenav::planning
