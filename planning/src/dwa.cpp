#include "carenav/planning/dwa.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "carenav/core/angle.hpp"
#include "carenav/planning/critics/clearance_critic.hpp"
#include "carenav/planning/critics/heading_critic.hpp"
#include "carenav/planning/critics/nf_progress_critic.hpp"
#include "carenav/planning/critics/oscillation_critic.hpp"
#include "carenav/planning/critics/speed_critic.hpp"
#include "carenav/planning/planner_registry.hpp"

namespace carenav::planning {
namespace {

/// m a trajectory may lose while escaping from inside the padded radius (range noise).
constexpr double kEscapeMargin = 0.02;

constexpr double kInf = std::numeric_limits<double>::infinity();

struct FootprintField {
  const Footprint& fp;
  void validate(Validator& v) const { validate_footprint(fp, v); }
};

const PlannerConfig& checked(const PlannerConfig& cfg) {
  Validator v("planner");
  cfg.validate(v);
  throw_if_invalid(v, "PlannerConfig");
  return cfg;
}

int sign_beyond(double x, double eps) { return x > eps ? 1 : (x < -eps ? -1 : 0); }

bool finite(const Pose2& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw); }

}  // namespace

const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::Ok: return "ok";
    case PlanStatus::Rotating: return "rotating";
    case PlanStatus::Stopped: return "stopped";
    case PlanStatus::Stuck: return "stuck";
    case PlanStatus::GoalReached: return "goal_reached";
    case PlanStatus::NoPath: return "no_path";
    case PlanStatus::NoPose: return "no_pose";
    case PlanStatus::Idle: return "idle";
    case PlanStatus::BadInput: return "bad_input";
    case PlanStatus::MinRisk: return "min_risk";
  }
  return "unknown";
}

void PlannerConfig::validate(Validator& v) const {
  v.nested("global", global);
  v.nested("dwa", dwa);
  v.check(find_planner_variant(variant) != nullptr, "variant", variant, "must be one of: " + planner_variant_names());
  v.nested("moving_obstacles", moving_obstacles);
  v.nested("collision_probability", collision_probability);
  if (std::isfinite(moving_obstacles.horizon_s) && std::isfinite(dwa.horizon_s)) {
    v.check(moving_obstacles.horizon_s <= dwa.horizon_s + 1e-9, "moving_obstacles.horizon_s", moving_obstacles.horizon_s,
            "must be <= dwa.horizon_s (" + std::to_string(dwa.horizon_s) + " s): only the rolled-out poses can be checked");
  }
  Validator fv;
  validate_footprint(footprint, fv);
  v.nested("footprint", FootprintField{footprint});
  if (fv.ok() && std::isfinite(global.nf.robot_radius)) {
    const double inscribed = footprint.inscribed_radius();
    v.check(global.nf.robot_radius >= inscribed - 1e-9, "global.nf.robot_radius", global.nf.robot_radius,
            "must be >= the footprint's inscribed radius (" + std::to_string(inscribed) +
                " m) so that the global path fits the robot");
  }
}

Planner::Planner(const OccupancyGrid& static_map, const PlannerConfig& cfg)
    : cfg_(checked(cfg)),
      global_(static_map, cfg.global),
      checker_(cfg.footprint, 0.5 * static_map.geometry.resolution),
      batch_(cfg.dwa.nv * cfg.dwa.nw, cfg.dwa.steps(), cfg.dwa.dt_s),
      unit_arcs_(cfg.dwa.nw, cfg.dwa.steps(), cfg.dwa.dt_s),
      rotation_(1, cfg.dwa.steps(), cfg.dwa.dt_s),
      v_samples_(static_cast<std::size_t>(cfg.dwa.nv)),
      w_samples_(static_cast<std::size_t>(cfg.dwa.nw)),
      v_profile_(static_cast<std::size_t>(cfg.dwa.nv) * static_cast<std::size_t>(cfg.dwa.steps())),
      progress_(cfg.dwa.stuck_distance, from_seconds(cfg.dwa.stuck_time_s)),
      oscillation_window_(from_seconds(cfg.dwa.oscillation_window_s)) {
  const DwaConfig& d = cfg.dwa;
  ramp_ = d.rollout == "ramp" || (d.rollout == "auto" && find_planner_variant(cfg_.variant)->ramp_rollouts);
  const double scale = d.v_max * d.horizon_s;
  // Largest |ΔNF| over a trajectory is speed × horizon × the largest clearance multiplier.
  const double worst = (1.0 + cfg.global.nf.clearance_weight) * std::max(d.v_max, -d.v_min) * d.horizon_s / scale;
  add_critic(std::make_unique<NfProgressCritic>(d.weight_progress, scale, worst + 1.0));
  add_critic(std::make_unique<SpeedCritic>(d.weight_speed, d.v_max));
  add_critic(std::make_unique<HeadingCritic>(d.weight_heading));
  add_critic(std::make_unique<ClearanceCritic>(d.weight_clearance, d.clearance_saturation));
  add_critic(std::make_unique<OscillationCritic>(d.weight_oscillation, d.oscillation_v_epsilon, d.oscillation_w_epsilon));
  find_planner_variant(cfg_.variant)->configure(*this, cfg_);  // validated above
}

