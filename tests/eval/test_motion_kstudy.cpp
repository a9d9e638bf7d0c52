// The K study of the marginal motion model (thesis Fig. 6.2–6.3): the exact
// Gamma(1, 1) moments, the proven error bound at the default K = 20, and the
// error shrinking as K grows.
#include <cmath>

#include <gtest/gtest.h>

#include "carenav/eval/motion_kstudy.hpp"
#include "carenav/planning/prediction/intention_model.hpp"

namespace carenav::eval {
namespace {

/// E[f(β)] under Exp(1) by the midpoint rule in u = 1 − e^(−β) with n cells.
template <class F>
double quantile_midpoint(F&& f, int n) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += f(-std::log1p(-(i + 0.5) / n));
  return s / n;
}

TEST(MotionKStudy, ClosedFormsMatchQuadrature) {
  for (double t : {0.3, 1.0, 2.5, 5.0}) {
    const double m2 = quantile_midpoint([&](double b) { return std::pow(planning::intention_mean_factor(t, b), 2); },
                                        400000);
    EXPECT_NEAR(marginal_mean_sq_factor_exact(t), m2, 1e-7 * (1.0 + m2)) << t;
    // E[s] = ∫₀ᵗ E[m²]: Simpson on the closed form of E[m²].
    constexpr int kN = 2000;
    double simpson = 0.0;
    for (int i = 0; i <= kN; ++i) {
      const double w = (i == 0 || i == kN) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
      simpson += w * marginal_mean_sq_factor_exact(t * i / kN);
    }
    simpson *= t / (3.0 * kN);
    EXPECT_NEAR(marginal_noise_factor_exact(t), simpson, 1e-9 * (1.0 + simpson)) << t;
    EXPECT_NEAR(marginal_mean_factor_exact(t),
                quantile_midpoint([&](double b) { return planning::intention_mean_factor(t, b); }, 400000), 1e-7);
  }
  // Small t: the Gamma mixture still starts as t, t², t³/3.
  EXPECT_NEAR(marginal_mean_sq_factor_exact(1e-3) / 1e-6, 1.0, 2e-3);
  EXPECT_NEAR(marginal_noise_factor_exact(1e-2) / (1e-6 / 3.0), 1.0, 2e-2);
}

TEST(MotionKStudy, DefaultKIsWithinTheProvenBoundAndErrorsShrinkWithK) {
  const auto rows = kstudy({5, 10, 20, 50, 100});
  ASSERT_EQ(rows.size(), 5u);
  for (const auto& r : rows) {
    EXPECT_LT(r.mean_err, r.mean_bound) << "K = " << r.k;
  }
  // K = 20: the bound (5.0e-3 s over 0..5 s) and the measured error (6.4e-4 s).
  EXPECT_EQ(rows[2].k, 20);
  EXPECT_LT(rows[2].mean_bound, 5.1e-3);
  EXPECT_LT(rows[2].mean_err, 1e-3);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_LT(rows[i].mean_err, rows[i - 1].mean_err) << "K = " << rows[i].k;
    EXPECT_LT(rows[i].var_err, rows[i - 1].var_err) << "K = " << rows[i].k;
    EXPECT_LT(rows[i].noise_err, rows[i - 1].noise_err) << "K = " << rows[i].k;
    EXPECT_LT(rows[i].mean_bound, rows[i - 1].mean_bound) << "K = " << rows[i].k;
  }
}

TEST(MotionKStudy, BoundHoldsAtEveryTime) {
  for (int k : {2, 3, 7, 20, 64}) {
    planning::IntentionPriorConfig prior;
    prior.samples = k;
    const auto betas = planning::stratified_beta_samples(prior);
    for (double t = 0.05; t <= 8.0; t += 0.05) {
      const double err = std::abs(planning::intention_moments(t, betas).m - std::log1p(t));
      EXPECT_LE(err, kstudy_mean_error_bound(k, t)) << "K = " << k << ", t = " << t;
    }
  }
}

}  // namespace
}  // namespace carenav::eval
