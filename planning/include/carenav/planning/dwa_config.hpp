#pragma once
#include <string>

#include "carenav/core/validation.hpp"

namespace carenav::planning {

/// Dynamic Window Approach parameters (DESIGN §4.2). Critic costs use fixed scales (each
/// about [0, 1], see critics/*.hpp), so the weights are directly comparable.
struct DwaConfig {
  int nv = 15, nw = 21;            ///< samples of v and ω over the dynamic window
  double horizon_s = 3.0;          ///< s, each command is held this long
  double dt_s = 0.1;               ///< s, pose spacing; horizon_s must be a whole multiple
  double control_period_s = 0.1;   ///< s, the window is what is reachable in one period
  double v_min = 0.0, v_max = 0.8; ///< m/s (v_min ≤ 0 so that the robot can always stop)
  double w_max = 1.2;              ///< rad/s, |ω| limit
  double acc_v = 0.8;              ///< m/s²
  double acc_w = 2.0;              ///< rad/s²
  /// s from this cycle's command to the wheels following it (CAN cycle, SYNC slot,
  /// the drives' ramp and motor lag). Trajectories start from the pose predicted
  /// this far ahead (plus the snapshot's age) at the measured velocity, not from
  /// the measured pose: the robot keeps moving while the command travels.
  double actuation_latency_s = 0.08;
  double goal_tolerance = 0.25;    ///< m, goal reached within this distance of the final goal
  double stuck_distance = 0.3;     ///< m, moving less than this ...
  double stuck_time_s = 10.0;      ///< s, ... for this long with an active goal reports Stuck
  double weight_progress = 1.0;    ///< NF progress over the horizon
  double weight_speed = 0.3;       ///< forward speed
  double weight_heading = 0.2;     ///< end heading vs direction to the local goal
  double weight_clearance = 0.3;   ///< closeness to obstacles
  double clearance_saturation = 1.0;  ///< m, clearance beyond this costs nothing
  // --- additions ---
  double weight_oscillation = 0.5;     ///< penalty for reversing the sign of ω (or v) within the window
  double oscillation_window_s = 1.0;   ///< s, how long a commanded sign is remembered
  double oscillation_w_epsilon = 0.05; ///< rad/s, |ω| below this has no sign
  double oscillation_v_epsilon = 0.02; ///< m/s, |v| below this has no sign
  /// How a candidate moves over the horizon. "constant": the classic DWA, commands
  /// sampled over the window reachable in one control period and held (from a
  /// standstill every candidate stays slow). "ramp": target velocities sampled over
  /// the whole range [v_min, v_max] × [−w_max, w_max], approached at acc_v / acc_w
  /// and then held, so braking to a stop or accelerating away is seen as what it
  /// is; the command sent is the first control period's step towards the target.
  /// "auto": the variant's choice (ramp for pa and pa-beta, constant for the
  /// gdwa baselines; planner_registry.hpp).
  std::string rollout = "auto";
  double rotate_tolerance = 0.1;       ///< rad, fallback: rotate in place only if the path direction is further off than this

  /// Poses per trajectory: horizon_s / dt_s.
  int steps() const;
  void validate(Validator& v) const;
};

}  // namespace carenav::planning