Critic& Planner::add_critic(std::unique_ptr<Critic> critic) {
  Critic& c = critics_.add(std::move(critic));
  raw_costs_.resize(critics_.size() * static_cast<std::size_t>(batch_.count), 0.0);
  base_cost_.assign(static_cast<std::size_t>(batch_.count), 0.0);
  return c;
}

std::span<const double> Planner::critic_costs(std::size_t c) const {
  const auto n = static_cast<std::size_t>(batch_.count);
  return {raw_costs_.data() + c * n, n};
}

bool Planner::set_goal(const Eigen::Vector2d& goal_map) {
  goal_reached_ = false;
  progress_reset_pending_ = true;
  last_v_sign_ = last_w_sign_ = 0;
  goal_active_ = global_.set_goal(goal_map);
  return goal_active_;
}

void Planner::clear_goal() {
  goal_active_ = false;
  goal_reached_ = false;
  global_.clear_goal();
}

namespace {
// One control step of a velocity towards its target, at most `reach` away.
double approach(double current, double target, double reach) {
  return current + std::clamp(target - current, -reach, reach);
}
}  // namespace

void Planner::prepare_ramp(const Pose2& X, const Twist2& vel) {
  // A trajectory's speed profile depends only on its v target and its turn-rate
  // profile only on its ω target, so the poses are p_k = p_0 + Σ_{j≤k} v_j u_j with
  // u_j the unit-speed displacement of step j of the ω profile: trigonometry per ω
  // target (nw × steps), one multiply-add per pose.
  const int steps = batch_.steps;
  const double dt = batch_.dt, reach_v = cfg_.dwa.acc_v * dt, reach_w = cfg_.dwa.acc_w * dt;
  for (std::size_t iv = 0; iv < v_samples_.size(); ++iv) {
    double v = vel.v;
    double* out = v_profile_.data() + iv * static_cast<std::size_t>(steps);
    for (int k = 0; k < steps; ++k) out[k] = v = approach(v, v_samples_[iv], reach_v);
  }
  for (std::size_t iw = 0; iw < w_samples_.size(); ++iw) {
    const std::size_t at = unit_arcs_.at(static_cast<int>(iw), 0);
    double* ux = unit_arcs_.x.data() + at;
    double* uy = unit_arcs_.y.data() + at;
    double* uyaw = unit_arcs_.yaw.data() + at;
    double w = vel.w, yaw = X.yaw, s = std::sin(yaw), c = std::cos(yaw);
    for (int k = 0; k < steps; ++k) {
      w = approach(w, w_samples_[iw], reach_w);  // held over step k: an exact arc
      const double dth = w * dt;
      const double s1 = std::sin(yaw + dth), c1 = std::cos(yaw + dth);
      if (std::abs(dth) < 1e-9) {
        ux[k] = dt * c;
        uy[k] = dt * s;
      } else {
        ux[k] = (s1 - s) / w;
        uy[k] = -(c1 - c) / w;
      }
      yaw += dth;  // not wrapped, as set_arc
      uyaw[k] = yaw;
      s = s1;
      c = c1;
    }
  }
}

