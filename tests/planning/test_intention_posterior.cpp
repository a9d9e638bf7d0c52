// The β posterior from a person's velocity history (intention_posterior.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "carenav/planning/prediction/intention_posterior.hpp"
#include "past_velocity.hpp"

namespace carenav::planning {
namespace {

constexpr double kQ = 0.12;

std::vector<double> prior_betas() { return stratified_beta_samples(IntentionPriorConfig{}); }

/// The velocity `age` s ago, σ = 0.1 m/s unless given.
PastVelocity past(double vx, double vy, double age, double var = 0.01) { return test::past_velocity(vx, vy, age, var); }

double mean_beta(const std::vector<double>& b, const std::vector<double>& w) {
  return std::inner_product(b.begin(), b.end(), w.begin(), 0.0);
}

TEST(IntentionPosterior, SteadyWalkerIsExpectedToKeepWalking) {
  const auto b = prior_betas();
  std::vector<double> w(b.size());
  ASSERT_TRUE(intention_posterior_weights(b, past(1.3, 0.0, 1.0), {1.3, 0.0}, 0.01 * Eigen::Matrix2d::Identity(), kQ, w));
  EXPECT_NEAR(std::accumulate(w.begin(), w.end(), 0.0), 1.0, 1e-12);
  // The prior's mean β is 1 /s; kept speed over a second rules most of it out.
  EXPECT_LT(mean_beta(b, w), 0.35);
  // So the walker is expected to cover most of constant velocity's 3 m per m/s in
  // 3 s, where the prior expects ln 4 = 1.39.
  const IntentionMoments prior = intention_moments(3.0, b), post = intention_moments_weighted(3.0, b, w);
  EXPECT_NEAR(prior.m, std::log(4.0), 0.02);
  EXPECT_GT(post.m, 2.1);
  EXPECT_LT(post.m, 3.0);
  EXPECT_LT(post.m2 - post.m * post.m, prior.m2 - prior.m * prior.m) << "the spread of the means shrinks too";
}

TEST(IntentionPosterior, SlowingWalkerIsExpectedToStop) {
  const auto b = prior_betas();
  std::vector<double> steady(b.size()), slowing(b.size());
  const Eigen::Matrix2d P = 0.01 * Eigen::Matrix2d::Identity();
  ASSERT_TRUE(intention_posterior_weights(b, past(1.2, 0.0, 1.0), {1.2, 0.0}, P, kQ, steady));
  // 1.2 → 0.5 m/s in a second: e^(−β) = 0.42, β ≈ 0.9 /s.
  ASSERT_TRUE(intention_posterior_weights(b, past(1.2, 0.0, 1.0), {0.5, 0.0}, P, kQ, slowing));
  EXPECT_GT(mean_beta(b, slowing), 0.6);
  EXPECT_LT(mean_beta(b, slowing), 1.5);
  EXPECT_GT(mean_beta(b, slowing), 2.0 * mean_beta(b, steady));
  EXPECT_LT(intention_moments_weighted(3.0, b, slowing).m, intention_moments(3.0, b).m + 0.2);
}

TEST(IntentionPosterior, DirectionOfTheChangeMatters) {
  // The same speed in another direction is not a decay: a turn of 90° in a
  // second is explained by noise, better with little memory of the old velocity.
  const auto b = prior_betas();
  std::vector<double> turn(b.size()), steady(b.size());
  const Eigen::Matrix2d P = 0.01 * Eigen::Matrix2d::Identity();
  ASSERT_TRUE(intention_posterior_weights(b, past(1.0, 0.0, 1.0), {0.0, 1.0}, P, kQ, turn));
  ASSERT_TRUE(intention_posterior_weights(b, past(1.0, 0.0, 1.0), {1.0, 0.0}, P, kQ, steady));
  EXPECT_GT(mean_beta(b, turn), mean_beta(b, steady));
}

TEST(IntentionPosterior, NoUsableHistoryKeepsThePrior) {
  const auto b = prior_betas();
  std::vector<double> w(b.size(), 7.0);
  const Eigen::Matrix2d P = 0.01 * Eigen::Matrix2d::Identity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  PastVelocity invalid = past(1.0, 0.0, 1.0);
  invalid.valid = false;
  PastVelocity nan_v = past(nan, 0.0, 1.0), nan_cov = past(1.0, 0.0, 1.0, nan), zero_age = past(1.0, 0.0, 0.0);
  for (const PastVelocity& p : {invalid, nan_v, nan_cov, zero_age}) {
    EXPECT_FALSE(intention_posterior_weights(b, p, {1.0, 0.0}, P, kQ, w));
    for (double x : w) EXPECT_DOUBLE_EQ(x, 1.0 / static_cast<double>(b.size()));
  }
  EXPECT_FALSE(intention_posterior_weights(b, past(1.0, 0.0, 1.0), {nan, 0.0}, P, kQ, w));
  EXPECT_FALSE(intention_posterior_weights(b, past(1.0, 0.0, 1.0), {1.0, 0.0}, P, -1.0, w));
  // Every covariance zero and q = 0: no sample has a likelihood (a singular Gaussian).
  EXPECT_FALSE(intention_posterior_weights(b, past(1.0, 0.0, 1.0, 0.0), {1.0, 0.0}, Eigen::Matrix2d::Zero(), 0.0, w));
  for (double x : w) EXPECT_DOUBLE_EQ(x, 1.0 / static_cast<double>(b.size()));
}

TEST(IntentionPosterior, WeightsAreADistributionForExtremeInputs) {
  // Speeds up to 50 m/s, covariances from 0 to 1e6: the log-sum keeps them finite.
  const auto b = prior_betas();
  std::vector<double> w(b.size());
  for (double v : {0.0, 0.3, 1.5, 50.0}) {
    for (double var : {0.0, 1e-6, 1.0, 1e6}) {
      for (double age : {0.05, 1.0, 2.0}) {
        intention_posterior_weights(b, past(v, -v, age, var), {0.2 * v, v}, var * Eigen::Matrix2d::Identity(), kQ, w);
        double sum = 0.0;
        for (double x : w) {
          ASSERT_TRUE(std::isfinite(x) && x >= 0.0) << v << " " << var << " " << age;
          sum += x;
        }
        EXPECT_NEAR(sum, 1.0, 1e-12);
      }
    }
  }
}

TEST(IntentionPosterior, EqualWeightsGiveThePriorMoments) {
  const auto b = prior_betas();
  const std::vector<double> w(b.size(), 1.0 / static_cast<double>(b.size()));
  for (double t : {0.1, 1.0, 3.0, 8.0}) {
    const IntentionMoments a = intention_moments(t, b), c = intention_moments_weighted(t, b, w);
    EXPECT_NEAR(a.m, c.m, 1e-12 * t);
    EXPECT_NEAR(a.m2, c.m2, 1e-12 * t * t);
    EXPECT_NEAR(a.s, c.s, 1e-12 * t * t * t);
  }
}

}  // namespace
}  // namespace carenav::planning
