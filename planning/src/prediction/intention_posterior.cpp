#include "carenav/planning/prediction/intention_posterior.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace carenav::planning {
namespace {

void fill_prior(std::span<double> w) {
  const double u = w.empty() ? 0.0 : 1.0 / static_cast<double>(w.size());
  std::fill(w.begin(), w.end(), u);
}

/// q (1 − e^(−2βτ)) / (2β): the velocity variance the noise adds over τ (qτ at β = 0).
double velocity_noise(double q, double beta, double tau) {
  const double x = 2.0 * beta * tau;
  return x < 1e-8 ? q * tau : q * (-std::expm1(-x)) / (2.0 * beta);
}

}  // namespace

bool intention_posterior_weights(std::span<const double> betas, const PastVelocity& past,
                                 const Eigen::Vector2d& v_now, const Eigen::Matrix2d& P_now, double q,
                                 std::span<double> weights) {
  const std::size_t n = std::min(betas.size(), weights.size());
  weights = weights.first(n);
  fill_prior(weights);
  if (n == 0 || !past.valid || !(past.age_s > 0.0) || !std::isfinite(past.age_s) || !past.v.allFinite() ||
      !past.cov.allFinite() || !v_now.allFinite() || !P_now.allFinite() || !std::isfinite(q) || q < 0.0) {
    return false;
  }
  // Log-likelihoods first, then normalised against their maximum: a walker's
  // likelihood under a large β is far below a double's range, the ratio is not.
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < n; ++c) {
    const double e = std::exp(-betas[c] * past.age_s);
    const Eigen::Vector2d d = v_now - e * past.v;
    const double noise = velocity_noise(q, betas[c], past.age_s);
    const double s00 = P_now(0, 0) + e * e * past.cov(0, 0) + noise;
    const double s11 = P_now(1, 1) + e * e * past.cov(1, 1) + noise;
    const double s01 = 0.5 * (P_now(0, 1) + P_now(1, 0)) + 0.5 * e * e * (past.cov(0, 1) + past.cov(1, 0));
    const double det = s00 * s11 - s01 * s01;
    double l = -std::numeric_limits<double>::infinity();
    if (det > 0.0 && s00 > 0.0) {
      const double m2 = (s11 * d.x() * d.x() - 2.0 * s01 * d.x() * d.y() + s00 * d.y() * d.y()) / det;
      l = -0.5 * m2 - 0.5 * std::log(det);
    }
    weights[c] = l;
    best = std::max(best, l);
  }
  if (!std::isfinite(best)) {
    fill_prior(weights);
    return false;
  }
  double sum = 0.0;
  for (std::size_t c = 0; c < n; ++c) {
    weights[c] = std::exp(weights[c] - best);  // exp(−inf) = 0
    sum += weights[c];
  }
  for (std::size_t c = 0; c < n; ++c) weights[c] /= sum;  // sum ≥ 1: the best sample contributes 1
  return true;
}

IntentionMoments intention_moments_weighted(double t, std::span<const double> betas, std::span<const double> weights) {
  IntentionMoments mo;
  const std::size_t n = std::min(betas.size(), weights.size());
  for (std::size_t c = 0; c < n; ++c) {
    const double m = intention_mean_factor(t, betas[c]);
    mo.m += weights[c] * m;
    mo.m2 += weights[c] * m * m;
    mo.s += weights[c] * intention_noise_factor(t, betas[c]);
  }
  return mo;
}

}  // namespace carenav::planning
