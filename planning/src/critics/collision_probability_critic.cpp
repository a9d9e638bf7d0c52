#include "carenav/planning/critics/collision_probability_critic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "carenav/planning/navigation_function.hpp"

namespace carenav::planning {
namespace {

bool positive(double x) { return std::isfinite(x) && x > 0.0; }

/// Marks (in a zeroed `mark`) candidate `last` if eligible, then up to k more
/// eligible ones, each the best of the rest by `better(i, j)`; returns how many.
/// The probes and the safety rule's seeds: last cycle's choice and a few likely ones.
template <class Eligible, class Better>
int mark_last_and_best(std::span<std::uint8_t> mark, int last, int k, Eligible eligible, Better better) {
  const std::size_t n = mark.size();
  int marked = 0;
  if (last >= 0 && static_cast<std::size_t>(last) < n && eligible(static_cast<std::size_t>(last))) {
    mark[static_cast<std::size_t>(last)] = 1;
    ++marked;
  }
  for (int p = 0; p < k; ++p) {
    std::size_t top = n;
    for (std::size_t i = 0; i < n; ++i) {
      if (!mark[i] && eligible(i) && (top == n || better(i, top))) top = i;
    }
    if (top == n) break;
    mark[top] = 1;
    ++marked;
  }
  return marked;
}

const CollisionProbabilityConfig& checked(const CollisionProbabilityConfig& c, int max_trajectories, int steps) {
  Validator v("collision_probability");
  c.validate(v);
  v.check(max_trajectories >= 1, "max_trajectories", max_trajectories, "must be >= 1");
  v.check(steps >= 1, "steps", steps, "must be >= 1");
  throw_if_invalid(v, "CollisionProbabilityCritic");
  return c;
}

PeopleCollisionConfig people_config(const CollisionProbabilityConfig& c, bool marginal) {
  PeopleCollisionConfig p = c.people;
  p.intention = marginal ? PeopleCollisionConfig::Intention::kMarginal : PeopleCollisionConfig::Intention::kFixedBeta;
  p.beta = c.beta;
  return p;
}

/// The localisation covariance, symmetrised, with non-finite entries replaced by the
/// caps and each axis scaled down to its cap (D P D keeps it positive semi-definite).
PoseCovariance capped(const PoseCovariance& P_in, const CollisionProbabilityConfig& c) {
  PoseCovariance P = P_in;
  const double caps[3] = {c.max_pose_sigma_xy, c.max_pose_sigma_xy, c.max_pose_sigma_yaw};
  if (!P.allFinite()) {
    P.setZero();
    for (int i = 0; i < 3; ++i) P(i, i) = caps[i] * caps[i];
    return P;
  }
  P = 0.5 * (P + P.transpose()).eval();
  Eigen::Vector3d d;
  for (int i = 0; i < 3; ++i) {
    const double s = std::sqrt(std::max(P(i, i), 0.0));
    d[i] = s > caps[i] ? caps[i] / s : 1.0;
  }
  return d.asDiagonal() * P * d.asDiagonal();
}

}  // namespace

void CollisionProbabilityConfig::validate(Validator& v) const {
  v.check(policy == "trajectory" || policy == "step", "policy", policy, "must be trajectory or step");
  v.check(std::isfinite(weight) && weight >= 0.0, "weight", weight, "must be finite and >= 0");
  v.check(std::isfinite(step_discount) && step_discount > 0.0 && step_discount <= 1.0, "step_discount", step_discount,
          "must be in (0, 1]");
  v.check(std::isfinite(reject_above) && reject_above > 0.0 && reject_above <= 1.0, "reject_above", reject_above,
          "must be in (0, 1]");
  v.check(std::isfinite(fallback_margin) && fallback_margin >= 0.0 && fallback_margin <= 1.0, "fallback_margin",
          fallback_margin, "must be in [0, 1]");
  v.check(fallback_rule == "least_risk" || fallback_rule == "latest_contact", "fallback_rule", fallback_rule,
          "must be least_risk or latest_contact");
  v.check(std::isfinite(beta) && beta >= 0.0, "beta", beta, "must be finite and >= 0 (1/s)");
  v.check(positive(max_age_s), "max_age_s", max_age_s, "must be finite and > 0 (s)");
  v.check(positive(max_pose_sigma_xy), "max_pose_sigma_xy", max_pose_sigma_xy, "must be finite and > 0 (m)");
  v.check(positive(max_pose_sigma_yaw), "max_pose_sigma_yaw", max_pose_sigma_yaw, "must be finite and > 0 (rad)");
  v.check(max_people >= 1 && max_people <= 4096, "max_people", max_people, "must be in [1, 4096]");
  // The file has the people model's keys at this level, the prior's renamed
  // (config_loader.cpp): an error names the key as written there.
  v.nested_as(people, [](const std::string& key) -> std::string {
    if (key == "prior.samples") return "beta_samples";
    if (key.rfind("prior.", 0) == 0) return "beta_prior_" + key.substr(6);
    if (key.rfind("robot.", 0) == 0) return key.substr(6);
    return key;
  });
}

CollisionProbabilityCritic::CollisionProbabilityCritic(const CollisionProbabilityConfig& cfg, bool marginal,
                                                       const Footprint& footprint, int max_trajectories, int steps,
                                                       double dt)
    : Critic(kName, checked(cfg, max_trajectories, steps).weight),
      cfg_(cfg),
      robot_radius_(footprint.radius),
      people_(people_config(cfg, marginal), steps, dt, cfg.max_people, max_trajectories),
      past_(static_cast<std::size_t>(cfg.max_people)),
      static_(footprint, cfg.people.robot),
      p_step_(static_cast<std::size_t>(max_trajectories) * static_cast<std::size_t>(steps), 0.0),
      p_beyond_(static_cast<std::size_t>(max_trajectories), 0.0),
      risk_(static_cast<std::size_t>(max_trajectories), 0.0),
      bound_(static_cast<std::size_t>(max_trajectories), 0),
      redo_(static_cast<std::size_t>(max_trajectories), 0),
      each_(static_cast<std::size_t>(max_trajectories), 0.0),
      time_(static_cast<std::size_t>(max_trajectories), 0.0),
      arrive_(static_cast<std::size_t>(max_trajectories), steps) {
  if (marginal && cfg.people.history_s > 0.0) {
    history_.emplace(cfg.people.history_s, cfg.max_people, cfg.people.max_person_speed);
  }
}

RiskCutoff CollisionProbabilityCritic::cutoff_at(double above) const {
  return {above, cfg_.step_policy(), cfg_.step_discount, {}};
}

bool CollisionProbabilityCritic::mark_arrivals(const TrajectoryBatch& b, const CriticContext& ctx,
                                              std::span<const std::uint8_t> valid) {
  const double tol = ctx.goal_tolerance;
  bool any = false;
  const Eigen::Vector2d g = ctx.goal_map;
  // No candidate goes farther than its speed allows: most cycles need no search.
  double v_max = 0.0;
  for (int i = 0; i < b.count; ++i) v_max = std::max(v_max, std::abs(b.v[static_cast<std::size_t>(i)]));
  const double reach = v_max * b.steps * b.dt + tol;
  const bool near = cfg_.until_goal && tol > 0.0 && (g - ctx.X_map_base.translation()).squaredNorm() <= reach * reach;
  for (int i = 0; i < b.count; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    arrive_[ui] = b.steps;
    if (!near || !valid[ui]) continue;
    for (int k = 0; k < b.steps; ++k) {
      const std::size_t a = b.at(i, k);
      const double dx = b.x[a] - g.x(), dy = b.y[a] - g.y();
      if (dx * dx + dy * dy <= tol * tol) {
        arrive_[ui] = k;
        any = true;
        ++stats_.goal_trajectories;
        break;
      }
    }
  }
  if (any) ++stats_.goal_cycles;
  return any;
}

void CollisionProbabilityCritic::compute(const TrajectoryBatch& b, const CriticContext& ctx,
                                         std::span<const std::uint8_t> valid, const RiskCutoff& cutoff,
                                         std::span<const std::uint8_t> redo) {
  if (redo.empty() ? !prepare(b, ctx, valid) : risk_batch_ != &b) return;
  evaluate(b, ctx, valid, cutoff, redo);
}

bool CollisionProbabilityCritic::prepare(const TrajectoryBatch& b, const CriticContext& ctx,
                                         std::span<const std::uint8_t> valid) {
  risk_batch_ = nullptr;
  risk_count_ = 0;
  if (static_cast<std::size_t>(b.count) > risk_.size() ||
      static_cast<std::size_t>(b.count) * static_cast<std::size_t>(b.steps) > p_step_.size() || ctx.world == nullptr) {
    return false;  // larger than configured: no risk known (the critic then scores 0)
  }
  arrivals_ = mark_arrivals(b, ctx, valid);
  const auto& world = *ctx.world;
  const double age = to_seconds(ctx.rollout_start - world.people_stamp);
  if (!world.people.empty() && !(age <= cfg_.max_age_s)) {
    stats_.stale_people += world.people.size();
    people_.predict({}, 0.0);
  } else if (history_) {
    // Once per snapshot (the planner may score several batches against one).
    history_->record(world.people_stamp, world.people);
    const std::size_t n = std::min(world.people.size(), past_.size());
    for (std::size_t e = 0; e < n; ++e) past_[e] = history_->lookup(world.people[e].id, world.people_stamp);
    people_.predict(world.people, age, {past_.data(), n});
    stats_.conditioned += static_cast<std::uint64_t>(people_.conditioned_people());
  } else {
    people_.predict(world.people, age);
  }
  return true;
}

void CollisionProbabilityCritic::evaluate(const TrajectoryBatch& b, const CriticContext& ctx,
                                          std::span<const std::uint8_t> valid, const RiskCutoff& cutoff,
                                          std::span<const std::uint8_t> redo) {
  const bool again = !redo.empty();
  const auto& world = *ctx.world;
  const PoseCovariance P0 = capped(world.pose_cov, cfg_);
  const std::span<double> p_step(p_step_.data(), static_cast<std::size_t>(b.count) * static_cast<std::size_t>(b.steps));
  const std::span<double> p_beyond(p_beyond_.data(), static_cast<std::size_t>(b.count));
  // Trajectories already rejected (e.g. by the footprint check) are not scored.
  // A bound on the whole horizon says nothing about the steps up to the goal: in full.
  const RiskCutoff cut = arrivals_ ? RiskCutoff{} : cutoff;
  people_.evaluate(b, ctx.X_map_base, P0, robot_radius_, cfg_.unexplored, p_step, p_beyond, valid, cut, redo);
  if (cfg_.static_obstacles && ctx.nf != nullptr) {
    const ObstacleView obs(world.costmap, ctx.nf->grid());
    if (obs.costmap_ok()) static_.accumulate(b, ctx.X_map_base, P0, obs, world.costmap, p_step, redo);
  }
  const bool step = cfg_.step_policy();
  // Past a bound of 1 the step policy's risk is exactly 1 (it saturates); not so
  // past a candidate's own bound.
  const bool saturated = step && cutoff.above >= 1.0 && cutoff.each.empty();
  const double g = cfg_.step_discount;
  for (int i = 0; i < b.count; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (again && !redo[ui]) continue;
    const double* p = p_step_.data() + b.at(i, 0);
    // Up to the goal step included; beyond the horizon only if the goal is not reached.
    const int last = arrivals_ ? std::min(arrive_[ui] + 1, b.steps) : b.steps;
    const double beyond = last < b.steps ? 0.0 : p_beyond_[ui];
    double r = 0.0;
    if (step) {
      double w = 1.0;
      for (int k = 0; k < last; ++k, w *= g) r += w * p[k];
      if (last == b.steps) r += w * beyond;
      r = std::min(1.0, r);
    } else {
      double survive = 1.0 - beyond;
      for (int k = 0; k < last; ++k) survive *= 1.0 - p[k];
      r = 1.0 - survive;
    }
    if (!std::isfinite(r)) {
      ++stats_.non_finite;
      r = 1.0;
    }
    risk_[ui] = std::clamp(r, 0.0, 1.0);
    // (The latest-contact rule reads every step: a saturated cut still lacks some.)
    bound_[ui] = people_.was_cut(i) && (!saturated || cfg_.latest_contact()) ? 1 : 0;
  }
  risk_count_ = b.count;
  risk_batch_ = &b;
}

double CollisionProbabilityCritic::contact_free_steps(const TrajectoryBatch& b, int i) const {
  if (risk_batch_ != &b || i < 0 || i >= risk_count_) return 0.0;  // not this critic's last batch
  const auto ui = static_cast<std::size_t>(i);
  const double* p = p_step_.data() + b.at(i, 0);
  // Up to the goal step; the robot then stands at the goal, its survival held.
  const int last = arrivals_ ? std::min(arrive_[ui] + 1, b.steps) : b.steps;
  double survive = 1.0, steps = 0.0;
  for (int k = 0; k < b.steps; ++k) {
    if (k < last) survive *= 1.0 - p[k];
    steps += survive;
  }
  if (last == b.steps) steps += survive * (1.0 - p_beyond_[ui]);
  return std::isfinite(steps) ? steps : 0.0;
}

void CollisionProbabilityCritic::settle_latest_contact(const TrajectoryBatch& b, const CriticContext& ctx,
                                                       std::span<const std::uint8_t> valid) {
  // A cut candidate's p_step lacks the people past its cut (p_beyond is 0), so the
  // same sum over it bounds its contact-free time from above: the ones whose bound
  // is not above the best exact time cannot win and stay cut.
  const auto n = static_cast<std::size_t>(b.count);
  const std::span<const std::uint8_t> redo(redo_.data(), n);
  for (std::size_t i = 0; i < n; ++i) time_[i] = valid[i] ? contact_free_steps(b, static_cast<int>(i)) : -1.0;
  // First last cycle's choice and the best bounds, in full: the best exact time.
  constexpr int kSeeds = 4;
  std::fill(redo_.begin(), redo_.begin() + static_cast<std::ptrdiff_t>(n), std::uint8_t{0});
  const int seeds = mark_last_and_best(
      {redo_.data(), n}, last_best_, kSeeds, [&](std::size_t i) { return valid[i] && bound_[i]; },
      [&](std::size_t i, std::size_t j) { return time_[i] > time_[j]; });
  const RiskCutoff full{};  // every step
  if (seeds > 0) {
    stats_.resumed += static_cast<std::uint64_t>(seeds);
    compute(b, ctx, valid, full, redo);
  }
  double best = -1.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (redo_[i]) time_[i] = contact_free_steps(b, static_cast<int>(i));
    if (valid[i] && !bound_[i]) best = std::max(best, time_[i]);
  }
  // Then the others whose bound beats it, in stages: cut again past a higher
  // risk, each one's bound tightens (its survival there is at most 1 − level)
  // and most fall below the best; the last stage is in full.
  constexpr double kLevels[] = {0.9, 0.99, 0.999};
  for (std::size_t stage = 0; stage <= std::size(kLevels); ++stage) {
    bool any = false;
    for (std::size_t i = 0; i < n; ++i) {
      redo_[i] = valid[i] && bound_[i] && time_[i] > best ? 1 : 0;
      if (redo_[i]) {
        any = true;
        ++stats_.resumed;
      }
    }
    if (!any) return;
    compute(b, ctx, valid, stage < std::size(kLevels) ? cutoff_at(kLevels[stage]) : full, redo);
    for (std::size_t i = 0; i < n; ++i) {
      if (!redo_[i]) continue;
      time_[i] = contact_free_steps(b, static_cast<int>(i));
      if (!bound_[i]) best = std::max(best, time_[i]);
    }
  }
}

