// The critic's early exit (early_exit, on by default) against the full evaluation
// over random crowds: the same candidates kept, the same safety-rule choice, and
// bit-identical risks of what is kept, under both policies, with and without the
// unexplored times, static obstacles and the mixture. Then the score bound
// (score_bound, on by default), given the other critics' costs: the candidate the
// full evaluation chooses, with its exact risk, in the critic and in the planner.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "carenav/core/random.hpp"
#include "carenav/planning/critics/collision_probability_critic.hpp"
#include "carenav/planning/dwa.hpp"
#include "carenav/planning/navigation_function.hpp"
#include "planning_test_worlds.hpp"

namespace carenav::planning {
namespace {

constexpr int kV = 6, kW = 9, kSteps = 30;
constexpr int kTrajectories = kV * kW;
constexpr double kDt = 0.1;

struct Scene {
  CollisionProbabilityConfig cfg;
  bool marginal = true;
  estimation::WorldSnapshot world;
};

Scene random_scene(Rng& rng, int n) {
  Scene s;
  auto& c = s.cfg;
  c.policy = rng.uniform() < 0.7 ? "step" : "trajectory";
  c.unexplored = rng.uniform() < 0.7;
  const double bounds[] = {0.02, 0.1, 0.3, 0.5, 0.8};
  c.reject_above = bounds[n % 5];
  const double margins[] = {0.0, 0.1, 0.3};
  c.fallback_margin = margins[(n / 5) % 3];
  c.step_discount = rng.uniform() < 0.5 ? 0.9 : 1.0;
  c.people.mixture = rng.uniform() < 0.2;
  s.marginal = rng.uniform() < 0.8;
  s.world.pose_valid = true;
  s.world.X_map_base = {5.0, 5.0, rng.uniform(-3.0, 3.0)};
  const double sp = rng.uniform(0.01, 0.3);
  s.world.pose_cov = PoseCovariance::Identity() * sp * sp;
  s.world.pose_cov(2, 2) = 0.01;
  s.world.costmap = test::make_costmap({5.0, 5.0}, 9.0);
  if (rng.uniform() < 0.5) test::add_lethal_disc(s.world.costmap, {5.0 + rng.uniform(-2.0, 2.0), 5.0 + rng.uniform(-2.0, 2.0)}, 0.3);
  test::finalise(s.world.costmap, 0.3);
  // From nobody near to a dense crowd pressing in: all rejected, some, or none.
  const int people = 1 + static_cast<int>(rng.uniform() * 40.0);
  const double near = rng.uniform(0.5, 2.0);
  for (int j = 0; j < people; ++j) {
    PersonEstimate p;
    p.id = static_cast<std::uint32_t>(j + 1);
    const double a = rng.uniform(-3.2, 3.2), r = rng.uniform(near, near + 3.5);
    p.p_map = {5.0 + r * std::cos(a), 5.0 + r * std::sin(a)};
    p.v_map = {rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2)};
    const double sg = rng.uniform(0.03, 0.4);
    p.cov = Eigen::Matrix4d::Identity() * sg * sg;
    p.radius = 0.25;
    s.world.people.push_back(p);
  }
  return s;
}

struct Outcome {
  std::vector<std::uint8_t> valid;
  std::vector<double> cost;
  bool fallback = false;
  CollisionProbabilityCritic::Stats stats;
  std::vector<double> risk;
};

/// One reject() and score() of `proto`; `base`, if not empty, the other critics'
/// costs, and `rounds` calls before it on the same critic (its last choice probed).
Outcome evaluate(const Scene& s, bool early_exit, const TrajectoryBatch& proto, const NavigationFunction& nf,
                 std::span<const double> base = {}, int rounds = 0) {
  CollisionProbabilityConfig c = s.cfg;
  c.early_exit = early_exit;
  CollisionProbabilityCritic critic(c, s.marginal, [] {
    Footprint f;
    f.radius = 0.4;
    return f;
  }(), kTrajectories, kSteps, kDt);
  TrajectoryBatch b = proto;
  CriticContext ctx;
  ctx.world = &s.world;
  ctx.nf = &nf;
  ctx.X_map_base = s.world.X_map_base;
  ctx.base_cost = base;
  for (int k = 0; k < rounds; ++k) {
    TrajectoryBatch again = proto;
    critic.reject(again, ctx, again.valid);
  }
  Outcome r;
  critic.reject(b, ctx, b.valid);
  r.valid = b.valid;
  r.cost.assign(static_cast<std::size_t>(kTrajectories), -1.0);
  critic.score(b, ctx, r.cost);
  r.fallback = critic.safety_fallback();
  r.stats = critic.stats();
  r.risk.assign(critic.risk().begin(), critic.risk().end());
  return r;
}

TEST(CollisionProbabilityEarlyExit, SameDecisionsAndRisksAsTheFullEvaluation) {
  const OccupancyGrid map = test::empty_map(200, 200, 0.05);
  const NavigationFunction nf(map, NavigationFunctionConfig{});
  Rng rng(20261221);
  std::uint64_t cut = 0, settled = 0, resumed = 0, slowest_only = 0, fallbacks = 0, partly_rejected = 0;
  std::uint64_t cut_within = 0, resumed_within = 0;
  for (int n = 0; n < 120; ++n) {
    const Scene s = random_scene(rng, n);
    TrajectoryBatch proto(kTrajectories, kSteps, kDt);
    // Odd scenes have no standing candidate: the slowest are distinct arcs, whose
    // risks the slowest-only path must tell apart.
    const double v0 = n % 2 == 1 ? 0.1 : 0.0;
    for (int a = 0; a < kV; ++a) {
      for (int w = 0; w < kW; ++w) {
        proto.set_arc(a * kW + w, s.world.X_map_base, v0 + 0.2 * a, -1.2 + 0.3 * w);
      }
    }
    std::fill(proto.valid.begin(), proto.valid.end(), std::uint8_t{1});
    std::fill(proto.min_clearance.begin(), proto.min_clearance.end(), 0.0);
    proto.valid[static_cast<std::size_t>(n % kTrajectories)] = 0;  // one already rejected upstream
    const Outcome full = evaluate(s, false, proto, nf);
    const Outcome early = evaluate(s, true, proto, nf);
    const std::string what = "scene " + std::to_string(n) + " policy " + s.cfg.policy + " bound " +
                             std::to_string(s.cfg.reject_above) + " margin " + std::to_string(s.cfg.fallback_margin);
    ASSERT_EQ(full.stats.cut, 0u) << what;
    EXPECT_EQ(early.fallback, full.fallback) << what;
    ASSERT_EQ(early.valid, full.valid) << what;
    for (int i = 0; i < kTrajectories; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      if (full.valid[ui]) {
        EXPECT_EQ(early.cost[ui], full.cost[ui]) << what << " trajectory " << i;
        EXPECT_EQ(early.risk[ui], full.risk[ui]) << what << " trajectory " << i;
      } else if (proto.valid[ui]) {
        // A rejected candidate's risk is exact or a lower bound of it, and still
        // past what it failed.
        EXPECT_LE(early.risk[ui], full.risk[ui]) << what << " trajectory " << i;
        if (!full.fallback) {
          EXPECT_GT(early.risk[ui], s.cfg.reject_above) << what << " trajectory " << i;
        }
      }
    }
    cut += early.stats.cut;
    cut_within += early.stats.cut_within;
    resumed_within += early.stats.resumed_within;
    settled += early.stats.settled;
    resumed += early.stats.resumed;
    slowest_only += early.stats.slowest_only;
    fallbacks += full.fallback ? 1 : 0;
    const auto kept = std::count(full.valid.begin(), full.valid.end(), std::uint8_t{1});
    partly_rejected += !full.fallback && kept > 0 && kept < kTrajectories - 1 ? 1 : 0;
  }
  // The scenes must exercise every path: cuts, the safety rule settled from cut
  // candidates (with every candidate within the margin, and not), and scenes
  // where only some candidates are rejected.
  EXPECT_GT(cut, 100u);
  // Cut within a step (at the person that takes the risk past the bound), and
  // resumed from there: the rest of that step's people.
  EXPECT_GT(cut_within, 50u);
  EXPECT_GT(resumed_within, 5u);
  EXPECT_GT(settled, 5u);
  EXPECT_GT(resumed, settled);
  EXPECT_GT(slowest_only, 3u);
  EXPECT_GT(settled, slowest_only + 3u);
  EXPECT_GT(fallbacks, 5u);
  EXPECT_GT(partly_rejected, 5u);
  RecordProperty("cut", static_cast<int>(cut));
  RecordProperty("settled", static_cast<int>(settled));
  RecordProperty("slowest_only", static_cast<int>(slowest_only));
  RecordProperty("cut_within", static_cast<int>(cut_within));
  RecordProperty("resumed_within", static_cast<int>(resumed_within));
}

TrajectoryBatch arcs(const Scene& s, int n) {
  TrajectoryBatch proto(kTrajectories, kSteps, kDt);
  const double v0 = n % 2 == 1 ? 0.1 : 0.0;
  for (int a = 0; a < kV; ++a) {
    for (int w = 0; w < kW; ++w) proto.set_arc(a * kW + w, s.world.X_map_base, v0 + 0.2 * a, -1.2 + 0.3 * w);
  }
  std::fill(proto.valid.begin(), proto.valid.end(), std::uint8_t{1});
  std::fill(proto.min_clearance.begin(), proto.min_clearance.end(), 0.0);
  proto.valid[static_cast<std::size_t>(n % kTrajectories)] = 0;
  return proto;
}

/// The first valid candidate of least base + weight · risk (the planner's rule).
int chosen(const Outcome& o, std::span<const double> base, double weight) {
  int best = -1;
  for (int i = 0; i < kTrajectories; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (!o.valid[ui]) continue;
    const auto ub = static_cast<std::size_t>(best);
    if (best < 0 || base[ui] + weight * o.risk[ui] < base[ub] + weight * o.risk[ub]) best = i;
  }
  return best;
}

TEST(CollisionProbabilityEarlyExit, LatestContactRuleKeepsWhatTheFullEvaluationKeeps) {
  // fallback_rule latest_contact: under the safety rule the candidate of the
  // longest expected contact-free time. With the early exit only those whose
  // bound (the sum over their evaluated steps) beats the best exact one are
  // evaluated further, in stages; the choice and its risk must be the full
  // evaluation's.
  const OccupancyGrid map = test::empty_map(200, 200, 0.05);
  const NavigationFunction nf(map, NavigationFunctionConfig{});
  Rng rng(20261225);
  std::uint64_t fallbacks = 0, settled = 0, scored = 0, spared = 0, differs = 0;
  for (int n = 0; n < 120; ++n) {
    Scene s = random_scene(rng, n);
    s.cfg.fallback_rule = "latest_contact";
    const TrajectoryBatch proto = arcs(s, n);
    const Outcome full = evaluate(s, false, proto, nf);
    const Outcome early = evaluate(s, true, proto, nf);
    const std::string what = "scene " + std::to_string(n) + " policy " + s.cfg.policy;
    EXPECT_EQ(early.fallback, full.fallback) << what;
    ASSERT_EQ(early.valid, full.valid) << what;
    for (int i = 0; i < kTrajectories; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      if (full.valid[ui]) {
        EXPECT_EQ(early.risk[ui], full.risk[ui]) << what << " trajectory " << i;
      }
    }
    if (!full.fallback) continue;
    ++fallbacks;
    settled += early.stats.settled;
    for (int i = 0; i < kTrajectories; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      if (!proto.valid[ui]) continue;
      ++scored;
      // Left cut: its risk stays a lower bound (never above the full one).
      EXPECT_LE(early.risk[ui], full.risk[ui]) << what << " trajectory " << i;
      if (early.risk[ui] < full.risk[ui]) ++spared;
    }
    // The least-risky rule on the same scene keeps another candidate in some.
    Scene least = s;
    least.cfg.fallback_rule = "least_risk";
    least.cfg.fallback_margin = 0.0;
    if (evaluate(least, false, proto, nf).valid != full.valid) ++differs;
  }
  EXPECT_GT(fallbacks, 10u);
  EXPECT_GT(settled, 5u);
  // The bound spares candidates the rest of their evaluation (37 % here).
  EXPECT_GT(spared, scored / 4);
  EXPECT_GT(differs, 2u);
  RecordProperty("fallbacks", static_cast<int>(fallbacks));
  RecordProperty("spared", static_cast<int>(spared));
  RecordProperty("scored", static_cast<int>(scored));
  RecordProperty("differs", static_cast<int>(differs));
}

TEST(CollisionProbabilityScoreBound, ChoosesWhatTheFullEvaluationChooses) {
  const OccupancyGrid map = test::empty_map(200, 200, 0.05);
  const NavigationFunction nf(map, NavigationFunctionConfig{});
  Rng rng(20261222);
  int bounded = 0, outscored = 0, kept_lower = 0;
  for (int n = 0; n < 120; ++n) {
    Scene s = random_scene(rng, n);
    s.cfg.weight = rng.uniform() < 0.5 ? 2.0 : rng.uniform(0.2, 8.0);
    const TrajectoryBatch proto = arcs(s, n);
    // Other critics' costs: the speed term and noise, so the probes are sometimes
    // the best and sometimes far from it.
    std::vector<double> base(static_cast<std::size_t>(kTrajectories));
    for (int i = 0; i < kTrajectories; ++i) {
      base[static_cast<std::size_t>(i)] = 0.3 * (1.0 - proto.v[static_cast<std::size_t>(i)]) + rng.uniform(-0.5, 0.5);
    }
    const Outcome full = evaluate(s, false, proto, nf, base);
    const Outcome fast = evaluate(s, true, proto, nf, base, n % 3);
    const std::string what = "scene " + std::to_string(n) + " policy " + s.cfg.policy;
    ASSERT_EQ(full.stats.cut, 0u) << what;
    EXPECT_EQ(fast.fallback, full.fallback) << what;
    const int best = chosen(full, base, s.cfg.weight);
    ASSERT_EQ(chosen(fast, base, s.cfg.weight), best) << what;
    if (best < 0) continue;
    const auto ub = static_cast<std::size_t>(best);
    EXPECT_EQ(fast.risk[ub], full.risk[ub]) << what;
    const double best_cost = base[ub] + s.cfg.weight * full.risk[ub];
    for (int i = 0; i < kTrajectories; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      // Kept by the full evaluation: kept, and exact or provably dearer than the choice.
      if (full.valid[ui]) {
        ASSERT_TRUE(fast.valid[ui]) << what << " trajectory " << i;
      }
      if (!fast.valid[ui]) continue;
      EXPECT_LE(fast.risk[ui], full.risk[ui]) << what << " trajectory " << i;
      if (fast.risk[ui] != full.risk[ui]) {
        EXPECT_GT(base[ui] + s.cfg.weight * fast.risk[ui], best_cost) << what << " trajectory " << i;
        ++outscored;
        if (!full.valid[ui]) ++kept_lower;  // valid only with its lower bound: never chosen
      }
    }
    bounded += fast.stats.bounded_cycles > 0 ? 1 : 0;
  }
  // Scenes with a bound, candidates stopped by it, and some of those kept valid.
  EXPECT_GT(bounded, 20);
  EXPECT_GT(outscored, 200);
  EXPECT_GT(kept_lower, 5);
  RecordProperty("bounded", bounded);
  RecordProperty("outscored", outscored);
}

TEST(CollisionProbabilityScoreBound, PlannerDrivesTheSameThroughACrowd) {
  // Closed loop on an ideal unicycle: with and without the bound, every cycle's
  // command, choice and cost are the same, under both policies.
  const OccupancyGrid map = test::empty_map(400, 200, 0.05);
  for (const char* policy : {"step", "trajectory"}) {
    PlannerConfig on, off;
    on.variant = off.variant = "pa";
    on.collision_probability.policy = off.collision_probability.policy = policy;
    off.collision_probability.score_bound = false;
    Planner a(map, on), b(map, off);
    ASSERT_TRUE(a.set_goal({18.0, 5.0}));
    ASSERT_TRUE(b.set_goal({18.0, 5.0}));
    Rng rng(7);
    std::vector<PersonEstimate> people;
    for (int j = 0; j < 25; ++j) {
      PersonEstimate p;
      p.id = static_cast<std::uint32_t>(j + 1);
      p.p_map = {rng.uniform(3.0, 17.0), rng.uniform(1.0, 9.0)};
      p.v_map = {rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)};
      p.cov = Eigen::Matrix4d::Identity() * 0.01;
      p.radius = 0.25;
      people.push_back(p);
    }
    Pose2 X{1.0, 5.0, 0.0};
    Twist2 v{0.0, 0.0};
    std::uint64_t bounded = 0;
    for (int cycle = 0; cycle < 80; ++cycle) {
      estimation::WorldSnapshot w = test::open_world(X, v, 4e-4);
      for (auto& p : people) {
        p.p_map += 0.1 * p.v_map;
        if (p.p_map.y() < 0.5 || p.p_map.y() > 9.5) p.v_map.y() = -p.v_map.y();
      }
      w.people = people;
      const TimeNs now = static_cast<TimeNs>(cycle) * 100'000'000;
      w.stamp = w.people_stamp = now;
      const PlanResult ra = a.plan(w, now), rb = b.plan(w, now);
      ASSERT_EQ(ra.status, rb.status) << policy << " cycle " << cycle;
      ASSERT_EQ(ra.best_index, rb.best_index) << policy << " cycle " << cycle;
      ASSERT_EQ(ra.cmd.v, rb.cmd.v) << policy << " cycle " << cycle;
      ASSERT_EQ(ra.cmd.w, rb.cmd.w) << policy << " cycle " << cycle;
      if (ra.best_index >= 0) {
        ASSERT_EQ(ra.best_cost, rb.best_cost) << policy << " cycle " << cycle;
      }
      if (ra.status == PlanStatus::GoalReached) break;
      v = ra.cmd;
      X = integrate_twist(X, v, 0.1);
    }
    const auto* c = static_cast<const CollisionProbabilityCritic*>(a.critics().find(CollisionProbabilityCritic::kName));
    ASSERT_NE(c, nullptr);
    bounded = c->stats().bounded_cycles;
    EXPECT_GT(bounded, 20u) << policy;
  }
}

}  // namespace
}  // namespace carenav::planning
