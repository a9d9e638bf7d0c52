#pragma once
// The simulated robot's drive hardware: two emulated CiA 402 drives on the
// in-process virtual CAN bus, stepped with the physics (DESIGN §3 order: … → CAN
// → physics), so every simulated run exercises the production CAN path — the
// controller's CiA 402 client talks to them through a bus node exactly as it talks
// to SocketCAN on the robot. Scheduled faults (over-current, heartbeat stop,
// bus-off, frame loss) are applied here at their controller time.
#include <cstddef>
#include <memory>
#include <vector>

#include "carenav/core/diff_drive.hpp"
#include "carenav/hal/can/drive_emulator.hpp"
#include "carenav/hal/can/virtual_bus_hub.hpp"
#include "carenav/rt/drives_config.hpp"

namespace carenav::rt {

class EmulatedDrives {
 public:
  /// Builds the hub, the two drives (node ids and scaling from `cfg.can`) and
  /// their bus node. Not real-time safe.
  explicit EmulatedDrives(const DrivesConfig& cfg);
  ~EmulatedDrives();

  /// A new node on the in-process bus for the controller's client. Call before
  /// the run. Not real-time safe.
  std::unique_ptr<hal::can::CanTransport> connect_controller();

  /// Applies due faults, moves frames (hub → drives → hub) and runs the drives'
  /// timers and motors up to `now`. Real-time safe.
  void step(TimeNs now);

  /// The wheels' actual angular velocities (rad/s, wheel direction). Real-time safe.
  WheelSpeeds wheel_speeds() const;
  const hal::can::DriveEmulator& drive(std::size_t wheel) const { return drives_[wheel]; }
  const hal::can::VirtualBusHub& hub() const { return hub_; }
  std::size_t faults_applied() const { return next_fault_; }

 private:
  void apply_faults(TimeNs now);

  DrivesConfig cfg_;
  hal::can::VirtualBusHub hub_;
  hal::can::DriveEmulatorSet drives_;
  std::unique_ptr<hal::can::CanTransport> node_;
  hal::can::FrameSink sink_;
  std::vector<DriveFaultEvent> faults_;  ///< sorted by time
  std::size_t next_fault_ = 0;
};

}  // namespace carenav::rt
