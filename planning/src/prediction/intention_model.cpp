#include "carenav/planning/prediction/intention_model.hpp"

#include <cmath>
#include <iterator>

#include <boost/math/distributions/gamma.hpp>

namespace carenav::planning {
namespace {
// s(t; β) = t³ f(βt) with f(x) = Σ_{n≥3} (−1)^(n+1) (2^(n−1) − 2) / n! · x^(n−3):
// below x = 0.1 the closed form loses digits to cancellation, and eight terms of
// the series are accurate to ~1e-12 relative there.
constexpr double kSeriesBelow = 0.1;
constexpr double kNoiseSeries[] = {0.3333333333333333, -0.25, 0.11666666666666667, -0.041666666666666664, 0.012301587301587301, -0.003125, 0.0006999559082892416, -0.00014054232804232804};
}  // namespace

double intention_mean_factor(double t, double beta) {
  const double x = beta * t;
  // expm1 keeps full precision for every x > 0; only x = 0 needs the limit.
  if (x == 0.0) return t;
  return -std::expm1(-x) / beta;
}

double intention_noise_factor(double t, double beta) {
  const double x = beta * t;
  if (x < kSeriesBelow) {
    double f = 0.0;
    for (auto it = std::rbegin(kNoiseSeries); it != std::rend(kNoiseSeries); ++it) f = f * x + *it;
    return t * t * t * f;
  }
  const double e1 = -std::expm1(-x);       // 1 − e^(−βt)
  const double e2 = -std::expm1(-2.0 * x); // 1 − e^(−2βt)
  return (t - 2.0 * e1 / beta + e2 / (2.0 * beta)) / (beta * beta);
}

void IntentionPriorConfig::validate(Validator& v) const {
  v.check(std::isfinite(shape) && shape > 0.0, "shape", shape, "must be > 0");
  v.check(std::isfinite(scale) && scale > 0.0, "scale", scale, "must be > 0 (1/s)");
  v.check(samples >= 1 && samples <= 1000, "samples", samples, "must be in [1, 1000]");
}

std::vector<double> stratified_beta_samples(const IntentionPriorConfig& prior) {
  // Boost.Math's inverse incomplete gamma: the quantile for any shape, not just
  // the exponential case of the thesis's prior.
  const boost::math::gamma_distribution<double> g(prior.shape, prior.scale);
  std::vector<double> betas(static_cast<std::size_t>(prior.samples));
  for (std::size_t i = 0; i < betas.size(); ++i) {
    const double u = (static_cast<double>(i) + 0.5) / static_cast<double>(betas.size());
    betas[i] = boost::math::quantile(g, u);
  }
  return betas;
}

IntentionMoments intention_moments(double t, std::span<const double> betas) {
  IntentionMoments mo;
  if (betas.empty()) return intention_moments_fixed(t, 0.0);
  for (double b : betas) {
    const double m = intention_mean_factor(t, b);
    mo.m += m;
    mo.m2 += m * m;
    mo.s += intention_noise_factor(t, b);
  }
  const double w = 1.0 / static_cast<double>(betas.size());
  mo.m *= w;
  mo.m2 *= w;
  mo.s *= w;
  return mo;
}

IntentionMoments intention_moments_fixed(double t, double beta) {
  const double m = intention_mean_factor(t, beta);
  return {m, m * m, intention_noise_factor(t, beta)};
}

Gaussian2 predict_position(const PersonState4& x, const IntentionMoments& mo, double q) {
  Gaussian2 g;
  g.mean = x.p + mo.m * x.v;
  const Eigen::Matrix2d Ppp = x.cov.topLeftCorner<2, 2>();
  const Eigen::Matrix2d Ppv = x.cov.topRightCorner<2, 2>();
  const Eigen::Matrix2d Pvv = x.cov.bottomRightCorner<2, 2>();
  // E[(p0 + m v)(…)ᵀ] over β and the state: the cross term carries E[m], the
  // velocity term E[m²]; the spread of the means is (E[m²] − E[m]²) v0 v0ᵀ.
  const double var_m = std::max(0.0, mo.m2 - mo.m * mo.m);
  g.cov = Ppp + mo.m * (Ppv + Ppv.transpose()) + mo.m2 * Pvv + var_m * (x.v * x.v.transpose()) +
          q * mo.s * Eigen::Matrix2d::Identity();
  // Symmetrise: the caller's covariance may be slightly asymmetric.
  g.cov = 0.5 * (g.cov + g.cov.transpose()).eval();
  return g;
}

Gaussian2 predict_position_for_beta(const PersonState4& x, double t, double beta, double q) {
  return predict_position(x, intention_moments_fixed(t, beta), q);
}

}  // namespace carenav::planning
