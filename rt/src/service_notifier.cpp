#include "carenav/rt/service_notifier.hpp"

#include <cstdint>
#include <cstdlib>
#include <systemd/sd-daemon.h>

// Why libsystemd and not our own sendto() on an AF_UNIX datagram socket: the
// protocol looks trivial but has corners that a hand-written sender gets wrong
// and that only show up on some systems: abstract-namespace sockets ('@' prefix),
// vsock addresses (AF_VSOCK "vsock:CID:PORT" for VMs and containers), sending
// with SCM_CREDENTIALS so the manager attributes the message to the right PID
// under NotifyAccess=main, WATCHDOG_PID checking in sd_watchdog_enabled, and the
// message length limits. libsystemd is already on every systemd host (it is
// what systemd itself links), is a Debian package with a stable ABI, and tracks
// protocol changes for us.

namespace carenav::rt {

namespace {
std::string one_line(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return s;
}
}  // namespace

ServiceNotifier::ServiceNotifier() {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  enabled_ = socket != nullptr && socket[0] != '\0';
  std::uint64_t usec = 0;
  // > 0: WATCHDOG_USEC is set and WATCHDOG_PID (if set) is our PID.
  if (enabled_ && sd_watchdog_enabled(0, &usec) > 0 && usec > 0) {
    watchdog_period_ = static_cast<TimeNs>(usec) * kNsPerMicrosecond;
  }
}

void ServiceNotifier::send(const std::string& message) {
  if (!enabled_) return;
  const int r = sd_notify(0, message.c_str());
  if (r > 0) {
    ++sent_;
  } else if (r < 0) {
    ++failures_;
    last_error_ = r;
  }
}

void ServiceNotifier::ready(const std::string& status) {
  if (ready_sent_) return;
  ready_sent_ = true;
  send(status.empty() ? std::string("READY=1") : "READY=1\nSTATUS=" + one_line(status));
}

bool ServiceNotifier::watchdog(TimeNs now) {
  if (!watchdog_enabled()) return false;
  if (pinged_ && now - last_ping_ < watchdog_period_ / 2) return false;
  pinged_ = true;
  last_ping_ = now;
  send("WATCHDOG=1");
  return true;
}

void ServiceNotifier::status(const std::string& text) { send("STATUS=" + one_line(text)); }

void ServiceNotifier::stopping(const std::string& status) {
  if (stopping_sent_) return;
  stopping_sent_ = true;
  send(status.empty() ? std::string("STOPPING=1") : "STOPPING=1\nSTATUS=" + one_line(status));
}

}  // namespace carenav::rt
