#pragma once
// The estimation step, independent of threads and clocks: odometry + fixes → pose,
// laser → local costmap and (with track_people) the laser people tracker, all →
// WorldSnapshot for the planner. The runtime drains its queues into the on_*()
// methods and publishes snapshot() after each scan.
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/people_sample.hpp"
#include "carenav/core/pose.hpp"
#include "carenav/core/samples.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/estimation/localisation/pose_estimator.hpp"
#include "carenav/estimation/localisation/wheel_odometry.hpp"
#include "carenav/estimation/obstacles/obstacle_layer.hpp"
#include "carenav/estimation/people/people_tracker.hpp"
#include "carenav/estimation/world_snapshot.hpp"

namespace carenav::estimation {

struct EstimationConfig {
  WheelOdometryConfig odometry;
  PoseEstimatorConfig pose;
  LocalCostmapConfig costmap;
  Pose2 X_base_laser{0.2, 0.0, 0.0};      ///< laser mount in base_link
  int max_people = 64;                    ///< capacity reserved in the snapshot
  double max_scan_extrapolation_s = 0.1;  ///< s, the pose is carried to the scan stamp at most this far
  bool clear_footprint = true;            ///< free the inscribed disc under the robot before each scan
  /// Run the laser people tracker on every scan and report its tracks as the
  /// snapshot's people (the runtime sets it for `perception.mode: pipeline`).
  bool track_people = false;
  /// The tracker's configuration (YAML estimation.people_tracker). Its beams and
  /// laser mount are overwritten from `people_tracker.beams` as the runtime sets
  /// it (the laser's beam count) and from X_base_laser.
  people::PeopleTrackerConfig people_tracker;
  void validate(Validator& v) const;      ///< nested: odometry.*, pose.*, costmap.*, people_tracker.*
  /// The tracker's configuration with the laser mount filled in from X_base_laser.
  people::PeopleTrackerConfig tracker_config() const;
};

class EstimationPipeline {
 public:
  /// Validates (throws ConfigError listing every issue) and allocates. Not real-time safe.
  explicit EstimationPipeline(const EstimationConfig& config);

  void set_initial_pose(const Pose2& X_map_base);  ///< real-time safe
  [[nodiscard]] bool on_wheel_state(const WheelState& s) { return pose_.on_wheel_state(s); }  ///< real-time safe
  [[nodiscard]] bool on_fix(const LocalisationFix& f) { return pose_.on_fix(f); }            ///< real-time safe

  /// Folds a scan into the costmap (recentre, footprint clearing, marking and
  /// clearing) and, with track_people, runs the people tracker on it in the map
  /// frame at the same pose; its tracks (the nearest max_people when there are
  /// more, counted) become the people of the next snapshots, stamped with the
  /// scan's time. Inflation and the distance field wait for the next snapshot(), so
  /// a 40 Hz laser costs one distance transform per snapshot, not per scan.
  /// The laser pose is the latest X_map_base carried to the scan stamp with the
  /// odometry twist (|Δt| ≤ max_scan_extrapolation_s); beams are not de-skewed.
  /// Rejects and counts: non-finite or degenerate geometry (zero increment,
  /// range_max ≤ range_min, range_min < 0), a beam count that differs from the first
  /// accepted scan or exceeds costmap.max_beams, a stamp not after the previous
  /// accepted scan, no valid pose yet. Real-time safe.
  [[nodiscard]] bool on_scan(const LaserScan& scan);

  /// Marks obstacle points seen by a depth camera (base_link, already cut to the
  /// robot's height band by DepthPointCloud) in the costmap, at the pose carried to
  /// `stamp`. Depth cameras see what the laser plane misses (table tops, bed
  /// frames, overhangs) but only mark: they never clear, since a depth image does
  /// not say which cells in the laser plane are free. Non-finite points are counted
  /// and skipped; no pose yet rejects the frame. Returns the points marked.
  /// Real-time safe.
  std::size_t on_depth_points(std::span<const Eigen::Vector3f> points_base, TimeNs stamp);

