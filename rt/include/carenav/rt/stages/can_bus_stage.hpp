#pragma once
// The CAN thread's work (DESIGN §3): moves frames between the CiA 402 client and
// its transport, hands the actuation stage's wheel targets to the drives, turns
// the drives' feedback into wheel odometry, and latches the safe state when the
// client reports drive loss, a drive fault or a bus failure. The SYNC clock is the
// client's, driven by this stage's period (the drive rate, 100 Hz by default).
#include <atomic>
#include <cstdint>
#include <string>

#include "carenav/hal/can/cia402_client.hpp"
#include "carenav/rt/stage.hpp"
#include "carenav/rt/wiring.hpp"

namespace carenav::rt {

struct CanBusCounters {
  std::uint64_t rx_frames = 0;
  std::uint64_t tx_frames = 0;
  std::uint64_t tx_failed = 0;      ///< send refused (buffer full, bus-off, closed)
  std::uint64_t error_frames = 0;   ///< CAN_ERR_FLAG frames from the transport
  std::uint64_t wheel_states = 0;   ///< odometry samples pushed
};

class CanBusStage final : public Stage {
 public:
  /// The client and transport outlive the stage. Not real-time safe.
  CanBusStage(Wiring& wiring, hal::can::Cia402Client& client, hal::can::CanTransport& transport);
  const char* name() const override { return "can"; }
  /// One CAN cycle: receive, command, step the client (SYNC, RPDOs, heartbeat),
  /// send, odometry, safety. Real-time safe.
  void tick(TimeNs now) override;

  /// Asks for the orderly end: once the wheels have been ramped to zero by the
  /// actuation stage, the drives are disabled (ramp, then shutdown). Any thread.
  void request_disable() { disable_requested_.store(true, std::memory_order_release); }
  /// True once both drives reached Operation enabled at least once. Any thread.
  bool enabled_once() const { return enabled_once_.load(std::memory_order_acquire); }
  /// True when the drives are disabled after request_disable(). Any thread.
  bool disabled() const { return disabled_.load(std::memory_order_acquire); }

  const hal::can::Cia402Client& client() const { return client_; }
  /// Read after the stage stopped (or from its own thread).
  const CanBusCounters& counters() const { return counters_; }

 private:
  void drain(TimeNs now);
  void latch_if_safe_state(TimeNs now);

  Wiring& wiring_;
  hal::can::Cia402Client& client_;
  hal::can::CanTransport& transport_;
  hal::can::FrameSink sink_;
  CanBusCounters counters_;
  bool started_ = false;
  bool disable_sent_ = false;
  std::atomic<bool> disable_requested_{false};
  std::atomic<bool> enabled_once_{false};
  std::atomic<bool> disabled_{false};
};

/// The CiA 402 client's safe-state cause as the controller's latch reason.
SafeReason safe_reason_of(hal::can::SafeReason r);

}  // namespace carenav::rt
