#pragma once
// What a run produced, for the JSON summary, the human report and the tests.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "carenav/estimation/people/people_tracker.hpp"
#include "carenav/hal/sim/sim_world.hpp"
#include "carenav/rt/stages/planner_stage.hpp"
#include "carenav/rt/stages/sim_devices_stage.hpp"
#include "carenav/rt/telemetry/log_summary.hpp"

namespace carenav::rt {

struct Percentiles {
  double p50_ms = 0.0, p90_ms = 0.0, p99_ms = 0.0, max_ms = 0.0;
  std::uint64_t count = 0;
};
Percentiles percentiles_of(const LatencyHistogram& h);

/// One device's health at the end of a run (laser, drives, cameras).
struct DeviceReport {
  std::string name;
  std::string state;             ///< e.g. "operation_enabled", "ok", "stale", "fault"
  std::uint64_t samples = 0;     ///< scans, frames or feedback PDOs received
  double rate_hz = 0.0;          ///< measured over the run
  std::uint64_t drops = 0;       ///< lost or skipped samples
  std::uint64_t errors = 0;      ///< corrupt, malformed or failed I/O, counted and skipped
  std::string last_error;
  std::vector<std::pair<std::string, std::uint64_t>> counters;  ///< device-specific counters
};

/// The laser people tracker's statistics over the run (`pipeline` perception).
struct PeopleTrackerReport {
  bool enabled = false;           ///< false: oracle perception, no tracker ran
  std::string mode;               ///< phd_legs_clusters | phd_legs | nn_kalman
  bool map_registered = false;    ///< the static map's structure was removed
  estimation::people::PeopleTrackerStats stats;  ///< scans accepted / rejected by reason, bad beams
  estimation::people::PhdStats phd;
  estimation::people::LegDetectorStats legs;
  estimation::people::ClusterStats clusters;
  estimation::people::NnKalmanStats nn;
  std::size_t tracks = 0, components = 0;          ///< after the last scan
  std::size_t max_tracks = 0, max_components = 0;  ///< most after one scan
  std::uint64_t people_truncated = 0;              ///< tracks beyond estimation.max_people not given to the planner
};

struct RunResult {
  Outcome outcome = Outcome::Running;
  bool realtime = false;
  std::uint64_t seed = 0;
  std::string config_file;
  double sim_time_s = 0.0;       ///< controller time at the end
  double wall_time_s = 0.0;
  double time_to_goal_s = -1.0;  ///< -1 if the (last) goal was not reached
  double path_length_m = 0.0;
  double min_person_distance_m = 0.0;  ///< body to footprint; +inf encoded as -1 when nobody was met
  std::uint64_t goals_reached = 0;
  std::vector<hal::sim::CollisionEvent> collisions;
  Percentiles planner_cycle;
  Percentiles planner_wakeup;    ///< real-time mode only
  std::uint64_t planner_cycles = 0;
  std::uint64_t planner_overruns = 0;
  std::uint64_t planner_skipped_slots = 0;
  std::uint64_t drops_scans = 0, drops_wheel_states = 0, drops_fixes = 0;
  std::uint64_t watchdog_trips = 0;
  std::uint64_t stale_cycles = 0;
  std::uint64_t fallback_cycles = 0;
  std::uint64_t replans = 0;
  std::uint64_t overlay_refreshes = 0;  ///< overlay NFs checked against the current costmap
  std::uint64_t overlays_cleared = 0;   ///< of which the static NF came back
  std::uint64_t rejected_scans = 0, rejected_wheel_states = 0, rejected_fixes = 0;
  PeopleTrackerReport people_tracker;
  std::uint64_t command_hash = 0;
  std::string rt_settings;       ///< what the real-time settings achieved
  std::string safe_reason;       ///< SafeReason name if the safety latch was set, else empty
  std::string safe_detail;       ///< what latched it
  double safe_time_s = -1.0;     ///< controller time of the latch
  std::vector<DeviceReport> devices;
  SimRecording recording;        ///< ground truth for the picture
  telemetry::LogSummary log;     ///< --log: what the MCAP file holds (file empty without --log)
  std::vector<Goal> goals;
  Pose2 start;
};

}  // namespace carenav::rt
