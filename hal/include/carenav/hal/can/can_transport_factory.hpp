#pragma once
// Opens a CAN transport from a configuration string.
#include <memory>
#include <string>

#include "carenav/hal/can/can_transport.hpp"

namespace carenav::hal::can {

/// "socketcan:<ifname>" (SocketCanTransport) or "virtual:<socket path>"
/// (VirtualBusTransport connected to a running carenav-canbus). Returns nullptr and
/// sets `error` (naming the URI and the cause) on failure. Not real-time safe.
std::unique_ptr<CanTransport> open_can_transport(const std::string& uri, std::string& error);

}  // namespace carenav::hal::can
