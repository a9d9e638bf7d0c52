#include "carenav/planning/collision/robot_uncertainty.hpp"

#include <algorithm>
#include <cmath>

namespace carenav::planning {

void RobotUncertaintyConfig::validate(Validator& v) const {
  v.check(std::isfinite(alpha_trans) && alpha_trans >= 0.0, "alpha_trans", alpha_trans, "must be ≥ 0 (m²/m)");
  v.check(std::isfinite(min_sigma_xy) && min_sigma_xy >= 0.0, "min_sigma_xy", min_sigma_xy, "must be ≥ 0 (m)");
}

Eigen::Matrix2d robot_position_covariance(const PoseCovariance& P0, double dx, double dy, double distance,
                                          const RobotUncertaintyConfig& cfg) {
  const Eigen::Vector2d J(-dy, dx);  // ∂p/∂θ0
  const Eigen::Matrix2d Ppp = P0.topLeftCorner<2, 2>();
  const Eigen::Vector2d Ppt = P0.topRightCorner<2, 1>();
  const double Ptt = P0(2, 2);
  Eigen::Matrix2d S = Ppp + J * Ppt.transpose() + Ppt * J.transpose() + Ptt * (J * J.transpose());
  const double floor = cfg.min_sigma_xy * cfg.min_sigma_xy + cfg.alpha_trans * std::max(distance, 0.0);
  S(0, 0) += floor;
  S(1, 1) += floor;
  return S;
}

}  // namespace carenav::planning
