#include "carenav/rt/emulated_drives.hpp"

#include <algorithm>

namespace carenav::rt {
namespace {

std::vector<hal::can::DriveEmulatorConfig> drive_configs(const DrivesConfig& c) {
  std::vector<hal::can::DriveEmulatorConfig> out(2, c.emulator);
  out[0].node_id = c.can.left_node_id;
  out[1].node_id = c.can.right_node_id;
  out[1].seed = c.emulator.seed + 1;  // independent frame-loss draws per drive
  for (auto& d : out) {
    d.counts_per_rev = c.can.counts_per_rev;
    d.gear_motor_revs = c.can.gear_motor_revs;
    d.gear_shaft_revs = c.can.gear_shaft_revs;
    d.velocity_unit = c.can.velocity_unit;
  }
  return out;
}

hal::can::VirtualBusConfig hub_config(const DrivesConfig& c) {
  hal::can::VirtualBusConfig h;
  h.seed = c.emulator.seed + 100;
  return h;
}

}  // namespace

EmulatedDrives::EmulatedDrives(const DrivesConfig& cfg)
    : cfg_(cfg), hub_(hub_config(cfg)), drives_(drive_configs(cfg)), sink_(128), faults_(cfg.faults) {
  node_ = hub_.connect_inprocess("emulated-drives");
  std::stable_sort(faults_.begin(), faults_.end(),
                   [](const DriveFaultEvent& a, const DriveFaultEvent& b) { return a.at_s < b.at_s; });
}

EmulatedDrives::~EmulatedDrives() = default;

std::unique_ptr<hal::can::CanTransport> EmulatedDrives::connect_controller() {
  return hub_.connect_inprocess("carenav");
}

void EmulatedDrives::apply_faults(TimeNs now) {
  while (next_fault_ < faults_.size() && from_seconds(faults_[next_fault_].at_s) <= now) {
    const DriveFaultEvent& f = faults_[next_fault_++];
    hal::can::DriveEmulator* d = drives_.find(static_cast<std::uint8_t>(f.node));
    if (f.kind == "overcurrent" && d) d->inject_overcurrent(now, sink_);
    else if (f.kind == "heartbeat_stop" && d) d->set_heartbeat_enabled(false);
    else if (f.kind == "heartbeat_resume" && d) d->set_heartbeat_enabled(true);
    else if (f.kind == "bus_off") hub_.set_bus_off(now);
    else if (f.kind == "recover") hub_.recover(now);
    else if (f.kind == "drop") hub_.set_drop_probability(f.value);
    else if (f.kind == "delay") hub_.set_delay(from_seconds(f.value));
  }
}

void EmulatedDrives::step(TimeNs now) {
  sink_.clear();
  apply_faults(now);
  hub_.pump(now);
  hal::can::RxFrame rx;
  while (node_->receive(rx) == hal::can::IoStatus::kOk) drives_.on_frame(rx.frame, now, sink_);
  drives_.step(now, sink_);
  for (std::size_t i = 0; i < sink_.size(); ++i) (void)node_->send(sink_[i]);  // bus-off: the drives' frames are lost
  hub_.pump(now);
}

WheelSpeeds EmulatedDrives::wheel_speeds() const {
  const double l = drives_[0].wheel_velocity();
  const double r = drives_[1].wheel_velocity();
  return {cfg_.can.invert_left ? -l : l, cfg_.can.invert_right ? -r : r};
}

}  // namespace carenav::rt
