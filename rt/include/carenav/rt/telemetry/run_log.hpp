#pragma once
// The log writer (issue 4): drains the telemetry queues, formats Foxglove JSON
// (and carenav's own channels, log_codec.hpp) and writes one MCAP file per run
// (hal/log/mcap_writer.hpp: zstd chunks, CRCs, message indexes, summary). The
// configuration YAML and the seed go into a Metadata record right after the
// Header, so replay finds them even when the end of the file is damaged.
//
// Off the real-time path: in real-time mode drain() runs on its own thread; in
// deterministic mode LogDrainStage calls it at the end of every scheduler
// instant, so a --fast log is complete and byte-identical for the same
// configuration and seed (nothing from the wall clock goes into it).
//
// Messages are written in log-time order (the records of one drain are merged
// by time; a record older than what was already written — real time only — is
// written at the last written time, its own stamp stays in publish_time).
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "carenav/core/grid.hpp"
#include "carenav/rt/stage.hpp"
#include "carenav/rt/telemetry/log_summary.hpp"
#include "carenav/rt/telemetry/telemetry.hpp"
#include "carenav/rt/wiring.hpp"

namespace carenav::hal {
class McapWriter;
}

namespace carenav::rt::telemetry {

struct RunLogInfo {
  std::string config_yaml;   ///< the configuration file's text
  std::string config_file;   ///< its absolute path (relative paths in it resolve there)
  std::uint64_t seed = 0;
  double duration_s = 0.0;
  bool realtime = false;
  const OccupancyGrid* map = nullptr;  ///< written once as /map
  Pose2 X_base_laser;
};

/// What the writer polls for events; read-only, safe from any thread.
struct EventSources {
  const Wiring* wiring = nullptr;
  const PlannerStage* planner = nullptr;
  const std::atomic<std::uint64_t>* planner_overruns = nullptr;  ///< real time only
};

class RunLog {
 public:
  /// Creates the file, writes schemas, channels, the configuration metadata and
  /// the map. Throws std::runtime_error naming the path. Not real-time safe.
  RunLog(const std::filesystem::path& path, const RunLogInfo& info, TelemetryQueues& queues, EventSources events);
  ~RunLog();
  RunLog(const RunLog&) = delete;
  RunLog& operator=(const RunLog&) = delete;

  /// Writes everything queued, and events for what changed since the last call.
  /// One thread at a time (the writer's). Not real-time safe.
  void drain(TimeNs now);
  /// Last drain, the outcome (event and /outcome), then closes the file.
  void finish(const std::string& outcome, TimeNs outcome_time);
  const LogSummary& summary() const { return summary_; }

 private:
  struct Pending;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  LogSummary summary_;
};

/// Deterministic mode: drains the log at every instant, after the other stages.
class LogDrainStage final : public Stage {
 public:
  explicit LogDrainStage(RunLog& log) : log_(log) {}
  const char* name() const override { return "log-writer"; }
  /// NOT real-time safe (formats and writes the file): never on a real-time thread.
  void tick(TimeNs now) override { log_.drain(now); }

 private:
  RunLog& log_;
};

}  // namespace carenav::rt::telemetry
