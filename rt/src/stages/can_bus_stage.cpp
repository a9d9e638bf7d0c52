#include "carenav/rt/stages/can_bus_stage.hpp"

#include <array>
#include <cmath>

namespace carenav::rt {

using hal::can::BusError;
using hal::can::IoStatus;

SafeReason safe_reason_of(hal::can::SafeReason r) {
  switch (r) {
    case hal::can::SafeReason::kDriveLost: return SafeReason::kDriveLost;
    case hal::can::SafeReason::kEmcy:
    case hal::can::SafeReason::kDriveFault: return SafeReason::kDriveFault;
    case hal::can::SafeReason::kBusOff:
    case hal::can::SafeReason::kTransportClosed: return SafeReason::kBusOff;
    case hal::can::SafeReason::kSdoConfigFailed:
    case hal::can::SafeReason::kBootTimeout:
    case hal::can::SafeReason::kEnableTimeout: return SafeReason::kDriveStartup;
    case hal::can::SafeReason::kNone: break;
  }
  return SafeReason::kNone;
}

CanBusStage::CanBusStage(Wiring& wiring, hal::can::Cia402Client& client, hal::can::CanTransport& transport)
    : wiring_(wiring), client_(client), transport_(transport), sink_(128) {
  // Only what the client consumes from its two drives (EMCY, TPDO1, TPDO2, SDO
  // responses, heartbeat), so a busy bus cannot fill our receive queue; plus the
  // error frames for bus-off and error-passive.
  std::array<can_filter, 10> filters{};
  std::size_t n = 0;
  for (const std::uint8_t node : {client_.config().left_node_id, client_.config().right_node_id}) {
    for (const canid_t base : {0x080u, 0x180u, 0x280u, 0x580u, 0x700u}) {
      filters[n++] = can_filter{base + node, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG};
    }
  }
  transport_.set_filters(filters);
  transport_.set_error_mask(CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_RESTARTED | CAN_ERR_TX_TIMEOUT);
}

void CanBusStage::drain(TimeNs now) {
  hal::can::RxFrame rx;
  for (;;) {
    const IoStatus s = transport_.receive(rx);
    if (s == IoStatus::kWouldBlock) return;
    if (s != IoStatus::kOk) {
      client_.on_bus_error(s == IoStatus::kBusOff ? BusError::kBusOff
                           : s == IoStatus::kClosed ? BusError::kClosed
                                                    : BusError::kTransportError,
                           now);
      return;
    }
    // The client's clock is the controller's; the transport's receive stamps may
    // come from another clock (the kernel's, the hub's).
    rx.timestamp = now;
    if ((rx.frame.can_id & CAN_ERR_FLAG) != 0u) {
      ++counters_.error_frames;
      client_.on_bus_error(hal::can::classify_error_frame(rx.frame), now);
      continue;
    }
    ++counters_.rx_frames;
    client_.on_frame(rx);
  }
}

void CanBusStage::latch_if_safe_state(TimeNs now) {
  if (!client_.in_safe_state()) return;
  wiring_.safety.latch(safe_reason_of(client_.safe_reason()), client_.safe_reason_text(), now);
}

void CanBusStage::tick(TimeNs now) {
  if (!started_) {
    client_.start(now);
    started_ = true;
  }
  drain(now);

  if (wiring_.wheel_command.fetch() || wiring_.wheel_command.version() > 0) {
    const WheelCommand& cmd = wiring_.wheel_command.read();
    client_.set_wheel_velocity(cmd.speeds.left, cmd.speeds.right);
    // Orderly end: the actuation stage has ramped the wheels to zero.
    if (disable_requested_.load(std::memory_order_acquire) && !disable_sent_ && cmd.speeds.left == 0.0 &&
        cmd.speeds.right == 0.0) {
      client_.disable();
      disable_sent_ = true;
    }
  }
  if (client_.operational()) enabled_once_.store(true, std::memory_order_release);
  if (disable_sent_ && client_.phase() == hal::can::ClientPhase::kDisabled) {
    disabled_.store(true, std::memory_order_release);
  }

  sink_.clear();
  client_.step(now, sink_);
  for (std::size_t i = 0; i < sink_.size(); ++i) {
    const IoStatus s = transport_.send(sink_[i]);
    if (s == IoStatus::kOk) {
      ++counters_.tx_frames;
      continue;
    }
    ++counters_.tx_failed;
    if (s == IoStatus::kBusOff) client_.on_bus_error(BusError::kBusOff, now);
    else if (s == IoStatus::kClosed) client_.on_bus_error(BusError::kClosed, now);
    else if (s == IoStatus::kError) client_.on_bus_error(BusError::kTransportError, now);
    if (s == IoStatus::kBusOff || s == IoStatus::kClosed) break;
  }
  latch_if_safe_state(now);

  WheelState ws;
  if (client_.poll_wheel_state(ws)) {
    wiring_.wheel_states.push(ws);
    ++counters_.wheel_states;
    WheelCommand& fb = wiring_.wheel_feedback.write_buffer();
    fb.stamp = now;
    fb.speeds = {ws.left_velocity, ws.right_velocity};
    wiring_.wheel_feedback.publish();
    wiring_.estimation_bell.ring();
  }
}

}  // namespace carenav::rt
