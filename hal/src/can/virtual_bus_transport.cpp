#include "carenav/hal/can/virtual_bus_transport.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

#include "carenav/core/validation.hpp"
#include "carenav/hal/can/can_frame_util.hpp"
#include "unix_socket_util.hpp"

namespace carenav::hal::can {
using detail::errno_text;
using detail::monotonic_now;

namespace {

int poll_ms_left(TimeNs deadline) {
  const TimeNs left = deadline - monotonic_now();
  if (left <= 0) return 0;
  return static_cast<int>(left / kNsPerMillisecond + 1);
}

}  // namespace

VirtualBusTransport::VirtualBusTransport(int fd, std::string name) : fd_(fd), name_(std::move(name)) {
  filters_.reserve(wire::kMaxFilters);
  filters_.push_back(kAcceptAll);
}

VirtualBusTransport::~VirtualBusTransport() {
  if (fd_ >= 0) ::close(fd_);
}

std::unique_ptr<VirtualBusTransport> VirtualBusTransport::adopt(int fd, std::string name) {
  const int flags = fcntl(fd, F_GETFL);
  if (flags < 0 || fcntl(fd, F_SETFL, flags | O_NONBLOCK) < 0) {
    const int err = errno;
    ::close(fd);
    throw ConfigError("virtual CAN node '" + name + "': cannot make the socket non-blocking: " + errno_text(err));
  }
  // Room for a cycle's burst of sends before the hub reads them (the default
  // 208 KiB holds ~270 frames; capped by net.core.wmem_max). Best effort.
  const int sndbuf = 1 << 20;
  (void)::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &sndbuf, sizeof sndbuf);
  return std::unique_ptr<VirtualBusTransport>(new VirtualBusTransport(fd, std::move(name)));
}

std::unique_ptr<VirtualBusTransport> VirtualBusTransport::connect(const std::string& socket_path,
                                                                 const VirtualNodeOptions& options) {
  const std::string what = "virtual CAN bus '" + socket_path + "'";
  const sockaddr_un addr = detail::unix_address(socket_path, what);
  const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
  if (fd < 0) throw ConfigError(what + ": socket: " + errno_text(errno));
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int err = errno;
    ::close(fd);
    throw ConfigError(what + ": connect: " + errno_text(err) + " (is carenav-canbus running?)");
  }
  auto node = adopt(fd, options.name);
  node->send_control(std::span<const std::uint8_t>(
      node->rx_buf_.data(),
      wire::encode_hello(node->rx_buf_, wire::Role::kNode, options.recv_own_msgs, options.name)));
  if (!node->last_error_.empty()) throw ConfigError(what + ": hello: " + node->last_error_);
  // Wait for HelloAck; anything else first means the peer is not a hub of this version.
  const TimeNs deadline = monotonic_now() + options.connect_timeout;
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, poll_ms_left(deadline));
    if (r == 0) throw ConfigError(what + ": no answer to hello within the connect timeout (not a carenav virtual CAN hub?)");
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw ConfigError(what + ": poll: " + errno_text(errno));
    const ssize_t n = ::recv(fd, node->rx_buf_.data(), node->rx_buf_.size(), MSG_DONTWAIT);
    if (n == 0) throw ConfigError(what + ": the hub closed the connection during the handshake (wire version mismatch?)");
    if (n < 0) {
      if (errno == EAGAIN || errno == EINTR) continue;
      throw ConfigError(what + ": recv: " + errno_text(errno));
    }
    wire::Packet pkt;
    const auto st = wire::decode(std::span<const std::uint8_t>(node->rx_buf_.data(), static_cast<std::size_t>(n)), pkt);
    std::uint32_t index = 0;
    if (st == wire::DecodeStatus::kBadMagic || st == wire::DecodeStatus::kTooShort) {
      throw ConfigError(what + ": the peer is not a carenav virtual CAN hub (bad magic)");
    }
    if (st == wire::DecodeStatus::kBadVersion) {
      throw ConfigError(what + ": the hub speaks another wire version (this node speaks " +
                        std::to_string(wire::kVersion) + ")");
    }
    if (st != wire::DecodeStatus::kOk || pkt.type != wire::Type::kHelloAck || !wire::decode_hello_ack(pkt.payload, index)) {
      throw ConfigError(what + ": unexpected answer to hello (" + std::string(wire::to_string(st)) + ")");
    }
    break;
  }
  return node;
}

