#pragma once
// CanTransport over a Linux SocketCAN raw socket (CAN_RAW) bound to one interface:
// non-blocking, CAN_RAW_FILTER / CAN_RAW_ERR_FILTER, receive timestamps from the
// kernel (SO_TIMESTAMPNS, CLOCK_REALTIME) read with recvmsg.
//
// Bus-off: the socket always subscribes to CAN_ERR_BUSOFF and CAN_ERR_RESTARTED
// (delivered to the reader only if its error mask asks for them), so send() can
// answer kBusOff between the controller's bus-off and restart error frames.
#include <string>
#include <vector>

#include "carenav/hal/can/can_transport.hpp"

namespace carenav::hal::can {

/// True when this kernel supports CAN_RAW sockets and a virtual CAN interface can
/// be used for tests: the interface named by the environment variable
/// CARENAV_VCAN, else "vcan0" if it exists. On false `why` says what is missing;
/// on true `ifname` (when given) receives the interface name.
bool socketcan_available(std::string& why, std::string* ifname = nullptr);

class SocketCanTransport final : public CanTransport {
 public:
  /// Opens and binds a CAN_RAW socket on `ifname`. Throws ConfigError naming the
  /// interface and the errno text when the kernel has no CAN support or the
  /// interface does not exist. Not real-time safe.
  explicit SocketCanTransport(const std::string& ifname);
  ~SocketCanTransport() override;
  SocketCanTransport(const SocketCanTransport&) = delete;
  SocketCanTransport& operator=(const SocketCanTransport&) = delete;

  /// Real-time safe.
  [[nodiscard]] IoStatus send(const can_frame& frame) override;
  /// Real-time safe.
  [[nodiscard]] IoStatus receive(RxFrame& out) override;
  /// Not real-time safe.
  void set_filters(std::span<const can_filter> filters) override;
  /// Not real-time safe.
  void set_error_mask(can_err_mask_t mask) override;
  /// CAN_RAW_RECV_OWN_MSGS. Not real-time safe.
  void set_recv_own_msgs(bool on);
  [[nodiscard]] int poll_fd() const override { return fd_; }
  [[nodiscard]] TransportStats stats() const override { return stats_; }
  [[nodiscard]] const std::string& name() const override { return name_; }
  [[nodiscard]] const std::string& last_error() const override { return last_error_; }
  [[nodiscard]] bool bus_off() const { return bus_off_; }

 private:
  void set_option(int option, const void* value, unsigned size, const char* what);

  int fd_ = -1;
  std::string name_;
  std::string last_error_;
  can_err_mask_t user_err_mask_ = 0;
  bool bus_off_ = false;
  TransportStats stats_;
};

}  // namespace carenav::hal::can
