#pragma once
// Navigation-quality metrics of one episode and their aggregates (issue 4). Pure
// functions on plain arrays, so each can be checked on hand-made trajectories.
//
// Distance to a person, everywhere here: centre distance − person body radius −
// robot footprint radius (circumscribed), i.e. robot edge to body edge, as
// hal::sim::SimWorld::min_person_distance measures it; negative means contact.
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/grid.hpp"
#include "carenav/core/pose.hpp"
#include "carenav/planning/navigation_function.hpp"

namespace carenav::eval {

inline constexpr double kNoPerson = std::numeric_limits<double>::infinity();

/// One person's positions sampled at the same times as the robot (NaN = not present).
struct PersonTrack {
  std::span<const Eigen::Vector2d> p_map;
  double radius = 0.25;  ///< m, body disc
};

/// Minimum over samples and present people of the edge-to-edge distance (m);
/// kNoPerson if nobody was ever present.
double min_person_distance(std::span<const Pose2> robot, std::span<const PersonTrack> people, double robot_radius);

/// Share of the episode's duration during which some person was closer than
/// `threshold` (edge to edge). Sample k stands for the interval [t_k, t_k+1), the last
/// sample for nothing; 0 for fewer than two samples.
double intrusion_share(std::span<const double> t_s, std::span<const Pose2> robot, std::span<const PersonTrack> people,
                       double robot_radius, double threshold);

struct JerkStats {
  double mean = 0.0;  ///< m/s³, mean |jerk| over the interior samples
  double max = 0.0;   ///< m/s³
};
/// Jerk of the linear velocity: the second finite difference of v(t) on the given
/// (possibly non-uniform) sample times, without further filtering — the record
/// period (0.1 s) is the low-pass. Zeros for fewer than three samples.
JerkStats linear_jerk(std::span<const double> t_s, std::span<const double> v);

struct StallThresholds {
  double v = 0.05;     ///< m/s
  double w = 0.1;      ///< rad/s
  double goal_tolerance = 0.3;  ///< m; samples this close to the goal are "at the goal"
};
/// Seconds with |v| < v and |ω| < w while farther than goal_tolerance from the goal,
/// from the first sample where the robot moved (the wait for the drives at the start
/// is not a stall); interval convention as intrusion_share.
double stalled_time(std::span<const double> t_s, std::span<const Pose2> robot, std::span<const Twist2> twist,
                    const Eigen::Vector2d& goal, const StallThresholds& th = {});

/// Geometric shortest paths for a disc of `radius` on one map (its blocked cells
/// inflated by the radius): A* on the 8-connected grid, then shortened by
/// line-of-sight shortcuts on the same grid, so that open space is measured in
/// straight lines rather than grid moves. The grid is built once (about 0.1 s for
/// the ward map); length() may be called from several threads at once.
class ShortestPath {
 public:
  ShortestPath(const OccupancyGrid& map, double radius);
  /// Length (m) from start to goal; an end inside the inflation band is moved to the
  /// nearest traversable cell within radius + 2 cells (the step counted); +inf if
  /// there is no path. Not real-time safe (allocates the search).
  double length(const Eigen::Vector2d& start, const Eigen::Vector2d& goal) const;
  double radius() const { return radius_; }

 private:
  planning::NavigationFunction nf_;
  double radius_;
};

/// ShortestPath(map, radius).length(start, goal).
double shortest_path_length(const OccupancyGrid& map, double radius, const Eigen::Vector2d& start,
                            const Eigen::Vector2d& goal);

// --- aggregates -----------------------------------------------------------

struct Interval {
  double lo = 0.0, hi = 0.0;
};
/// Wilson score interval for k successes in n trials (z = 1.959964: 95 %); [0, 1] for n = 0.
Interval wilson_interval(std::size_t k, std::size_t n, double z = 1.959963984540054);

/// Quantile q in [0, 1] by linear interpolation between order statistics (the
/// "type 7" rule of R and numpy's default). NaN for an empty input.
double quantile(std::vector<double> values, double q);
inline double median(std::vector<double> values) { return quantile(std::move(values), 0.5); }

}  // namespace carenav::eval
