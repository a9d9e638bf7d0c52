#include "carenav/hal/can/can_transport_factory.hpp"

#include "carenav/core/validation.hpp"
#include "carenav/hal/can/socketcan_transport.hpp"
#include "carenav/hal/can/virtual_bus_transport.hpp"

namespace carenav::hal::can {

std::unique_ptr<CanTransport> open_can_transport(const std::string& uri, std::string& error) {
  error.clear();
  try {
    if (uri.starts_with("socketcan:")) return std::make_unique<SocketCanTransport>(uri.substr(10));
    if (uri.starts_with("virtual:")) return VirtualBusTransport::connect(uri.substr(8));
    error = "CAN transport '" + uri + "': expected socketcan:<ifname> or virtual:<socket path>";
  } catch (const ConfigError& e) {
    error = e.what();
  }
  return nullptr;
}

}  // namespace carenav::hal::can
