// The Gaussian mass of a disc against independent references: a Monte Carlo
// count (the DESIGN §4.4 requirement, ≤ 1e-3 absolute) and, for isotropic
// covariances, the exact non-central χ² distribution (2 degrees of freedom).
#include <cmath>
#include <limits>
#include <cstdint>
#include <cstdio>
#include <numbers>

#include <boost/math/distributions/non_central_chi_squared.hpp>
#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "carenav/planning/collision/gaussian_disc.hpp"

namespace carenav::planning {
namespace {

Eigen::Matrix2d covariance(double sigma_major, double ratio, double angle) {
  const Eigen::Rotation2Dd rot(angle);
  const Eigen::Matrix2d d = Eigen::Vector2d(sigma_major * sigma_major, sigma_major * sigma_major * ratio * ratio).asDiagonal();
  return rot.toRotationMatrix() * d * rot.toRotationMatrix().transpose();
}

double radical_inverse(std::uint32_t i, std::uint32_t base) {
  double f = 1.0, r = 0.0;
  while (i > 0) {
    f /= base;
    r += f * (i % base);
    i /= base;
  }
  return r;
}

/// Quasi-Monte Carlo count: Halton points (bases 2, 3) through Box–Muller. It
/// samples the Gaussian and counts hits like plain Monte Carlo — independent of
/// the function's quadrature — but its error falls about as N^(−3/4) instead of
/// N^(−1/2): 2^18 points give a reference good to ~2e-4.
double monte_carlo(const Eigen::Vector2d& mean, const Eigen::Matrix2d& cov, double radius, std::uint32_t n) {
  const Eigen::Matrix2d L = cov.llt().matrixL();
  std::uint32_t inside = 0;
  for (std::uint32_t i = 1; i <= n; ++i) {
    const double r = std::sqrt(-2.0 * std::log(radical_inverse(i, 2)));
    const double a = 2.0 * std::numbers::pi * radical_inverse(i, 3);
    const Eigen::Vector2d d = mean + L * Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
    inside += d.squaredNorm() < radius * radius ? 1u : 0u;
  }
  return static_cast<double>(inside) / n;
}

TEST(GaussianDisc, MatchesMonteCarloOverMeansCovariancesAndRadii) {
  constexpr std::uint32_t kSamples = 1u << 18;
  int cases = 0;
  double worst = 0.0;
  for (double radius : {0.3, 0.75}) {
    for (double sigma : {0.03, 0.2, 0.8}) {
      for (double ratio : {1.0, 0.2}) {
        for (double angle : {0.0, 0.9}) {
          for (const Eigen::Vector2d& unit : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.6, 0.5), Eigen::Vector2d(1.0, 0.0),
                                              Eigen::Vector2d(0.9, 0.9)}) {
            const Eigen::Vector2d mean = unit * radius;
            const Eigen::Matrix2d cov = covariance(sigma, ratio, angle);
            const double p = gaussian_disc_probability(mean, cov, radius);
            const double mc = monte_carlo(mean, cov, radius, kSamples);
            EXPECT_NEAR(p, mc, 1e-3) << "radius " << radius << " sigma " << sigma << " ratio " << ratio << " angle " << angle
                                     << " mean (" << mean.transpose() << ")";
            worst = std::max(worst, std::abs(p - mc));
            ++cases;
          }
        }
      }
    }
  }
  EXPECT_EQ(cases, 96);
  std::printf("worst |P - P_qmc| over %d cases: %.2e\n", cases, worst);
}

