#pragma once
// Small helpers shared by the device classes (rt/src/devices only).
#include <time.h>

#include <algorithm>
#include <cstring>
#include <string_view>

#include "carenav/core/time.hpp"
#include "carenav/hal/device_health.hpp"
#include "carenav/rt/devices/device_health_snapshot.hpp"
#include "carenav/rt/mailbox.hpp"

namespace carenav::rt::detail {

/// Sleeps `ns` (nothing when <= 0). Real-time safe (a system call, no allocation).
inline void sleep_ns(TimeNs ns) {
  if (ns <= 0) return;
  timespec ts{static_cast<time_t>(ns / kNsPerSecond), static_cast<long>(ns % kNsPerSecond)};
  nanosleep(&ts, nullptr);
}

/// Sets the last error text and time without counting an error. Real-time safe.
inline void note_error(hal::DeviceHealth& h, TimeNs now, std::string_view what) {
  const std::size_t n = std::min(what.size(), h.last_error.size() - 1);
  std::memcpy(h.last_error.data(), what.data(), n);
  h.last_error[n] = '\0';
  h.last_error_time = now;
}

/// Opens `dev` when it is closed and its next attempt (`next_open`) is due; the
/// attempt after is `interval` later, so a missing device is not retried in a busy
/// loop. Returns true when `dev` is open. Otherwise it sleeps until the next
/// attempt or for `max_wait`, whichever is sooner, and returns false. `now()` is the
/// device's clock. Real-time safe while open; opening is not.
template <class Device, class Clock>
bool open_when_due(Device& dev, TimeNs& next_open, TimeNs interval, TimeNs max_wait, const Clock& now) {
  if (dev.is_open()) return true;
  TimeNs t = now();
  if (t >= next_open) {
    next_open = t + interval;
    (void)dev.open();
    t = now();
  }
  if (dev.is_open()) return true;
  sleep_ns(std::min(max_wait, next_open - t));
  return false;
}

/// Health of a driver (`driver`) plus the device's own errors (`own`) and the
/// queue's drops: the newer last error wins. Real-time safe.
inline hal::DeviceHealth merge_health(const hal::DeviceHealth& driver, const hal::DeviceHealth& own,
                                      std::uint64_t queue_drops) {
  hal::DeviceHealth h = driver;
  h.drops += queue_drops + own.drops;
  h.errors += own.errors;
  if (own.last_error_time != hal::DeviceHealth::kNever && own.last_error_time >= h.last_error_time) {
    h.last_error = own.last_error;
    h.last_error_time = own.last_error_time;
  }
  return h;
}

/// Publishes one health snapshot to the device's mailbox and, if set, its second
/// reader's. Real-time safe.
inline void publish_health(Mailbox<DeviceHealthSnapshot>& mailbox, Mailbox<DeviceHealthSnapshot>* second,
                           const hal::DeviceHealth& health, DeviceState state, TimeNs now, TimeNs period,
                           std::uint64_t queue_drops) {
  DeviceHealthSnapshot s;
  s.health = health;
  s.state = state;
  s.at = now;
  s.period = period;
  s.queue_drops = queue_drops;
  mailbox.write(s);
  if (second != nullptr) second->write(s);
}

}  // namespace carenav::rt::detail