void CollisionProbabilityCritic::settle_least_risky(const TrajectoryBatch& b, const CriticContext& ctx,
                                                    std::span<const std::uint8_t> valid) {
  // A cut candidate's risk is a lower bound of its full one (bound_), an exact
  // one's is its own. What the safety rule reads of them decides what is worth
  // evaluating further.
  ++stats_.settled;
  if (cfg_.latest_contact()) {
    settle_latest_contact(b, ctx, valid);
    return;
  }
  const auto n = static_cast<std::size_t>(b.count);
  const std::span<const std::uint8_t> redo(redo_.data(), n);
  // redo_ = the cut candidates `pick` selects; false when there are none.
  const auto select = [&](auto&& pick) {
    bool any = false;
    for (std::size_t i = 0; i < n; ++i) {
      redo_[i] = valid[i] && bound_[i] && pick(i) ? 1 : 0;
      if (redo_[i]) {
        any = true;
        ++stats_.resumed;
      }
    }
    return any;
  };
  const auto lowest = [&] {
    double m = 2.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (valid[i]) m = std::min(m, risk_[i]);
    }
    return m;
  };
  const double margin = cfg_.fallback_margin;
  // Crowded: when no exact risk is below 1 − margin, lift the bounds there. If
  // then every risk is within the margin of the least (all are ≤ 1), the rule
  // keeps the slowest candidate, and only the slowest ones' risks (the tie-break
  // and the kept cost) are needed in full.
  const double lift = 1.0 - margin;
  bool high = margin > 0.0;
  for (std::size_t i = 0; i < n && high; ++i) high = !(valid[i] && !bound_[i] && risk_[i] < lift);
  if (high) {
    if (select([&](std::size_t i) { return risk_[i] <= lift; })) compute(b, ctx, valid, cutoff_at(lift), redo);
    if (lowest() + margin >= 1.0) {
      ++stats_.slowest_only;
      double slowest = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < n; ++i) {
        if (valid[i]) slowest = std::min(slowest, std::abs(b.v[i]));
      }
      if (select([&](std::size_t i) { return std::abs(b.v[i]) == slowest; })) {
        compute(b, ctx, valid, cutoff_at(1.0), redo);
      }
      return;
    }
  }
  // Otherwise a few likely least risky ones first, in full: last cycle's choice
  // and those that crossed the bound latest (the first pass cut them all just
  // past it, so their bounds alone do not tell them apart). The tighter this
  // upper bound of the least risk, the sooner the others stop below.
  constexpr int kSeeds = 4;
  std::fill(redo_.begin(), redo_.begin() + static_cast<std::ptrdiff_t>(n), std::uint8_t{0});
  const auto step = [&](std::size_t i) { return people_.cut_step(static_cast<int>(i)); };
  const int seeds = mark_last_and_best(
      {redo_.data(), n}, last_best_, kSeeds, [&](std::size_t i) { return valid[i] && bound_[i]; },
      [&](std::size_t i, std::size_t j) { return step(i) > step(j) || (step(i) == step(j) && risk_[i] < risk_[j]); });
  if (seeds > 0) {
    stats_.resumed += static_cast<std::uint64_t>(seeds);
    compute(b, ctx, valid, cutoff_at(1.0), redo);
  }
  // Then the lowest bound, in full, if it is below those. Then every cut candidate
  // whose bound lies within the margin of the least, stopped past that limit: the
  // least risky and those within the margin of it are then all exact (the least
  // risk can only have gone down), the rest provably beyond.
  std::size_t lo = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (valid[i] && (!valid[lo] || risk_[i] < risk_[lo])) lo = i;
  }
  if (bound_[lo] && select([&](std::size_t i) { return i == lo; })) compute(b, ctx, valid, cutoff_at(1.0), redo);
  double least = 2.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (valid[i] && !bound_[i]) least = std::min(least, risk_[i]);
  }
  const double limit = least + margin;
  if (select([&](std::size_t i) { return risk_[i] <= limit; })) {
    compute(b, ctx, valid, cutoff_at(cfg_.step_policy() ? std::min(limit, 1.0) : limit), redo);
  }
}

