#pragma once
// Probability that a trajectory step hits a static obstacle (DESIGN §4.4): the
// robot's pose uncertainty at each step (robot_uncertainty.hpp) is represented by
// unscented sigma points, each tested against the costmap's and the static map's
// distance fields; P_k is the weighted fraction in collision. A disc footprint
// needs the position only (5 points, two lookups each); a polygon also the yaw
// (7 points) and, where the nearest obstacle lies between its inscribed and
// circumscribed radii, an exact convex test (libccd GJK) of the polygon against
// each lethal costmap cell nearby.
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/footprint.hpp"
#include "carenav/core/pose.hpp"
#include "carenav/estimation/local_costmap.hpp"
#include "carenav/planning/collision/robot_uncertainty.hpp"
#include "carenav/planning/footprint_checker.hpp"
#include "carenav/planning/trajectory_batch.hpp"

namespace carenav::planning {

class StaticCollisionModel {
 public:
  /// `fp` validated (convex polygon or disc). Not real-time safe.
  StaticCollisionModel(const Footprint& fp, const RobotUncertaintyConfig& robot);

  /// For every valid trajectory i of `b` and step k: folds the static collision
  /// probability into p_step[i·steps + k] as 1 − (1 − p)(1 − P_static). `P0`: the
  /// start pose covariance (positive semi-definite). Trajectories whose
  /// b.min_clearance (the planner's rollout) exceeds every sigma point's reach are
  /// skipped exactly (distance fields are 1-Lipschitz). `only`, if not empty: just
  /// the trajectories i with only[i] ≠ 0. Real-time safe.
  void accumulate(const TrajectoryBatch& b, const Pose2& start, const PoseCovariance& P0, const ObstacleView& obs,
                  const estimation::LocalCostmap& costmap, std::span<double> p_step,
                  std::span<const std::uint8_t> only = {});

  /// Whether the footprint at (x, y, yaw) overlaps an obstacle (the sigma points' test).
  bool hits(double x, double y, double yaw, const ObstacleView& obs, const estimation::LocalCostmap& costmap);

  std::uint64_t gjk_calls() const { return gjk_calls_; }

 private:
  bool polygon_hits(double x, double y, double yaw, const estimation::LocalCostmap& costmap);

  bool disc_;
  double inscribed_, circumscribed_;
  std::vector<Eigen::Vector2d> polygon_;
  RobotUncertaintyConfig robot_;
  std::uint64_t gjk_calls_ = 0;
};

}  // namespace carenav::planning
