#pragma once
// Small helpers shared by the hal executables (carenav-drive-emulator,
// carenav-laser-emulator): the stop flag their signal handlers set, the monotonic
// clock of their loops, and strict number parsing for command-line values.
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <ctime>

#include "carenav/core/time.hpp"

namespace carenav::app {

/// Set by on_stop_signal (SIGTERM/SIGINT); the main loop runs while it is 0.
inline volatile std::sig_atomic_t g_stop = 0;
inline void on_stop_signal(int) { g_stop = 1; }

inline TimeNs monotonic() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

/// The whole of `s` as a finite number; false for empty, trailing text, NaN, inf.
inline bool parse_double(const char* s, double& out) {
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end != s && *end == '\0' && std::isfinite(out);
}

}  // namespace carenav::app