void Planner::rollout(const Pose2& X, const Twist2& vel, const ObstacleView& obs) {
  const bool disc = checker_.is_disc();
  // A robot that already sits closer to an obstacle than its (padded) radius — noise,
  // or a person who stepped up to it — would see every trajectory collide and stop
  // for good. Then only trajectories that never get closer than it already is are
  // valid, so it can turn and drive away.
  double r = checker_.inscribed_radius();
  if (disc) {
    const double d0 = std::min(obs.costmap_distance(X.x, X.y), obs.static_distance(X.x, X.y));
    if (d0 < r) r = std::max(0.0, d0 - kEscapeMargin);
  }
  const int steps = batch_.steps;
  // Every row of v samples shares the ω samples. For a constant command the arc is
  // linear in v: p_k = p_0 + v·u_k(ω), one unit arc per ω (exact: a 1 m/s trajectory,
  // i.e. TrajectoryBatch::set_arc with v = 1), then each trajectory is a scaled copy.
  // Ramped rollouts keep per-step unit displacements instead (prepare_ramp).
  if (ramp_) {
    prepare_ramp(X, vel);
  } else {
    for (std::size_t iw = 0; iw < w_samples_.size(); ++iw) {
      unit_arcs_.set_arc(static_cast<int>(iw), {0.0, 0.0, X.yaw}, 1.0, w_samples_[iw]);
    }
  }
  int i = 0;
  for (std::size_t iv = 0; iv < v_samples_.size(); ++iv) {
    const double v = v_samples_[iv];
    for (std::size_t iw = 0; iw < w_samples_.size(); ++iw) {
      const auto ui = static_cast<std::size_t>(i);
      batch_.v[ui] = v;
      batch_.w[ui] = w_samples_[iw];
      batch_.valid[ui] = 1;
      batch_.collision_step[ui] = -1;
      batch_.cost[ui] = 0.0;
      {
        const std::size_t src = unit_arcs_.at(static_cast<int>(iw), 0), dst = batch_.at(i, 0);
        const double* ux = unit_arcs_.x.data() + src;
        const double* uy = unit_arcs_.y.data() + src;
        const double* uyaw = unit_arcs_.yaw.data() + src;
        double* bx = batch_.x.data() + dst;
        double* by = batch_.y.data() + dst;
        double* byaw = batch_.yaw.data() + dst;
        if (ramp_) {  // unit_arcs_ holds each step's unit-speed displacement
          const double* vk = v_profile_.data() + iv * static_cast<std::size_t>(steps);
          double x = X.x, y = X.y;
          for (int k = 0; k < steps; ++k) {
            x += vk[k] * ux[k];
            y += vk[k] * uy[k];
            bx[k] = x;
            by[k] = y;
            byaw[k] = uyaw[k];
          }
        } else {  // unit_arcs_ holds the 1 m/s arc itself
          for (int k = 0; k < steps; ++k) {
            bx[k] = X.x + v * ux[k];
            by[k] = X.y + v * uy[k];
            byaw[k] = uyaw[k];
          }
        }
      }
      const double* px = batch_.x.data() + batch_.at(i, 0);
      const double* py = batch_.y.data() + batch_.at(i, 0);
      const double* pyaw = batch_.yaw.data() + batch_.at(i, 0);
      double min_d = kInf;
      int hit = -1;
      if (disc) {
        // Hot loop: two distance lookups per pose; negated comparisons so NaN collides.
        for (int k = 0; k < batch_.steps; ++k) {
          const double dc = obs.costmap_distance(px[k], py[k]);
          const double ds = obs.static_distance(px[k], py[k]);
          if (!(dc >= r) || !(ds >= r)) {
            hit = k;
            break;
          }
          const double d = dc < ds ? dc : ds;
          if (d < min_d) min_d = d;
        }
        min_d -= r;
      } else {
        for (int k = 0; k < batch_.steps; ++k) {
          double c = 0.0;
          if (checker_.collides(px[k], py[k], pyaw[k], obs, c)) {
            hit = k;
            break;
          }
          if (c < min_d) min_d = c;
        }
      }
      if (hit >= 0) {
        batch_.valid[ui] = 0;
        batch_.collision_step[ui] = hit;
      }
      batch_.min_clearance[ui] = min_d;
      ++i;
    }
  }
}

int Planner::apply_constraints(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<std::uint8_t> valid) {
  int rejected = 0;
  for (std::size_t c = 0; c < critics_.size(); ++c) {
    if (critics_[c].enabled()) rejected += critics_[c].reject(batch, ctx, valid);
  }
  return rejected;
}

std::span<const double> Planner::base_costs(const CriticContext& ctx) {
  pure_scored_ = false;
  int constraints = 0;
  for (std::size_t c = 0; c < critics_.size(); ++c) {
    if (critics_[c].enabled() && !critics_[c].pure_cost()) ++constraints;
  }
  if (constraints != 1) return {};
  const auto un = static_cast<std::size_t>(batch_.count);
  for (std::size_t i = 0; i < un; ++i) base_cost_[i] = 0.0;
  // In score()'s order: with the constraint last, its sums are bit-identical to these.
  for (std::size_t c = 0; c < critics_.size(); ++c) {
    const Critic& critic = critics_[c];
    if (!critic.enabled() || !critic.pure_cost() || critic.weight() == 0.0) continue;
    const std::span<double> raw(raw_costs_.data() + c * un, un);
    critic.score(batch_, ctx, raw);
    const double w = critic.weight();
    for (std::size_t i = 0; i < un; ++i) {
      if (batch_.valid[i]) base_cost_[i] += w * raw[i];
    }
  }
  pure_scored_ = true;
  return {base_cost_.data(), un};
}

