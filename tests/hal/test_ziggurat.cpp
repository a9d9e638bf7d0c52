#include "carenav/hal/sim/ziggurat.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace carenav::hal::sim {
namespace {

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

TEST(ZigguratNormal, MomentsAndCdfMatchTheStandardNormal) {
  const ZigguratNormal normal;
  Rng rng(123);
  constexpr int kN = 400000;
  const std::vector<double> edges = {-3.0, -2.0, -1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 3.8};
  std::vector<int> below(edges.size(), 0);
  double sum = 0.0, sum2 = 0.0, sum4 = 0.0;
  for (int i = 0; i < kN; ++i) {
    const double x = normal(rng);
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
    for (std::size_t k = 0; k < edges.size(); ++k) below[k] += x < edges[k] ? 1 : 0;
  }
  EXPECT_NEAR(sum / kN, 0.0, 0.006);
  EXPECT_NEAR(sum2 / kN, 1.0, 0.008);
  EXPECT_NEAR(sum4 / kN, 3.0, 0.06);  // kurtosis: the tail and wedges are right
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const double p = normal_cdf(edges[k]);
    const double tol = 4.0 * std::sqrt(p * (1.0 - p) / kN) + 1e-5;
    EXPECT_NEAR(static_cast<double>(below[k]) / kN, p, tol) << "at " << edges[k];
  }
}

TEST(ZigguratNormal, SameSeedSameSequence) {
  const ZigguratNormal normal;
  Rng a(9), b(9), c(10);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const double x = normal(a);
    EXPECT_EQ(x, normal(b));
    differs = differs || x != normal(c);
  }
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace carenav::hal::sim
