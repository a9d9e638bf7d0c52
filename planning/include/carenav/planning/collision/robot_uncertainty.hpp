#pragma once
// The robot's position uncertainty along a candidate trajectory (DESIGN §4.4):
// the localisation covariance at the start, with the heading error swinging the
// position sideways in proportion to the distance from the start, plus odometry
// noise that grows with the distance driven.
#include <Eigen/Core>

#include "carenav/core/gaussian.hpp"
#include "carenav/core/validation.hpp"

namespace carenav::planning {

struct RobotUncertaintyConfig {
  double alpha_trans = 0.0025;  ///< m²/m: position variance added per metre driven, per axis
  double min_sigma_xy = 0.01;   ///< m: floor on the start covariance (a perfect fix is never perfect)

  void validate(Validator& v) const;
};

/// Position covariance (map frame) at a point displaced by (dx, dy) from the
/// start after driving `distance` metres, linearised in the start pose error:
/// δp = δp0 + δθ0 (−dy, dx). Real-time safe.
Eigen::Matrix2d robot_position_covariance(const PoseCovariance& P0, double dx, double dy, double distance,
                                          const RobotUncertaintyConfig& cfg);

}  // namespace carenav::planning
