#pragma once
// Probability that a candidate trajectory meets a person (DESIGN §4.3–4.4):
// people predicted with the unknown-intention motion model, the robot's position
// uncertainty propagated along the trajectory, and the Gaussian mass of the
// contact disc for each step and person. The per-step probabilities are left to
// the cost policy (trajectory-wise or step-wise), plus one more probability at
// the earliest time beyond the horizon at which contact is physically possible
// (the "unexplored times", thesis Fig. 6.5).
//
// Cost: per cycle, people × steps predictions; per trajectory, only the
// (person, step) pairs that a quick bound cannot rule out reach the disc
// integral (cutoff_sigma standard deviations: the neglected mass is < 1e-9).
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/gaussian.hpp"
#include "carenav/core/pose.hpp"
#include "carenav/core/samples.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/planning/collision/robot_uncertainty.hpp"
#include "carenav/planning/prediction/intention_model.hpp"
#include "carenav/planning/trajectory_batch.hpp"

namespace carenav::planning {

struct PeopleCollisionConfig {
  enum class Intention { kMarginal, kFixedBeta };
  Intention intention = Intention::kMarginal;  ///< β marginalised under the prior, or one fixed β
  double beta = 0.61;                ///< 1/s, the fixed β (thesis: 0.61 and 1.59)
  IntentionPriorConfig prior;        ///< the Gamma prior on β and its K samples
  double q = 0.3;                    ///< m²/s³, people's acceleration noise density
  RobotUncertaintyConfig robot;
  double cutoff_sigma = 6.0;         ///< pairs further than this many σ from contact are skipped
  double max_person_speed = 1.8;     ///< m/s, bound used for the unexplored times
  double unexplored_max_s = 5.0;     ///< s beyond the horizon; later contact is not considered
  double max_speed_for_nan = 1.8;    ///< m/s: a person with a non-finite velocity is taken as standing with this velocity σ

  void validate(Validator& v) const;
};

class PeopleCollisionModel {
 public:
  /// Sized for `steps` poses every `dt` s and up to `max_people`. Not real-time safe.
  PeopleCollisionModel(const PeopleCollisionConfig& cfg, int steps, double dt, int max_people);

  /// Predicts everyone at the trajectory step times, shifted by `time_offset_s`
  /// (how much older the people's estimate is than the trajectories' start).
  /// People with a non-finite position are skipped and counted; a non-finite
  /// velocity or a covariance that is not positive semi-definite is repaired
  /// (standing with a wide velocity σ; eigenvalues clamped) and counted.
  /// Real-time safe.
  void predict(std::span<const PersonEstimate> people, double time_offset_s);

  /// For every trajectory of `batch` (valid or not): the collision probability
  /// of each step with anyone, p_step[i·steps + k] = 1 − Π_j (1 − P_ijk), and the
  /// probability at the earliest possible later contact, p_beyond[i] (0 when
  /// `unexplored` is false). `start`: the pose the trajectories start from,
  /// `P0` its covariance; `robot_radius`: the footprint's circumscribed radius.
  /// Real-time safe.
  void evaluate(const TrajectoryBatch& batch, const Pose2& start, const PoseCovariance& P0, double robot_radius,
                bool unexplored, std::span<double> p_step, std::span<double> p_beyond);

  int people() const { return n_people_; }
  /// Predicted position of person j at step k (after predict()).
  Gaussian2 prediction(int j, int k) const;
  std::uint64_t skipped_people() const { return skipped_; }
  std::uint64_t repaired_people() const { return repaired_; }
  /// Disc integrals evaluated in the last evaluate() (the rest were ruled out by the bound).
  std::uint64_t last_integrals() const { return last_integrals_; }

 private:
  IntentionMoments moments_at(double t) const;
  /// Moments beyond the horizon, interpolated in a table filled by predict():
  /// the unexplored times need them per trajectory and person.
  IntentionMoments beyond_moments(double tau) const;
  static constexpr double kBeyondStep = 0.05;  ///< s between table entries
  std::size_t at(int j, int k) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(steps_) + static_cast<std::size_t>(k);
  }

  PeopleCollisionConfig cfg_;
  int steps_;
  double dt_;
  int max_people_;
  std::vector<double> betas_;
  // Per (person, step): predicted mean, covariance and an upper bound of its σ.
  std::vector<double> mx_, my_, cxx_, cxy_, cyy_, sig_;
  // Per person: the repaired state (for the unexplored times) and contact radius.
  std::vector<PersonState4> state_;
  std::vector<double> radius_;
  std::vector<IntentionMoments> beyond_;  ///< at T + n·kBeyondStep, T the horizon
  double time_offset_ = 0.0;
  int n_people_ = 0;
  std::uint64_t skipped_ = 0, repaired_ = 0, last_integrals_ = 0;
};

}  // namespace carenav::planning
