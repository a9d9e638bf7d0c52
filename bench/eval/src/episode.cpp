#include "carenav/eval/episode.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

#include "carenav/rt/controller.hpp"

namespace carenav::eval {

const char* to_string(EpisodeOutcome o) {
  switch (o) {
    case EpisodeOutcome::Success: return "success";
    case EpisodeOutcome::CollisionPerson: return "collision_person";
    case EpisodeOutcome::CollisionWall: return "collision_wall";
    case EpisodeOutcome::Timeout: return "timeout";
    case EpisodeOutcome::Stuck: return "stuck";
    case EpisodeOutcome::Error: return "error";
  }
  return "error";
}

EpisodeOutcome classify(const rt::RunResult& r) {
  switch (r.outcome) {
    case rt::Outcome::Goal:
    case rt::Outcome::PatrolDone: return EpisodeOutcome::Success;
    case rt::Outcome::Collision:
      if (!r.collisions.empty() && r.collisions.front().kind == hal::sim::CollisionKind::Wall) {
        return EpisodeOutcome::CollisionWall;
      }
      return EpisodeOutcome::CollisionPerson;
    case rt::Outcome::Timeout: return EpisodeOutcome::Timeout;
    case rt::Outcome::Stuck: return EpisodeOutcome::Stuck;
    default: return EpisodeOutcome::Error;  // safe stop, stopped, still running
  }
}

double shortest_path_radius(const rt::ControllerConfig& cfg) { return cfg.world.robot.footprint.inscribed_radius(); }

EpisodeMetrics compute_metrics(const rt::ControllerConfig& cfg, const OccupancyGrid& map, const rt::RunResult& r,
                               const ShortestPath* paths) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  EpisodeMetrics m;
  m.outcome = classify(r);
  if (m.outcome == EpisodeOutcome::Error) {
    m.detail = r.safe_reason.empty() ? std::string("run ended as ") + rt::to_string(r.outcome)
                                     : r.safe_reason + ": " + r.safe_detail;
  }
  m.sim_time_s = r.sim_time_s;
  m.time_to_goal_s = m.outcome == EpisodeOutcome::Success ? r.sim_time_s : kNaN;
  m.path_length_m = r.path_length_m;

  const auto& rec = r.recording;
  std::vector<double> t(rec.times.size());
  std::vector<double> v(rec.twist.size());
  for (std::size_t k = 0; k < t.size(); ++k) t[k] = to_seconds(rec.times[k]);
  for (std::size_t k = 0; k < v.size(); ++k) v[k] = rec.twist[k].v;
  std::vector<PersonTrack> people(rec.people.size());
  for (std::size_t i = 0; i < people.size(); ++i) {
    people[i].p_map = rec.people[i];
    people[i].radius = i < rec.people_radius.size() ? rec.people_radius[i] : 0.25;
  }
  const double robot_radius = cfg.world.robot.footprint.radius;
  const double md = min_person_distance(rec.robot, people, robot_radius);
  m.min_person_distance_m = std::isfinite(md) ? md : kNaN;
  m.share_within_045 = intrusion_share(t, rec.robot, people, robot_radius, 0.45);
  m.share_within_12 = intrusion_share(t, rec.robot, people, robot_radius, 1.2);
  const JerkStats j = linear_jerk(t, v);
  m.jerk_mean = j.mean;
  m.jerk_max = j.max;
  const Eigen::Vector2d goal = cfg.goals.empty() ? cfg.start.translation()
                                                 : Eigen::Vector2d(cfg.goals.back().x, cfg.goals.back().y);
  StallThresholds th;
  th.goal_tolerance = cfg.planner.dwa.goal_tolerance;
  m.stalled_s = stalled_time(t, rec.robot, rec.twist, goal, th);
  m.contact_speed_mps = kNaN;
  if (m.outcome == EpisodeOutcome::CollisionPerson && !r.collisions.empty() && !t.empty()) {
    // The last recorded sample at or before the contact (the recording's period).
    const double tc = to_seconds(r.collisions.front().t);
    const auto it = std::upper_bound(t.begin(), t.end(), tc);
    const std::size_t k = it == t.begin() ? 0 : static_cast<std::size_t>(it - t.begin()) - 1;
    if (k < v.size()) m.contact_speed_mps = std::abs(v[k]);
  }
  // Geometric shortest path to the edge of the goal region: the run succeeds
  // goal_tolerance before the goal itself.
  const double to_goal = paths != nullptr ? paths->length(cfg.start.translation(), goal)
                                          : ShortestPath(map, shortest_path_radius(cfg)).length(cfg.start.translation(), goal);
  m.shortest_path_m = std::max(0.0, to_goal - cfg.planner.dwa.goal_tolerance);
  m.path_ratio = (m.outcome == EpisodeOutcome::Success && std::isfinite(m.shortest_path_m) && m.shortest_path_m > 0.0)
                     ? m.path_length_m / m.shortest_path_m
                     : kNaN;
  return m;
}

EpisodeMetrics run_episode(const rt::ControllerConfig& cfg, EpisodeTrace* trace, const ShortestPath* paths,
                           EpisodeRecording* recording) {
  EpisodeMetrics m;
  try {
    rt::Controller controller(cfg);
    rt::RunOptions options;
    options.realtime = false;
    if (recording != nullptr) options.log_file = recording->log_file;
    rt::RunResult r = controller.run(options);
    m = compute_metrics(cfg, controller.map(), r, paths);
    if (trace != nullptr) {
      trace->robot.clear();
      for (const auto& p : r.recording.robot) trace->robot.emplace_back(p.x, p.y);
      trace->people = r.recording.people;
      trace->start = cfg.start.translation();
      if (!cfg.goals.empty()) trace->goal = {cfg.goals.back().x, cfg.goals.back().y};
      trace->outcome = m.outcome;
    }
    if (recording != nullptr) {
      recording->result = std::move(r);
      recording->ran = true;
    }
  } catch (const std::exception& e) {
    m = EpisodeMetrics{};
    m.outcome = EpisodeOutcome::Error;
    m.detail = e.what();
    m.time_to_goal_s = m.path_ratio = m.min_person_distance_m = std::numeric_limits<double>::quiet_NaN();
  }
  return m;
}

}  // namespace carenav::eval
