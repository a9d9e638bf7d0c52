#pragma once
// The service manager's side channel (DESIGN §3: the main thread does systemd
// notify and watchdog). A thin wrapper over libsystemd's sd_notify(3): READY=1,
// WATCHDOG=1, STATUS=, STOPPING=1. Outside systemd (NOTIFY_SOCKET unset) every
// call is a no-op, so the same binary runs from a shell, a test or a unit.
#include <string>

#include "carenav/core/time.hpp"

namespace carenav::rt {

class ServiceNotifier {
 public:
  /// Reads NOTIFY_SOCKET, WATCHDOG_USEC and WATCHDOG_PID once. The variables are
  /// left in the environment (nothing here spawns children, and NotifyAccess=main
  /// ignores them anyway). Not real-time safe.
  ServiceNotifier();

  /// NOTIFY_SOCKET is set: we run under a service manager that listens.
  bool enabled() const { return enabled_; }
  /// The manager expects WATCHDOG=1 pings (WatchdogSec= set, for this PID).
  bool watchdog_enabled() const { return watchdog_period_ > 0; }
  /// WatchdogUsec in ns (0 when the watchdog is off).
  TimeNs watchdog_period() const { return watchdog_period_; }

  /// READY=1 and, with `status`, a STATUS= in the same datagram. Sent once;
  /// later calls do nothing. Not real-time safe (a syscall, a string).
  void ready(const std::string& status = {});
  /// WATCHDOG=1 if the watchdog is enabled and at least half the period has
  /// passed since the last ping (`now` is any monotonic time in ns; the first
  /// call always pings). Returns true when a ping was sent. Not real-time safe.
  bool watchdog(TimeNs now);
  /// STATUS=<text> (one line; newlines are replaced by spaces). Not real-time safe.
  void status(const std::string& text);
  /// STOPPING=1, with an optional STATUS=. Sent once. Not real-time safe.
  void stopping(const std::string& status = {});

  /// Datagrams sent and sd_notify failures (negative errno), for the report and tests.
  int sent() const { return sent_; }
  int failures() const { return failures_; }
  int last_error() const { return last_error_; }

 private:
  void send(const std::string& message);

  bool enabled_ = false;
  TimeNs watchdog_period_ = 0;
  TimeNs last_ping_ = 0;
  bool pinged_ = false;
  bool ready_sent_ = false;
  bool stopping_sent_ = false;
  int sent_ = 0;
  int failures_ = 0;
  int last_error_ = 0;
};

}  // namespace carenav::rt
