#pragma once
// The controller assembly (DESIGN §1, §3): builds the stages from a validated
// configuration, wires them with queues and mailboxes, and runs them either on
// their own threads against the monotonic clock, or under the deterministic
// scheduler against a virtual clock.
#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "carenav/rt/controller_config.hpp"
#include "carenav/rt/run_result.hpp"
#include "carenav/rt/scheduler.hpp"

namespace carenav::rt {

struct RunOptions {
  bool realtime = false;                 ///< threads + wall clock; otherwise deterministic and as fast as possible
  const std::atomic<bool>* stop = nullptr;   ///< set by a signal handler to stop cleanly
  std::function<void(const std::string&)> log;  ///< status lines (real-time mode prints one a second)
  StageObserver* observer = nullptr;     ///< deterministic mode: hooks around each stage tick (tests)
  /// Service hooks (systemd notify), called from the main thread only:
  std::function<void()> on_ready;        ///< once: the HAL is up and the first planner cycle has run
  std::function<void()> on_healthy;      ///< about once a second while the planner loop is healthy (watchdog)
  std::function<void(const std::string&)> on_status;  ///< a one-line status for the service manager
  std::function<void()> on_stopping;     ///< once: a stop was requested and shutdown begins
  std::filesystem::path log_file;        ///< --log: the MCAP file to record (telemetry/run_log.hpp); empty = none
};

class EstimationStage;
class PlannerStage;
struct Wiring;

/// What replay (replay.hpp) drives instead of the simulator: the stages after
/// the HAL, on the virtual clock. Valid while the controller lives.
struct ReplayParts {
  Wiring& wiring;
  EstimationStage& estimation;
  PlannerStage& planner;
  VirtualClock& clock;
  TimeNs planner_period;
};

class Controller {
 public:
  /// Loads the map and builds everything; every allocation of the run happens
  /// here. Throws ConfigError (start or goal not in free space, unreachable goal,
  /// bad map or trajectory file). Not real-time safe.
  explicit Controller(const ControllerConfig& cfg);
  ~Controller();
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  /// Runs until the mission ends, duration_s passes, a collision (if configured)
  /// or a stop request. Call once.
  RunResult run(const RunOptions& options);

  const ControllerConfig& config() const { return cfg_; }
  const OccupancyGrid& map() const;
  /// For replay only, instead of run(). Not real-time safe.
  ReplayParts replay_parts();

 private:
  struct Parts;
  void run_deterministic(const RunOptions& options);
  void run_threads(const RunOptions& options);
  RunResult collect(const RunOptions& options, double wall_s);
  bool check_end(TimeNs now);
  void start_log(const RunOptions& options);

  ControllerConfig cfg_;
  std::unique_ptr<Parts> parts_;
};

}  // namespace carenav::rt
