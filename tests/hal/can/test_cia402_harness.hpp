#pragma once
// A direct client ↔ emulator exchange for the CiA 402 tests: time advances in
// fixed steps passed to both sides; frames between them can be dropped or
// rewritten (the fault-injection fake of DESIGN §6). Deterministic (seeded).
#include <functional>
#include <vector>

#include "carenav/core/random.hpp"
#include "carenav/hal/can/cia402_client.hpp"
#include "carenav/hal/can/drive_emulator.hpp"

namespace carenav::hal::can::testing {

inline DriveBusConfig test_bus_config() {
  DriveBusConfig c;
  c.left_node_id = 1;
  c.right_node_id = 2;
  return c;
}

inline std::vector<DriveEmulatorConfig> test_drive_configs(std::uint64_t seed = 1) {
  DriveEmulatorConfig a;
  a.node_id = 1;
  a.seed = seed;
  DriveEmulatorConfig b = a;
  b.node_id = 2;
  b.seed = seed + 1;
  return {a, b};
}

struct Harness {
  explicit Harness(const DriveBusConfig& bus = test_bus_config(),
                   const std::vector<DriveEmulatorConfig>& drives_cfg = test_drive_configs())
      : client(bus), drives(drives_cfg) {}

  Cia402Client client;
  DriveEmulatorSet drives;
  FrameSink client_out{64};
  FrameSink drive_out{512};
  Rng rng{42};
  TimeNs now = 0;
  TimeNs dt = kNsPerMillisecond;
  double drop_to_drives = 0.0;  ///< probability a client frame is lost
  double drop_to_client = 0.0;  ///< probability a drive frame is lost
  bool client_silent = false;   ///< nothing the client sends reaches the drives
  /// Return false to drop; may rewrite the frame. Unset = pass.
  std::function<bool(can_frame&)> to_drives_filter;
  std::function<bool(can_frame&)> to_client_filter;
  std::uint64_t dropped = 0;

  void deliver() {
    for (int round = 0; round < 8 && (!client_out.empty() || !drive_out.empty()); ++round) {
      for (const can_frame& f0 : client_out) {
        can_frame f = f0;
        if (client_silent) continue;
        if (drop_to_drives > 0.0 && rng.uniform() < drop_to_drives) {
          ++dropped;
          continue;
        }
        if (to_drives_filter && !to_drives_filter(f)) continue;
        drives.on_frame(f, now, drive_out);
      }
      client_out.clear();
      // Copy out: the client does not emit from on_frame, but be safe.
      for (const can_frame& f0 : drive_out) {
        can_frame f = f0;
        if (drop_to_client > 0.0 && rng.uniform() < drop_to_client) {
          ++dropped;
          continue;
        }
        if (to_client_filter && !to_client_filter(f)) continue;
        client.on_frame(RxFrame{f, now});
      }
      drive_out.clear();
    }
  }

  void tick() {
    now += dt;
    drives.step(now, drive_out);
    deliver();
    client.step(now, client_out);
    deliver();
  }

  void run_for(double seconds) {
    const TimeNs end = now + from_seconds(seconds);
    while (now < end) tick();
  }

  template <class Pred>
  bool run_until(Pred pred, double max_seconds) {
    const TimeNs end = now + from_seconds(max_seconds);
    while (now < end) {
      tick();
      if (pred()) return true;
    }
    return false;
  }

  bool start_and_wait_operational(double max_seconds = 3.0) {
    client.start(now);
    return run_until([this] { return client.operational(); }, max_seconds);
  }
};

}  // namespace carenav::hal::can::testing
