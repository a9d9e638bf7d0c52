#include "carenav/hal/can/virtual_bus_hub.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "carenav/hal/can/can_frame_util.hpp"
#include "unix_socket_util.hpp"

namespace carenav::hal::can {
using detail::errno_text;
using detail::monotonic_now;

namespace {

// Packets read from one node per poll wake-up in threaded mode, so a flooding node
// cannot starve the others.
constexpr int kThreadedReadBatch = 64;

}  // namespace

void VirtualBusConfig::validate(Validator& v) const {
  v.check(max_nodes >= 1 && max_nodes <= 1024, "max_nodes", max_nodes, "must be in [1, 1024]");
  v.check(delay_queue_capacity >= 1, "delay_queue_capacity", delay_queue_capacity, "must be >= 1");
  v.check(drop_probability >= 0.0 && drop_probability <= 1.0, "drop_probability", drop_probability,
          "must be in [0, 1]");
  v.check(delay >= 0, "delay", delay, "must be >= 0 ns");
}

VirtualBusHub::VirtualBusHub(const VirtualBusConfig& config) : config_(config), rng_(config.seed) {
  Validator v("virtual_bus");
  config.validate(v);
  throw_if_invalid(v, "virtual CAN bus hub");
  nodes_.resize(static_cast<std::size_t>(config.max_nodes));
  for (Node& n : nodes_) n.filters.resize(wire::kMaxFilters);
  queue_.resize(static_cast<std::size_t>(config.delay_queue_capacity));
}

VirtualBusHub::~VirtualBusHub() {
  stop();
  for (std::size_t i = 0; i < nodes_.size(); ++i) close_slot(static_cast<int>(i));
}

int VirtualBusHub::free_slot() const {
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i].fd < 0) return static_cast<int>(i);
  }
  return -1;
}

void VirtualBusHub::open_slot(int slot, int fd, bool handshaken) {
  // Room for bursts to a node that reads once per cycle (~270 frames with the
  // default 208 KiB; the kernel caps the request at net.core.wmem_max). Best effort.
  const int sndbuf = 1 << 20;
  (void)::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &sndbuf, sizeof sndbuf);
  Node& n = nodes_[static_cast<std::size_t>(slot)];
  n.fd = fd;
  n.handshaken = handshaken;
  n.control = false;
  n.recv_own = false;
  n.filters[0] = kAcceptAll;  // a new CAN_RAW socket receives everything
  n.filter_count = 1;
  n.err_mask = 0;
  n.stats = HubNodeStats{};
  n.stats.connected = true;
  ++stats_.nodes_accepted;
}

void VirtualBusHub::close_slot(int slot) {
  Node& n = nodes_[static_cast<std::size_t>(slot)];
  if (n.fd < 0) return;
  ::close(n.fd);
  n.fd = -1;
  n.stats.connected = false;
}

std::unique_ptr<VirtualBusTransport> VirtualBusHub::connect_inprocess(const std::string& name, bool recv_own_msgs) {
  if (running()) throw std::logic_error("VirtualBusHub::connect_inprocess while the hub thread runs");
  const int slot = free_slot();
  if (slot < 0) {
    throw ConfigError("virtual CAN bus hub: no free node slot for '" + name + "' (max_nodes = " +
                      std::to_string(config_.max_nodes) + ")");
  }
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC | SOCK_NONBLOCK, 0, fds) != 0) {
    throw ConfigError("virtual CAN bus hub: socketpair for '" + name + "': " + errno_text(errno));
  }
  open_slot(slot, fds[0], true);
  Node& n = nodes_[static_cast<std::size_t>(slot)];
  n.stats.name = name.substr(0, wire::kNameSize);
  n.recv_own = recv_own_msgs;
  auto node = VirtualBusTransport::adopt(fds[1], name);
  if (bus_off_) {
    const std::size_t len = wire::encode_bus_state(tx_buf_, true);
    send_to(slot, std::span<const std::uint8_t>(tx_buf_.data(), len));
  }
  return node;
}

bool VirtualBusHub::adopt_connection(int fd) {
  const int slot = free_slot();
  if (slot < 0) {
    ::close(fd);
    ++stats_.rejected_peers;
    return false;
  }
  const int flags = fcntl(fd, F_GETFL);
  if (flags >= 0) (void)fcntl(fd, F_SETFL, flags | O_NONBLOCK);
  open_slot(slot, fd, false);
  return true;
}

