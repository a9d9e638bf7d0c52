#pragma once
// Helpers shared by the virtual CAN bus's hub, node transport and control client
// (internal to hal/src/can): the AF_UNIX address of a socket path, the monotonic
// clock the timeouts use, and errno as text.
#include <sys/socket.h>
#include <sys/un.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <string>

#include "carenav/core/time.hpp"
#include "carenav/core/validation.hpp"

namespace carenav::hal::can::detail {

/// `socket_path` as an AF_UNIX address. Throws ConfigError("<what>: socket path must
/// be 1..N characters") when it is empty or does not fit sun_path.
inline sockaddr_un unix_address(const std::string& socket_path, const std::string& what) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (socket_path.empty() || socket_path.size() >= sizeof addr.sun_path) {
    throw ConfigError(what + ": socket path must be 1.." + std::to_string(sizeof addr.sun_path - 1) + " characters");
  }
  std::memcpy(addr.sun_path, socket_path.c_str(), socket_path.size() + 1);
  return addr;
}

inline TimeNs monotonic_now() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

inline std::string errno_text(int err) { return std::strerror(err); }

}  // namespace carenav::hal::can::detail
