#pragma once
// The whole controller's configuration: plain structs with defaults, filled from
// YAML by config_loader and validated as one (DESIGN §5, §6).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "carenav/core/pose.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/estimation/estimation_pipeline.hpp"
#include "carenav/hal/sim/sim_world.hpp"
#include "carenav/planning/dwa.hpp"
#include "carenav/rt/devices/sensors_config.hpp"
#include "carenav/rt/drives_config.hpp"
#include "carenav/rt/perception_config.hpp"
#include "carenav/rt/thread_settings.hpp"

namespace carenav::rt {

/// Timing and safety of the runtime (DESIGN §3).
struct RuntimeConfig {
  double planner_rate_hz = 10.0;       ///< fixed planner loop
  double drive_rate_hz = 100.0;        ///< actuation / command watchdog (the CAN thread's rate)
  double physics_rate_hz = 100.0;      ///< simulator integration step
  double wheel_state_rate_hz = 100.0;  ///< encoder feedback rate
  double snapshot_rate_hz = 20.0;      ///< estimation → planner snapshots (at most the laser rate)
  double log_grid_rate_hz = 1.0;       ///< --log: costmap, global path (and NF when it changed)
  double log_truth_rate_hz = 10.0;     ///< --log: simulator truth (pose, people)
  int max_consecutive_overruns = 3;    ///< planner overruns in a row → safe stop
  double command_timeout_periods = 2.0;  ///< planner command older than this many periods → ramp to zero
  double stale_laser_periods = 3.0;      ///< laser older than this many scan periods → zero velocity
  double ramp_decel_v = 1.0;           ///< m/s², deceleration used when ramping to zero
  double ramp_decel_w = 3.0;           ///< rad/s²
  /// End the run when the safety latch is set (simulation, tests). false on the
  /// robot: the process stays up in the safe state, reporting, until restarted by
  /// an operator — a restart by the service manager must not re-enable the drives.
  bool end_on_safe_state = true;
  ProcessSettings process;
  ThreadSettings planner_thread{"cn-planner", 0, {}};
  ThreadSettings estimation_thread{"cn-estimation", 0, {}};
  ThreadSettings drive_thread{"cn-drive", 0, {}};
  ThreadSettings sim_thread{"cn-sim", 0, {}};

  void validate(Validator& v) const;
};

/// One navigation goal in the map frame.
struct Goal {
  double x = 0.0;  ///< m
  double y = 0.0;  ///< m
};

struct ControllerConfig {
  std::filesystem::path source;  ///< the YAML file this came from (for messages)
  std::string mode = "sim";      ///< "sim": embedded simulator (the only backend until the HAL issue)
  std::uint64_t seed = 1;
  double duration_s = 120.0;     ///< simulated (or wall, in real time) seconds before the run ends
  std::filesystem::path map;     ///< ROS map_server YAML, resolved against the config's folder
  Pose2 start;                   ///< initial pose of the robot in map
  std::vector<Goal> goals;       ///< visited in order
  bool patrol = false;           ///< loop over goals until duration_s ends
  bool stop_on_collision = true; ///< end the run at the first collision
  bool write_png = true;         ///< picture next to the summary
  /// m added all round the robot's footprint for planning (not for the simulator's
  /// collision check): the laser sees people's legs, not their bodies, so the planner
  /// keeps this much more room than the bare footprint (Nav2's footprint_padding).
  double footprint_padding = 0.10;

  hal::sim::WorldConfig world;
  estimation::EstimationConfig estimation;
  planning::PlannerConfig planner;
  RuntimeConfig runtime;
  DrivesConfig drives;
  SensorsConfig sensors;  ///< real sensors (real time only); the simulator's otherwise
  PerceptionConfig perception;

  /// Checks every field and the cross-field rules (wheel speeds vs. velocity limits, …).
  void validate(Validator& v) const;
};

}  // namespace carenav::rt
