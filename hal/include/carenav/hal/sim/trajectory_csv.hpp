#pragma once
// Pedestrian trajectories in the shared data's `t_s,id,x_m,y_m` CSV format.
#include <filesystem>
#include <vector>

#include <Eigen/Core>

namespace carenav::hal::sim {

struct Trajectory {
  int id = 0;
  std::vector<double> t;            ///< s, strictly increasing
  std::vector<Eigen::Vector2d> p;   ///< m, source frame
};

/// Parses a `t_s,id,x_m,y_m` CSV: lines starting with '#' and blank lines are
/// skipped, the first other line must be that header, every row has 4 finite
/// numbers, ids are integers (`1` or `1.0`), and time increases strictly per id.
/// Returns the tracks sorted by id. Throws ConfigError "<file>:<line>: ..." naming
/// the value and the rule. Not real-time safe.
std::vector<Trajectory> load_trajectory_csv(const std::filesystem::path& file);

}  // namespace carenav::hal::sim
