#pragma once
// The JSON of carenav's own log channels: the exact controller inputs replay
// needs (wheel states, localisation fixes, laser scans), the velocity commands
// and the run's outcome. Doubles are written so that they parse back to the same
// bits (shortest round-trip digits; NaN and ±inf as the strings "nan", "inf",
// "-inf"); scan ranges as base64 of the little-endian float32s, bit-exact.
// Times are integer nanoseconds. Not real-time safe (writer and replay only).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "carenav/core/people_sample.hpp"
#include "carenav/core/samples.hpp"
#include "carenav/planning/dwa.hpp"

namespace carenav::rt::telemetry {

inline constexpr std::string_view kTopicWheelState = "/input/wheel_state";
inline constexpr std::string_view kTopicFix = "/input/fix";
inline constexpr std::string_view kTopicScanInput = "/input/scan";
inline constexpr std::string_view kTopicPeopleInput = "/input/people";
inline constexpr std::string_view kTopicCmdVel = "/cmd_vel";
inline constexpr std::string_view kTopicOutcome = "/outcome";
inline constexpr std::string_view kConfigMetadata = "carenav.config";  ///< MCAP Metadata name

/// Which estimation tick consumed an input, and when.
struct TickInfo {
  std::uint64_t tick = 0;
  TimeNs tick_time = 0;
};

struct CommandSample {
  TimeNs stamp = 0;
  std::uint64_t cycle = 0;
  double v = 0.0, w = 0.0;
  std::string status;
  bool operator==(const CommandSample&) const = default;
};

struct OutcomeSample {
  std::string outcome;        ///< to_string(Outcome)
  TimeNs time = 0;            ///< controller time it was decided
  std::string safe_reason;    ///< empty unless the safety latch was set
  TimeNs safe_time = -1;
};

/// The schema (JSON Schema text) of each own channel, by schema name.
const std::string& own_schema(std::string_view schema_name);

std::string encode_wheel_state(const TickInfo& t, const WheelState& s);
std::string encode_fix(const TickInfo& t, const LocalisationFix& f);
std::string encode_scan_input(const TickInfo& t, const LaserScan& s);
std::string encode_people_input(const TickInfo& t, const PeopleObservation& o);
std::string encode_command(const CommandSample& c);
std::string encode_outcome(const OutcomeSample& o);

/// Decoders: false with `error` set for malformed JSON or missing/ill-typed fields.
/// decode_scan_input resizes s.ranges to the recorded beam count.
bool decode_wheel_state(std::string_view json, TickInfo& t, WheelState& s, std::string& error);
bool decode_fix(std::string_view json, TickInfo& t, LocalisationFix& f, std::string& error);
bool decode_scan_input(std::string_view json, TickInfo& t, LaserScan& s, std::string& error);
/// Fills o.people (resized to at least the recorded count) and o.count.
bool decode_people_input(std::string_view json, TickInfo& t, PeopleObservation& o, std::string& error);
bool decode_command(std::string_view json, CommandSample& c, std::string& error);
bool decode_outcome(std::string_view json, OutcomeSample& o, std::string& error);

}  // namespace carenav::rt::telemetry
