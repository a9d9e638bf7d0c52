#pragma once
// Control client of a running virtual CAN bus hub (carenav-canbus --ctl, tests):
// fault commands and statistics over the hub's socket, as a "control" connection
// that receives no frames. Not real-time: every call waits for the hub's answer.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "carenav/core/time.hpp"
#include "carenav/hal/can/virtual_bus_stats.hpp"
#include "carenav/hal/can/virtual_bus_wire.hpp"

namespace carenav::hal::can {

class VirtualBusControl {
 public:
  /// Connects and completes the handshake. Throws ConfigError naming the path.
  explicit VirtualBusControl(const std::string& socket_path, TimeNs timeout = 2 * kNsPerSecond);
  ~VirtualBusControl();
  VirtualBusControl(const VirtualBusControl&) = delete;
  VirtualBusControl& operator=(const VirtualBusControl&) = delete;

  // Each throws ConfigError when the hub refuses the command, goes away or does not
  // answer within the timeout.
  void bus_off();
  void recover();
  void error_frame(can_err_mask_t classes, const std::array<std::uint8_t, 8>& data = {});
  void set_drop_probability(double p);  ///< [0, 1]
  void set_delay(TimeNs delay);         ///< ns >= 0
  HubStats stats(std::vector<HubNodeStats>* nodes = nullptr);

 private:
  void command(const wire::Command& c);
  /// Sends `packet` and waits for a packet of type `reply`; returns its payload size.
  std::span<const std::uint8_t> request(std::span<const std::uint8_t> packet, wire::Type reply);

  std::string path_;
  TimeNs timeout_;
  int fd_ = -1;
  std::array<std::uint8_t, wire::kMaxPacket> buf_{};
};

/// Multi-line text of the counters, for carenav-canbus --ctl stats.
std::string format_stats(const HubStats& hub, std::span<const HubNodeStats> nodes);

}  // namespace carenav::hal::can