TEST(GaussianDisc, IsotropicEqualsNonCentralChiSquared) {
  // |d|²/σ² ~ χ'²(2, |μ|²/σ²) for Σ = σ² I: an exact reference.
  for (double sigma : {0.01, 0.05, 0.3, 1.0, 3.0}) {
    for (double radius : {0.2, 0.6}) {
      for (double dist : {0.0, 0.1, 0.59, 0.6, 0.61, 1.0, 2.0}) {
        const double lambda = dist * dist / (sigma * sigma);
        const double x = radius * radius / (sigma * sigma);
        double exact = 0.0;
        if (lambda == 0.0) exact = 1.0 - std::exp(-x / 2.0);
        else exact = boost::math::cdf(boost::math::non_central_chi_squared_distribution<double>(2.0, lambda), x);
        const Eigen::Vector2d mean(dist * 0.6, dist * 0.8);
        EXPECT_NEAR(gaussian_disc_probability(mean, sigma * sigma * Eigen::Matrix2d::Identity(), radius), exact, 1e-5)
            << "sigma " << sigma << " radius " << radius << " distance " << dist;
      }
    }
  }
}

TEST(GaussianDisc, SeriesAndQuadratureAgreeWhereTheySwitch) {
  // σ_min = kDiscSeriesSigma·radius switches from the quadrature to the series.
  const double radius = 0.5, s = kDiscSeriesSigma * radius;
  for (double ratio : {1.0, 0.5, 0.1}) {
    for (double d : {0.0, 0.5, 1.5, 3.0}) {
      const auto cov = [&](double f) { return covariance(s * f / ratio, ratio, 0.4); };
      const Eigen::Vector2d mean(d, 0.3 * d);
      EXPECT_NEAR(gaussian_disc_probability(mean, cov(1.0 - 1e-9), radius),
                  gaussian_disc_probability(mean, cov(1.0 + 1e-9), radius), 1e-4)
          << "ratio " << ratio << " distance " << d;
    }
  }
}

TEST(GaussianDisc, SeriesMatchesMonteCarloAtItsLowerLimit) {
  // The series' worst case is at σ_min = kDiscSeriesSigma·R: check it there against
  // the sampling reference too, not only against the quadrature.
  constexpr std::uint32_t kSamples = 1u << 18;
  const double radius = 0.65;
  for (double ratio : {1.0, 0.6, 0.3}) {
    for (double d : {0.0, 0.4, 0.9, 1.8}) {
      const Eigen::Matrix2d cov = covariance(kDiscSeriesSigma * radius * 1.0001 / ratio, ratio, 0.7);
      const Eigen::Vector2d mean(d, -0.5 * d);
      EXPECT_NEAR(gaussian_disc_probability(mean, cov, radius), monte_carlo(mean, cov, radius, kSamples), 1e-3)
          << "ratio " << ratio << " distance " << d;
    }
  }
}

TEST(GaussianDisc, RealTimeRuleMatchesReferenceOverTheNarrowRegime) {
  // The hot path's 6-point rule with a one-exponential CDF against the 10-point
  // reference rule (~1e-10), over the whole quadrature regime σ_min < 1.1 R:
  // σ_min from 0.5 % of R to the switch, anisotropy 1 to 200, every angle,
  // means from the centre to 7σ beyond the rim.
  int cases = 0;
  double worst = 0.0;
  for (double radius : {0.3, 0.65, 1.0}) {
    for (double f_min : {0.005, 0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 0.7, 0.9, 1.0999}) {
      for (double aniso : {1.0, 1.3, 2.0, 4.0, 10.0, 40.0, 200.0}) {
        const double s_min = f_min * radius, s_max = s_min * aniso;
        for (double angle : {0.0, 0.37, 1.1}) {
          for (double dist : {0.0, 0.3, 0.7, 0.95, 1.0, 1.05, 1.3, 2.0}) {
            for (double dir : {0.0, 0.8, 1.9}) {
              const Eigen::Vector2d mean = radius * dist * Eigen::Vector2d(std::cos(dir), std::sin(dir)) +
                                           0.5 * s_max * Eigen::Vector2d(std::cos(dir), std::sin(dir));
              const Eigen::Matrix2d cov = covariance(s_max, 1.0 / aniso, angle);
              const double p = gaussian_disc_probability(mean, cov, radius);
              const double ref = gaussian_disc_probability_reference(mean, cov, radius);
              EXPECT_NEAR(p, ref, 2e-5) << "radius " << radius << " sigma_min " << s_min << " aniso " << aniso
                                        << " angle " << angle << " mean (" << mean.transpose() << ")";
              worst = std::max(worst, std::abs(p - ref));
              ++cases;
            }
          }
        }
      }
    }
  }
  EXPECT_EQ(cases, 3 * 10 * 7 * 3 * 8 * 3);
  std::printf("worst |P_fast - P_reference| over %d cases: %.2e\n", cases, worst);
}

