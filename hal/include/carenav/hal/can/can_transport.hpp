#pragma once
// A CAN transport carries Linux `struct can_frame` (classic CAN, 8 data bytes), so
// the same CiA 402 code runs over SocketCAN on the robot and over the userspace
// virtual bus on machines without kernel CAN support. All I/O is non-blocking:
// the CAN thread waits on `poll_fd()` (poll/epoll) or on its own period.
#include <linux/can.h>
#include <linux/can/error.h>

#include <cstdint>
#include <span>
#include <string>

#include "carenav/core/time.hpp"

namespace carenav::hal::can {

/// A received frame with its receive time (CLOCK_MONOTONIC or the virtual clock
/// of the transport's owner; SocketCAN uses the kernel's SO_TIMESTAMPNS).
struct RxFrame {
  can_frame frame{};
  TimeNs timestamp = 0;
};

enum class IoStatus : std::uint8_t {
  kOk,          ///< one frame sent or received
  kWouldBlock,  ///< nothing to receive, or the send buffer is full (frame not sent)
  kBusOff,      ///< the controller (or the virtual bus) is bus-off; frame not sent
  kClosed,      ///< the peer or the interface went away
  kError,       ///< any other failure; see last_error()
};

const char* to_string(IoStatus s);

/// Counters every transport keeps; read by the CAN thread's health report.
struct TransportStats {
  std::uint64_t tx_frames = 0;
  std::uint64_t rx_frames = 0;
  std::uint64_t rx_error_frames = 0;  ///< frames with CAN_ERR_FLAG delivered to the reader
  std::uint64_t tx_would_block = 0;
  std::uint64_t tx_failed = 0;
  std::uint64_t rx_malformed = 0;  ///< wrong size or DLC > 8: counted and skipped
};

class CanTransport {
 public:
  virtual ~CanTransport() = default;

  /// Non-blocking send. Real-time safe.
  [[nodiscard]] virtual IoStatus send(const can_frame& frame) = 0;
  /// Non-blocking receive of one frame that passed the filters. Real-time safe.
  [[nodiscard]] virtual IoStatus receive(RxFrame& out) = 0;
  /// Receive filters with SocketCAN semantics (CAN_RAW_FILTER: a frame passes when
  /// `(id & mask) == (filter.can_id & mask)` for any filter; CAN_INV_FILTER inverts).
  /// An empty span receives nothing but error frames. Not real-time safe.
  virtual void set_filters(std::span<const can_filter> filters) = 0;
  /// Which error classes (CAN_ERR_* in linux/can/error.h) are delivered as error
  /// frames (CAN_RAW_ERR_FILTER). Not real-time safe.
  virtual void set_error_mask(can_err_mask_t mask) = 0;
  /// A descriptor that becomes readable when a frame is waiting.
  [[nodiscard]] virtual int poll_fd() const = 0;
  [[nodiscard]] virtual TransportStats stats() const = 0;
  [[nodiscard]] virtual const std::string& name() const = 0;
  /// The last errno-style failure, for reports; empty if none.
  [[nodiscard]] virtual const std::string& last_error() const = 0;
};

}  // namespace carenav::hal::can
