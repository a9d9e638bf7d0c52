#include "carenav/rt/devices/device_health_snapshot.hpp"

namespace carenav::rt {

const char* to_string(DeviceState s) noexcept {
  switch (s) {
    case DeviceState::connecting: return "connecting";
    case DeviceState::streaming: return "streaming";
    case DeviceState::stale: return "stale";
    case DeviceState::error: return "error";
  }
  return "?";
}

DeviceState classify_device(const hal::DeviceHealth& h, TimeNs now, TimeNs period, int stale_periods,
                            bool failed) noexcept {
  if (failed) return DeviceState::error;
  if (h.last_frame_time == hal::DeviceHealth::kNever) return DeviceState::connecting;
  return h.stale(now, period, stale_periods) ? DeviceState::stale : DeviceState::streaming;
}

}  // namespace carenav::rt
