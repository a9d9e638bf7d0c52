#pragma once
// What the estimation stage hands the planner through a latest-value mailbox.
#include <cstdint>
#include <vector>

#include "carenav/core/samples.hpp"
#include "carenav/estimation/local_costmap.hpp"

namespace carenav::estimation {

struct WorldSnapshot {
  TimeNs stamp = 0;            ///< time of the newest input folded in
  TimeNs laser_stamp = 0;      ///< stamp of the newest laser scan in the costmap
  std::uint64_t scan_seq = 0;
  bool pose_valid = false;
  Pose2 X_map_base;
  PoseCovariance pose_cov = PoseCovariance::Identity();
  Twist2 velocity;             ///< base frame, from wheel odometry
  LocalCostmap costmap;
  /// People known to the controller (simulator truth in `oracle` perception);
  /// capacity reserved at start-up, size() ≤ capacity.
  std::vector<PersonEstimate> people;
};

}  // namespace carenav::estimation
