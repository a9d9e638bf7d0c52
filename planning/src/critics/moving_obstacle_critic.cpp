#include "carenav/planning/critics/moving_obstacle_critic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace carenav::planning {
namespace {

/// m a trajectory may lose against a person who is already too close (as the
/// planner's costmap escape rule): position noise must not freeze the robot.
constexpr double kEscapeMargin = 0.02;

bool positive(double x) { return std::isfinite(x) && x > 0.0; }
bool non_negative(double x) { return std::isfinite(x) && x >= 0.0; }

const MovingObstaclesConfig& checked(const MovingObstaclesConfig& c, double robot_radius, int max_trajectories,
                                     int max_steps) {
  Validator v("moving_obstacles");
  c.validate(v);
  v.check(non_negative(robot_radius), "robot_radius", robot_radius, "must be finite and >= 0 (m)");
  v.check(max_trajectories >= 1, "max_trajectories", max_trajectories, "must be >= 1");
  v.check(max_steps >= 1, "max_steps", max_steps, "must be >= 1");
  throw_if_invalid(v, "MovingObstacleCritic");
  return c;
}

}  // namespace

void MovingObstaclesConfig::validate(Validator& v) const {
  v.check(non_negative(margin), "margin", margin, "must be finite and >= 0 (m)");
  v.check(positive(horizon_s), "horizon_s", horizon_s, "must be finite and > 0 (s)");
  v.check(positive(max_age_s), "max_age_s", max_age_s, "must be finite and > 0 (s)");
  v.check(positive(max_position_sigma), "max_position_sigma", max_position_sigma, "must be finite and > 0 (m)");
  v.check(positive(max_velocity_sigma), "max_velocity_sigma", max_velocity_sigma, "must be finite and > 0 (m/s)");
  v.check(non_negative(weight), "weight", weight, "must be finite and >= 0");
  v.check(positive(clearance_saturation), "clearance_saturation", clearance_saturation, "must be finite and > 0 (m)");
}

MovingObstacleCritic::MovingObstacleCritic(const MovingObstaclesConfig& cfg, double robot_radius, int max_trajectories,
                                           int max_steps)
    : Critic(kName, checked(cfg, robot_radius, max_trajectories, max_steps).weight),
      cfg_(cfg),
      robot_radius_(robot_radius),
      qx_(static_cast<std::size_t>(max_steps)),
      qy_(static_cast<std::size_t>(max_steps)),
      gap_(static_cast<std::size_t>(max_trajectories), std::numeric_limits<double>::infinity()) {}

void MovingObstacleCritic::score(const TrajectoryBatch& batch, const CriticContext& /*ctx*/,
                                 std::span<double> cost) const {
  const bool have_gaps = gap_batch_ == &batch && static_cast<std::size_t>(batch.count) <= gap_.size();
  const double s = cfg_.clearance_saturation, inv = 1.0 / s;
  for (int i = 0; i < batch.count; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (!batch.valid[ui]) continue;
    cost[ui] = have_gaps ? (s - std::clamp(gap_[ui], 0.0, s)) * inv : 0.0;  // +inf → 0
  }
}

