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
  /// People known to the controller, as of people_stamp: in `oracle` perception the
  /// simulator's people with noise (EstimationPipeline::on_people); in `pipeline`
  /// perception the laser people tracker's tracks (label as id, existence weight).
  /// Capacity reserved at start-up (max_people), size() ≤ capacity.
  std::vector<PersonEstimate> people;
  TimeNs people_stamp = 0;     ///< time the people's positions and velocities refer to
};

}  // namespace carenav::estimation
