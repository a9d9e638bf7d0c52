#pragma once
// Struct-of-arrays batch of constant-command trajectories (DESIGN §6, after Nav2 MPPI):
// trajectory i holds command (v[i], w[i]); its pose after step k (time (k+1)·dt) is at
// flat index i·steps + k of x, y, yaw. Sized once; filling it does not allocate.
#include <cstdint>
#include <span>
#include <vector>

#include "carenav/core/pose.hpp"

namespace carenav::planning {

struct TrajectoryBatch {
  TrajectoryBatch() = default;
  /// Allocates count trajectories of `steps` poses, step dt (s). Not real-time safe.
  TrajectoryBatch(int count, int steps, double dt);

  int count = 0;   ///< trajectories
  int steps = 0;   ///< poses per trajectory (the start pose is not stored)
  double dt = 0;   ///< s between poses

  std::vector<double> v;    ///< m/s, command of each trajectory
  std::vector<double> w;    ///< rad/s
  std::vector<double> x;    ///< m, map frame, count·steps
  std::vector<double> y;    ///< m
  std::vector<double> yaw;  ///< rad, NOT wrapped: start yaw + w·t, continuous along the trajectory
  std::vector<std::uint8_t> valid;     ///< 1 if the footprint stays clear of lethal cells and the static map
  std::vector<int> collision_step;     ///< first colliding step, -1 if valid
  std::vector<double> min_clearance;   ///< m, min over the checked steps of (centre distance to the nearest obstacle − inscribed radius)
  std::vector<double> cost;            ///< total weighted critic cost (valid trajectories only)

  std::size_t at(int i, int k) const {
    return static_cast<std::size_t>(i) * static_cast<std::size_t>(steps) + static_cast<std::size_t>(k);
  }
  std::size_t last(int i) const { return at(i, steps - 1); }
  Pose2 pose(int i, int k) const {
    const std::size_t j = at(i, k);
    return {x[j], y[j], yaw[j]};
  }

  /// Fills trajectory i with command (v, w) held from `start`, by exact arc integration
  /// (a straight line when |w·dt| < 1e-9, as integrate_twist). Marks it valid with infinite
  /// clearance. Real-time safe: one sin/cos per trajectory, a rotation recurrence per step.
  void set_arc(int i, const Pose2& start, double v_cmd, double w_cmd);
};

}  // namespace carenav::planning
