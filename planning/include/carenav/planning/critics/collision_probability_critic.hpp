#pragma once
// The probabilistic planner's critic (thesis chapters 5–6, DESIGN §4.3–4.4): every
// candidate's probability of collision with people (unknown-intention motion model,
// robot pose uncertainty from the snapshot's localisation covariance) and with static
// obstacles (pose sigma points against the distance fields). Cost policies:
//   trajectory  risk = 1 − Π_k (1 − P_k) · (1 − P_beyond)
//   step        risk = min(1, Σ_k γ^k P_k + γ^N P_beyond)
// where P_beyond is the probability at the earliest later contact (unexplored times,
// switchable); with until_goal, a candidate that reaches the goal counts its steps up
// to arrival only (the robot stops there). reject() removes candidates whose risk
// exceeds reject_above; when every candidate does, the safety rule keeps the least
// risky (with fallback_margin > 0, the slowest within that margin of the minimum) and
// reports it (safety_fallback(), PlanStatus::MinRisk).
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "carenav/core/footprint.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/planning/collision/people_collision.hpp"
#include "carenav/planning/collision/static_collision.hpp"
#include "carenav/planning/critics/critic.hpp"
#include "carenav/planning/prediction/velocity_history.hpp"

namespace carenav::planning {

/// planner.collision_probability.*
struct CollisionProbabilityConfig {
  // Defaults: the best setting of the ones tried in the scenario suite (README).
  std::string policy = "trajectory";  ///< trajectory | step
  bool unexplored = true;             ///< add the probability at the earliest contact beyond the horizon
  bool static_obstacles = true;       ///< fold in the static obstacles' probability (sigma points)
  double weight = 1.0;                ///< critic weight (the other critics are about [0, 1])
  double step_discount = 0.9;         ///< γ per step of the step policy
  double reject_above = 0.5;          ///< candidates with a higher risk are rejected (1: never)
  /// Safety rule: of the candidates within this much risk of the least risky one,
  /// the slowest is kept (braking first). 0: the least risky, the command that
  /// minimises the risk; it may drive away, where stopping gets the robot hit by
  /// people who do not see it (a standing robot in the crowded hall, README).
  double fallback_margin = 0.0;
  /// Safety rule's criterion: least_risk (the lowest risk under the policy) or
  /// latest_contact (the longest expected contact-free time over the horizon,
  /// Σ_k Π_{m≤k} (1 − P_m): a contact later leaves more cycles to replan).
  std::string fallback_rule = "least_risk";
  /// Stop evaluating a candidate once its risk is certain to exceed reject_above
  /// (and, under the safety rule, to be out of the running). The decisions and the
  /// kept candidates' risks are those of the full evaluation; false evaluates every
  /// candidate in full (the reference, for checks and timing).
  bool early_exit = true;
  /// With early_exit, when the planner knows the other critics' costs before this
  /// one's (CriticContext::base_cost): also stop a candidate once its total cost
  /// provably exceeds that of one already evaluated (a few probes first: the last
  /// cycle's choice and the best by the other critics). The command chosen is the
  /// full evaluation's; a candidate stopped so keeps a lower bound of its risk and
  /// may stay valid where the full evaluation would reject it (it is not chosen).
  bool score_bound = true;
  /// A candidate that comes within the goal tolerance counts the risk of its steps up to
  /// there only (and none beyond the horizon): the planner stops the robot at the goal,
  /// the arc past it is never driven. Without it, a goal beside a standing person is
  /// never reached, the time there scored as if the robot drove on.
  bool until_goal = true;
  double beta = 0.61;                 ///< 1/s, β of the fixed-β variant (pa-beta)
  double max_age_s = 1.0;             ///< s: people's estimates older than this are ignored
  double max_pose_sigma_xy = 0.5;     ///< m: the localisation covariance is capped here (lost fix: not the planner's job)
  double max_pose_sigma_yaw = 0.3;    ///< rad: same for the heading
  int max_people = 128;               ///< people evaluated per cycle (the rest are counted)
  PeopleCollisionConfig people;       ///< prior, q, robot uncertainty, bound, unexplored-time bounds (intention set by the variant)

  bool step_policy() const { return policy == "step"; }
  bool latest_contact() const { return fallback_rule == "latest_contact"; }
  void validate(Validator& v) const;
};

class CollisionProbabilityCritic final : public Critic {
 public:
  static constexpr const char* kName = "collision_probability";
  /// `marginal`: β marginalised (pa); else the fixed cfg.beta (pa-beta). Sized for
  /// batches of `max_trajectories` × `steps` of `dt`. Not real-time safe.
  CollisionProbabilityCritic(const CollisionProbabilityConfig& cfg, bool marginal, const Footprint& footprint,
                             int max_trajectories, int steps, double dt);

  void score(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<double> cost) const override;
  int reject(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<std::uint8_t> valid) override;
  bool safety_fallback() const override { return fallback_; }

