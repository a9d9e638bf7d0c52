#include "carenav/rt/controller_config.hpp"

#include <string>

#include "carenav/planning/planner_registry.hpp"

namespace carenav::rt {

void DriveFaultEvent::validate(Validator& v) const {
  static constexpr const char* kKinds[] = {"overcurrent", "heartbeat_stop", "heartbeat_resume", "bus_off",
                                           "recover",     "drop",           "delay"};
  bool known = false;
  for (const char* k : kKinds) known = known || kind == k;
  v.check(known, "kind", kind,
          "must be one of overcurrent, heartbeat_stop, heartbeat_resume, bus_off, recover, drop, delay");
  v.check(at_s >= 0.0, "at_s", at_s, "must be >= 0 s");
  const bool per_node = kind == "overcurrent" || kind == "heartbeat_stop" || kind == "heartbeat_resume";
  v.check(!per_node || (node >= 1 && node <= 127), "node", node, "must be a drive's node id in [1, 127]");
  v.check(kind != "drop" || (value >= 0.0 && value <= 1.0), "value", value, "must be a probability in [0, 1]");
  v.check(kind != "delay" || (value >= 0.0 && value <= 1.0), "value", value, "must be a delay in [0, 1] s");
}

void DrivesConfig::validate(Validator& v) const {
  v.check(backend == "can" || backend == "direct", "backend", backend, "must be \"can\" or \"direct\"");
  const bool known_bus = bus == "inprocess" || (bus.rfind("virtual:", 0) == 0 && bus.size() > 8) ||
                         (bus.rfind("socketcan:", 0) == 0 && bus.size() > 10);
  v.check(known_bus, "bus", bus, "must be inprocess, virtual:<socket path> or socketcan:<interface>");
  if (backend != "can") return;
  can.validate(v);  // its keys are the YAML keys under drives
  if (bus == "inprocess") {
    v.nested("emulator", emulator);
    for (std::size_t i = 0; i < faults.size(); ++i) {
      v.nested("faults[" + std::to_string(i) + "]", faults[i]);
      const bool per_node = faults[i].kind == "overcurrent" || faults[i].kind.rfind("heartbeat", 0) == 0;
      v.check(!per_node || faults[i].node == can.left_node_id || faults[i].node == can.right_node_id,
              "faults[" + std::to_string(i) + "].node", faults[i].node, "must be the left or the right drive's node id");
    }
  } else {
    v.check(faults.empty(), "faults", faults.size(),
            "only apply to the in-process bus (inject faults with carenav-canbus --ctl or carenav-drive-emulator)");
  }
}

void RuntimeConfig::validate(Validator& v) const {
  v.check(planner_rate_hz > 0.0 && planner_rate_hz <= 100.0, "planner_rate_hz", planner_rate_hz, "must be in (0, 100] Hz");
  v.check(drive_rate_hz >= planner_rate_hz && drive_rate_hz <= 1000.0, "drive_rate_hz", drive_rate_hz,
          "must be in [planner_rate_hz, 1000] Hz");
  v.check(physics_rate_hz >= planner_rate_hz && physics_rate_hz <= 10000.0, "physics_rate_hz", physics_rate_hz,
          "must be in [planner_rate_hz, 10000] Hz");
  v.check(wheel_state_rate_hz > 0.0 && wheel_state_rate_hz <= physics_rate_hz, "wheel_state_rate_hz",
          wheel_state_rate_hz, "must be in (0, physics_rate_hz] Hz");
  v.check(snapshot_rate_hz >= planner_rate_hz, "snapshot_rate_hz", snapshot_rate_hz, "must be >= planner_rate_hz");
  v.check(log_grid_rate_hz > 0.0 && log_grid_rate_hz <= planner_rate_hz, "log_grid_rate_hz", log_grid_rate_hz,
          "must be in (0, planner_rate_hz] Hz");
  v.check(log_truth_rate_hz > 0.0 && log_truth_rate_hz <= 100.0, "log_truth_rate_hz", log_truth_rate_hz,
          "must be in (0, 100] Hz");
  v.check(max_consecutive_overruns >= 1, "max_consecutive_overruns", max_consecutive_overruns, "must be >= 1");
  v.check(command_timeout_periods >= 1.0, "command_timeout_periods", command_timeout_periods, "must be >= 1");
  v.check(stale_laser_periods >= 1.0, "stale_laser_periods", stale_laser_periods, "must be >= 1");
  v.check(ramp_decel_v > 0.0, "ramp_decel_v", ramp_decel_v, "must be > 0 m/s²");
  v.check(ramp_decel_w > 0.0, "ramp_decel_w", ramp_decel_w, "must be > 0 rad/s²");
  v.nested("threads.planner", planner_thread);
  v.nested("threads.estimation", estimation_thread);
  v.nested("threads.drive", drive_thread);
  v.nested("threads.sim", sim_thread);
}

void ControllerConfig::validate(Validator& v) const {
  v.check(mode == "sim", "mode", mode, "must be \"sim\" (the hardware backend lands with the HAL issue)");
  v.check(duration_s > 0.0 && duration_s <= 7.0 * 24.0 * 3600.0, "duration_s", duration_s, "must be in (0, 604800] s");
  v.check(footprint_padding >= 0.0 && footprint_padding <= 1.0, "footprint_padding", footprint_padding,
          "must be in [0, 1] m");
  v.check(!goals.empty(), "goals", goals.size(), "must list at least one goal");
  v.check(!patrol || goals.size() >= 2, "patrol", patrol, "needs at least two goals to travel between");
  v.nested("robot", world.robot);
  v.nested("laser", world.laser);
  v.nested("localisation", world.localisation);
  for (std::size_t i = 0; i < world.walkers.size(); ++i) v.nested("people.walkers[" + std::to_string(i) + "]", world.walkers[i]);
  for (std::size_t i = 0; i < world.replays.size(); ++i) v.nested("people.replays[" + std::to_string(i) + "]", world.replays[i]);
  v.nested("people.crowd", world.crowd);
  v.check(world.max_people >= static_cast<int>(world.walkers.size() + world.crowd.agents.size()), "people.max_people",
          world.max_people,
          "must be >= the number of walkers and crowd agents (" +
              std::to_string(world.walkers.size() + world.crowd.agents.size()) + ")");
  v.nested("estimation", estimation);
  v.nested("planner", planner);
  v.nested("runtime", runtime);
  v.nested("drives", drives);
  v.nested("sensors", sensors);
  v.nested("perception", perception);
  if (const auto* pv = planning::find_planner_variant(planner.variant); pv && pv->needs_people) {
    v.check(perception.provides_people(), "planner.variant", planner.variant,
            "needs people's positions and velocities, which perception.mode " + perception.mode + " does not give");
  }
  if (sensors.laser.is_scip()) {
    v.check(estimation.costmap.max_beams >= sensors.laser.expected_beams, "sensors.laser.expected_beams",
            sensors.laser.expected_beams, "must be <= estimation.costmap.max_beams");
  }
  if (drives.backend == "can") {
    v.check(drives.can.sync_rate <= runtime.drive_rate_hz, "drives.sync_rate", drives.can.sync_rate,
            "must be <= runtime.drive_rate_hz (the CAN thread emits at most one SYNC per cycle)");
  }

  // Cross-field rules: the planner may only ask for what the wheels can give.
  const auto& wh = world.robot.wheels;
  if (wh.wheel_radius > 0.0) {
    const double wheel_for_v = planner.dwa.v_max / wh.wheel_radius;
    v.check(wheel_for_v <= world.robot.max_wheel_speed, "planner.dwa.v_max", planner.dwa.v_max,
            "needs " + std::to_string(wheel_for_v) + " rad/s at the wheels, above robot.max_wheel_speed");
    const double wheel_for_w = planner.dwa.w_max * 0.5 * wh.track_width / wh.wheel_radius;
    v.check(wheel_for_w <= world.robot.max_wheel_speed, "planner.dwa.w_max", planner.dwa.w_max,
            "needs " + std::to_string(wheel_for_w) + " rad/s at the wheels, above robot.max_wheel_speed");
  }
  const double scan_period = world.laser.rate_hz > 0.0 ? 1.0 / world.laser.rate_hz : 0.0;
  v.check(scan_period * runtime.stale_laser_periods < 1.0, "runtime.stale_laser_periods", runtime.stale_laser_periods,
          "times the scan period must stay under 1 s");
  v.check(estimation.costmap.size_x >= 2.0 * planner.global.lookahead, "estimation.costmap.size_x",
          estimation.costmap.size_x, "must be at least twice planner.global.lookahead");
}

}  // namespace carenav::rt
