#include "carenav/hal/can/virtual_bus_control.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <sstream>

#include "carenav/core/validation.hpp"
#include "unix_socket_util.hpp"

namespace carenav::hal::can {
using detail::errno_text;
using detail::monotonic_now;

VirtualBusControl::VirtualBusControl(const std::string& socket_path, TimeNs timeout)
    : path_(socket_path), timeout_(timeout) {
  const std::string what = "virtual CAN bus '" + socket_path + "'";
  const sockaddr_un addr = detail::unix_address(socket_path, what);
  fd_ = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw ConfigError(what + ": socket: " + errno_text(errno));
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw ConfigError(what + ": connect: " + errno_text(err) + " (is carenav-canbus running?)");
  }
  std::array<std::uint8_t, 64> hello{};
  const std::size_t len = wire::encode_hello(hello, wire::Role::kControl, false, "control");
  try {
    request(std::span<const std::uint8_t>(hello.data(), len), wire::Type::kHelloAck);
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
}

VirtualBusControl::~VirtualBusControl() {
  if (fd_ >= 0) ::close(fd_);
}

std::span<const std::uint8_t> VirtualBusControl::request(std::span<const std::uint8_t> packet, wire::Type reply) {
  const std::string what = "virtual CAN bus '" + path_ + "'";
  if (::send(fd_, packet.data(), packet.size(), MSG_NOSIGNAL) < 0) {
    throw ConfigError(what + ": send: " + std::strerror(errno));
  }
  const TimeNs deadline = monotonic_now() + timeout_;
  for (;;) {
    const TimeNs left = deadline - monotonic_now();
    if (left <= 0) throw ConfigError(what + ": no answer from the hub within the timeout");
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(left / kNsPerMillisecond + 1));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) continue;
    const ssize_t n = ::recv(fd_, buf_.data(), buf_.size(), MSG_DONTWAIT);
    if (n == 0) throw ConfigError(what + ": the hub closed the connection (not a carenav hub of wire version " +
                                  std::to_string(wire::kVersion) + "?)");
    if (n < 0) {
      if (errno == EAGAIN || errno == EINTR) continue;
      throw ConfigError(what + ": recv: " + std::strerror(errno));
    }
    wire::Packet pkt;
    const auto st = wire::decode(std::span<const std::uint8_t>(buf_.data(), static_cast<std::size_t>(n)), pkt);
    if (st != wire::DecodeStatus::kOk) {
      throw ConfigError(what + ": bad answer from the peer: " + wire::to_string(st));
    }
    if (pkt.type == reply) return pkt.payload;
  }
}

void VirtualBusControl::command(const wire::Command& c) {
  std::array<std::uint8_t, 64> out{};
  const std::size_t len = wire::encode_command(out, c);
  const auto payload = request(std::span<const std::uint8_t>(out.data(), len), wire::Type::kCommandAck);
  wire::CommandOp op{};
  bool ok = false;
  if (!wire::decode_command_ack(payload, op, ok) || op != c.op || !ok) {
    throw ConfigError("virtual CAN bus '" + path_ + "': the hub refused the command");
  }
}

void VirtualBusControl::bus_off() { command({wire::CommandOp::kBusOff, 0, 0, {}}); }
void VirtualBusControl::recover() { command({wire::CommandOp::kRecover, 0, 0, {}}); }

void VirtualBusControl::error_frame(can_err_mask_t classes, const std::array<std::uint8_t, 8>& data) {
  wire::Command c{wire::CommandOp::kErrorFrame, classes, 0, {}};
  std::memcpy(c.data, data.data(), 8);
  command(c);
}

void VirtualBusControl::set_drop_probability(double p) {
  if (!(p >= 0.0 && p <= 1.0)) throw ConfigError("drop probability must be in [0, 1], got " + std::to_string(p));
  command({wire::CommandOp::kDrop, 0, static_cast<std::int64_t>(std::llround(p * 1e9)), {}});
}

void VirtualBusControl::set_delay(TimeNs delay) {
  if (delay < 0) throw ConfigError("delay must be >= 0, got " + std::to_string(delay) + " ns");
  command({wire::CommandOp::kDelay, 0, delay, {}});
}

HubStats VirtualBusControl::stats(std::vector<HubNodeStats>* nodes) {
  std::array<std::uint8_t, 16> out{};
  const std::size_t len = wire::encode_stats_query(out);
  const auto payload = request(std::span<const std::uint8_t>(out.data(), len), wire::Type::kStatsReply);
  HubStats hub;
  std::vector<HubNodeStats> ns;
  if (!wire::decode_stats_reply(payload, hub, ns)) {
    throw ConfigError("virtual CAN bus '" + path_ + "': malformed statistics reply");
  }
  if (nodes != nullptr) *nodes = std::move(ns);
  return hub;
}

std::string format_stats(const HubStats& h, std::span<const HubNodeStats> nodes) {
  std::ostringstream os;
  os << "bus_off " << h.bus_off << "\nframes_in " << h.frames_in << "\nframes_delivered " << h.frames_delivered
     << "\ndropped_injected " << h.dropped_injected << "\ndropped_bus_off " << h.dropped_bus_off
     << "\nfiltered_out " << h.filtered_out << "\nrx_overflow " << h.rx_overflow << "\nqueue_overflow "
     << h.queue_overflow << "\nmalformed " << h.malformed << "\nerror_frames " << h.error_frames
     << "\nnodes_connected " << h.nodes_connected << "\nnodes_accepted " << h.nodes_accepted
     << "\nrejected_peers " << h.rejected_peers << "\npending " << h.pending << '\n';
  for (const HubNodeStats& n : nodes) {
    os << "node " << (n.name.empty() ? "?" : n.name) << (n.control ? " (control)" : "")
       << (n.connected ? "" : " (gone)") << ": from " << n.frames_from << " to " << n.frames_to << " filtered "
       << n.filtered_out << " overflow " << n.rx_overflow << " malformed " << n.malformed << " bus_off_drops "
       << n.dropped_bus_off << '\n';
  }
  return os.str();
}

}  // namespace carenav::hal::can
