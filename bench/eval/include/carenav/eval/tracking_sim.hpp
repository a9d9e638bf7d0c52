#pragma once
// `carenav-eval tracking-sim`: simulated laser data sets with truth for the
// tracking evaluation (issue 5). ETH/UCY trajectories are replayed by the
// simulator (hal/sim: replayed tracks, two swinging legs per person, the laser
// model's ray casting and noise) around a standing or moving robot, and written
// as a data-set folder in the real recording's format (shared data README §3a):
// scan_geometry.txt, scans.csv[.gz], odom.csv, frames.txt, people_gt.csv and
// annotated_scans.csv. Every scan is annotated. Deterministic from the seed.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "carenav/core/pose.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/hal/sim/laser_model.hpp"
#include "carenav/hal/sim/person.hpp"

namespace carenav::eval {

enum class RobotPath : std::uint8_t { kStanding, kLine, kCircle };
enum class OdomSource : std::uint8_t { kEncoders, kExact };

struct TrackingSimConfig {
  std::string name;                    ///< folder name under the output folder
  std::filesystem::path trajectories;  ///< `t_s,id,x_m,y_m` CSV (shared data pedestrians/)
  std::filesystem::path map;           ///< map_server YAML in the scene frame; empty = open space
  double start_s = 0.0;                ///< s, file time replayed at sim time 0 (copy 0)
  double duration_s = 60.0;            ///< s of simulated time written
  /// Overlaid copies of the file, to reach crowds the file never has: copy k
  /// replays file time start_s + k·copy_shift_s onwards, enters at sim time
  /// k·copy_stagger_s (so the count of people ramps up over the run) and is
  /// rotated by k·copy_rotation_rad about the scene centre (so copies do not walk
  /// the same lanes). Copies do not see each other: people may pass through people.
  int copies = 1;
  double copy_shift_s = 60.0;      ///< s of file time between copies
  double copy_stagger_s = 0.0;     ///< s of sim time between the copies' entries
  double copy_rotation_rad = 0.0;  ///< rad between copies
  /// The scene frame: p_scene = R(rotation) (p_file − centre). The robot's path and
  /// the map are in the scene frame.
  double rotation_rad = 0.0;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< m, file frame
  bool auto_centre = true;  ///< centre = mean position of the file's samples in [start_s, start_s + duration_s]

  RobotPath path = RobotPath::kStanding;
  Pose2 robot_start{0.0, 0.0, 0.0};  ///< standing and line: the pose in the scene frame
  double speed = 0.5;                ///< m/s, line and circle
  double circle_radius = 3.0;        ///< m, circle about the scene origin, counter-clockwise, starting at (r, 0)
  OdomSource odom = OdomSource::kEncoders;  ///< encoders: wheel odometry from the simulator's noisy encoders

  double scan_rate_hz = 10.0;   ///< Hz, scans written
  double odom_rate_hz = 100.0;  ///< Hz, simulation step and odometry rows
  hal::sim::LaserModelConfig laser;  ///< 1081 beams, 270°, 30 m, σ 1 cm, 0.2 % dropouts, 0.2 m ahead of base_link
  hal::sim::PersonBodyConfig body;
  int min_visible_beams = 3;    ///< a person is annotated when at least this many beams hit one of its legs first
  bool include_occluded = false;  ///< annotate everyone in range and field of view, visible or not
  bool gzip = false;              ///< scans.csv.gz instead of scans.csv
  std::uint64_t seed = 1;

  void validate(Validator& v) const;
};

/// One person's truth at one scan, laser frame.
struct PersonInView {
  std::uint32_t id = 0;          ///< simulator person id (unique over copies)
  Eigen::Vector2d p_laser = Eigen::Vector2d::Zero();  ///< m, body centre
  int beams_hit = 0;             ///< beams whose first (noise-free) return is one of its legs
  bool in_range_fov = false;     ///< centre within range_max and the field of view
};

/// People in range and field of view at this instant, with the beams on their
/// legs. `true_ranges` are the noise-free ranges of the scan taken from
/// X_map_laser with these people (+inf for no return), `scan_angles` the beam
/// angles in the laser frame.
std::vector<PersonInView> people_in_view(const Pose2& X_map_laser, std::span<const hal::sim::PersonState> people,
                                         const hal::sim::PersonBodyConfig& body,
                                         const hal::sim::LaserModelConfig& laser, std::span<const double> scan_angles,
                                         std::span<const float> true_ranges);

struct TrackingSimSummary {
  std::filesystem::path folder;
  std::size_t scans = 0;
  std::size_t gt_rows = 0;
  std::size_t people_replayed = 0;
  int min_in_view = 0, max_in_view = 0;  ///< annotated people per scan
  double mean_in_view = 0.0;
  std::vector<std::size_t> histogram;    ///< scans by annotated people: [0,5), [5,10), ... [40, ∞)
  /// Robot contact episodes with people or walls (SimWorld): replayed people do not avoid the
  /// robot, so some walk through it; they stay in the data as the laser sees them.
  std::uint64_t contacts = 0;
};

/// Simulates and writes `out_dir / cfg.name`. Throws ConfigError (bad config,
/// missing or bad trajectory file, a window with no samples) or
/// std::runtime_error (cannot write). Not real-time safe.
TrackingSimSummary write_tracking_sim(const TrackingSimConfig& cfg, const std::filesystem::path& out_dir);

/// The six default data sets: biwi_eth, biwi_hotel, crowds_zara01, each with the
/// robot standing and moving (circle at 0.5 m/s), found in `pedestrians_dir`.
std::vector<TrackingSimConfig> tracking_sim_presets(const std::filesystem::path& pedestrians_dir);

/// The subcommand: parses `args` (after `tracking-sim`), writes the folders,
/// prints a summary. Returns the exit status (0, 1 failure, 2 usage/config error).
int run_tracking_sim(const std::vector<std::string>& args, const std::filesystem::path& data_dir);
std::string tracking_sim_usage();

}  // namespace carenav::eval
