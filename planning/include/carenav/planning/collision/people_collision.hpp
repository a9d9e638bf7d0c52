#pragma once
// Probability that a candidate trajectory meets a person (DESIGN §4.3–4.4):
// people predicted with the unknown-intention motion model, the robot's position
// uncertainty propagated along the trajectory, and the Gaussian mass of the
// contact disc for each step and person. The per-step probabilities are left to
// the cost policy (trajectory-wise or step-wise), plus one more probability at
// the earliest time beyond the horizon at which contact is physically possible
// (the "unexplored times", thesis Fig. 6.5).
//
// Cost: per cycle, people × steps predictions. Then step by step: a person
// whose disc mass is provably below negligible_probability for every pose of
// the step (a strip bound against the poses' bounding box) costs nothing; the
// rest are evaluated per trajectory in step-major struct-of-arrays loops, the
// same bound first, then the closed-form series when the combined Gaussian is
// wider than the disc (most pairs late in the horizon), else the quadrature.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/gaussian.hpp"
#include "carenav/core/pose.hpp"
#include "carenav/core/samples.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/planning/collision/gaussian_disc.hpp"
#include "carenav/planning/collision/robot_uncertainty.hpp"
#include "carenav/planning/prediction/intention_model.hpp"
#include "carenav/planning/prediction/intention_posterior.hpp"
#include "carenav/planning/trajectory_batch.hpp"

namespace carenav::planning {

struct PeopleCollisionConfig {
  enum class Intention { kMarginal, kFixedBeta };
  Intention intention = Intention::kMarginal;  ///< β marginalised under the prior, or one fixed β
  double beta = 0.61;                ///< 1/s, the fixed β (thesis: 0.61 and 1.59)
  IntentionPriorConfig prior;        ///< the Gamma prior on β and its K samples
  /// m²/s³, people's acceleration noise density: the maximum-likelihood value on
  /// the ETH/UCY files (`carenav-eval motion --default-q 0.12`, pooled) of the model
  /// the planner runs, β conditioned on the history (marginal-history). With the
  /// posterior's weights at the same q the fit is flat down to ≈ 0.03, which
  /// collided more on fresh scenario episodes (README). Without the history the
  /// marginal fits 0.12. It applies to people whose estimated speed |v̂| is
  /// walking_speed or more.
  double q = 0.055;
  /// m²/s³, the density for people at standing_speed or slower; linear in |v̂|
  /// between the two speeds (the ETH/UCY fits by speed: README, motion section).
  /// Equal to q: one density for everyone.
  double q_standing = 0.055;
  double standing_speed = 0.05;  ///< m/s
  double walking_speed = 0.3;    ///< m/s
  /// The density for a person estimated at `speed` m/s.
  double q_at_speed(double speed) const;
  /// β marginalised: keep the K components as a mixture (the disc mass is their
  /// mean) instead of one moment-matched Gaussian per step. K× the disc masses,
  /// at the unexplored times too.
  bool mixture = false;
  /// s: β marginalised, each person's β samples reweighted by how their velocity
  /// changed over the last history_s (intention_posterior.hpp): a steady walker is
  /// expected to keep walking, a slowing one to stop. 0: the prior for everyone.
  double history_s = 1.0;
  RobotUncertaintyConfig robot;
  /// Pairs whose disc mass is provably below this (strip bound) count as 0: the
  /// error per pair is at most this. 1e-6 skips most pairs of a crowd.
  double negligible_probability = 1e-6;
  double max_person_speed = 1.8;     ///< m/s, bound used for the unexplored times
  double unexplored_max_s = 5.0;     ///< s beyond the horizon; later contact is not considered
  double max_speed_for_nan = 1.8;    ///< m/s: a person with a non-finite velocity is taken as standing with this velocity σ

  void validate(Validator& v) const;
};

/// Early exit for evaluate(): a trajectory whose people risk alone already exceeds
/// `above` under the critic's cost policy is past that bound whatever its later
/// steps hold (the risk only grows with steps, people and the static term), so its
/// remaining steps are not evaluated. Its p_step then stops at that step (a lower
/// bound of the full risk, still above the bound) and p_beyond is 0. Under the
/// step policy, whose risk saturates at 1, a cut with above ≥ 1 loses nothing.
/// `each`, if not empty: per trajectory a bound of its own (the lower of the two
/// applies); a trajectory whose bound is below 0 is not evaluated at all (cut
/// before its first step, its values 0).
struct RiskCutoff {
  double above = std::numeric_limits<double>::infinity();  ///< stop once the risk > above
  bool step_policy = true;   ///< risk Σ_k γ^k P_k, else 1 − Π_k (1 − P_k)
  double discount = 1.0;     ///< γ of the step policy
  std::span<const double> each;  ///< per trajectory of the batch (size ≥ count), or empty
};

class PeopleCollisionModel {
 public:
  /// Sized for `steps` poses every `dt` s, up to `max_people` and batches of up to
  /// `max_trajectories` (larger batches are evaluated in chunks). Not real-time safe.
  PeopleCollisionModel(const PeopleCollisionConfig& cfg, int steps, double dt, int max_people,
                       int max_trajectories = 512);

