#include "carenav/rt/safety_latch.hpp"

#include <algorithm>
#include <cstring>

namespace carenav::rt {

const char* to_string(SafeReason r) {
  switch (r) {
    case SafeReason::kNone: return "none";
    case SafeReason::kPlannerOverruns: return "planner_overruns";
    case SafeReason::kDriveLost: return "drive_lost";
    case SafeReason::kDriveFault: return "drive_fault";
    case SafeReason::kBusOff: return "bus_off";
    case SafeReason::kDriveStartup: return "drive_startup";
    case SafeReason::kDeviceStale: return "device_stale";
  }
  return "?";
}

bool SafetyLatch::latch(SafeReason reason, const char* detail, TimeNs t) {
  int expected = kIdle;
  if (!state_.compare_exchange_strong(expected, kWriting, std::memory_order_acq_rel)) {
    later_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  // Only the winner writes; readers look only after kPublished (release below).
  reason_ = reason;
  time_ = t;
  const std::size_t n = detail ? std::min(std::strlen(detail), detail_.size() - 1) : 0;
  if (n > 0) std::memcpy(detail_.data(), detail, n);
  detail_[n] = '\0';
  state_.store(kPublished, std::memory_order_release);
  return true;
}

}  // namespace carenav::rt