TEST(GaussianDisc, IsotropicTableMatchesReference) {
  // The table's own interpolation error, off its grid in both s and y, from the
  // disc's centre to 8σ beyond the rim: the budget its header states (2.3e-5),
  // before any Gauss–Hermite error.
  const DiscMassTable& table = DiscMassTable::instance();
  const double R = 0.65;
  int cases = 0;
  double worst = 0.0;
  for (double s = 1.0003 * DiscMassTable::kSMin; s < kDiscSeriesSigma; s += 0.0137) {
    const double sigma = s * R;
    for (double t = -std::min(8.0, 1.0 / s); t <= 8.0; t += 0.0131) {
      const double rho = std::max(R + t * sigma, 0.0);
      const double p = table.isotropic(rho, sigma, R);
      const double ref =
          gaussian_disc_probability_reference({rho, 0.0}, sigma * sigma * Eigen::Matrix2d::Identity(), R);
      EXPECT_NEAR(p, ref, 2.3e-5) << "s " << s << " t " << t;
      worst = std::max(worst, std::abs(p - ref));
      ++cases;
    }
  }
  EXPECT_GT(cases, 50000);
  std::printf("worst |P_isotropic - P_reference| over %d cases: %.2e\n", cases, worst);
}

TEST(GaussianDisc, TableMatchesReferenceOverItsRegime) {
  // DiscMassTable over its whole regime: σ_min from kSMin·R to the series'
  // switch, λ_max/λ_min from 1 to 1 + kMaxExcess, every angle, means from the
  // centre to 8σ beyond the rim. Outside it, it must refuse (−1).
  const DiscMassTable& table = DiscMassTable::instance();
  int cases = 0;
  double worst = 0.0;
  for (double radius : {0.3, 0.65, 1.0}) {
    for (double f_min : {1.001 * DiscMassTable::kSMin, 0.06, 0.08, 0.1, 0.17, 0.25, 0.35, 0.5, 0.7, 0.9, 1.0999}) {
      for (double ratio2 : {1.0, 1.1, 1.5, 2.0, 2.5, 3.5, 4.5, 1.0 + 0.999 * DiscMassTable::kMaxExcess}) {
        const double s_min = f_min * radius, s_max = s_min * std::sqrt(ratio2);
        for (double angle : {0.0, 0.37, 1.1}) {
          for (double dist : {0.0, 0.3, 0.7, 0.95, 1.0, 1.05, 1.3, 2.0}) {
            for (double dir : {0.0, 0.8, 1.9}) {
              for (double beyond : {0.0, 0.5, 2.0}) {
                const Eigen::Vector2d u(std::cos(dir), std::sin(dir));
                const Eigen::Vector2d mean = radius * dist * u + beyond * s_max * u;
                const Eigen::Matrix2d cov = covariance(s_max, s_min / s_max, angle);
                const double p = table.probability(mean.x(), mean.y(), cov(0, 0), cov(0, 1), cov(1, 1), radius);
                const double ref = gaussian_disc_probability_reference(mean, cov, radius);
                ASSERT_GE(p, 0.0) << "refused inside its regime: radius " << radius << " sigma_min " << s_min;
                EXPECT_NEAR(p, ref, 1.5e-4) << "radius " << radius << " sigma_min " << s_min << " ratio² " << ratio2
                                          << " angle " << angle << " mean (" << mean.transpose() << ")";
                worst = std::max(worst, std::abs(p - ref));
                ++cases;
              }
            }
          }
        }
      }
    }
  }
  EXPECT_EQ(cases, 3 * 11 * 8 * 3 * 8 * 3 * 3);
  std::printf("worst |P_table - P_reference| over %d cases: %.2e\n", cases, worst);
  // Outside: too narrow, too wide (the series' regime), too anisotropic, degenerate.
  const double R = 0.5;
  const double narrow = 0.5 * DiscMassTable::kSMin * R, wide = 1.2 * R;
  EXPECT_EQ(table.probability(0.3, 0.0, narrow * narrow, 0.0, narrow * narrow, R), -1.0);
  EXPECT_EQ(table.probability(0.3, 0.0, wide * wide, 0.0, wide * wide, R), -1.0);
  EXPECT_EQ(table.probability(0.3, 0.0, 0.01, 0.0, 0.01 * (1.0 + 1.01 * DiscMassTable::kMaxExcess), R), -1.0);
  EXPECT_EQ(table.probability(0.3, 0.0, 0.01, 0.0, 0.0, R), -1.0);
}

