#pragma once
#include <Eigen/Core>

namespace carenav {

/// A 2-D Gaussian: mean and covariance in the frame named by the variable.
struct Gaussian2 {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
};

/// Covariance of (x, y, yaw), m² and rad².
using PoseCovariance = Eigen::Matrix3d;

}  // namespace carenav
