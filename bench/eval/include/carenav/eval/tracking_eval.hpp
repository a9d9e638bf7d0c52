#pragma once
// `carenav-eval tracking` (issue 5): the three people trackers on the same scans of
// a data set, scored at every annotated scan in the leg_tracker_benchmarks
// protocol (CLEAR-MOT with a 0.75 m gate, minimum-cost matching, ID switches
// against the previous match) and by OSPA (c = 1 m and 0.75 m, p = 1).
// Tracking runs in the odometry frame (odometry interpolated at each scan's header
// stamp) or, without odometry, in the laser frame; tracks are converted into the
// annotation (laser) frame at each annotated scan.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "carenav/estimation/people/people_tracker.hpp"
#include "carenav/eval/tracking_dataset.hpp"
#include "carenav/tracking_metrics/clear_mot.hpp"
#include "carenav/tracking_metrics/ospa.hpp"

namespace carenav::eval {

using estimation::people::PeopleTrackerConfig;
using estimation::people::TrackerMode;

/// Tracker settings of one evaluation: a base configuration with per-tracker
/// overrides (the YAML of read_tracking_config()).
struct TrackingConfigSet {
  PeopleTrackerConfig common;
  std::array<PeopleTrackerConfig, 3> per_mode;  ///< indexed by TrackerMode
  std::filesystem::path source;                 ///< file read, empty for the defaults
  const PeopleTrackerConfig& of(TrackerMode m) const { return per_mode[static_cast<std::size_t>(m)]; }
};

/// Reads a tracker configuration YAML: top-level keys of PeopleTrackerConfig
/// (detection_range, p_detect_occluded, occlusion_margin, use_online_static_grid,
/// legs.*, clusters.*, static_grid.*, phd.*, nn.*) apply to every tracker; maps
/// named after a tracker (phd_legs_clusters:, phd_legs:, nn_kalman:) override
/// them for that tracker. Unknown keys, wrong types and invalid values throw
/// ConfigError naming the file, the key path and the rule. An empty path gives
/// the defaults.
TrackingConfigSet read_tracking_config(const std::filesystem::path& file);

struct TrackingEvalOptions {
  std::vector<TrackerMode> trackers = {TrackerMode::kPhdLegsClusters, TrackerMode::kPhdLegs, TrackerMode::kNnKalman};
  double gate = 0.75;                        ///< m, CLEAR-MOT matching threshold
  std::array<double, 2> ospa_c = {1.0, 0.75};  ///< m
  double ospa_p = 1.0;
  std::vector<double> range_edges = {3.0, 6.0, 10.0};  ///< m, rings [0,3) [3,6) [6,10) [10,inf)
  double moving_speed = 0.3;  ///< m/s, a false positive faster than this counts as "moving"
  /// Scored scans (0-based rows of scans.csv, inclusive): the trackers run over
  /// every scan, only annotated scans in [score_first, score_last] are scored
  /// (a held-out half of a recording). The default scores all of them.
  std::size_t score_first = 0;
  std::size_t score_last = static_cast<std::size_t>(-1);
  /// Score every scan, not only the annotated ones: a scan without annotations
  /// then scores its tracks as false positives. This is what clear_mot.py does
  /// (it scores each /people_tracked message against the annotations of that
  /// scan, none when nobody was clicked); only right where every person in the
  /// scored bearings was annotated in every scan.
  bool every_scan = false;
  /// Bearing window (degrees, laser frame, inclusive) outside which annotations
  /// and tracks are not scored, as clear_mot.py's constrain_to_specific_angle
  /// does. kBenchmark: the window the data set's benchmark launch file sets
  /// (benchmark_sector_deg), else every bearing; kAll: every bearing; kGiven:
  /// sector_deg.
  enum class Sector : std::uint8_t { kBenchmark, kAll, kGiven };
  Sector sector = Sector::kBenchmark;
  std::array<double, 2> sector_deg = {-180.0, 180.0};
  /// When set, each tracker's stages are written per scan to
  /// trace_dir/trace_<data set>_<tracker>.csv, in the laser frame of the scan
  /// (columns: scan,kind,id,x,y,value; kind truth|leg|cluster|component|track):
  /// what a person reading a missed annotation needs to see.
  std::filesystem::path trace_dir;
};

/// One annotated scan's scores for one tracker.
struct TrackingFrame {
  std::size_t scan = 0;
  double t = 0.0;  ///< s since the first scan
  std::uint32_t truths = 0, tracks = 0;
  tracking_metrics::ClearMotCounts mot;
  std::uint32_t fp_moving = 0;  ///< false positives moving faster than moving_speed
  std::array<tracking_metrics::OspaResult, 2> ospa;  ///< per ospa_c
};

/// Mean OSPA over a set of frames.
struct OspaMean {
  std::size_t frames = 0;
  double ospa = 0.0, localisation = 0.0, cardinality = 0.0;  ///< m
  void add(const tracking_metrics::OspaResult& r);
  OspaMean mean() const;
};

/// A track's position in the tracker frame at one scan (for the plots).
struct TrackPoint {
  std::size_t scan = 0;
  std::uint32_t label = 0;
  double x = 0.0, y = 0.0;
};

struct PersonScore {
  std::int64_t id = 0;
  std::uint64_t annotated = 0, matched = 0;
  double distance_sum = 0.0;
  double recall() const;
  double motp() const;
};

struct TrackerRun {
  TrackerMode mode = TrackerMode::kPhdLegsClusters;
  tracking_metrics::ClearMotCounts totals;
  std::uint64_t fp_moving = 0;
  std::array<OspaMean, 2> ospa;                      ///< per ospa_c, over annotated scans
  std::vector<std::array<OspaMean, 2>> ospa_by_people;  ///< index = annotated people in the frame
  std::vector<std::array<OspaMean, 2>> ospa_by_range;   ///< per ring, frames with anything in the ring
  std::vector<PersonScore> people;                   ///< per annotated id
  std::vector<TrackingFrame> frames;
  std::vector<TrackPoint> track_points;
  // Processing: thread CPU time of update() per scan.
  std::uint64_t scans = 0, scans_rejected = 0;
  double cpu_total_s = 0.0, cpu_p50_us = 0.0, cpu_p99_us = 0.0, cpu_max_us = 0.0;
  double scans_per_s() const { return cpu_total_s > 0.0 ? static_cast<double>(scans) / cpu_total_s : 0.0; }
  std::uint64_t tracks_started = 0;  ///< distinct labels reported
};

struct DatasetRun {
  std::string name;
  std::filesystem::path dir;
  std::string frame;  ///< tracking frame: odom, map or the laser frame
  std::size_t scans = 0, scans_without_odom = 0, annotated_scans = 0, annotations = 0, person_ids = 0;
  std::vector<std::string> notes;
  std::filesystem::path config;
  std::vector<TrackerRun> trackers;
  std::vector<Eigen::Vector2f> cloud;  ///< scan points in the tracking frame (subsampled), for the plot
  std::vector<TrackPoint> truth_points;  ///< annotations in the tracking frame
  std::optional<std::array<double, 2>> sector_deg;  ///< scored bearing window, laser frame (nullopt: all)
  std::size_t annotations_outside_sector = 0;       ///< not scored
};

/// Frame-level scoring shared by the evaluator and its tests: one annotated scan's
/// truth and tracks (both in the annotation frame) into the running totals.
class TrackingScorer {
 public:
  explicit TrackingScorer(const TrackingEvalOptions& o);
  /// `track_speed` holds each track's speed (m/s), for the moving false positives.
  TrackingFrame add(std::span<const tracking_metrics::LabelledPoint> truth,
                    std::span<const tracking_metrics::LabelledPoint> tracks, std::span<const double> track_speed);
  /// Copies the aggregates into `run` (frames are appended by add()).
  void finish(TrackerRun& run) const;

