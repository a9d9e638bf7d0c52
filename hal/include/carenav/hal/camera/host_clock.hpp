#pragma once
// The host clock a camera driver stamps frames with. The runtime passes its
// Clock (rt::MonotonicClock in real mode); an empty function means CLOCK_MONOTONIC.
#include <functional>

#include "carenav/core/time.hpp"

namespace carenav::hal::camera {

using HostClock = std::function<TimeNs()>;

/// CLOCK_MONOTONIC in ns. Real-time safe.
TimeNs monotonic_now() noexcept;

}  // namespace carenav::hal::camera