void VirtualBusTransport::send_control(std::span<const std::uint8_t> packet) {
  // Configuration-time path: wait (bounded) for room rather than lose a filter change.
  const TimeNs deadline = monotonic_now() + kNsPerSecond;
  for (;;) {
    const ssize_t n = ::send(fd_, packet.data(), packet.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n >= 0) return;
    if (errno == EINTR) continue;
    if ((errno == EAGAIN || errno == ENOBUFS) && monotonic_now() < deadline) {
      pollfd p{fd_, POLLOUT, 0};
      (void)::poll(&p, 1, poll_ms_left(deadline));
      continue;
    }
    last_error_ = "control packet to the hub: " + errno_text(errno);
    return;
  }
}

IoStatus VirtualBusTransport::send(const can_frame& frame) {
  if (closed_) return IoStatus::kClosed;
  if (bus_off_) {
    ++stats_.tx_failed;
    return IoStatus::kBusOff;
  }
  if (!is_valid_frame(frame, false)) {
    ++stats_.tx_failed;
    return IoStatus::kError;
  }
  const std::size_t len = wire::encode_frame(tx_buf_, frame, 0);
  for (;;) {
    const ssize_t n = ::send(fd_, tx_buf_.data(), len, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n >= 0) {
      ++stats_.tx_frames;
      return IoStatus::kOk;
    }
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == ENOBUFS) {
      ++stats_.tx_would_block;
      return IoStatus::kWouldBlock;
    }
    ++stats_.tx_failed;
    if (errno == EPIPE || errno == ECONNRESET || errno == ENOTCONN) {
      closed_ = true;
      return IoStatus::kClosed;
    }
    return IoStatus::kError;
  }
}

IoStatus VirtualBusTransport::receive(RxFrame& out) {
  if (closed_) return IoStatus::kClosed;
  for (;;) {
    const ssize_t n = ::recv(fd_, rx_buf_.data(), rx_buf_.size(), MSG_DONTWAIT | MSG_TRUNC);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN) return IoStatus::kWouldBlock;
      if (errno == ECONNRESET) {
        closed_ = true;
        return IoStatus::kClosed;
      }
      return IoStatus::kError;
    }
    if (n == 0) {
      closed_ = true;
      return IoStatus::kClosed;
    }
    if (static_cast<std::size_t>(n) > rx_buf_.size()) {  // truncated: larger than any valid packet
      ++stats_.rx_malformed;
      continue;
    }
    wire::Packet pkt;
    if (wire::decode(std::span<const std::uint8_t>(rx_buf_.data(), static_cast<std::size_t>(n)), pkt) !=
        wire::DecodeStatus::kOk) {
      ++stats_.rx_malformed;
      continue;
    }
    switch (pkt.type) {
      case wire::Type::kFrame: {
        RxFrame rx;
        if (!wire::decode_frame(pkt.payload, rx.frame, rx.timestamp) || !is_valid_frame(rx.frame)) {
          ++stats_.rx_malformed;
          continue;
        }
        if (!frame_passes(rx.frame, filters_, err_mask_)) continue;
        if (is_error_frame(rx.frame)) ++stats_.rx_error_frames;
        ++stats_.rx_frames;
        out = rx;
        return IoStatus::kOk;
      }
      case wire::Type::kBusState: {
        bool off = false;
        if (!wire::decode_bus_state(pkt.payload, off)) {
          ++stats_.rx_malformed;
          continue;
        }
        bus_off_ = off;
        continue;
      }
      case wire::Type::kHelloAck:
      case wire::Type::kCommandAck:
      case wire::Type::kStatsReply:
        continue;  // answers to requests this node did not make through receive()
      default:
        ++stats_.rx_malformed;  // node-to-hub packet types never come from a hub
        continue;
    }
  }
}

void VirtualBusTransport::set_filters(std::span<const can_filter> filters) {
  if (filters.size() > wire::kMaxFilters) {
    last_error_ = "set_filters: " + std::to_string(filters.size()) + " filters, at most " +
                  std::to_string(wire::kMaxFilters);
    return;
  }
  filters_.assign(filters.begin(), filters.end());
  std::array<std::uint8_t, wire::kMaxPacket> buf{};
  send_control(std::span<const std::uint8_t>(buf.data(), wire::encode_filters(buf, filters)));
}

void VirtualBusTransport::set_error_mask(can_err_mask_t mask) {
  err_mask_ = mask;
  std::array<std::uint8_t, 16> buf{};
  send_control(std::span<const std::uint8_t>(buf.data(), wire::encode_err_mask(buf, mask)));
}

void VirtualBusTransport::set_recv_own_msgs(bool on) {
  std::array<std::uint8_t, 16> buf{};
  send_control(std::span<const std::uint8_t>(buf.data(), wire::encode_options(buf, on)));
}

}  // namespace carenav::hal::can
