#pragma once
// The queues and mailboxes that connect the stages (DESIGN §1). Capacities are
// compile-time; element buffers are sized from the configuration through the
// prototypes given at construction, so no push or publish allocates.
#include <memory>
#include <vector>

#include "carenav/core/depth_points_sample.hpp"
#include "carenav/core/diff_drive.hpp"
#include "carenav/core/people_sample.hpp"
#include "carenav/core/samples.hpp"
#include "carenav/estimation/world_snapshot.hpp"
#include "carenav/rt/doorbell.hpp"
#include "carenav/rt/mailbox.hpp"
#include "carenav/rt/devices/device_health_snapshot.hpp"
#include "carenav/rt/safety_latch.hpp"
#include "carenav/rt/spsc_queue.hpp"

namespace carenav::rt {

/// A wheel command as the actuation stage hands it to the drives.
struct WheelCommand {
  TimeNs stamp = 0;
  WheelSpeeds speeds;
};

struct Wiring {
  Wiring(const LaserScan& scan_prototype, const estimation::WorldSnapshot& snapshot_prototype)
      : scans(scan_prototype),
        people(PeopleObservation(snapshot_prototype.people.capacity())),
        snapshot(snapshot_prototype) {
    // Copies of the prototype lose the people's reserved capacity.
    const std::size_t max_people = snapshot_prototype.people.capacity();
    snapshot.for_each_slot([max_people](estimation::WorldSnapshot& s) { s.people.reserve(max_people); });
  }

  SpscQueue<LaserScan, 8> scans;               ///< HAL laser → estimation (0.2 s at 40 Hz)
  SpscQueue<WheelState, 64> wheel_states;      ///< HAL drives → estimation
  SpscQueue<LocalisationFix, 16> fixes;        ///< localisation → estimation
  SpscQueue<PeopleObservation, 4> people;      ///< simulator's people oracle → estimation (`oracle` perception)
  Doorbell estimation_bell;                    ///< rung after any push above
  Mailbox<estimation::WorldSnapshot> snapshot; ///< estimation → planner
  Mailbox<VelocityCommand> command;            ///< planner → actuation
  Mailbox<WheelCommand> wheel_command;         ///< actuation → drives (CAN or the simulated wheels)
  Mailbox<WheelCommand> wheel_feedback;        ///< drives' measured wheel speeds → the simulated body (CAN mode)
  SafetyLatch safety;                          ///< latched safe state, set by any stage
  /// Depth cameras → estimation, one queue per camera (one producer each); slots
  /// sized from each camera's prototype when the controller is built.
  std::vector<std::unique_ptr<SpscQueue<DepthPoints, 4>>> depth_points;
  Mailbox<DeviceHealthSnapshot> laser_health;  ///< real laser → main thread (reports)
  std::vector<std::unique_ptr<Mailbox<DeviceHealthSnapshot>>> depth_health;  ///< per camera → main thread

  std::uint64_t total_drops() const {
    std::uint64_t d = scans.drops() + wheel_states.drops() + fixes.drops() + people.drops();
    for (const auto& q : depth_points) d += q->drops();
    return d;
  }
};

}  // namespace carenav::rt
