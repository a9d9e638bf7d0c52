#pragma once
// Health of one device stream (laser, camera, CAN node): counters, a smoothed
// frame rate, the last error and a staleness test. Owned and written by the
// device's thread; other threads see copies published through an rt mailbox.
// Every method is real-time safe (no allocation: the error text is a fixed array).
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string_view>

#include "carenav/core/time.hpp"

namespace carenav::hal {

struct DeviceHealth {
  static constexpr TimeNs kNever = std::numeric_limits<TimeNs>::min();

  std::uint64_t frames = 0;  ///< frames delivered
  std::uint64_t drops = 0;   ///< frames known lost (sequence gaps, queue overflow)
  std::uint64_t errors = 0;  ///< failed reads, bad frames (each also sets last_error)
  TimeNs last_frame_time = kNever;
  TimeNs last_error_time = kNever;
  double interval_ns = 0.0;  ///< exponentially smoothed time between frames, 0 until two frames
  std::array<char, 160> last_error{};  ///< NUL-terminated, truncated

  /// Counts a frame at `now` and updates the smoothed interval (weight `alpha` for the newest).
  void record_frame(TimeNs now, double alpha = 0.1) noexcept {
    if (last_frame_time != kNever && now > last_frame_time) {
      const double dt = static_cast<double>(now - last_frame_time);
      interval_ns = interval_ns > 0.0 ? interval_ns + alpha * (dt - interval_ns) : dt;
    }
    last_frame_time = now;
    ++frames;
  }
  void record_drops(std::uint64_t n) noexcept { drops += n; }
  void record_error(TimeNs now, std::string_view what) noexcept {
    ++errors;
    last_error_time = now;
    const std::size_t n = std::min(what.size(), last_error.size() - 1);
    std::memcpy(last_error.data(), what.data(), n);
    last_error[n] = '\0';
  }
  std::string_view last_error_text() const noexcept { return {last_error.data()}; }

  /// Smoothed frame rate in Hz (0 until two frames).
  double rate_hz() const noexcept { return interval_ns > 0.0 ? 1e9 / interval_ns : 0.0; }

  /// True when no frame arrived yet or the last one is more than n periods old.
  bool stale(TimeNs now, TimeNs period, int n) const noexcept {
    if (last_frame_time == kNever) return true;
    return now - last_frame_time > period * static_cast<TimeNs>(n);
  }
};

}  // namespace carenav::hal