bool VirtualBusHub::send_to(int slot, std::span<const std::uint8_t> packet) {
  Node& n = nodes_[static_cast<std::size_t>(slot)];
  for (;;) {
    const ssize_t r = ::send(n.fd, packet.data(), packet.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
    if (r >= 0) return true;
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == ENOBUFS) {
      // The node is not reading fast enough: like a full socket receive queue.
      ++n.stats.rx_overflow;
      ++stats_.rx_overflow;
      return false;
    }
    close_slot(slot);  // EPIPE, ECONNRESET: the node went away
    return false;
  }
}

void VirtualBusHub::deliver(const can_frame& f, int sender, TimeNs now) {
  const std::size_t len = wire::encode_frame(tx_buf_, f, now);
  const std::span<const std::uint8_t> packet(tx_buf_.data(), len);
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    Node& n = nodes_[i];
    if (n.fd < 0 || !n.handshaken || n.control) continue;
    if (static_cast<int>(i) == sender && !n.recv_own) continue;
    if (!frame_passes(f, std::span<const can_filter>(n.filters.data(), n.filter_count), n.err_mask)) {
      ++n.stats.filtered_out;
      ++stats_.filtered_out;
      continue;
    }
    if (send_to(static_cast<int>(i), packet)) {
      ++n.stats.frames_to;
      ++stats_.frames_delivered;
    }
  }
}

void VirtualBusHub::accept_frame(int slot, const can_frame& f, TimeNs now) {
  Node& n = nodes_[static_cast<std::size_t>(slot)];
  if (bus_off_) {
    ++n.stats.dropped_bus_off;
    ++stats_.dropped_bus_off;
    return;
  }
  ++n.stats.frames_from;
  ++stats_.frames_in;
  // The generator is drawn only when the fault is on, so runs without it do not
  // depend on the seed.
  if (config_.drop_probability > 0.0 && rng_.uniform() < config_.drop_probability) {
    ++stats_.dropped_injected;
    return;
  }
  if (config_.delay == 0 && queue_size_ == 0) {
    deliver(f, slot, now);
    return;
  }
  if (queue_size_ == queue_.size()) {
    ++stats_.queue_overflow;
    return;
  }
  Pending& p = queue_[(queue_head_ + queue_size_) % queue_.size()];
  p.frame = f;
  p.sender = slot;
  p.due = now + config_.delay;
  ++queue_size_;
}

void VirtualBusHub::deliver_due(TimeNs now) {
  // FIFO: the bus is serial, so a frame never overtakes an earlier one even if the
  // delay was shortened in between.
  while (queue_size_ > 0 && queue_[queue_head_].due <= now) {
    const Pending p = queue_[queue_head_];
    queue_head_ = (queue_head_ + 1) % queue_.size();
    --queue_size_;
    deliver(p.frame, p.sender, now);
  }
}

void VirtualBusHub::send_error_frame(can_err_mask_t classes, const std::array<std::uint8_t, 8>& data, TimeNs now) {
  ++stats_.error_frames;
  deliver(make_error_frame(classes, data), -1, now);
}

void VirtualBusHub::broadcast_bus_state() {
  const std::size_t len = wire::encode_bus_state(tx_buf_, bus_off_);
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const Node& n = nodes_[i];
    if (n.fd >= 0 && n.handshaken && !n.control) send_to(static_cast<int>(i), std::span<const std::uint8_t>(tx_buf_.data(), len));
  }
}

void VirtualBusHub::set_drop_probability(double p) {
  config_.drop_probability = std::isnan(p) ? 0.0 : std::clamp(p, 0.0, 1.0);
}

void VirtualBusHub::set_delay(TimeNs delay) { config_.delay = delay < 0 ? 0 : delay; }

void VirtualBusHub::inject_error_frame(can_err_mask_t classes, const std::array<std::uint8_t, 8>& data, TimeNs now) {
  send_error_frame(classes, data, now);
}

void VirtualBusHub::set_bus_off(TimeNs now) {
  if (bus_off_) return;
  bus_off_ = true;
  stats_.dropped_bus_off += queue_size_;  // a bus-off controller transmits nothing more
  queue_size_ = 0;
  broadcast_bus_state();
  send_error_frame(CAN_ERR_BUSOFF, {}, now);
}

void VirtualBusHub::recover(TimeNs now) {
  if (!bus_off_) return;
  bus_off_ = false;
  broadcast_bus_state();
  send_error_frame(CAN_ERR_RESTARTED, {}, now);
}

HubStats VirtualBusHub::stats() const {
  HubStats s = stats_;
  s.nodes_connected = 0;
  for (const Node& n : nodes_) s.nodes_connected += n.fd >= 0 ? 1 : 0;
  s.pending = queue_size_;
  s.bus_off = bus_off_ ? 1 : 0;
  return s;
}

