#include "carenav/rt/stages/planner_stage.hpp"

#include <ctime>

namespace carenav::rt {
namespace {

TimeNs monotonic_now() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

}  // namespace

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::Running: return "running";
    case Outcome::Goal: return "goal";
    case Outcome::PatrolDone: return "patrol_done";
    case Outcome::Collision: return "collision";
    case Outcome::Timeout: return "timeout";
    case Outcome::Stuck: return "stuck";
    case Outcome::SafeStop: return "safe_stop";
    case Outcome::Stopped: return "stopped";
  }
  return "?";
}

PlannerStage::PlannerStage(planning::Planner& planner, Wiring& wiring, const PlannerStageConfig& cfg)
    : planner_(planner), wiring_(wiring), cfg_(cfg) {
  if (cfg_.goals.empty()) throw std::invalid_argument("planner stage: no goals");
  const auto& g = cfg_.goals.front();
  if (!planner_.set_goal({g.x, g.y})) {
    throw ConfigError("goals[0] = (" + std::to_string(g.x) + ", " + std::to_string(g.y) +
                      "): must be reachable from free space of the map");
  }
}

void PlannerStage::finish(Outcome o, TimeNs t) {
  Outcome expected = Outcome::Running;
  if (outcome_.compare_exchange_strong(expected, o, std::memory_order_acq_rel)) outcome_time_ = t;
}

void PlannerStage::publish(TimeNs now, const Twist2& cmd, planning::PlanStatus status) {
  VelocityCommand& out = wiring_.command.write_buffer();
  out.stamp = now;
  out.twist = cmd;
  out.cycle = stats_.cycles;
  wiring_.command.publish();
  last_cmd_ = out;
  last_status_ = status;
  hash_.add(static_cast<std::uint64_t>(stats_.cycles));
  hash_.add(static_cast<std::uint64_t>(now));
  hash_.add(cmd.v);
  hash_.add(cmd.w);
  hash_.add(static_cast<std::uint64_t>(status));
  const auto s = static_cast<std::size_t>(status);
  if (s < std::size(stats_.status_counts)) ++stats_.status_counts[s];
}

void PlannerStage::advance_goal(TimeNs now) {
  ++stats_.goals_reached;
  const bool last = goal_index_ + 1 == cfg_.goals.size();
  if (last && !cfg_.patrol) {
    finish(Outcome::Goal, now);
    return;
  }
  goal_index_ = last ? 0 : goal_index_ + 1;
  const auto& g = cfg_.goals[goal_index_];
  // Bounded work (one wavefront); goals were checked reachable at start-up.
  if (!planner_.set_goal({g.x, g.y})) finish(Outcome::Stuck, now);
}

void PlannerStage::tick(TimeNs now) {
  const TimeNs t0 = monotonic_now();
  ++stats_.cycles;
  planned_ = false;
  // In the safe state the planner keeps its rhythm (the watchdog sees a live
  // loop) and commands zero; whether the run ends is the controller's choice.
  if (outcome() != Outcome::Running || wiring_.safety.latched()) {
    publish(now, {}, planning::PlanStatus::Stopped);
  } else if (wiring_.snapshot.fetch() || wiring_.snapshot.version() > 0) {
    // The triple buffer's front slot belongs to this reader until the next fetch: no copy.
    const estimation::WorldSnapshot& world = wiring_.snapshot.read();
    if (now - world.laser_stamp > cfg_.stale_laser_after) {
      ++stats_.stale_cycles;
      publish(now, {}, planning::PlanStatus::Stopped);
    } else {
      last_ = planner_.plan(world, now);
      planned_ = true;
      if (last_.status == planning::PlanStatus::Rotating || last_.status == planning::PlanStatus::Stopped) {
        ++stats_.fallback_cycles;
      }
      publish(now, last_.cmd, last_.status);
      if (last_.status == planning::PlanStatus::GoalReached) advance_goal(now);
      else if (last_.status == planning::PlanStatus::Stuck) finish(Outcome::Stuck, now);
      // NoPath, BadInput, Idle and NoPose command zero (the planner's own rule) and are counted.
    }
  } else {
    ++stats_.no_snapshot_cycles;
    publish(now, {}, planning::PlanStatus::NoPose);
  }
  cycle_time_.record(monotonic_now() - t0);
}

}  // namespace carenav::rt