  /// Predicts everyone at the trajectory step times, shifted by `time_offset_s`
  /// (how much older the people's estimate is than the trajectories' start).
  /// People with a non-finite position are skipped and counted; a non-finite
  /// velocity or a covariance that is not positive semi-definite is repaired
  /// (standing with a wide velocity σ; eigenvalues clamped) and counted.
  /// `past`, if not empty: per entry of `people`, their velocity history_s
  /// before (β marginalised with history_s > 0: their β posterior; an invalid
  /// entry, or none, keeps the prior). Real-time safe.
  void predict(std::span<const PersonEstimate> people, double time_offset_s,
               std::span<const PastVelocity> past = {});

  /// For every trajectory of `batch`: the collision probability of each step
  /// with anyone, p_step[i·steps + k] = 1 − Π_j (1 − P_ijk), and the probability
  /// at the earliest possible later contact, p_beyond[i] (0 when `unexplored` is
  /// false). `start`: the pose the trajectories start from, `P0` its covariance;
  /// `robot_radius`: the footprint's circumscribed radius. `only`, if not empty:
  /// just the trajectories i with only[i] ≠ 0 (those still valid), the others
  /// get 0. `cutoff`: stop early on trajectories past its bound (was_cut()); the
  /// values of the others are exactly those of a full evaluation. `redo`, if not
  /// empty: evaluate again just the trajectories i with redo[i] ≠ 0 (of `only`) after
  /// a call with the same batch, people and `only`, leaving the others' values as
  /// they are; theirs come out bit-identical to that first call's without a cut.
  /// Right after predict(), with no call on this batch in between, `redo` instead
  /// evaluates just those trajectories from their first step (a probe), with the
  /// values a call without `redo` gives them; the call without `redo` that follows
  /// it, on the same batch and `only`, reuses its poses.
  /// Real-time safe.
  void evaluate(const TrajectoryBatch& batch, const Pose2& start, const PoseCovariance& P0, double robot_radius,
                bool unexplored, std::span<double> p_step, std::span<double> p_beyond,
                std::span<const std::uint8_t> only = {}, const RiskCutoff& cutoff = {},
                std::span<const std::uint8_t> redo = {});

  int people() const { return n_people_; }
  /// Predicted position of person j at step k (after predict()): the moment-
  /// matched Gaussian, or with `mixture` its component c (of components()).
  Gaussian2 prediction(int j, int k, int c = 0) const;
  int components() const { return comps_; }
  std::uint64_t skipped_people() const { return skipped_; }
  std::uint64_t repaired_people() const { return repaired_; }
  /// People of the last predict() whose β came from their history (the rest: the prior).
  int conditioned_people() const { return n_conditioned_; }
  /// Person j's β sample weights (after predict(); the prior's 1/K unless conditioned).
  std::span<const double> beta_weights(int j) const;
  /// Disc masses evaluated in the last evaluate() (the rest were ruled out by the bound).
  std::uint64_t last_integrals() const { return last_integrals_; }
  /// Of these, the ones that needed the quadrature (the rest used the series or the table).
  std::uint64_t last_quadratures() const { return last_quadratures_; }
  /// Of last_integrals(), those taken from the isotropic table (DiscMassTable).
  std::uint64_t last_table_lookups() const { return last_table_; }
  /// Trajectories the last evaluate() stopped early (RiskCutoff): their values are
  /// lower bounds, above the cutoff.
  int last_cut() const { return last_cut_; }
  /// Of these, the ones stopped within a step, and the resumed ones that went on
  /// from within one (the rest of the step's people, the product in the same order).
  int last_cut_within() const { return last_cut_within_; }
  int last_resumed_within() const { return last_resumed_within_; }
  /// Whether trajectory i was stopped early by the last evaluate() that computed it.
  bool was_cut(int i) const {
    return i >= 0 && static_cast<std::size_t>(i) < cut_.size() && cut_[static_cast<std::size_t>(i)] != 0;
  }
  /// The step at which trajectory i was stopped (−1 if it was not).
  int cut_step(int i) const { return was_cut(i) ? cut_step_[static_cast<std::size_t>(i)] : -1; }

