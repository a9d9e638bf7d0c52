// The unknown-intention motion model (DESIGN §4.3) against its closed forms, a
// simulation of the Ornstein–Uhlenbeck velocity, and the exact marginal mean
// factor E[m(t; β)] = ln(1 + t) under the Gamma(1, 1) prior.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "carenav/planning/prediction/intention_model.hpp"

namespace carenav::planning {
namespace {

TEST(IntentionModel, MeanFactorLimitsAndContinuity) {
  EXPECT_DOUBLE_EQ(intention_mean_factor(2.0, 0.0), 2.0);
  EXPECT_NEAR(intention_mean_factor(2.0, 1.0), 1.0 - std::exp(-2.0), 1e-15);
  EXPECT_NEAR(intention_mean_factor(1e3, 2.0), 0.5, 1e-12);  // stops after 1/β s of travel
  // Tiny β: the factor tends to t without cancellation.
  EXPECT_NEAR(intention_mean_factor(1.0, 1e-12), 1.0 - 0.5e-12, 1e-15);
  EXPECT_NEAR(intention_mean_factor(1.0, 0.049), (1.0 - std::exp(-0.049)) / 0.049, 1e-13);
}

TEST(IntentionModel, NoiseFactorLimitsAndContinuity) {
  EXPECT_NEAR(intention_noise_factor(3.0, 0.0), 9.0, 1e-12);  // t³/3
  const double t = 2.0;
  // Across the series / closed-form switch (βt = 0.1) the factor is continuous.
  EXPECT_NEAR(intention_noise_factor(t, 0.05 - 1e-12), intention_noise_factor(t, 0.05 + 1e-12), 1e-11);
  // The series against the closed form where both are accurate (βt = 0.08, in
  // long double to keep the closed form's digits).
  const long double b = 0.04L, T = 2.0L;
  const long double closed = (T - 2.0L * (1.0L - std::exp(-b * T)) / b + (1.0L - std::exp(-2.0L * b * T)) / (2.0L * b)) / (b * b);
  EXPECT_NEAR(intention_noise_factor(2.0, 0.04), static_cast<double>(closed), 1e-10);
  // Large β: the velocity forgets fast and the position diffuses, s → t/β².
  EXPECT_NEAR(intention_noise_factor(100.0, 20.0) / (100.0 / 400.0), 1.0, 2e-3);
}

TEST(IntentionModel, MatchesSimulatedOrnsteinUhlenbeckVelocity) {
  // dv = −β v dt + √q dW, dp = v dt, from v0 with P = 0: compare mean and
  // variance of p(t) with the model.
  const double beta = 0.8, q = 0.3, t_end = 3.0, dt = 1e-3;
  const Eigen::Vector2d v0(1.2, -0.4);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> z;
  constexpr int kRuns = 4000;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double sum_sq = 0.0;
  const int steps = static_cast<int>(std::lround(t_end / dt));
  for (int r = 0; r < kRuns; ++r) {
    Eigen::Vector2d p = Eigen::Vector2d::Zero(), v = v0;
    for (int k = 0; k < steps; ++k) {
      // Exact OU transition for the velocity, trapezoid for the position.
      const double a = std::exp(-beta * dt);
      const double sd = std::sqrt(q * (1.0 - a * a) / (2.0 * beta));
      const Eigen::Vector2d v1 = a * v + sd * Eigen::Vector2d(z(rng), z(rng));
      p += 0.5 * (v + v1) * dt;
      v = v1;
    }
    sum += p;
    sum_sq += (p - intention_mean_factor(t_end, beta) * v0).squaredNorm();
  }
  PersonState4 x;
  x.v = v0;
  const Gaussian2 g = predict_position_for_beta(x, t_end, beta, q);
  EXPECT_NEAR((sum / kRuns - g.mean).norm(), 0.0, 0.03);
  const double var_per_axis = sum_sq / (2.0 * kRuns);
  EXPECT_NEAR(var_per_axis / g.cov(0, 0), 1.0, 0.06);
  EXPECT_NEAR(g.cov(0, 1), 0.0, 1e-12);
}

TEST(IntentionModel, ZeroBetaIsConstantVelocityWithCubicNoise) {
  PersonState4 x;
  x.p = {1.0, 2.0};
  x.v = {0.5, 0.0};
  x.cov = Eigen::Matrix4d::Identity() * 0.01;
  const Gaussian2 g = predict_position_for_beta(x, 2.0, 0.0, 0.5);
  EXPECT_NEAR(g.mean.x(), 2.0, 1e-12);
  EXPECT_NEAR(g.mean.y(), 2.0, 1e-12);
  // P_pp + t² P_vv + q t³/3 (no cross terms here).
  EXPECT_NEAR(g.cov(0, 0), 0.01 + 4.0 * 0.01 + 0.5 * 8.0 / 3.0, 1e-12);
}

TEST(IntentionModel, StratifiedSamplesApproachTheExactMarginalMean) {
  // E[(1 − e^(−βt))/β] under Gamma(1, 1) = ∫ (1 − e^(−βt)) e^(−β) / β dβ = ln(1 + t).
  double previous = 1.0;
  for (int k : {5, 10, 20, 50}) {
    IntentionPriorConfig prior;
    prior.samples = k;
    const auto betas = stratified_beta_samples(prior);
    ASSERT_EQ(betas.size(), static_cast<std::size_t>(k));
    double worst = 0.0;
    for (double t = 0.1; t <= 4.8 + 1e-9; t += 0.1) {
      worst = std::max(worst, std::abs(intention_moments(t, betas).m - std::log1p(t)));
    }
    EXPECT_LT(worst, previous) << "K = " << k;
    previous = worst;
    if (k == 20) {
      EXPECT_LT(worst, 1e-3);  // the default K
    }
  }
}

TEST(IntentionModel, SamplesAreTheGammaQuantiles) {
  IntentionPriorConfig prior;  // Gamma(1, 1) = exponential: quantile −ln(1 − u)
  prior.samples = 4;
  const auto betas = stratified_beta_samples(prior);
  for (std::size_t i = 0; i < betas.size(); ++i) {
    const double u = (static_cast<double>(i) + 0.5) / 4.0;
    EXPECT_NEAR(betas[i], -std::log1p(-u), 1e-12);
  }
}

TEST(IntentionModel, MomentMatchingEqualsTheMixtureMoments) {
  PersonState4 x;
  x.p = {0.5, -1.0};
  x.v = {1.1, 0.3};
  x.cov.setZero();
  x.cov.diagonal() << 0.02, 0.03, 0.05, 0.04;
  x.cov(0, 2) = x.cov(2, 0) = 0.01;
  IntentionPriorConfig prior;
  const auto betas = stratified_beta_samples(prior);
  const double t = 2.5, q = 0.4;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d second = Eigen::Matrix2d::Zero();
  for (double b : betas) {
    const Gaussian2 c = predict_position_for_beta(x, t, b, q);
    mean += c.mean / static_cast<double>(betas.size());
    second += (c.cov + c.mean * c.mean.transpose()) / static_cast<double>(betas.size());
  }
  const Gaussian2 g = predict_position(x, intention_moments(t, betas), q);
  EXPECT_NEAR((g.mean - mean).norm(), 0.0, 1e-12);
  EXPECT_NEAR((g.cov - (second - mean * mean.transpose())).norm(), 0.0, 1e-10);
}

TEST(IntentionModel, PriorValidationNamesTheField) {
  IntentionPriorConfig prior;
  prior.samples = 0;
  prior.shape = -1.0;
  Validator v;
  prior.validate(v);
  ASSERT_EQ(v.issues().size(), 2u);
  EXPECT_EQ(v.issues()[0].key, "shape");
  EXPECT_EQ(v.issues()[0].value, "-1");
  EXPECT_EQ(v.issues()[1].key, "samples");
  EXPECT_EQ(v.issues()[1].rule, "must be in [1, 1000]");
}

}  // namespace
}  // namespace carenav::planning