double CollisionProbabilityCritic::probe_bound(const TrajectoryBatch& b, const CriticContext& ctx,
                                               std::span<const std::uint8_t> valid) {
  // The probes: last cycle's choice (the same target with ramped rollouts), and
  // the candidates the other critics like best.
  constexpr int kBestByBase = 3;
  const auto n = static_cast<std::size_t>(b.count);
  const std::span<const double> base = ctx.base_cost;
  std::fill(redo_.begin(), redo_.begin() + static_cast<std::ptrdiff_t>(n), std::uint8_t{0});
  stats_.probes += static_cast<std::uint64_t>(mark_last_and_best(
      {redo_.data(), n}, last_best_, kBestByBase, [&](std::size_t i) { return valid[i] != 0; },
      [&](std::size_t i, std::size_t j) { return base[i] < base[j]; }));
  const std::span<const std::uint8_t> probes(redo_.data(), n);
  evaluate(b, ctx, valid, cutoff_at(cfg_.reject_above), probes);
  const double w = weight();
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    if (probes[i] && !bound_[i] && risk_[i] <= cfg_.reject_above) best = std::min(best, base[i] + w * risk_[i]);
  }
  if (!std::isfinite(best)) return best;
  // Past each_[i], candidate i costs more than `best` whatever else it holds. The
  // probes keep only reject_above (their full values are the ones being matched).
  for (std::size_t i = 0; i < n; ++i) {
    each_[i] = probes[i] || !valid[i] ? std::numeric_limits<double>::infinity() : (best - base[i]) / w;
  }
  return best;
}