TEST(GaussianDisc, GaussHermiteRulesIntegrateTheNormalMomentsExactly) {
  // An n-point rule is exact for polynomials of degree ≤ 2n − 1: E[Z^2k] = (2k − 1)!!.
  const DiscMassTable& table = DiscMassTable::instance();
  for (const int n : DiscMassTable::kRulePoints) {
    const auto* g = table.rule(n);
    ASSERT_NE(g, nullptr) << n;
    ASSERT_EQ(g->half, n / 2);
    double moment = 1.0;  // (2k − 1)!!
    for (int k = 0; 2 * k <= 2 * n - 1; ++k) {
      if (k > 0) moment *= 2 * k - 1;
      double sum = 0.0;
      for (int q = 0; q < g->half; ++q) sum += 2.0 * g->weight[static_cast<std::size_t>(q)] * std::pow(g->node[static_cast<std::size_t>(q)], 2 * k);
      // Relative: z^38 amplifies the nodes' rounding 38-fold.
      EXPECT_NEAR(sum / moment, 1.0, 1e-9) << n << " points, E[Z^" << 2 * k << "]";
    }
    for (int q = 0; q < g->half; ++q) EXPECT_GT(g->node[static_cast<std::size_t>(q)], 0.0);
    // The nodes the table leaves out: the outermost, lighter than kDroppedWeight together.
    ASSERT_GE(g->used, 1);
    ASSERT_LE(g->used, g->half);
    double dropped = 0.0;
    for (int q = g->used; q < g->half; ++q) dropped += g->weight[static_cast<std::size_t>(q)];
    EXPECT_LE(dropped, DiscMassTable::kDroppedWeight) << n;
    EXPECT_GT(g->weight[static_cast<std::size_t>(g->used - 1)], DiscMassTable::kDroppedWeight - dropped) << n;
    if (n <= 10) {
      EXPECT_EQ(g->used, g->half) << n;
    }
  }
  EXPECT_EQ(table.rule(7), nullptr);
  // The 2-point rule is ±1 with weights ½.
  EXPECT_NEAR(table.rule(2)->node[0], 1.0, 1e-15);
  EXPECT_NEAR(table.rule(2)->weight[0], 0.5, 1e-15);
}

