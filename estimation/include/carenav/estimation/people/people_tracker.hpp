#pragma once
// The laser people tracker (DESIGN §4.5, thesis chapter 4): one update per scan,
// leg detector + cluster module + GM-PHD filter, or one of the two baselines on
// the same inputs.
//   kPhdLegsClusters  the thesis's tracker: clusters update, legs give births
//   kPhdLegs          the same GM-PHD, leg detections both update and give births
//   kNnKalman         nearest-neighbour Kalman bank on leg detections
// Frames: pass X_map_base to track in the map (with a registered map its
// structure is removed from the clusters), or X_odom_base to track in odometry
// (static structure then comes from the online grid). The laser's mounting is
// X_base_laser in the configuration.
//
// Inputs that cannot be used are counted and rejected with a reason, never
// thrown: a beam count other than the configured one, a timestamp that goes
// backwards (or repeats), a non-finite pose or a broken scan geometry. Bad beams
// (NaN, inf, zero, max-range) are skipped and counted. Tracks are never NaN.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "carenav/core/grid.hpp"
#include "carenav/core/pose.hpp"
#include "carenav/core/samples.hpp"
#include "carenav/core/time.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/estimation/people/cluster_extractor.hpp"
#include "carenav/estimation/people/gm_phd_filter.hpp"
#include "carenav/estimation/people/leg_detector.hpp"
#include "carenav/estimation/people/nn_kalman_tracker.hpp"
#include "carenav/estimation/people/static_structure.hpp"

namespace carenav::estimation::people {

enum class TrackerMode : std::uint8_t { kPhdLegsClusters = 0, kPhdLegs = 1, kNnKalman = 2 };
const char* to_string(TrackerMode m);
/// Parses "phd_legs_clusters" | "phd_legs" | "nn_kalman"; false if unknown.
bool parse_tracker_mode(const std::string& s, TrackerMode& out);

enum class ScanReject : std::uint8_t {
  kNone = 0,
  kBeamCount,      ///< the scan's beam count differs from `beams`
  kTimeBackwards,  ///< earlier than the last accepted scan
  kTimeRepeated,   ///< same stamp as the last accepted scan
  kBadGeometry,    ///< non-finite or zero angle increment, range_max not > 0
  kBadPose,        ///< non-finite pose
};
const char* to_string(ScanReject r);

struct PeopleTrackerConfig {
  TrackerMode mode = TrackerMode::kPhdLegsClusters;
  int beams = 1081;                  ///< expected beams per scan; others are rejected
  double laser_x = 0.0;              ///< m, X_base_laser
  double laser_y = 0.0;              ///< m
  double laser_yaw = 0.0;            ///< rad
  double detection_range = 10.0;     ///< m, components beyond are not expected to be detected (p_detect 0)
  double p_detect_occluded = 0.15;   ///< detection probability of a component behind a nearer return
  double occlusion_margin = 0.4;     ///< m, a return this much nearer than a component occludes it
  bool use_online_static_grid = true;  ///< without a registered map, remove structure seen for long
  bool legs_off_static_grid = false;   ///< drop leg detections on the online grid's structure (every mode)
  double person_radius = 0.25;         ///< m, body disc reported with each track (the planner's person)
  double single_leg_birth_weight = 0.01;  ///< PHD birth weight of a single-leg detection (legs.single_leg)
  double classified_leg_birth_weight = 0.05;  ///< PHD birth weight of a classified leg (legs.classifier)
  /// In phd_legs_clusters mode, classified legs also update the PHD as
  /// measurements (besides the clusters); phd_legs always updates with every leg.
  bool classified_legs_update = false;
  /// m: a track is reported only once it has moved this far from where it was
  /// first extracted, and from then on for as long as it lives (as Leigh et
  /// al.'s leg_tracker initiates people only after they have travelled): static
  /// leg-like clutter (table and chair legs, wall fragments) never becomes a
  /// person. 0: every track is reported at once. A person who never walks is
  /// then not reported: use only where people are expected to move.
  double confirm_distance = 0.0;
  /// m: with confirm_distance, a track is also confirmed when a leg detection of
  /// the current scan lies this close to it: standing people show legs, while
  /// static clutter that never moves and never looks like legs is never reported.
  /// 0: off (travel alone confirms).
  double confirm_leg_distance = 0.0;
  /// The online static grid must not learn people who stand still (else their
  /// returns are removed as structure and their tracks starve). Beams within
  /// grid_track_radius (m) of a reported track of the previous scan add no hit
  /// (0: off); with grid_skip_legs, beams of this scan's leg detections add none
  /// either (leg_tracker maps only its non-leg clusters). Both default off.
  double grid_track_radius = 0.0;
  bool grid_skip_legs = false;
  /// Free-space evidence (phd_legs_clusters without a registered map): a cluster
  /// at least free_cluster_fraction of whose points lie where earlier scans saw
  /// free space (the online grid's cells seen through) is something that moved
  /// in. It may give a birth like a leg detection (free_cluster_birth_weight), and
  /// the clutter intensity at it is clutter_intensity × free_cluster_clutter_scale:
  /// the scene's clutter is structure, which lies in unknown or occupied cells,
  /// not in free ones. Walkers who show no leg pattern (one leg, or both legs
  /// together, at range) are then found and kept. 0: off.
  double free_cluster_fraction = 0.0;
  double free_cluster_birth_weight = 0.05;
  double free_cluster_clutter_scale = 1.0;
  LegDetectorConfig legs;
  ClusterConfig clusters;
  OnlineStaticGridConfig static_grid;
  PhdConfig phd;
  NnKalmanConfig nn;

