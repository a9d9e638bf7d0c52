#pragma once
// The simulated world: map, robot, people and sensors, stepped by the caller's
// virtual clock. Plain deterministic algorithm (DESIGN §1): no threads, no clocks,
// no I/O after construction. Contacts are recorded, not resolved: the robot and
// people pass through walls and each other, so a scenario runner decides what a
// collision ends.
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "carenav/core/grid.hpp"
#include "carenav/core/random.hpp"
#include "carenav/core/samples.hpp"
#include "carenav/hal/sim/collision.hpp"
#include "carenav/hal/sim/contact.hpp"
#include "carenav/hal/sim/crowd.hpp"
#include "carenav/hal/sim/laser_model.hpp"
#include "carenav/hal/sim/replay.hpp"
#include "carenav/hal/sim/robot_model.hpp"
#include "carenav/hal/sim/trajectory_csv.hpp"
#include "carenav/hal/sim/walker.hpp"
#include "carenav/hal/sim/world_config.hpp"
#include "carenav/hal/sim/ziggurat.hpp"

namespace carenav::hal::sim {

class SimWorld {
 public:
  /// Validates the config (ConfigError listing every broken rule), loads the replay
  /// files (ConfigError with file:line, the value and the rule for a bad row), and
  /// forks one random stream per source from `seed`: laser, odometry,
  /// localisation, then one per person (walkers, replayed tracks, crowd agents),
  /// so adding a person leaves the sensor streams unchanged. Builds the crowd's
  /// wall field when there are crowd agents. Time starts at 0. Not real-time safe.
  SimWorld(OccupancyGrid map, const WorldConfig& cfg, Pose2 X_map_base_start, std::uint64_t seed);

  /// Wheel speed targets (rad/s), clamped to ±max_wheel_speed. Real-time safe.
  void set_wheel_command(const WheelSpeeds& cmd);
  /// Advances by dt (> 0; otherwise ignored and counted): wheels slew at
  /// max_wheel_accel, the pose is integrated exactly along arcs, walkers' triggers
  /// see the moved robot, people move (the crowd in its own fixed steps), and
  /// contacts (footprint vs occupied cells, footprint vs body discs) are detected;
  /// an episode of contact is reported once when it starts. Real-time safe.
  void step(TimeNs dt);
  TimeNs now() const { return now_; }

  /// The scan at now() (all beams at one instant), stamp now() and increasing seq.
  /// Real-time safe when `out` comes from make_scan_prototype().
  void scan(LaserScan& out);
  /// Not real-time safe (allocates the ranges).
  LaserScan make_scan_prototype() const { return laser_.make_scan_prototype(); }
  /// Accumulated wheel angles and speeds with encoder slip noise. Real-time safe.
  WheelState wheel_state();
  /// True pose plus Gaussian noise, with the configured covariance. Real-time safe.
  LocalisationFix localisation_fix();

  const Pose2& robot_pose() const { return robot_.pose(); }
  Twist2 robot_twist() const { return robot_.twist(); }
  WheelSpeeds wheel_speeds() const { return robot_.wheel_speeds(); }
  /// Everyone, active or not, with their legs placed for now(). Real-time safe.
  std::span<const PersonState> people() const {
    refresh_legs();
    return people_;
  }
  /// The first max_collision_events episodes.
  std::span<const CollisionEvent> collisions() const { return collisions_; }
  /// Every episode, including those beyond the cap.
  std::uint64_t collision_count() const { return collision_count_; }
  /// Minimum so far over time and active people of (centre distance − person
  /// radius − footprint radius), m; +inf before any person was active.
  double min_person_distance() const { return min_person_distance_; }
  /// Steps ignored for dt <= 0, and non-finite wheel commands replaced by 0.
  std::uint64_t rejected_steps() const { return rejected_steps_; }
  std::uint64_t rejected_commands() const { return robot_.rejected_commands(); }

  const OccupancyGrid& map() const { return map_; }
  const WorldConfig& config() const { return cfg_; }

 private:
  struct PersonSource {
    int walker = -1;           ///< index into walkers_, or -1
    int replay = -1;           ///< index into replays_, or -1
    int crowd = -1;            ///< agent index in crowd_, or -1
    double phase_offset = 0.0; ///< gait phase at distance 0, in cycles
    double stride_scale = 1.0;
  };
  void observe_robot();
  void update_people();
  /// Places the legs of every person for now() if a step moved them since. Legs
  /// only matter to the laser and to readers of people(), so steps skip them.
  void refresh_legs() const;
  void detect_contacts();
  void record(CollisionKind kind, std::uint32_t person_id);

  OccupancyGrid map_;
  WorldConfig cfg_;
  ZigguratNormal normal_;
  LaserModel laser_;
  WallContact walls_;
  DiffDriveRobot robot_;
  Rng master_;  ///< forks the per-source streams, in declaration order
  Rng rng_laser_;
  WheelEncoders encoders_;  ///< owns the odometry stream
  Rng rng_localisation_;
  std::vector<Walker> walkers_;
  std::vector<ReplayTrack> replays_;
  SocialForceCrowd crowd_;
  std::vector<PersonSource> sources_;
  mutable std::vector<PersonState> people_;  ///< legs refreshed lazily (single-threaded, like all of SimWorld)
  std::vector<MotionSample> motion_;          ///< per person at now(), input to the legs
  mutable bool legs_stale_ = true;
  std::vector<std::uint8_t> person_contact_;  ///< 1 while in contact with person i
  bool wall_contact_ = false;
  std::vector<CollisionEvent> collisions_;  ///< capacity max_collision_events
  std::uint64_t collision_count_ = 0;
  std::uint64_t rejected_steps_ = 0;
  std::uint64_t scan_seq_ = 0;
  double min_person_distance_ = std::numeric_limits<double>::infinity();
  TimeNs now_ = 0;
};

}  // namespace carenav::hal::sim
