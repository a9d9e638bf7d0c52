#include "carenav/hal/can/socketcan_transport.hpp"

#include <fcntl.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "carenav/core/validation.hpp"
#include "carenav/hal/can/can_frame_util.hpp"

namespace carenav::hal::can {
namespace {

constexpr can_err_mask_t kAlwaysWatched = CAN_ERR_BUSOFF | CAN_ERR_RESTARTED;

std::string errno_text(int err) { return std::strerror(err); }

}  // namespace

bool socketcan_available(std::string& why, std::string* ifname) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    why = std::string("no kernel CAN support: socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: ") + errno_text(errno) +
          " (modprobe can_raw vcan)";
    return false;
  }
  ::close(fd);
  const char* env = std::getenv("CARENAV_VCAN");
  const std::string name = env != nullptr && env[0] != '\0' ? env : "vcan0";
  if (::if_nametoindex(name.c_str()) == 0) {
    why = "no CAN interface '" + name + "' (" + errno_text(errno) +
          "); create one with: ip link add dev vcan0 type vcan && ip link set up vcan0, or set CARENAV_VCAN";
    return false;
  }
  if (ifname != nullptr) *ifname = name;
  why.clear();
  return true;
}

SocketCanTransport::SocketCanTransport(const std::string& ifname) : name_(ifname) {
  const std::string what = "socketcan '" + ifname + "'";
  if (ifname.empty() || ifname.size() >= IFNAMSIZ) {
    throw ConfigError(what + ": interface name must be 1.." + std::to_string(IFNAMSIZ - 1) + " characters");
  }
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC | SOCK_NONBLOCK, CAN_RAW);
  if (fd_ < 0) {
    throw ConfigError(what + ": cannot open a CAN_RAW socket: " + errno_text(errno) +
                      " (the kernel has no CAN support; load the can and can_raw modules, or use virtual:<path>)");
  }
  const unsigned index = ::if_nametoindex(ifname.c_str());
  if (index == 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw ConfigError(what + ": no such interface: " + errno_text(err));
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw ConfigError(what + ": bind: " + errno_text(err));
  }
  const int on = 1;
  if (::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw ConfigError(what + ": SO_TIMESTAMPNS: " + errno_text(err));
  }
  set_error_mask(0);
  if (!last_error_.empty()) {
    ::close(fd_);
    fd_ = -1;
    throw ConfigError(what + ": " + last_error_);
  }
}

SocketCanTransport::~SocketCanTransport() {
  if (fd_ >= 0) ::close(fd_);
}

void SocketCanTransport::set_option(int option, const void* value, unsigned size, const char* what) {
  if (::setsockopt(fd_, SOL_CAN_RAW, option, value, size) != 0) {
    last_error_ = std::string(what) + ": " + errno_text(errno);
  }
}

void SocketCanTransport::set_filters(std::span<const can_filter> filters) {
  if (filters.size() > CAN_RAW_FILTER_MAX) {
    last_error_ = "CAN_RAW_FILTER: at most " + std::to_string(CAN_RAW_FILTER_MAX) + " filters";
    return;
  }
  set_option(CAN_RAW_FILTER, filters.empty() ? nullptr : filters.data(),
             static_cast<unsigned>(filters.size() * sizeof(can_filter)), "CAN_RAW_FILTER");
}

void SocketCanTransport::set_error_mask(can_err_mask_t mask) {
  user_err_mask_ = mask & CAN_ERR_MASK;
  const can_err_mask_t kernel_mask = user_err_mask_ | kAlwaysWatched;
  set_option(CAN_RAW_ERR_FILTER, &kernel_mask, sizeof kernel_mask, "CAN_RAW_ERR_FILTER");
}

void SocketCanTransport::set_recv_own_msgs(bool on) {
  const int v = on ? 1 : 0;
  set_option(CAN_RAW_RECV_OWN_MSGS, &v, sizeof v, "CAN_RAW_RECV_OWN_MSGS");
}

IoStatus SocketCanTransport::send(const can_frame& frame) {
  if (bus_off_) {
    ++stats_.tx_failed;
    return IoStatus::kBusOff;
  }
  for (;;) {
    const ssize_t n = ::write(fd_, &frame, sizeof frame);
    if (n == static_cast<ssize_t>(sizeof frame)) {
      ++stats_.tx_frames;
      return IoStatus::kOk;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == ENOBUFS)) {
      ++stats_.tx_would_block;
      return IoStatus::kWouldBlock;
    }
    ++stats_.tx_failed;
    if (n < 0 && (errno == ENETDOWN || errno == ENODEV || errno == ENXIO)) return IoStatus::kClosed;
    return IoStatus::kError;
  }
}

IoStatus SocketCanTransport::receive(RxFrame& out) {
  for (;;) {
    can_frame frame{};
    iovec iov{&frame, sizeof frame};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN) return IoStatus::kWouldBlock;
      if (errno == ENETDOWN || errno == ENODEV) return IoStatus::kClosed;
      return IoStatus::kError;
    }
    if (static_cast<std::size_t>(n) != sizeof frame || (msg.msg_flags & MSG_TRUNC) != 0 || frame.len > CAN_MAX_DLEN) {
      ++stats_.rx_malformed;  // CAN FD frames on this socket, or garbage
      continue;
    }
    TimeNs stamp = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        stamp = static_cast<TimeNs>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
      }
    }
    if (is_error_frame(frame)) {
      if ((frame.can_id & CAN_ERR_BUSOFF) != 0) bus_off_ = true;
      if ((frame.can_id & CAN_ERR_RESTARTED) != 0) bus_off_ = false;
      if ((frame.can_id & user_err_mask_) == 0) continue;  // only watched internally
      ++stats_.rx_error_frames;
    }
    ++stats_.rx_frames;
    out.frame = frame;
    out.timestamp = stamp;
    return IoStatus::kOk;
  }
}

}  // namespace carenav::hal::can
