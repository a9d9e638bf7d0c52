#pragma once
// How the controller reaches its wheels (DESIGN §3, issue 3): through the CiA 402
// client on a CAN bus — the production path, also in simulation, where the bus is
// the in-process virtual bus and the drives are emulated — or, for tests of the
// planner alone, by commanding the simulated wheels directly.
#include <string>
#include <vector>

#include "carenav/core/validation.hpp"
#include "carenav/hal/can/cia402_client.hpp"
#include "carenav/hal/can/drive_emulator.hpp"

namespace carenav::rt {

/// A scheduled fault on the in-process bus or emulated drives (tests, demos).
struct DriveFaultEvent {
  double at_s = 0.0;     ///< controller time
  std::string kind;      ///< overcurrent | heartbeat_stop | heartbeat_resume | bus_off | recover | drop | delay
  int node = 0;          ///< overcurrent, heartbeat_*: the drive's node id
  double value = 0.0;    ///< drop: probability; delay: seconds
  void validate(Validator& v) const;
};

struct DrivesConfig {
  std::string backend = "can";    ///< "can" | "direct" (simulated wheels commanded without a bus)
  /// "inprocess" (virtual bus + emulated drives inside carenav; deterministic),
  /// "virtual:PATH" (a carenav-canbus hub) or "socketcan:IFNAME" (the robot).
  std::string bus = "inprocess";
  hal::can::DriveBusConfig can;             ///< node ids, scaling, mode, ramps, heartbeats, SYNC rate
  hal::can::DriveEmulatorConfig emulator;   ///< in-process drives (node_id set per wheel)
  std::vector<DriveFaultEvent> faults;      ///< in-process only

  bool external_bus() const { return backend == "can" && bus != "inprocess"; }
  void validate(Validator& v) const;
};

}  // namespace carenav::rt
