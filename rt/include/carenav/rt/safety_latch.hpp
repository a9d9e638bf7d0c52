#pragma once
// The controller's latched safe state (DESIGN §3): the first stage that finds a
// condition the robot must not drive through (drive fault, heartbeat loss, bus-off,
// planner overruns) latches it with a reason; the wheels ramp to zero and stay
// there until the process restarts. Later latches are counted, not recorded, so
// the report names the cause, not its consequences.
#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "carenav/core/time.hpp"

namespace carenav::rt {

enum class SafeReason : std::uint8_t {
  kNone,
  kPlannerOverruns,   ///< N consecutive planner overruns
  kDriveLost,         ///< a drive's heartbeat stopped
  kDriveFault,        ///< EMCY or the drive entered Fault
  kBusOff,            ///< the CAN controller (or the virtual bus) went bus-off
  kDriveStartup,      ///< the drives could not be configured or enabled
  kDeviceStale,       ///< a sensor stopped delivering for longer than allowed
};
const char* to_string(SafeReason r);

class SafetyLatch {
 public:
  /// Latches `reason` with a human-readable detail at time `t` unless already
  /// latched. Returns true for the first latch. Real-time safe, any thread.
  bool latch(SafeReason reason, const char* detail, TimeNs t);

  [[nodiscard]] bool latched() const { return state_.load(std::memory_order_acquire) == kPublished; }
  /// Valid once latched() is true.
  [[nodiscard]] SafeReason reason() const { return latched() ? reason_ : SafeReason::kNone; }
  [[nodiscard]] TimeNs time() const { return time_; }
  [[nodiscard]] std::string detail() const { return latched() ? std::string(detail_.data()) : std::string(); }
  /// Latch attempts after the first (follow-on conditions).
  [[nodiscard]] std::uint64_t later_attempts() const { return later_.load(std::memory_order_relaxed); }

 private:
  static constexpr int kIdle = 0, kWriting = 1, kPublished = 2;
  std::atomic<int> state_{kIdle};
  std::atomic<std::uint64_t> later_{0};
  SafeReason reason_ = SafeReason::kNone;
  TimeNs time_ = 0;
  std::array<char, 160> detail_{};
};

}  // namespace carenav::rt
