#pragma once
// Human motion with an unknown intention (thesis 5.2.2 and 6.2, DESIGN §4.3).
//
// A tracked person's velocity decays toward zero at a rate β ≥ 0 (the person may
// stop or turn away: an Ornstein–Uhlenbeck velocity) under white acceleration
// noise of spectral density q. For a known β the position at time t is Gaussian:
//   mean  p0 + m(t; β) v0,                     m(t; β) = (1 − e^(−βt)) / β
//   cov   P_pp + m (P_pv + P_vp) + m² P_vv + q s(t; β) I
// with s(t; β) the integrated noise (→ t³/3 as β → 0). With β unknown under a
// Gamma prior, the marginal over β is a mixture; its first two moments need only
// E[m], E[m²] and E[s] per time, which depend on t alone, so they are computed
// once per horizon and every person costs a few multiply-adds per step.
#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/gaussian.hpp"
#include "carenav/core/validation.hpp"

namespace carenav::planning {

/// m(t; β): how far (in units of the initial velocity) the mean moves by time t.
/// Exact for β = 0 (m = t) and numerically stable near it. Real-time safe.
double intention_mean_factor(double t, double beta);
/// s(t; β): the position variance per unit noise density q accumulated by time t
/// (m² per m²/s³). t³/3 at β = 0. Real-time safe.
double intention_noise_factor(double t, double beta);

/// The Gamma(shape, scale) prior on β and its stratified samples.
struct IntentionPriorConfig {
  double shape = 1.0;   ///< Gamma shape k (thesis: 1)
  double scale = 1.0;   ///< Gamma scale θ, 1/s (thesis: 1)
  int samples = 20;     ///< K stratified quantiles (thesis Fig. 6.2–6.3 study K)

  void validate(Validator& v) const;
};

/// K samples of β at the quantiles (i + ½) / K of the prior, each weight 1/K:
/// deterministic, and the mean-factor error shrinks like 1/K² for smooth
/// integrands. Not real-time safe (allocates).
std::vector<double> stratified_beta_samples(const IntentionPriorConfig& prior);

/// Per-time moments of the mixture over β: E[m], E[m²], E[s].
struct IntentionMoments {
  double m = 0.0;   ///< s, E[m(t; β)]
  double m2 = 0.0;  ///< s², E[m(t; β)²]
  double s = 0.0;   ///< s³, E[s(t; β)]
};

/// Moments at time t over the given β samples (equal weights). Real-time safe.
IntentionMoments intention_moments(double t, std::span<const double> betas);
/// Moments for one known β (the fixed-β planner). Real-time safe.
IntentionMoments intention_moments_fixed(double t, double beta);

/// A person's state as the tracker gives it: [x, y, vx, vy] and its 4×4 covariance.
struct PersonState4 {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();  ///< m, map
  Eigen::Vector2d v = Eigen::Vector2d::Zero();  ///< m/s, map
  Eigen::Matrix4d cov = Eigen::Matrix4d::Zero();
};

/// The moment-matched Gaussian of the person's position given the moments at one
/// time and the noise density q (m²/s³): for a fixed β it is exact; for the
/// mixture it adds the spread of the means, Var(m) v0 v0ᵀ. Real-time safe.
Gaussian2 predict_position(const PersonState4& x, const IntentionMoments& mo, double q);

/// Component i of the mixture (one β sample) at time t. Real-time safe.
Gaussian2 predict_position_for_beta(const PersonState4& x, double t, double beta, double q);

}  // namespace carenav::planning