std::vector<HubNodeStats> VirtualBusHub::node_stats() const {
  std::vector<HubNodeStats> out;
  for (const Node& n : nodes_) {
    if (n.fd >= 0 || n.stats.connected || n.stats.frames_from > 0 || n.stats.frames_to > 0 || !n.stats.name.empty()) {
      out.push_back(n.stats);
    }
  }
  return out;
}

void VirtualBusHub::handle_command(int slot, const wire::Command& c, TimeNs now) {
  bool ok = true;
  switch (c.op) {
    case wire::CommandOp::kBusOff: set_bus_off(now); break;
    case wire::CommandOp::kRecover: recover(now); break;
    case wire::CommandOp::kErrorFrame: {
      std::array<std::uint8_t, 8> data{};
      std::copy(std::begin(c.data), std::end(c.data), data.begin());
      ok = (c.arg32 & CAN_ERR_MASK) != 0;
      if (ok) send_error_frame(c.arg32, data, now);
      break;
    }
    case wire::CommandOp::kDrop:
      ok = c.arg64 >= 0 && c.arg64 <= 1'000'000'000;
      if (ok) set_drop_probability(static_cast<double>(c.arg64) * 1e-9);
      break;
    case wire::CommandOp::kDelay:
      ok = c.arg64 >= 0;
      if (ok) set_delay(c.arg64);
      break;
  }
  if (nodes_[static_cast<std::size_t>(slot)].fd < 0) return;
  const std::size_t len = wire::encode_command_ack(tx_buf_, c.op, ok);
  send_to(slot, std::span<const std::uint8_t>(tx_buf_.data(), len));
}

void VirtualBusHub::handle_packet(int slot, std::span<const std::uint8_t> message, TimeNs now) {
  Node& n = nodes_[static_cast<std::size_t>(slot)];
  wire::Packet pkt;
  const wire::DecodeStatus st = wire::decode(message, pkt);
  if (!n.handshaken) {
    // The first packet decides whether the peer speaks this protocol at all.
    wire::Hello hello;
    if (st != wire::DecodeStatus::kOk || pkt.type != wire::Type::kHello || !wire::decode_hello(pkt.payload, hello)) {
      ++stats_.rejected_peers;
      close_slot(slot);
      return;
    }
    n.handshaken = true;
    n.control = hello.role == wire::Role::kControl;
    n.recv_own = hello.recv_own_msgs;
    n.stats.name = hello.name;
    n.stats.control = n.control;
    const std::size_t len = wire::encode_hello_ack(tx_buf_, static_cast<std::uint32_t>(slot));
    if (send_to(slot, std::span<const std::uint8_t>(tx_buf_.data(), len)) && bus_off_ && !n.control) {
      const std::size_t blen = wire::encode_bus_state(tx_buf_, true);
      send_to(slot, std::span<const std::uint8_t>(tx_buf_.data(), blen));
    }
    return;
  }
  bool ok = st == wire::DecodeStatus::kOk;
  if (ok) {
    switch (pkt.type) {
      case wire::Type::kFrame: {
        can_frame f{};
        TimeNs ts = 0;
        ok = wire::decode_frame(pkt.payload, f, ts) && is_valid_frame(f, false);
        if (ok) accept_frame(slot, f, now);
        break;
      }
      case wire::Type::kSetFilters:
        ok = wire::decode_filters(pkt.payload, n.filters, n.filter_count);
        break;
      case wire::Type::kSetErrMask:
        ok = wire::decode_err_mask(pkt.payload, n.err_mask);
        break;
      case wire::Type::kSetOptions:
        ok = wire::decode_options(pkt.payload, n.recv_own);
        break;
      case wire::Type::kCommand: {
        wire::Command c;
        ok = wire::decode_command(pkt.payload, c);
        if (ok) handle_command(slot, c, now);
        break;
      }
      case wire::Type::kStatsQuery: {
        ok = pkt.payload.empty();
        if (ok) {
          const HubStats s = stats();
          const std::vector<HubNodeStats> ns = node_stats();
          const std::size_t len = wire::encode_stats_reply(tx_buf_, s, ns);
          send_to(slot, std::span<const std::uint8_t>(tx_buf_.data(), len));
        }
        break;
      }
      default:
        ok = false;  // hub-to-node types, or a second Hello
        break;
    }
  }
  if (!ok) {
    ++n.stats.malformed;
    ++stats_.malformed;
  }
}

