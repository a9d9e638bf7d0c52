#pragma once
// Actuation: turns the planner's velocity command into wheel speeds at the drive
// rate, with the command watchdog of DESIGN §3 — a command older than the timeout
// is replaced by a ramp to zero — and the latched safe stop.
#include <atomic>
#include <cstdint>

#include "carenav/core/diff_drive.hpp"
#include "carenav/rt/stage.hpp"
#include "carenav/rt/wiring.hpp"

namespace carenav::rt {

struct DriveStageConfig {
  DiffDriveGeometry wheels;
  TimeNs period = 10'000'000;
  TimeNs command_timeout = 200'000'000;
  double decel_v = 1.0;  ///< m/s² while ramping to zero
  double decel_w = 3.0;  ///< rad/s²
};

class DriveStage final : public Stage {
 public:
  DriveStage(Wiring& wiring, const DriveStageConfig& cfg) : wiring_(wiring), cfg_(cfg) {}
  const char* name() const override { return "drive"; }
  /// Real-time safe.
  void tick(TimeNs now) override;

  /// The wheels ramp to zero and stay there once the wiring's safety latch is set.
  bool safe_stopped() const { return wiring_.safety.latched(); }
  std::uint64_t watchdog_trips() const { return watchdog_trips_.load(std::memory_order_relaxed); }
  const Twist2& applied() const { return applied_; }

 private:
  Wiring& wiring_;
  DriveStageConfig cfg_;
  Twist2 applied_;
  bool timed_out_ = false;
  std::atomic<std::uint64_t> watchdog_trips_{0};
};

}  // namespace carenav::rt