  void validate(Validator& v) const;
};

struct PeopleTrackerStats {
  std::uint64_t scans_accepted = 0;
  std::uint64_t rejected_beam_count = 0;
  std::uint64_t rejected_time_backwards = 0;
  std::uint64_t rejected_time_repeated = 0;
  std::uint64_t rejected_bad_geometry = 0;
  std::uint64_t rejected_bad_pose = 0;
  BeamCounts beams;                        ///< over all accepted scans
  std::uint64_t non_finite_tracks_dropped = 0;
  std::uint64_t tracks_unconfirmed = 0;    ///< track-scans withheld by confirm_distance
  std::uint64_t free_clusters = 0;         ///< clusters in free space (free_cluster_fraction)
  ScanReject last_reject = ScanReject::kNone;
};

class PeopleTracker {
 public:
  /// Validates (throws ConfigError) and allocates everything. Not real-time safe.
  explicit PeopleTracker(const PeopleTrackerConfig& config);

  /// Registers a map (frame = map): its structure is removed from the clusters.
  /// Not real-time safe (runs the distance transform).
  void set_map(const OccupancyGrid& map);
  void clear_map();
  bool has_map() const { return map_.has_map(); }

  /// One scan, with the base's pose in the output frame at the scan's time t.
  /// Returns the tracks after the scan (the previous ones when it was rejected;
  /// last_reject() says why). Real-time safe.
  std::span<const PersonTrack> update(const LaserScan& scan, const Pose2& X_frame_base, TimeNs t);
  void reset();

  std::span<const PersonTrack> tracks() const { return {tracks_.data(), track_count_}; }
  std::span<const LegDetection> detections() const { return legs_.detections(); }
  std::span<const Cluster> clusters() const { return clusters_.clusters(); }
  ScanReject last_reject() const { return stats_.last_reject; }
  const PeopleTrackerStats& stats() const { return stats_; }
  const PhdStats& phd_stats() const { return phd_.stats(); }
  /// The GM-PHD mixture after the last scan (empty in nn_kalman mode).
  std::span<const PhdComponent> components() const { return phd_.components(); }
  const LegDetectorStats& leg_stats() const { return legs_.stats(); }
  const ClusterStats& cluster_stats() const { return clusters_.stats(); }
  const NnKalmanStats& nn_stats() const { return nn_.stats(); }
  const OnlineStaticGrid& static_grid() const { return grid_; }
  const PeopleTrackerConfig& config() const { return config_; }

 private:
  ScanReject check(const LaserScan& scan, const Pose2& X, TimeNs t) const;
  void detection_probabilities(const ScanPoints& pts);
  void publish(std::span<const PersonTrack> in, std::span<const LegDetection> legs);
  std::span<const std::uint8_t> people_beams(std::span<const LegDetection> legs);

  PeopleTrackerConfig config_;
  Pose2 X_base_laser_;
  ScanPoints points_;
  LegDetector legs_;
  ClusterExtractor clusters_;
  StaticMapField map_;
  OnlineStaticGrid grid_;
  GmPhdFilter phd_;
  NnKalmanTracker nn_;
  std::vector<Measurement> measurements_, births_;
  std::vector<double> birth_weights_;  ///< per birth candidate
  std::vector<std::uint8_t> no_hit_;   ///< per beam: not a hit for the online grid (people)
  std::vector<double> p_detect_;
  std::vector<PersonTrack> tracks_;
  std::size_t track_count_ = 0;
  // Confirmation by travel, per live label (double-buffered, preallocated).
  struct Candidate {
    std::uint32_t label = 0;
    Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< position when first extracted
    bool confirmed = false;
  };
  std::vector<Candidate> candidates_, candidates_next_;
  std::size_t candidate_count_ = 0;
  bool started_ = false;
  TimeNs last_t_ = 0;
  PeopleTrackerStats stats_;
};

}  // namespace carenav::estimation::people