  /// Risk of each trajectory of the last batch reject() saw (policy value, [0, 1]);
  /// with early_exit, of a rejected one only a lower bound above the limit it failed.
  std::span<const double> risk() const { return {risk_.data(), static_cast<std::size_t>(risk_count_)}; }
  const CollisionProbabilityConfig& config() const { return cfg_; }
  /// Σ_k Π_{m≤k} (1 − P_m) over the horizon, plus the time beyond it as one more
  /// step (the survival held after the goal step): trajectory i's expected
  /// contact-free steps in the last batch reject() saw; for one still cut
  /// (early_exit) an upper bound. The latest-contact rule's criterion.
  double contact_free_steps(const TrajectoryBatch& batch, int i) const;
  const PeopleCollisionModel& people_model() const { return people_; }
  /// The people's velocity history (β marginalised with people.history_s > 0), else null.
  const VelocityHistory* velocity_history() const { return history_ ? &*history_ : nullptr; }

  struct Stats {
    std::uint64_t calls = 0;
    std::uint64_t rejected = 0;        ///< trajectories rejected above the bound
    std::uint64_t fallbacks = 0;       ///< cycles in which every candidate exceeded the bound
    std::uint64_t stale_people = 0;    ///< people ignored as older than max_age_s
    std::uint64_t non_finite = 0;      ///< risks that came out non-finite (taken as 1)
    std::uint64_t cut = 0;             ///< trajectory evaluations stopped early (early_exit)
    std::uint64_t cut_within = 0;      ///< of those, stopped within a step (after some of its people)
    std::uint64_t resumed_within = 0;  ///< resumed evaluations that went on from within a step
    std::uint64_t settled = 0;         ///< safety-rule cycles that evaluated cut candidates further
    std::uint64_t resumed = 0;         ///< trajectories evaluated again in those cycles
    std::uint64_t slowest_only = 0;    ///< of those, cycles where every candidate was within the margin: only the slowest were needed
    std::uint64_t goal_cycles = 0;     ///< cycles in which some candidate reached the goal (until_goal: evaluated in full)
    std::uint64_t goal_trajectories = 0;  ///< candidates whose risk ended at the goal
    std::uint64_t bounded_cycles = 0;  ///< cycles with a finite score bound (score_bound)
    std::uint64_t probes = 0;          ///< candidates evaluated first, for the score bound
    std::uint64_t conditioned = 0;     ///< people predicted with their β posterior (people.history_s), summed over cycles
  };
  const Stats& stats() const { return stats_; }

 private:
  /// Risks of the trajectories still `valid` (the others are never chosen), those
  /// past `cutoff` stopped early (bound_). `redo`, if not empty: of the same batch
  /// again, just the trajectories marked there.
  void compute(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<const std::uint8_t> valid,
               const RiskCutoff& cutoff, std::span<const std::uint8_t> redo = {});
  /// compute()'s first part for a new batch: arrivals, people's prediction. False
  /// when no risk can be known (the critic then scores 0).
  bool prepare(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<const std::uint8_t> valid);
  /// The risks of `valid` (of `redo` only, if not empty), prepare() done.
  void evaluate(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<const std::uint8_t> valid,
                const RiskCutoff& cutoff, std::span<const std::uint8_t> redo);
  /// score_bound: evaluates the probes and returns the lowest total cost of those
  /// within reject_above (∞ if none), each_ set to every candidate's risk bound.
  /// Rejects the candidates above reject_above, or applies the safety rule when
  /// every one is (settling cut candidates first); returns how many it rejected.
  int drop_risky(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<std::uint8_t> valid);
  double probe_bound(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<const std::uint8_t> valid);
  RiskCutoff cutoff_at(double above) const;
  /// until_goal: arrive_[i] = the first step of trajectory i within the goal
  /// tolerance (steps if none). True if any arrives.
  bool mark_arrivals(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<const std::uint8_t> valid);
  /// Safety rule with early_exit: evaluate further those cut candidates that could
  /// still be the least risky or within fallback_margin of it.
  void settle_least_risky(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<const std::uint8_t> valid);
  /// The same for fallback_rule latest_contact: those that could still have the
  /// longest contact-free time are evaluated further, in stages, until none can.
  void settle_latest_contact(const TrajectoryBatch& batch, const CriticContext& ctx, std::span<const std::uint8_t> valid);

  CollisionProbabilityConfig cfg_;
  double robot_radius_;
  PeopleCollisionModel people_;
  std::optional<VelocityHistory> history_;  ///< for the β posterior (people.history_s > 0, pa)
  std::vector<PastVelocity> past_;          ///< per person of the snapshot: their velocity history_s before
  StaticCollisionModel static_;
  std::vector<double> p_step_, p_beyond_, risk_;
  std::vector<std::uint8_t> bound_;  ///< per trajectory: risk_ is only a lower bound (cut)
  std::vector<std::uint8_t> redo_;   ///< settle_least_risky's selection, and the probes
  std::vector<double> each_;         ///< score_bound: per candidate, the risk past which it cannot win
  std::vector<double> time_;         ///< settle_latest_contact: per candidate, contact_free_steps()
  int last_best_ = -1;               ///< score_bound: the candidate this critic's costs chose last cycle
  std::vector<int> arrive_;          ///< per trajectory: the step that reaches the goal (until_goal)
  bool arrivals_ = false;            ///< some candidate of the batch reaches the goal
  int risk_count_ = 0;
  const TrajectoryBatch* risk_batch_ = nullptr;
  bool fallback_ = false;
  Stats stats_;
};

}  // namespace carenav::planning
