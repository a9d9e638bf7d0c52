#pragma once
// Counters of the userspace virtual CAN bus, kept by the hub and sent to control
// clients (carenav-canbus --ctl stats).
#include <cstdint>
#include <string>

namespace carenav::hal::can {

struct HubStats {
  std::uint64_t frames_in = 0;          ///< valid frames accepted from nodes
  std::uint64_t frames_delivered = 0;   ///< copies written to receiving nodes
  std::uint64_t dropped_injected = 0;   ///< removed by the drop-probability fault
  std::uint64_t dropped_bus_off = 0;    ///< sent (or pending) while the bus was off
  std::uint64_t filtered_out = 0;       ///< copies not sent because of a node's filters
  std::uint64_t rx_overflow = 0;        ///< copies lost because a node's socket was full
  std::uint64_t queue_overflow = 0;     ///< frames lost because the delay queue was full
  std::uint64_t malformed = 0;          ///< packets counted and skipped
  std::uint64_t error_frames = 0;       ///< error frames generated (injected, bus-off, restart)
  std::uint64_t nodes_connected = 0;    ///< nodes connected now
  std::uint64_t nodes_accepted = 0;     ///< nodes ever accepted
  std::uint64_t rejected_peers = 0;     ///< connections closed for a wrong magic/version
  std::uint64_t pending = 0;            ///< frames held by the delay fault now
  std::uint64_t bus_off = 0;            ///< 1 while bus-off
};

struct HubNodeStats {
  std::string name;
  bool connected = false;
  bool control = false;                 ///< a control client (receives no frames)
  std::uint64_t frames_from = 0;        ///< frames the node sent that the hub accepted
  std::uint64_t frames_to = 0;          ///< frames delivered to the node
  std::uint64_t filtered_out = 0;
  std::uint64_t rx_overflow = 0;
  std::uint64_t malformed = 0;
  std::uint64_t dropped_bus_off = 0;
};

}  // namespace carenav::hal::can
