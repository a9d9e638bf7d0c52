#pragma once
// Time sources for the runtime (DESIGN §3). Stages never read the system clock:
// they get a Clock by reference, so the same loop runs on CLOCK_MONOTONIC in real
// mode and on a hand-advanced VirtualClock in simulation, replay and tests.
#include <atomic>

#include "carenav/core/time.hpp"

namespace carenav::rt {

class Clock {
 public:
  virtual ~Clock() = default;
  /// Current time in ns. real-time safe.
  virtual TimeNs now() const = 0;
  /// Blocks until absolute time t (real: clock_nanosleep TIMER_ABSTIME on
  /// CLOCK_MONOTONIC, EINTR-safe; virtual: no-op, returns immediately). real-time safe.
  virtual void sleep_until(TimeNs t) = 0;
};

/// CLOCK_MONOTONIC in ns: never steps with NTP or settimeofday.
class MonotonicClock final : public Clock {
 public:
  TimeNs now() const override;         ///< real-time safe (vDSO, no syscall)
  void sleep_until(TimeNs t) override;  ///< real-time safe; returns at once if t has passed
};

/// Time that moves only when the owner says so. now() may be read from any thread.
class VirtualClock final : public Clock {
 public:
  explicit VirtualClock(TimeNs start = 0) : now_(start) {}
  TimeNs now() const override { return now_.load(std::memory_order_acquire); }
  /// No-op: in simulation the scheduler, not the sleeper, decides when time moves.
  void sleep_until(TimeNs) override {}
  /// Moves time forward to t; a t earlier than now() is ignored (time never runs
  /// backwards). real-time safe.
  void advance_to(TimeNs t);

 private:
  std::atomic<TimeNs> now_;
};

}  // namespace carenav::rt