int Planner::score(const CriticContext& ctx) {
  const int n = batch_.count;
  const auto un = static_cast<std::size_t>(n);
  for (std::size_t i = 0; i < un; ++i) batch_.cost[i] = 0.0;
  for (std::size_t c = 0; c < critics_.size(); ++c) {
    const Critic& critic = critics_[c];
    if (!critic.enabled() || critic.weight() == 0.0) continue;
    const std::span<double> raw(raw_costs_.data() + c * un, un);
    // A pure cost scored before the constraints: the same for the candidates left.
    if (!(pure_scored_ && critic.pure_cost())) critic.score(batch_, ctx, raw);
    const double w = critic.weight();
    for (std::size_t i = 0; i < un; ++i) {
      if (batch_.valid[i]) batch_.cost[i] += w * raw[i];
    }
  }
  int best = -1;
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (!batch_.valid[ui]) continue;
    if (best < 0 || batch_.cost[ui] < batch_.cost[static_cast<std::size_t>(best)]) best = i;
  }
  return best;
}

bool Planner::rotation_is_free(const Pose2& X, double yaw_error, double w, const ObstacleView& obs,
                               const CriticContext& ctx) {
  double c = 0.0;
  if (checker_.is_disc()) {
    if (checker_.collides(X.x, X.y, X.yaw, obs, c)) return false;
  } else {
    const int n = std::max(1, static_cast<int>(std::ceil(std::abs(yaw_error) / 0.1)));
    for (int j = 0; j <= n; ++j) {
      if (checker_.collides(X.x, X.y, X.yaw + yaw_error * j / n, obs, c)) return false;
    }
  }
  // The same constraints as every trajectory (a (0, ω) command is in the window
  // whenever v can reach 0, and would have been rejected there).
  rotation_.set_arc(0, X, 0.0, w);
  return apply_constraints(rotation_, ctx, rotation_.valid) == 0;
}

void Planner::remember(const Twist2& cmd, TimeNs now) {
  const int sw = sign_beyond(cmd.w, cfg_.dwa.oscillation_w_epsilon);
  const int sv = sign_beyond(cmd.v, cfg_.dwa.oscillation_v_epsilon);
  if (sw != 0) {
    last_w_sign_ = sw;
    last_w_time_ = now;
  }
  if (sv != 0) {
    last_v_sign_ = sv;
    last_v_time_ = now;
  }
}

CriticContext Planner::context(const estimation::WorldSnapshot& world, const Pose2& X, const Twist2& velocity,
                               const GlobalPlanner::Status& gs, TimeNs now) const {
  CriticContext ctx;
  ctx.world = &world;
  ctx.nf = &global_.nf();
  ctx.X_map_base = X;
  ctx.velocity = velocity;
  ctx.local_goal_map = gs.local_goal;
  ctx.goal_map = global_.goal();
  ctx.goal_tolerance = goal_active_ ? cfg_.dwa.goal_tolerance : 0.0;
  ctx.nf_start = gs.distance_to_goal;
  const Eigen::Vector2d d = gs.local_goal - X.translation();
  ctx.heading_to_local_goal = d.squaredNorm() > 1e-6 ? std::atan2(d.y(), d.x()) : X.yaw;
  ctx.recent_w_sign = (last_w_sign_ != 0 && now - last_w_time_ <= oscillation_window_) ? last_w_sign_ : 0;
  ctx.recent_v_sign = (last_v_sign_ != 0 && now - last_v_time_ <= oscillation_window_) ? last_v_sign_ : 0;
  ctx.footprint_inscribed_radius = checker_.inscribed_radius();
  ctx.now = now;
  return ctx;
}