int MovingObstacleCritic::reject(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<std::uint8_t> valid) {
  ++stats_.calls;
  gap_batch_ = nullptr;
  if (static_cast<std::size_t>(batch.count) > gap_.size()) return 0;  // larger than configured: cannot score it
  std::fill_n(gap_.begin(), batch.count, std::numeric_limits<double>::infinity());
  gap_batch_ = &batch;
  if (ctx.world == nullptr || ctx.world->people.empty() || batch.count <= 0 || !(batch.dt > 0.0)) return 0;
  const auto& people = ctx.world->people;
  stats_.people_seen += people.size();
  const int steps = std::min({batch.steps, static_cast<int>(qx_.size()),
                              static_cast<int>(std::floor(cfg_.horizon_s / batch.dt + 1e-9))});
  if (steps <= 0) return 0;
  const double age = to_seconds(ctx.rollout_start - ctx.world->people_stamp);
  if (!(age <= cfg_.max_age_s)) {
    stats_.ignored_stale += people.size();
    return 0;
  }

  // Bounding box of every pose still in play: a person whose predicted path stays
  // outside it (grown by the threshold) cannot reject anything.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double bx0 = kInf, by0 = kInf, bx1 = -kInf, by1 = -kInf;
  int candidates = 0;
  for (int i = 0; i < batch.count; ++i) {
    if (!valid[static_cast<std::size_t>(i)]) continue;
    ++candidates;
    const double* px = batch.x.data() + batch.at(i, 0);
    const double* py = batch.y.data() + batch.at(i, 0);
    for (int k = 0; k < steps; ++k) {
      bx0 = std::min(bx0, px[k]);
      bx1 = std::max(bx1, px[k]);
      by0 = std::min(by0, py[k]);
      by1 = std::max(by1, py[k]);
    }
  }
  if (candidates == 0) return 0;

  const double sp2_max = cfg_.max_position_sigma * cfg_.max_position_sigma;
  const double sv2_max = cfg_.max_velocity_sigma * cfg_.max_velocity_sigma;
  const Eigen::Vector2d start = ctx.X_map_base.translation();
  int rejected = 0;
  for (const PersonEstimate& person : people) {
    const Eigen::Vector2d& p = person.p_map;
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) {
      ++stats_.ignored_position;
      continue;
    }
    if (!(person.cov(0, 0) <= sp2_max && person.cov(1, 1) <= sp2_max)) {  // NaN too
      ++stats_.ignored_uncertain;
      continue;
    }
    Eigen::Vector2d vel = person.v_map;
    if (!std::isfinite(vel.x()) || !std::isfinite(vel.y()) ||
        !(person.cov(2, 2) <= sv2_max && person.cov(3, 3) <= sv2_max)) {
      vel.setZero();
      ++stats_.velocity_untrusted;
    }
    double radius = person.radius;
    if (!(radius >= 0.0) || !std::isfinite(radius)) {
      radius = 0.0;
      ++stats_.bad_radius;
    }
    double threshold = robot_radius_ + radius + cfg_.margin;
    // Already too close at the rollout start: only trajectories that do not get closer.
    const Eigen::Vector2d p0 = p + vel * age;
    const double d0 = (p0 - start).norm();
    if (d0 < threshold) threshold = std::max(0.0, d0 - kEscapeMargin);
    const double r2 = threshold * threshold;
    // People further than this from every pose cannot cost anything either.
    const double reach = threshold + cfg_.clearance_saturation;

    // Prediction for every step; the path is a segment, so its ends bound it.
    double* qx = qx_.data();
    double* qy = qy_.data();
    for (int k = 0; k < steps; ++k) {
      const double t = age + static_cast<double>(k + 1) * batch.dt;
      qx[k] = p.x() + vel.x() * t;
      qy[k] = p.y() + vel.y() * t;
    }
    const double last_x = qx[steps - 1], last_y = qy[steps - 1];
    if (std::min(qx[0], last_x) - reach > bx1 || std::max(qx[0], last_x) + reach < bx0 ||
        std::min(qy[0], last_y) - reach > by1 || std::max(qy[0], last_y) + reach < by0) {
      continue;
    }
    ++stats_.people_checked;
    for (int i = 0; i < batch.count; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      if (!valid[ui]) continue;
      const double* px = batch.x.data() + batch.at(i, 0);
      const double* py = batch.y.data() + batch.at(i, 0);
      // No early exit: a branch-free min reduction the compiler vectorises.
      double d2 = std::numeric_limits<double>::infinity();
      for (int k = 0; k < steps; ++k) {
        const double dx = px[k] - qx[k];
        const double dy = py[k] - qy[k];
        const double e = dx * dx + dy * dy;
        d2 = e < d2 ? e : d2;
      }
      if (d2 < r2) {
        valid[ui] = 0;
        ++rejected;
      } else {
        gap_[ui] = std::min(gap_[ui], std::sqrt(d2) - threshold);
      }
    }
  }
  stats_.rejected += static_cast<std::uint64_t>(rejected);
  return rejected;
}

}  // namespace carenav::planning