int VirtualBusHub::read_node(int slot, TimeNs now, int limit) {
  int count = 0;
  while (count < limit && nodes_[static_cast<std::size_t>(slot)].fd >= 0) {
    const int fd = nodes_[static_cast<std::size_t>(slot)].fd;
    const ssize_t r = ::recv(fd, rx_buf_.data(), rx_buf_.size(), MSG_DONTWAIT | MSG_TRUNC);
    if (r < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN) close_slot(slot);
      break;
    }
    if (r == 0) {  // the node closed its end
      close_slot(slot);
      break;
    }
    ++count;
    if (static_cast<std::size_t>(r) > rx_buf_.size()) {  // truncated: no valid packet is that long
      Node& n = nodes_[static_cast<std::size_t>(slot)];
      if (!n.handshaken) {
        ++stats_.rejected_peers;
        close_slot(slot);
        break;
      }
      ++n.stats.malformed;
      ++stats_.malformed;
      continue;
    }
    handle_packet(slot, std::span<const std::uint8_t>(rx_buf_.data(), static_cast<std::size_t>(r)), now);
  }
  return count;
}

void VirtualBusHub::pump(TimeNs now) {
  // One pass is enough: in this mode the nodes are driven by the pumping thread,
  // so nothing new is sent while the pass runs (the hub only writes to nodes).
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i].fd >= 0) read_node(static_cast<int>(i), now, 1 << 30);
  }
  deliver_due(now);
}

void VirtualBusHub::start(const std::string& socket_path) {
  if (running()) throw std::logic_error("VirtualBusHub::start: already running");
  const std::string what = "virtual CAN bus hub '" + socket_path + "'";
  const sockaddr_un addr = detail::unix_address(socket_path, what);
  const auto* sa = reinterpret_cast<const sockaddr*>(&addr);

  struct stat st{};
  if (::lstat(socket_path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) throw ConfigError(what + ": the path exists and is not a socket");
    const int probe = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
    const bool live = probe >= 0 && ::connect(probe, sa, sizeof addr) == 0;
    if (probe >= 0) ::close(probe);
    if (live) throw ConfigError(what + ": another hub is serving this socket");
    ::unlink(socket_path.c_str());  // stale file of a hub that did not exit cleanly
  }
  listen_fd_ = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (listen_fd_ < 0) throw ConfigError(what + ": socket: " + errno_text(errno));
  if (::bind(listen_fd_, sa, sizeof addr) != 0 || ::listen(listen_fd_, 16) != 0) {
    const int err = errno;
    ::close(listen_fd_);
    listen_fd_ = -1;
    throw ConfigError(what + ": bind/listen: " + errno_text(err));
  }
  wake_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (wake_fd_ < 0) {
    const int err = errno;
    ::close(listen_fd_);
    listen_fd_ = -1;
    ::unlink(socket_path.c_str());
    throw ConfigError(what + ": eventfd: " + errno_text(err));
  }
  socket_path_ = socket_path;
  running_.store(true, std::memory_order_release);
  thread_ = std::thread([this] { thread_main(); });
}

void VirtualBusHub::stop() {
  if (!thread_.joinable()) return;
  const std::uint64_t one = 1;
  (void)!::write(wake_fd_, &one, sizeof one);
  thread_.join();
  running_.store(false, std::memory_order_release);
  ::close(listen_fd_);
  ::close(wake_fd_);
  listen_fd_ = wake_fd_ = -1;
  ::unlink(socket_path_.c_str());
  for (std::size_t i = 0; i < nodes_.size(); ++i) close_slot(static_cast<int>(i));
}

void VirtualBusHub::thread_main() {
  std::vector<pollfd> fds(nodes_.size() + 2);
  std::vector<int> slot_of(nodes_.size());
  for (;;) {
    fds[0] = {wake_fd_, POLLIN, 0};
    fds[1] = {listen_fd_, POLLIN, 0};
    std::size_t count = 2;
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      if (nodes_[i].fd < 0) continue;
      slot_of[count - 2] = static_cast<int>(i);
      fds[count++] = {nodes_[i].fd, POLLIN, 0};
    }
    int timeout_ms = -1;
    if (queue_size_ > 0) {
      const TimeNs left = queue_[queue_head_].due - monotonic_now();
      timeout_ms = left <= 0 ? 0 : static_cast<int>(left / kNsPerMillisecond + 1);
    }
    const int r = ::poll(fds.data(), count, timeout_ms);
    if (r < 0 && errno != EINTR) break;
    if (fds[0].revents != 0) break;
    const TimeNs now = monotonic_now();
    if ((fds[1].revents & POLLIN) != 0) {
      for (;;) {
        const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (fd < 0) break;
        adopt_connection(fd);
      }
    }
    for (std::size_t k = 2; k < count; ++k) {
      if (fds[k].revents != 0) read_node(slot_of[k - 2], now, kThreadedReadBatch);
    }
    deliver_due(now);
  }
}

}  // namespace carenav::hal::can
