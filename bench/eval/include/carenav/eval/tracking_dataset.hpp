#pragma once
// A laser people-tracking data set folder (`carenav-eval tracking`, issue 5), in the
// format of /work/shared/data/laser (shared data README §3a). Every CSV may also be
// gzip-compressed (<name>.csv.gz); '#' lines are comments.
//   scan_geometry.txt   required: "key: value" lines frame_id, num_ranges,
//                       angle_min, angle_increment, range_min, range_max, scan_time
//   scans.csv           required: t_s,stamp_s,r0..r(N-1); stamps strictly increasing
//   odom.csv            optional: t_s,stamp_s,x,y,yaw,vx,wz (odom -> base_link);
//                       stamps strictly increasing. Without it the tracker works
//                       in the laser frame.
//   frames.txt          optional: rows "parent child x y z qx qy qz qw roll pitch yaw";
//                       base_link -> <frame_id> is the laser mount (identity when
//                       absent); map -> odom registers the map to the odometry.
//   people_gt.csv       optional: t_s,id,x,y,frame,scan_index; frame = frame_id
//                       (positions in the laser frame at that scan)
//   annotated_scans.csv optional: scan_index; every annotated scan, including those
//                       with nobody. Absent: the scans with people_gt rows.
//   *.yaml              optional: a map_server map, used as static structure only
//                       when frames.txt registers it (map -> odom).
// Frame names match with or without a leading '/'. Bad rows and inconsistent
// geometry throw ConfigError "<file>:<line>: <what>".
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "carenav/core/grid.hpp"
#include "carenav/core/pose.hpp"

namespace carenav::eval {

struct TrackingAnnotation {
  std::int64_t id = 0;
  double x = 0.0, y = 0.0;  ///< m, laser frame at the scan
  std::size_t scan = 0;     ///< 0-based scan row
};

struct TrackingOdomSample {
  double stamp = 0.0;  ///< s, header stamp
  Pose2 X_odom_base;
};

struct TrackingDataset {
  std::string name;  ///< folder name
  std::filesystem::path dir;

  std::string laser_frame;  ///< frame_id, without a leading '/'
  std::size_t beams = 0;
  double angle_min = 0.0, angle_increment = 0.0;  ///< rad
  double range_min = 0.0, range_max = 0.0;        ///< m
  double scan_time = 0.0;                         ///< s
  std::vector<double> scan_t;      ///< record time per scan (s)
  std::vector<double> scan_stamp;  ///< header stamp per scan (s)
  std::vector<float> ranges;       ///< scans × beams

  std::vector<TrackingOdomSample> odom;  ///< empty: no odometry
  Pose2 X_base_laser;                    ///< identity when frames.txt gives none
  bool has_mount = false;

  std::optional<OccupancyGrid> map;  ///< only a registered map
  Pose2 X_odom_map;                  ///< map registration (with `map`)
  std::filesystem::path map_file;    ///< the map found (registered or not)

  std::vector<TrackingAnnotation> people;    ///< sorted by scan
  std::vector<std::size_t> annotated_scans;  ///< sorted, unique
  bool annotated_list_given = false;         ///< annotated_scans.csv was present

  std::vector<std::string> notes;  ///< what was absent or ignored, for the report

  std::size_t size() const { return scan_t.size(); }
  const float* scan(std::size_t i) const { return ranges.data() + i * beams; }
  bool has_odom() const { return !odom.empty(); }
  /// Odometry pose at `stamp`, linearly interpolated (yaw on the short arc);
  /// nullopt outside the odometry's time span by more than `tolerance` s (clamped
  /// inside it).
  std::optional<Pose2> odom_at(double stamp, double tolerance = 0.1) const;
  /// Number of distinct annotated ids.
  std::size_t person_ids() const;
};

/// Loads a data set folder. Throws ConfigError naming the file and line. Not
/// real-time safe.
TrackingDataset load_tracking_dataset(const std::filesystem::path& dir);

/// `dir/<stem>.csv.gz` when it exists, else `dir/<stem>.csv` when it exists, else nullopt.
std::optional<std::filesystem::path> find_csv(const std::filesystem::path& dir, const std::string& stem);

}  // namespace carenav::eval