 private:
  TrackingEvalOptions o_;
  tracking_metrics::ClearMot mot_;
  std::uint64_t fp_moving_ = 0;
  std::array<OspaMean, 2> ospa_;
  std::vector<std::array<OspaMean, 2>> by_people_, by_range_;
  std::vector<PersonScore> people_;
};

/// Runs every tracker of `o` over `d`. Not real-time safe.
/// The scored bearing window of a data set in leg_tracker_benchmarks (its
/// clear_mot launch files: constrain_to_specific_angle, min_angle, max_angle);
/// nullopt where the benchmark scores every bearing or does not know the set.
std::optional<std::array<double, 2>> benchmark_sector_deg(const std::string& dataset);
/// The window `o` scores for this data set (nullopt: every bearing).
std::optional<std::array<double, 2>> scored_sector_deg(const TrackingEvalOptions& o, const std::string& dataset);

DatasetRun evaluate_tracking(const TrackingDataset& d, const TrackingConfigSet& cfg, const TrackingEvalOptions& o);

/// Outputs into `out`: tracking.json (deterministic: the same data and settings give
/// the same bytes), tracking_run.json (processing rates: CPU times), tracking.md,
/// ospa_<dataset>.png and tracks_<dataset>_<tracker>.png. False with `error` when a
/// file cannot be written.
bool write_tracking_outputs(const std::vector<DatasetRun>& runs, const TrackingEvalOptions& o,
                            const std::filesystem::path& out, std::string& error);
std::string tracking_json(const std::vector<DatasetRun>& runs, const TrackingEvalOptions& o);
std::string tracking_markdown(const std::vector<DatasetRun>& runs, const TrackingEvalOptions& o);
std::string tracking_run_json(const std::vector<DatasetRun>& runs);

}  // namespace carenav::eval
