#pragma once
// β conditioned on a person's own recent motion (DESIGN §4.3, an extension of the
// thesis's prior). The model says a person's velocity decays at rate β under
// white acceleration noise q (an Ornstein–Uhlenbeck velocity), so over τ seconds
//   v(now) | v(past), β  ~  N(e^(−βτ) v(past), q (1 − e^(−2βτ)) / (2β) I).
// With both velocities estimated (covariances P_now, P_past, taken as
// independent: wider than the truth, so the update is cautious), the likelihood
// of β is N(v_now − e^(−βτ) v_past; 0, P_now + e^(−2βτ) P_past + q (…) I).
// Reweighting the prior's K stratified samples by it gives the posterior: a
// person who has kept their speed for a second is unlikely to stop within the
// next, one who is slowing down likely to. Under the prior alone, every walker
// is expected to cover ln(1 + t) of their velocity's t seconds.
#include <span>

#include <Eigen/Core>

#include "carenav/planning/prediction/intention_model.hpp"

namespace carenav::planning {

/// A person's velocity estimate some time ago, from the planner's history.
struct PastVelocity {
  bool valid = false;
  double age_s = 0.0;  ///< τ, s before the current estimate
  Eigen::Vector2d v = Eigen::Vector2d::Zero();  ///< m/s
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();  ///< m²/s²
};

/// Posterior weights of the samples `betas` (prior weights equal) given the
/// velocity `past` and the current estimate (v_now, P_now), for noise density q.
/// The first min(K, weights.size()) entries of `weights` are written; they sum to 1. An invalid or non-finite `past`, τ ≤ 0,
/// or likelihoods that underflow for every sample leave the prior's 1/K.
/// Returns false in that case. Real-time safe.
bool intention_posterior_weights(std::span<const double> betas, const PastVelocity& past,
                                 const Eigen::Vector2d& v_now, const Eigen::Matrix2d& P_now, double q,
                                 std::span<double> weights);

/// Moments at time t over the samples with the given weights (summing to 1).
/// Real-time safe.
IntentionMoments intention_moments_weighted(double t, std::span<const double> betas,
                                            std::span<const double> weights);

}  // namespace carenav::planning
