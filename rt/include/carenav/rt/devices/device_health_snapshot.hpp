#pragma once
// What a device thread publishes for the others (DESIGN §3): a plain copy of its
// DeviceHealth plus a state, through an rt::Mailbox, so the main thread can
// report rate, drops and the last error and the planner can see staleness.
#include <cstdint>

#include "carenav/core/time.hpp"
#include "carenav/hal/device_health.hpp"

namespace carenav::rt {

enum class DeviceState : std::uint8_t {
  connecting,  ///< no frame yet (opening, connecting, starting up)
  streaming,   ///< frames arriving, the last within stale_periods periods
  stale,       ///< frames arrived before, none for stale_periods periods
  error,       ///< refused or failed for good (e.g. a beam-count mismatch); see health.last_error
};

/// "connecting" | "streaming" | "stale" | "error". Real-time safe.
const char* to_string(DeviceState s) noexcept;

struct DeviceHealthSnapshot {
  hal::DeviceHealth health;
  DeviceState state = DeviceState::connecting;
  TimeNs at = 0;                ///< host time the snapshot was taken
  TimeNs period = 0;            ///< the device's nominal frame period, ns
  std::uint64_t queue_drops = 0;  ///< of health.drops: dropped by the full sample queue

  /// Fresh data is flowing: the planner may use this sensor.
  bool usable() const { return state == DeviceState::streaming; }
};

/// The state from the health at `now`: error if `failed`, connecting before the
/// first frame, stale when the last frame is more than stale_periods periods old.
/// Real-time safe, deterministic.
DeviceState classify_device(const hal::DeviceHealth& h, TimeNs now, TimeNs period, int stale_periods,
                            bool failed) noexcept;

}  // namespace carenav::rt