  /// People from an outside source (the simulator's oracle in `oracle` perception):
  /// the newest observation replaces the people of the next snapshots. Rejects and
  /// counts an observation whose stamp is older than the last accepted one; keeps
  /// the first max_people of a larger one (counted). In `pipeline` perception
  /// nothing calls this: with track_people the tracker's tracks fill the same
  /// people at every accepted scan (on_scan). Real-time safe.
  [[nodiscard]] bool on_people(const PeopleObservation& obs);

  /// Registers the static map with the people tracker (its structure is removed
  /// from the clusters and from the births); no-op without track_people. Call
  /// before the run. Not real-time safe (distance transform of the map).
  void set_people_map(const OccupancyGrid& map);
  /// The tracker (track_people), else nullptr.
  const people::PeopleTracker* people_tracker() const { return tracker_.get(); }

  /// Finalises the costmap if scans were folded since the last call, then fills a
  /// caller-owned snapshot shaped by make_snapshot_prototype(), people included
  /// (the newest observation, or none): no allocation while out.people has
  /// max_people of capacity. Real-time safe.
  void snapshot(WorldSnapshot& out);
  /// Costmap buffers sized, people.reserve(max_people). Not real-time safe.
  WorldSnapshot make_snapshot_prototype() const;

  const PoseEstimator& pose() const { return pose_; }
  const ObstacleLayer& obstacles() const { return obstacles_; }
  const EstimationConfig& config() const { return config_; }

  struct Stats {
    std::uint64_t scans_folded = 0;
    std::uint64_t rejected_geometry = 0;
    std::uint64_t rejected_beam_count = 0;
    std::uint64_t rejected_stamp = 0;
    std::uint64_t rejected_no_pose = 0;
    std::uint64_t depth_frames = 0;          ///< depth point sets folded
    std::uint64_t depth_points_marked = 0;
    std::uint64_t depth_points_rejected = 0; ///< non-finite
    std::uint64_t depth_rejected_no_pose = 0;
    std::uint64_t people_observations = 0;   ///< accepted on_people() calls
    std::uint64_t people_rejected_stamp = 0; ///< older than the last accepted observation
    std::uint64_t people_truncated = 0;      ///< people beyond max_people dropped
    std::uint64_t tracker_updates = 0;       ///< scans the people tracker accepted
    std::uint64_t tracker_rejected = 0;      ///< scans folded here that the tracker rejected (its stats say why)
    std::size_t max_tracks = 0;              ///< most tracks after one scan
    std::size_t max_components = 0;          ///< most PHD components after one scan
  };
  const Stats& stats() const { return stats_; }
  std::uint64_t rejected_scans() const {
    return stats_.rejected_geometry + stats_.rejected_beam_count + stats_.rejected_stamp + stats_.rejected_no_pose;
  }

 private:
  void publish_tracks(std::span<const people::PersonTrack> tracks, const Pose2& X_map_base, TimeNs stamp);

  EstimationConfig config_;
  PoseEstimator pose_;
  bool costmap_dirty_ = false;
  ObstacleLayer obstacles_;
  std::size_t beams_ = 0;  ///< beam count of the first accepted scan (0: none yet)
  TimeNs laser_stamp_ = 0;
  std::uint64_t scan_seq_ = 0;
  bool have_scan_ = false;
  std::vector<PersonEstimate> people_;  ///< capacity max_people
  std::unique_ptr<people::PeopleTracker> tracker_;  ///< track_people only
  std::vector<std::uint32_t> track_order_;          ///< scratch: tracks by distance (tracker's capacity)
  std::vector<double> track_distance_;
  TimeNs people_stamp_ = 0;
  bool have_people_ = false;
  Stats stats_;
};

}  // namespace carenav::estimation
