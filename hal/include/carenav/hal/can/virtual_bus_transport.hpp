#pragma once
// Node side of the userspace virtual CAN bus (vcan semantics without kernel CAN
// support): a SOCK_SEQPACKET connection to a VirtualBusHub, either over the hub's
// listening socket (connect) or a socketpair made by VirtualBusHub::connect_inprocess.
//
// Filters and the error mask are sent to the hub, which applies them before a frame
// is written to this node's socket (as the kernel does before its receive queue, so
// a node with a narrow filter does not overflow on a busy bus), and are applied again
// here, so set_filters() takes effect at once for frames already in flight. A
// wider filter or error mask takes effect when the hub has read it: frames the hub
// handled before that were judged by the old settings (configure before traffic).
//
// Bus-off: the hub announces bus state in BusState packets, read by receive(); from
// then on send() returns kBusOff until the hub announces recovery. Frames sent before
// the node has read the announcement are discarded (and counted) by the hub.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "carenav/core/time.hpp"
#include "carenav/hal/can/can_transport.hpp"
#include "carenav/hal/can/virtual_bus_wire.hpp"

namespace carenav::hal::can {

struct VirtualNodeOptions {
  std::string name = "node";              ///< shown in the hub's statistics (<= 32 chars)
  bool recv_own_msgs = false;             ///< also receive the frames this node sends
  TimeNs connect_timeout = 2 * kNsPerSecond;  ///< ns, wait for the hub's HelloAck
};

class VirtualBusTransport final : public CanTransport {
 public:
  /// Connects to the hub serving `socket_path` and completes the Hello handshake.
  /// Throws ConfigError naming the path and the errno text (no such socket, not a
  /// hub, wrong wire version, timeout). Not real-time safe.
  static std::unique_ptr<VirtualBusTransport> connect(const std::string& socket_path,
                                                      const VirtualNodeOptions& options = {});
  /// Takes ownership of a connected SOCK_SEQPACKET descriptor whose peer (a hub)
  /// already registered this node, as connect_inprocess does. Not real-time safe.
  static std::unique_ptr<VirtualBusTransport> adopt(int fd, std::string name);

  ~VirtualBusTransport() override;
  VirtualBusTransport(const VirtualBusTransport&) = delete;
  VirtualBusTransport& operator=(const VirtualBusTransport&) = delete;

  /// Real-time safe.
  [[nodiscard]] IoStatus send(const can_frame& frame) override;
  /// Reads packets until a frame passes the filters or none is left; bus-state
  /// announcements are handled on the way, malformed packets counted and skipped.
  /// Real-time safe.
  [[nodiscard]] IoStatus receive(RxFrame& out) override;
  /// At most wire::kMaxFilters filters (more: the call records last_error and keeps
  /// the old ones). Not real-time safe.
  void set_filters(std::span<const can_filter> filters) override;
  /// Not real-time safe.
  void set_error_mask(can_err_mask_t mask) override;
  /// Like CAN_RAW_RECV_OWN_MSGS. Not real-time safe.
  void set_recv_own_msgs(bool on);
  [[nodiscard]] int poll_fd() const override { return fd_; }
  [[nodiscard]] TransportStats stats() const override { return stats_; }
  [[nodiscard]] const std::string& name() const override { return name_; }
  [[nodiscard]] const std::string& last_error() const override { return last_error_; }
  /// True from the hub's bus-off announcement until its recovery announcement.
  [[nodiscard]] bool bus_off() const { return bus_off_; }

 private:
  VirtualBusTransport(int fd, std::string name);
  void send_control(std::span<const std::uint8_t> packet);

  int fd_ = -1;
  std::string name_;
  std::string last_error_;
  std::vector<can_filter> filters_;  // capacity wire::kMaxFilters, reserved at construction
  can_err_mask_t err_mask_ = 0;
  bool bus_off_ = false;
  bool closed_ = false;
  TransportStats stats_;
  std::array<std::uint8_t, wire::kFrameSize> tx_buf_{};
  std::array<std::uint8_t, wire::kMaxPacket> rx_buf_{};
};

}  // namespace carenav::hal::can