int CollisionProbabilityCritic::reject(const TrajectoryBatch& b, const CriticContext& ctx, std::span<std::uint8_t> valid) {
  ++stats_.calls;
  fallback_ = false;
  if (!prepare(b, ctx, valid)) {
    last_best_ = -1;
    return 0;
  }
  // With the early exit, the candidates cut short are rejected anyway when some
  // other stays under the bound, or cost more than a probe that does; the rest
  // are exact.
  RiskCutoff cutoff = cfg_.early_exit ? cutoff_at(cfg_.reject_above) : RiskCutoff{};
  const auto n = static_cast<std::size_t>(b.count);
  // (Nobody around: the people's risk is 0 and nothing is worth probing.)
  const bool bounded = cfg_.early_exit && cfg_.score_bound && !arrivals_ && weight() > 0.0 && b.count > 1 &&
                       people_.people() > 0 && ctx.base_cost.size() >= n && n <= each_.size();
  if (bounded && std::isfinite(probe_bound(b, ctx, valid))) {
    cutoff.each = {each_.data(), n};
    ++stats_.bounded_cycles;
  }
  evaluate(b, ctx, valid, cutoff, {});
  const int rejected = drop_risky(b, ctx, valid);
  // The planner's choice, if this critic's cost is the last one it adds: the
  // first probe of the next cycle.
  last_best_ = -1;
  if (ctx.base_cost.size() >= n) {
    const double w = weight();
    for (std::size_t i = 0; i < n; ++i) {
      if (!valid[i]) continue;
      const auto best = static_cast<std::size_t>(last_best_);
      if (last_best_ < 0 || ctx.base_cost[i] + w * risk_[i] < ctx.base_cost[best] + w * risk_[best]) {
        last_best_ = static_cast<int>(i);
      }
    }
  }
  return rejected;
}

