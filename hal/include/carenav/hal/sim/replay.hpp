#pragma once
// People replayed from recorded trajectories (ETH/UCY CSVs), placed in the map by
// a rigid transform and a time shift.
#include <cstddef>
#include <filesystem>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/validation.hpp"
#include "carenav/hal/sim/person.hpp"
#include "carenav/hal/sim/trajectory_csv.hpp"

namespace carenav::hal::sim {

struct ReplayConfig {
  std::filesystem::path file;      ///< `t_s,id,x_m,y_m` CSV
  double rotation_rad = 0.0;       ///< rad, source frame → map: p_map = R(rotation) p_source + translation
  Eigen::Vector2d translation = Eigen::Vector2d::Zero();  ///< m
  double time_offset_s = 0.0;      ///< s; sim time = t_s - time_start_s + time_offset_s
  double time_start_s = 0.0;       ///< s, file time that maps to time_offset_s
  std::vector<int> ids;            ///< track ids to replay; empty → all
  /// s; > 0: only tracks with a sample time (file time) in
  /// [time_start_s, time_start_s + window_s] are replayed, so a scenario can pick a
  /// stretch of a long recording without exceeding max_people; 0 = every track.
  double window_s = 0.0;
  double radius = 0.25;            ///< m, body disc

  void validate(Validator& v) const;
};

/// One replayed person: linear interpolation between samples, active only inside
/// the track's time span, velocity from the current segment.
class ReplayTrack {
 public:
  /// Transforms the samples into the map frame and sim time. Not real-time safe.
  ReplayTrack(const Trajectory& source, const ReplayConfig& cfg);

  /// Motion at `t_s` seconds of sim time; `active` is false outside
  /// [first, last] sample time. O(1) for non-decreasing times; real-time safe.
  MotionSample at(double t_s);

  int source_id() const { return id_; }
  double start_s() const { return t_.front(); }
  double end_s() const { return t_.back(); }

 private:
  int id_ = 0;
  std::vector<double> t_;                ///< s, sim time
  std::vector<Eigen::Vector2d> p_;       ///< m, map
  std::vector<double> d_;                ///< m walked at each sample
  std::vector<Eigen::Vector2d> heading_; ///< unit, per segment (carried over zero-length segments)
  std::size_t cursor_ = 0;
};

/// Loads a replay: reads the file, selects the ids, builds the tracks. Throws
/// ConfigError for a bad file or row (file:line) or a requested id that is not in
/// the file. Not real-time safe.
std::vector<ReplayTrack> load_replay(const ReplayConfig& cfg);

}  // namespace carenav::hal::sim
