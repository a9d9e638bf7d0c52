#pragma once
// `carenav --replay FILE.mcap` (issue 4): feeds the estimation inputs a run
// recorded (telemetry/log_codec.hpp: wheel states, localisation fixes, laser
// scans, each with the estimation tick that consumed it) through the same
// estimation and planner stages on the virtual clock, without simulator
// physics, and compares the replayed velocity commands with the recorded ones
// bit for bit.
//
// - Inputs are grouped by recorded estimation tick; each group is pushed into
//   the wiring's queues and the estimation stage ticks once at the recorded
//   time; the planner ticks at its own period (from the configuration) up to the
//   last recorded command. Safe-state latches and external ends of the mission
//   (timeout, collision, stop) are re-applied at their recorded times: they come
//   from parts that replay does not run.
// - The configuration comes from the log's Metadata record (YAML text, seed,
//   duration) unless --config names another; with another configuration the
//   differences are the point and are reported, not an error.
// - A damaged log (truncated, a corrupt chunk): the damage is reported with its
//   byte offset and the messages before it are replayed and compared.
// - Exact for --fast logs. A --realtime log replays the recorded input timing,
//   but which snapshot each planner cycle saw depended on thread timing, so
//   differences there are expected.
//
// Not real-time safe (file I/O, allocation).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "carenav/rt/telemetry/log_codec.hpp"

namespace carenav::rt {

struct ReplayOptions {
  std::filesystem::path log;
  std::filesystem::path config;  ///< empty: the configuration recorded in the log
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_s;
};

struct ReplayResult {
  std::string config_source;         ///< "recorded in the log" or the --config path
  bool changed_config = false;       ///< --config given: differences are reported, not failures
  std::uint64_t recorded_commands = 0;
  std::uint64_t replayed_commands = 0;
  std::uint64_t input_ticks = 0, wheel_states = 0, fixes = 0, scans = 0, people = 0;
  std::uint64_t bad_messages = 0;    ///< input or command messages that did not decode (skipped)
  std::uint64_t queue_overflows = 0; ///< a recorded tick held more inputs than a queue holds
  bool identical = false;
  std::int64_t first_mismatch = -1;  ///< index into the command streams, -1 if none
  std::optional<telemetry::CommandSample> recorded_at_mismatch, replayed_at_mismatch;
  bool damaged = false;
  std::uint64_t damage_offset = 0;
  std::string damage;                ///< the reader's description of the first problem
  std::string notes;                 ///< further lines (bad messages, ...)

  /// The report: "replay: FILE: N commands, identical" or the first mismatch.
  std::string text(const std::filesystem::path& log) const;
  /// 0 identical (or a changed configuration ran), 1 mismatch or damage.
  int exit_code() const;
};

/// Runs the replay. Throws ConfigError for a bad or missing configuration and
/// std::runtime_error when the log cannot be opened or holds nothing to replay.
ReplayResult replay_log(const ReplayOptions& options);

}  // namespace carenav::rt