PlanResult Planner::plan(const estimation::WorldSnapshot& world, TimeNs now) {
  ++cycles_;
  PlanResult r;
  r.best_cost = kInf;
  r.distance_to_goal = kInf;
  const Pose2& X = world.X_map_base;
  r.local_goal = X.translation();
  const Twist2 previous_cmd = last_cmd_;
  last_cmd_ = {};  // every early return below commands zero

  if (!world.pose_valid || !finite(X)) {
    r.status = PlanStatus::NoPose;
    return r;
  }
  if (!goal_active_) {
    r.status = goal_reached_ ? PlanStatus::GoalReached : PlanStatus::Idle;
    return r;
  }
  const Eigen::Vector2d p = X.translation();
  if ((global_.goal() - p).norm() <= cfg_.dwa.goal_tolerance) {
    goal_active_ = false;
    goal_reached_ = true;
    r.status = PlanStatus::GoalReached;
    r.local_goal = global_.goal();
    r.distance_to_goal = global_.nf().value_at(p);
    return r;
  }
  if (progress_reset_pending_) {
    progress_.reset(p, now);
    progress_reset_pending_ = false;
  }
  r.stuck = progress_.update(p, now);

  const ObstacleView obs(world.costmap, global_.nf().grid());
  if (!obs.costmap_ok()) {
    ++bad_costmaps_;
    r.status = PlanStatus::BadInput;
    return r;
  }
  const GlobalPlanner::Status gs = global_.update(X, world.costmap);
  r.local_goal = gs.local_goal;
  r.distance_to_goal = gs.distance_to_goal;
  r.replanned = gs.replanned;
  if (!gs.has_path) {
    r.status = PlanStatus::NoPath;
    return r;
  }

  Twist2 vel = world.velocity;
  if (!std::isfinite(vel.v) || !std::isfinite(vel.w)) {
    ++bad_velocities_;  // odometry glitch: plan from the last command instead
    vel = previous_cmd;
  }
  window_ = dynamic_window(vel, cfg_.dwa);
  if (ramp_) {  // targets over the whole range; the window bounds the command sent
    sample_interval(cfg_.dwa.v_min, cfg_.dwa.v_max, v_samples_);
    sample_interval(-cfg_.dwa.w_max, cfg_.dwa.w_max, w_samples_);
  } else {
    sample_interval(window_.v_lo, window_.v_hi, v_samples_);
    sample_interval(window_.w_lo, window_.w_hi, w_samples_);
  }
  // Latency compensation: roll out from where the robot will be when the command
  // takes effect (snapshot age, bounded, plus the actuation latency).
  const double lead = std::clamp(to_seconds(now - world.stamp), 0.0, 0.25) + cfg_.dwa.actuation_latency_s;
  const Pose2 X0 = lead > 0.0 ? integrate_twist(X, vel, lead) : X;
  rollout(X0, vel, obs);
  CriticContext ctx = context(world, X0, vel, gs, now);
  ctx.rollout_start = world.stamp + from_seconds(lead);
  ctx.base_cost = base_costs(ctx);
  r.rejected_by_critics = apply_constraints(batch_, ctx, batch_.valid);
  for (std::size_t c = 0; c < critics_.size(); ++c) {
    if (critics_[c].enabled() && critics_[c].safety_fallback()) r.min_risk = true;
  }
  const int best = score(ctx);

  int valid = 0;
  for (const auto f : batch_.valid) valid += f;
  r.valid_trajectories = valid;
  if (best >= 0) {
    const auto ub = static_cast<std::size_t>(best);
    r.cmd = {batch_.v[ub], batch_.w[ub]};
    if (ramp_) {  // the first control period's step towards the chosen target
      r.cmd = {approach(vel.v, r.cmd.v, cfg_.dwa.acc_v * cfg_.dwa.control_period_s),
               approach(vel.w, r.cmd.w, cfg_.dwa.acc_w * cfg_.dwa.control_period_s)};
    }
    r.best_index = best;
    r.best_cost = batch_.cost[ub];
    // The event is the status change (the run log reports it on /events).
    r.status = r.min_risk ? PlanStatus::MinRisk : PlanStatus::Ok;
  } else {
    const double err = wrap_angle(ctx.heading_to_local_goal - X.yaw);
    // Fastest rate from which the rotation can still brake at acc_w before the heading.
    const double rate = std::min(cfg_.dwa.w_max, std::sqrt(2.0 * cfg_.dwa.acc_w * std::abs(err)));
    const double w = std::clamp(std::copysign(rate, err), window_.w_lo, window_.w_hi);
    // The rotation starts from the measured pose, at the snapshot's time.
    CriticContext rctx = ctx;
    rctx.X_map_base = X;
    rctx.rollout_start = world.stamp;
    rctx.base_cost = {};  // of batch_, not of the rotation
    if (std::abs(err) > cfg_.dwa.rotate_tolerance && rotation_is_free(X, err, w, obs, rctx)) {
      r.cmd = {0.0, w};
      r.status = PlanStatus::Rotating;
    } else {
      r.cmd = {};
      r.status = PlanStatus::Stopped;
    }
  }
  remember(r.cmd, now);
  last_cmd_ = r.cmd;
  if (r.stuck) r.status = PlanStatus::Stuck;
  return r;
}

}  // namespace carenav::planning
