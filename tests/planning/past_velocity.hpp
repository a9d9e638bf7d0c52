#pragma once
// A person's velocity some time ago, isotropic covariance: the β posterior's input in tests.
#include <Eigen/Core>

#include "carenav/planning/prediction/intention_posterior.hpp"

namespace carenav::planning::test {

inline PastVelocity past_velocity(double vx, double vy, double age_s, double var) {
  PastVelocity p;
  p.valid = true;
  p.age_s = age_s;
  p.v = {vx, vy};
  p.cov = var * Eigen::Matrix2d::Identity();
  return p;
}

}  // namespace carenav::planning::test