TEST(GaussianDisc, EachGaussHermiteOrderHoldsOverTheAnisotropyItIsUsedFor) {
  // points_for picks the smallest rule for the excess λ_max/λ_min − 1; each rule
  // must stay within the table's bound up to its threshold (the 10-point rule's
  // whole regime is TableMatchesReferenceOverItsRegime), and the next smaller
  // rule must not (else the threshold wastes time).
  const DiscMassTable& table = DiscMassTable::instance();
  const auto worst_for = [&](int points, double excess) {
    double worst = 0.0;
    for (double radius : {0.3, 0.65, 1.0}) {
      for (double f_min : {1.001 * DiscMassTable::kSMin, 0.1, 0.25, 0.5, 0.9, 1.0999}) {
        const double s_min = f_min * radius, s_max = s_min * std::sqrt(1.0 + excess);
        for (double angle : {0.0, 0.37, 1.1}) {
          for (double dist : {0.0, 0.7, 0.95, 1.05, 1.3}) {
            for (double dir : {0.0, 0.8, 1.9}) {
              const Eigen::Vector2d u(std::cos(dir), std::sin(dir));
              const Eigen::Vector2d mean = radius * dist * u + 0.5 * s_max * u;
              const Eigen::Matrix2d cov = covariance(s_max, s_min / s_max, angle);
              const double p = table.probability(mean.x(), mean.y(), cov(0, 0), cov(0, 1), cov(1, 1), radius, points);
              worst = std::max(worst, std::abs(p - gaussian_disc_probability_reference(mean, cov, radius)));
            }
          }
        }
      }
    }
    return worst;
  };
  const auto& rules = DiscMassTable::kRulePoints;
  for (std::size_t n = 0; n < DiscMassTable::kPointsBelow.size(); ++n) {
    const int points = rules[n];
    const double limit = DiscMassTable::kPointsBelow[n];
    EXPECT_EQ(DiscMassTable::points_for(limit), points);
    EXPECT_GT(DiscMassTable::points_for(limit * 1.001), points);
    EXPECT_LE(worst_for(points, limit), 1.5e-4) << points << " points at excess " << limit;
    if (n > 0) {
      EXPECT_GT(worst_for(rules[n - 1], limit), 2e-5) << rules[n - 1] << " points would do up to " << limit;
    }
  }
  EXPECT_EQ(DiscMassTable::points_for(DiscMassTable::kMaxExcess), rules.back());
  EXPECT_LE(worst_for(rules.back(), 0.999 * DiscMassTable::kMaxExcess), 1.5e-4);
  EXPECT_GT(worst_for(rules[rules.size() - 2], 0.999 * DiscMassTable::kMaxExcess), 2e-5);
  EXPECT_EQ(DiscMassTable::instance().probability(0.3, 0.0, 0.01, 0.0, 0.02, 0.5, 7), -1.0) << "no 7-point rule";
}

TEST(GaussianDisc, TableMatchesMonteCarlo) {
  constexpr std::uint32_t kSamples = 1u << 18;
  const DiscMassTable& table = DiscMassTable::instance();
  for (double ratio : {1.0, 0.8, 0.6}) {
    for (double d : {0.0, 0.4, 0.65, 0.9}) {
      const Eigen::Matrix2d cov = covariance(0.3, ratio, 0.9);
      const Eigen::Vector2d mean(d, -0.3 * d);
      EXPECT_NEAR(table.probability(mean.x(), mean.y(), cov(0, 0), cov(0, 1), cov(1, 1), 0.65),
                  monte_carlo(mean, cov, 0.65, kSamples), 1e-3)
          << "ratio " << ratio << " distance " << d;
    }
  }
}

TEST(GaussianDisc, ReferenceRuleMatchesMonteCarlo) {
  // The reference the real-time rule is checked against is itself checked.
  constexpr std::uint32_t kSamples = 1u << 18;
  for (double ratio : {1.0, 0.3}) {
    for (double d : {0.0, 0.5, 0.8}) {
      const Eigen::Matrix2d cov = covariance(0.25, ratio, 0.6);
      const Eigen::Vector2d mean(d, 0.2 * d);
      EXPECT_NEAR(gaussian_disc_probability_reference(mean, cov, 0.6), monte_carlo(mean, cov, 0.6, kSamples), 1e-3)
          << "ratio " << ratio << " distance " << d;
    }
  }
}

