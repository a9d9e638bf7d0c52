#include "carenav/hal/camera/host_clock.hpp"

#include <ctime>

namespace carenav::hal::camera {

TimeNs monotonic_now() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerSecond + static_cast<TimeNs>(ts.tv_nsec);
}

}  // namespace carenav::hal::camera
