#pragma once
// Time in carenav is an integer count of nanoseconds: exact, totally ordered and
// bit-identical across runs, which floating-point seconds are not.
#include <cmath>
#include <cstdint>

namespace carenav {

using TimeNs = std::int64_t;  ///< nanoseconds since an epoch chosen by the clock

inline constexpr TimeNs kNsPerSecond = 1'000'000'000;
inline constexpr TimeNs kNsPerMillisecond = 1'000'000;
inline constexpr TimeNs kNsPerMicrosecond = 1'000;

constexpr double to_seconds(TimeNs t) { return static_cast<double>(t) * 1e-9; }
inline TimeNs from_seconds(double s) { return static_cast<TimeNs>(std::llround(s * 1e9)); }
constexpr TimeNs from_millis(std::int64_t ms) { return ms * kNsPerMillisecond; }
constexpr TimeNs hz_to_period(double hz) { return static_cast<TimeNs>(1e9 / hz + 0.5); }

}  // namespace carenav
