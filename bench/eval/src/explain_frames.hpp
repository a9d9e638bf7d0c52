#pragma once
// The explained episode's ground truth as explain.md and the frames read it
// (internal to carenav_eval). Distances as metrics.hpp: robot edge (circumscribed
// radius) to body edge. Not real-time safe.
#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/footprint.hpp"
#include "carenav/core/grid.hpp"
#include "carenav/eval/explain.hpp"

namespace carenav::eval {

struct EpisodeView {
  EpisodeMetrics metrics;
  bool ran = false;                       ///< the controller ran (result is set)
  const rt::RunResult* result = nullptr;
  double robot_radius = 0.3;              ///< circumscribed, m
  Footprint footprint;
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();
  /// The first sample at or after the failure (the first contact for a collision,
  /// else the end): the frames and tables stop there, not at the wheels' ramp-down.
  std::size_t last = 0;

  std::size_t samples() const { return result == nullptr ? 0 : result->recording.times.size(); }
  std::size_t people() const { return result == nullptr ? 0 : result->recording.people.size(); }
  double time(std::size_t k) const { return to_seconds(result->recording.times[k]); }
  const Pose2& robot(std::size_t k) const { return result->recording.robot[k]; }
  double robot_speed(std::size_t k) const { return result->recording.twist[k].v; }
  /// NaN while the person is not present.
  Eigen::Vector2d person(std::size_t i, std::size_t k) const { return result->recording.people[i][k]; }
  double person_radius(std::size_t i) const {
    return i < result->recording.people_radius.size() ? result->recording.people_radius[i] : 0.25;
  }
  /// Central difference of the true positions (one-sided at the ends and where a
  /// neighbour is absent); zero if the person is present at one sample only.
  Eigen::Vector2d person_velocity(std::size_t i, std::size_t k) const;
  /// The nearest present person at sample k and the edge-to-edge distance; (-1, NaN) if nobody.
  std::pair<int, double> nearest(std::size_t k) const;
  /// The last sample at or before t (0 if none).
  std::size_t sample_at(double t) const;
};

/// The latest cycle at or before t, nullptr if none.
const PlannerCycle* latest_cycle(const std::vector<PlannerCycle>& cycles, double t);

/// frames/frame_NNNN.png, one per time. `written` counts them. False with `error`.
bool write_frames(const OccupancyGrid& map, const EpisodeView& ev, const std::vector<PlannerCycle>& cycles,
                  const std::vector<double>& times, const std::filesystem::path& dir, std::size_t& written,
                  std::string& error);

}  // namespace carenav::eval