TEST(GaussianDisc, InvariantUnderRotationAndReflection) {
  const Eigen::Matrix2d cov = covariance(0.25, 0.4, 0.3);
  const Eigen::Vector2d mean(0.4, -0.2);
  const double p = gaussian_disc_probability(mean, cov, 0.5);
  for (double a : {0.5, 1.7, -2.4}) {
    const Eigen::Matrix2d r = Eigen::Rotation2Dd(a).toRotationMatrix();
    EXPECT_NEAR(gaussian_disc_probability(r * mean, r * cov * r.transpose(), 0.5), p, 1e-9);
  }
  EXPECT_NEAR(gaussian_disc_probability(-mean, cov, 0.5), p, 1e-9);
}

TEST(GaussianDisc, FarInsideAndFarOutsideAreExact) {
  const Eigen::Matrix2d cov = 0.01 * Eigen::Matrix2d::Identity();
  EXPECT_EQ(gaussian_disc_probability({5.0, 0.0}, cov, 0.5), 0.0);
  EXPECT_EQ(gaussian_disc_probability({0.0, 0.0}, cov, 5.0), 1.0);
}

TEST(GaussianDisc, PointMassesAndDegenerateAxes) {
  const Eigen::Matrix2d zero = Eigen::Matrix2d::Zero();
  EXPECT_EQ(gaussian_disc_probability({0.2, 0.0}, zero, 0.5), 1.0);
  EXPECT_EQ(gaussian_disc_probability({0.7, 0.0}, zero, 0.5), 0.0);
  // Variance along x only: P = P(|x| < R) at y = 0.
  Eigen::Matrix2d line = Eigen::Matrix2d::Zero();
  line(0, 0) = 0.04;
  const double expected = std::erf(0.5 / (0.2 * std::sqrt(2.0)));
  EXPECT_NEAR(gaussian_disc_probability({0.0, 0.0}, line, 0.5), expected, 1e-9);
  // Mean off the line by more than the radius: the line misses the disc.
  EXPECT_EQ(gaussian_disc_probability({0.0, 0.6}, line, 0.5), 0.0);
}

TEST(GaussianDisc, BadInputNeverGivesNaN) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const Eigen::Matrix2d cov = 0.04 * Eigen::Matrix2d::Identity();
  EXPECT_EQ(gaussian_disc_probability({nan, 0.0}, cov, 0.5), 0.0);
  EXPECT_EQ(gaussian_disc_probability({0.0, 0.0}, cov, 0.0), 0.0);
  EXPECT_EQ(gaussian_disc_probability({0.0, 0.0}, cov, -1.0), 0.0);
  EXPECT_EQ(gaussian_disc_probability({0.0, 0.0}, cov, nan), 0.0);
  Eigen::Matrix2d bad = cov;
  bad(0, 1) = nan;
  EXPECT_EQ(gaussian_disc_probability({0.0, 0.0}, bad, 0.5), 0.0);
  bad = cov;
  bad(0, 0) = inf;
  EXPECT_EQ(gaussian_disc_probability({0.0, 0.0}, bad, 0.5), 0.0);
  // Not positive semi-definite: the negative eigenvalue is clamped to zero.
  Eigen::Matrix2d indefinite;
  indefinite << 0.04, 0.0, 0.0, -0.01;
  const double p = gaussian_disc_probability({0.0, 0.0}, indefinite, 0.5);
  EXPECT_FALSE(std::isnan(p));
  EXPECT_NEAR(p, std::erf(0.5 / (0.2 * std::sqrt(2.0))), 1e-9);
  // A huge covariance: the density is flat over the disc, P ≈ area / (2π σ²).
  const double big = 1e6;
  EXPECT_NEAR(gaussian_disc_probability({0.0, 0.0}, big * Eigen::Matrix2d::Identity(), 0.5), 0.25 / (2.0 * big), 1e-9);
}

}  // namespace
}  // namespace carenav::planning