 private:
  IntentionMoments moments_at(double t) const;
  /// Moments beyond the horizon, interpolated in a table filled by predict():
  /// the unexplored times need them per trajectory and person.
  /// Component comp's moments at τ past the horizon (interpolated in beyond_).
  IntentionMoments beyond_moments(double tau, int comp, int person) const;
  static constexpr double kBeyondStep = 0.05;  ///< s between table entries
  /// One chunk of the batch's trajectories: idx[0 .. n).
  void evaluate_chunk(const TrajectoryBatch& b, const int* idx, int n, const Pose2& start, const PoseCovariance& P0,
                      double robot_radius, bool unexplored, const RiskCutoff& cutoff,
                      std::span<const std::uint8_t> redo, bool resume, bool posed, std::span<double> p_step,
                      std::span<double> p_beyond);
  /// The probability at the earliest contact beyond the horizon of trajectory i.
  double beyond_probability(const TrajectoryBatch& b, int i, const Pose2& start, const PoseCovariance& P0,
                            double robot_radius);
  /// Disc mass of N((dx, dy), S) for contact radius R: 0 under the bound, else the
  /// series or the quadrature. Real-time safe.
  double pair_probability(double dx, double dy, double sxx, double sxy, double syy, double R);
  /// Person j, step k, mixture component c.
  std::size_t at(int j, int k, int c = 0) const {
    return (static_cast<std::size_t>(j) * static_cast<std::size_t>(steps_) + static_cast<std::size_t>(k)) *
               static_cast<std::size_t>(comps_) +
           static_cast<std::size_t>(c);
  }

  PeopleCollisionConfig cfg_;
  int steps_;
  double dt_;
  int max_people_;
  std::vector<double> betas_;
  int comps_ = 1;  ///< Gaussians per (person, step): K with `mixture`, else 1
  // Per (person, step): predicted mean, covariance and an upper bound of its σ.
  std::vector<double> mx_, my_, cxx_, cxy_, cyy_, sig_, lmin_;
  // Step-major scratch for one chunk of trajectories: pose, robot covariance and
  // survival probability at [k·chunk + i].
  int chunk_ = 0;
  std::vector<double> px_, py_, rxx_, rxy_, ryy_, surv_;
  std::vector<int> chunk_index_;  ///< the chunk's trajectory indices
  std::vector<int> active_;       ///< chunk positions still evaluated (RiskCutoff)
  std::vector<double> partial_;   ///< per chunk position: the policy's risk so far
  std::vector<double> limit_;     ///< per chunk position: its RiskCutoff bound (with the margin)
  std::vector<std::uint8_t> cut_;  ///< per trajectory: stopped early (was_cut)
  std::vector<int> cut_step_;      ///< per trajectory: the step it was stopped at
  std::vector<int> cut_person_;    ///< per trajectory: within that step, after this person (−1: after the step)
  std::vector<int> from_person_, late_;  ///< resume: per chunk position its first person; those not yet active
  std::vector<std::uint8_t> crossed_;    ///< per chunk position: past the bound within the current step
  std::vector<int> first_, pending_;  ///< resume: per chunk position its first step; those not yet active
  const TrajectoryBatch* resumable_ = nullptr;  ///< the batch whose single chunk the arrays hold
  const TrajectoryBatch* probed_ = nullptr;     ///< the batch the last call probed (its poses are in the chunk)
  bool built_ = false;                          ///< the current call filled the chunk's poses
  std::vector<double> acc_;       ///< mixture: one person's disc mass per trajectory of the chunk
  std::vector<double> box_;  ///< per step: x0, y0, x1, y1, σ_max of the robot
  double z_negligible_ = 0.0;  ///< the strip bound's z for negligible_probability
  const DiscMassTable* table_ = nullptr;  ///< built at construction, not on the real-time path
  // Per person: the repaired state (for the unexplored times) and contact radius.
  std::vector<PersonState4> state_;
  std::vector<double> radius_;
  std::vector<double> q_;  ///< m²/s³, each person's noise density (q_at_speed)
  std::vector<IntentionMoments> beyond_;  ///< [n][component] at T + n·kBeyondStep, T the horizon
  std::size_t beyond_n_ = 0;
  std::vector<IntentionMoments> step_moments_;  ///< at each step's time (× component with `mixture`)
  // The β posterior (history_s > 0, β marginalised): per-β moments at each step and
  // beyond-horizon time, and per person its weights and, moment-matched, its own
  // beyond-horizon table.
  bool conditioning_ = false;
  std::vector<IntentionMoments> beta_step_;    ///< [k × K + c]
  std::vector<IntentionMoments> beta_beyond_;  ///< [n × K + c]
  std::vector<double> weights_;                ///< [j × weight_stride() + c]
  std::size_t weight_stride() const { return std::max<std::size_t>(betas_.size(), 1); }
  /// Person j's K weights (a mixture's component weights).
  const double* person_weights(int j) const { return weights_.data() + static_cast<std::size_t>(j) * weight_stride(); }
  std::vector<std::uint8_t> conditioned_;      ///< per person
  std::vector<IntentionMoments> person_beyond_;  ///< [j × beyond_n_ + n]
  std::vector<IntentionMoments> own_steps_;      ///< one person's step moments, scratch
  int n_conditioned_ = 0;
  double time_offset_ = 0.0;
  int n_people_ = 0;
  std::uint64_t skipped_ = 0, repaired_ = 0, last_integrals_ = 0, last_quadratures_ = 0, last_table_ = 0;
  int last_cut_ = 0, last_cut_within_ = 0, last_resumed_within_ = 0;
};

}  // namespace carenav::planning