int CollisionProbabilityCritic::drop_risky(const TrajectoryBatch& b, const CriticContext& ctx,
                                           std::span<std::uint8_t> valid) {
  int best = -1, candidates = 0, above = 0;
  const auto count = [&] {
    best = -1;
    candidates = above = 0;
    for (int i = 0; i < b.count; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      if (!valid[ui]) continue;
      ++candidates;
      if (risk_[ui] > cfg_.reject_above) ++above;
      if (best < 0 || risk_[ui] < risk_[static_cast<std::size_t>(best)]) best = i;
    }
  };
  count();
  if (candidates > 0 && above == candidates && b.count > 1 && people_.last_cut() > 0) {
    settle_least_risky(b, ctx, valid);
    count();
  }
  stats_.cut += static_cast<std::uint64_t>(people_.last_cut());
  stats_.cut_within += static_cast<std::uint64_t>(people_.last_cut_within());
  stats_.resumed_within += static_cast<std::uint64_t>(people_.last_resumed_within());
  if (candidates == 0 || above == 0) return 0;
  int rejected = 0;
  // Safety rule: every candidate too risky → keep the least risky one only. A
  // single-trajectory batch (the planner's in-place rotation check) has no choice
  // to make and is simply rejected.
  const bool fallback = above == candidates && b.count > 1;
  if (fallback && cfg_.latest_contact()) {
    // The longest expected contact-free time over the exact candidates (those
    // still cut provably have less); ties: the least risky.
    double best_time = -1.0;
    for (int i = 0; i < b.count; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      if (!valid[ui] || bound_[ui]) continue;
      const double t = contact_free_steps(b, i);
      if (t > best_time || (t == best_time && risk_[ui] < risk_[static_cast<std::size_t>(best)])) {
        best_time = t;
        best = i;
      }
    }
  } else if (fallback && cfg_.fallback_margin > 0.0) {
    // Of the nearly least risky, the slowest (then the least risky).
    const double limit = risk_[static_cast<std::size_t>(best)] + cfg_.fallback_margin;
    int slow = best;
    for (int i = 0; i < b.count; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      if (!valid[ui] || risk_[ui] > limit) continue;
      const double vi = std::abs(b.v[ui]), vs = std::abs(b.v[static_cast<std::size_t>(slow)]);
      if (vi < vs || (vi == vs && risk_[ui] < risk_[static_cast<std::size_t>(slow)])) slow = i;
    }
    best = slow;
  }
  for (int i = 0; i < b.count; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (!valid[ui]) continue;
    const bool drop = fallback ? i != best : risk_[ui] > cfg_.reject_above;
    if (drop) {
      valid[ui] = 0;
      ++rejected;
    }
  }
  if (fallback) {
    fallback_ = true;
    ++stats_.fallbacks;
  }
  stats_.rejected += static_cast<std::uint64_t>(rejected);
  return rejected;
}

void CollisionProbabilityCritic::score(const TrajectoryBatch& b, const CriticContext& /*ctx*/,
                                       std::span<double> cost) const {
  const bool have = risk_batch_ == &b && risk_count_ == b.count;
  for (int i = 0; i < b.count; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (b.valid[ui]) cost[ui] = have ? risk_[ui] : 0.0;
  }
}

}  // namespace carenav::planning
