#pragma once
// The fixed-rate planner stage: reads the newest world snapshot, guards against
// stale sensing, runs the planner, sequences goals (and patrols), and publishes
// the velocity command. Also the place where the command stream is hashed.
#include <atomic>
#include <cstdint>
#include <vector>

#include "carenav/planning/dwa.hpp"
#include "carenav/rt/command_hash.hpp"
#include "carenav/rt/controller_config.hpp"
#include "carenav/rt/histogram.hpp"
#include "carenav/rt/stage.hpp"
#include "carenav/rt/wiring.hpp"

namespace carenav::rt {

/// Why a run ended; `Running` while it goes on.
enum class Outcome : int { Running, Goal, PatrolDone, Collision, Timeout, Stuck, SafeStop, Stopped };
const char* to_string(Outcome);

struct PlannerStageConfig {
  std::vector<Goal> goals;
  bool patrol = false;
  TimeNs period = 100'000'000;
  TimeNs stale_laser_after = 75'000'000;  ///< laser older than this → zero velocity
};

class PlannerStage final : public Stage {
 public:
  PlannerStage(planning::Planner& planner, Wiring& wiring, const PlannerStageConfig& cfg);  // sets the first goal
  const char* name() const override { return "planner"; }
  /// One cycle. Real-time safe: no allocation, no locks, no I/O.
  void tick(TimeNs now) override;

  /// The mission is over (all goals reached, or stuck); set from tick().
  Outcome outcome() const { return outcome_.load(std::memory_order_acquire); }
  TimeNs outcome_time() const { return outcome_time_; }
  /// Compute time of each cycle, measured on the monotonic clock in every mode.
  const LatencyHistogram& cycle_time() const { return cycle_time_; }

  struct Stats {
    std::uint64_t cycles = 0;
    std::uint64_t stale_cycles = 0;      ///< zero velocity because sensing was stale
    std::uint64_t no_snapshot_cycles = 0;
    std::uint64_t goals_reached = 0;
    std::uint64_t fallback_cycles = 0;   ///< rotate/stop fallbacks
    std::uint64_t status_counts[16] = {};
  };
  const Stats& stats() const { return stats_; }
  std::uint64_t command_hash() const { return hash_.value(); }
  const planning::PlanResult& last_result() const { return last_; }
  /// The command of the last cycle as published, its status, and whether the
  /// planner itself ran in that cycle (read on the planner's thread: the log tap).
  const VelocityCommand& last_command() const { return last_cmd_; }
  planning::PlanStatus last_status() const { return last_status_; }
  bool planned_last_cycle() const { return planned_; }
  std::size_t goal_index() const { return goal_index_; }
  /// Requests the end of the mission (signal, duration): the next tick commands zero.
  void finish(Outcome o, TimeNs t);

 private:
  void publish(TimeNs now, const Twist2& cmd, planning::PlanStatus status);
  void advance_goal(TimeNs now);

  planning::Planner& planner_;
  Wiring& wiring_;
  PlannerStageConfig cfg_;
  std::size_t goal_index_ = 0;
  std::atomic<Outcome> outcome_{Outcome::Running};
  TimeNs outcome_time_ = 0;
  LatencyHistogram cycle_time_;
  Stats stats_;
  CommandHash hash_;
  planning::PlanResult last_{};
  VelocityCommand last_cmd_{};
  planning::PlanStatus last_status_ = planning::PlanStatus::Idle;
  bool planned_ = false;
};

}  // namespace carenav::rt
