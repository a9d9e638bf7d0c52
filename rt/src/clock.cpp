#include "carenav/rt/clock.hpp"

#include <cerrno>
#include <ctime>

namespace carenav::rt {

TimeNs MonotonicClock::now() const {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerSecond + static_cast<TimeNs>(ts.tv_nsec);
}

void MonotonicClock::sleep_until(TimeNs t) {
  if (t <= 0) return;  // monotonic time is positive: such a deadline has passed
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t / kNsPerSecond);
  ts.tv_nsec = static_cast<long>(t % kNsPerSecond);
  // An absolute deadline makes restarting after a signal exact: no remaining-time
  // bookkeeping, no drift. clock_nanosleep returns the error, it does not set errno.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

void VirtualClock::advance_to(TimeNs t) {
  TimeNs cur = now_.load(std::memory_order_relaxed);
  while (t > cur && !now_.compare_exchange_weak(cur, t, std::memory_order_release,
                                                std::memory_order_relaxed)) {
  }
}

}  // namespace carenav::rt
