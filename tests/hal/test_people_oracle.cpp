// `oracle` perception: true people with seeded Gaussian noise, a covariance, a range,
// dropout and a fixed capacity.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "carenav/hal/sim/people_oracle.hpp"

namespace carenav::hal::sim {
namespace {

PersonState person(std::uint32_t id, double x, double y, double vx, double vy, bool active = true) {
  PersonState p;
  p.id = id;
  p.p_map = {x, y};
  p.v_map = {vx, vy};
  p.radius = 0.25;
  p.active = active;
  return p;
}

TEST(PeopleOracle, NoiseHasTheConfiguredMeanAndSpreadAndTheCovarianceSaysSo) {
  PeopleOracleConfig c;
  c.sigma_xy = 0.05;
  c.sigma_v = 0.10;
  PeopleOracle oracle(c, 7);
  const std::vector<PersonState> people{person(1, 3.0, 1.0, 0.8, -0.4)};
  PeopleObservation out(4);
  constexpr int kN = 20000;
  double sum[4] = {}, sq[4] = {};
  for (int k = 0; k < kN; ++k) {
    oracle.observe(people, {0.0, 0.0, 0.0}, k * 100 * kNsPerMillisecond, out);
    ASSERT_EQ(out.count, 1u);
    const PersonEstimate& e = out.people[0];
    const double err[4] = {e.p_map.x() - 3.0, e.p_map.y() - 1.0, e.v_map.x() - 0.8, e.v_map.y() + 0.4};
    for (int i = 0; i < 4; ++i) {
      sum[i] += err[i];
      sq[i] += err[i] * err[i];
    }
  }
  const double sigma[4] = {0.05, 0.05, 0.10, 0.10};
  for (int i = 0; i < 4; ++i) {
    const double mean = sum[i] / kN;
    const double sd = std::sqrt(sq[i] / kN - mean * mean);
    EXPECT_NEAR(mean, 0.0, 4.0 * sigma[i] / std::sqrt(double{kN})) << "axis " << i;  // 4 standard errors
    EXPECT_NEAR(sd / sigma[i], 1.0, 0.03) << "axis " << i;
  }
  const PersonEstimate& e = out.people[0];
  EXPECT_EQ(e.id, 1u);
  EXPECT_EQ(e.radius, 0.25);
  EXPECT_DOUBLE_EQ(e.cov(0, 0), 0.05 * 0.05);
  EXPECT_DOUBLE_EQ(e.cov(1, 1), 0.05 * 0.05);
  EXPECT_DOUBLE_EQ(e.cov(2, 2), 0.10 * 0.10);
  EXPECT_DOUBLE_EQ(e.cov(3, 3), 0.10 * 0.10);
  EXPECT_EQ(e.cov(0, 1), 0.0);
  EXPECT_EQ(e.cov(2, 0), 0.0);
  EXPECT_EQ(out.stamp, (kN - 1) * 100 * kNsPerMillisecond);
  EXPECT_EQ(out.seq, static_cast<std::uint64_t>(kN));
}

TEST(PeopleOracle, SameSeedSameObservationsOtherSeedOthers) {
  const std::vector<PersonState> people{person(1, 3.0, 1.0, 0.8, -0.4), person(2, -2.0, 0.5, 0.0, 1.0)};
  auto run = [&](std::uint64_t seed) {
    PeopleOracle oracle(PeopleOracleConfig{}, seed);
    PeopleObservation out(4);
    std::vector<double> xs;
    for (int k = 0; k < 50; ++k) {
      oracle.observe(people, {}, k, out);
      for (const auto& e : out.observed()) xs.push_back(e.p_map.x() + e.v_map.y());
    }
    return xs;
  };
  EXPECT_EQ(run(3), run(3));
  EXPECT_NE(run(3), run(4));
}

TEST(PeopleOracle, OnlyActivePeopleInRangeAndFiniteAreObserved) {
  PeopleOracleConfig c;
  c.range = 5.0;
  c.sigma_xy = 0.0;
  c.sigma_v = 0.0;
  PeopleOracle oracle(c, 1);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<PersonState> people{
      person(1, 12.0, 10.0, 0, 0),         // 4.5 m from the robot at (10, 14)
      person(2, 10.0, 19.5, 0, 0),         // 5.5 m: out of range
      person(3, 11.0, 14.0, 0, 0, false),  // inactive
      person(4, nan, 14.0, 0, 0),          // broken truth: skipped
      person(5, 10.0, 9.0, 0.3, 0.1),      // 5.0 m: on the boundary, in
  };
  PeopleObservation out(8);
  oracle.observe(people, {10.0, 14.0, 1.0}, 5, out);
  ASSERT_EQ(out.count, 2u);
  EXPECT_EQ(out.people[0].id, 1u);
  EXPECT_EQ(out.people[1].id, 5u);
  EXPECT_EQ(out.people[1].p_map, Eigen::Vector2d(10.0, 9.0));  // zero noise: the truth
  EXPECT_EQ(out.people[1].v_map, Eigen::Vector2d(0.3, 0.1));
}

TEST(PeopleOracle, CapacityAndDropoutAreCounted) {
  PeopleOracleConfig c;
  PeopleOracle small(c, 1);
  std::vector<PersonState> people;
  for (std::uint32_t i = 0; i < 6; ++i) people.push_back(person(i + 1, 1.0 * i, 0.0, 0.0, 0.0));
  PeopleObservation out(4);
  small.observe(people, {}, 0, out);
  EXPECT_EQ(out.count, 4u);
  EXPECT_EQ(out.observed().size(), 4u);
  EXPECT_EQ(small.truncated(), 2u);

  c.dropout_probability = 0.3;
  PeopleOracle lossy(c, 1);
  PeopleObservation big(6);
  std::uint64_t seen = 0;
  for (int k = 0; k < 1000; ++k) {
    lossy.observe(people, {}, k, big);
    seen += big.count;
  }
  EXPECT_EQ(seen + lossy.dropped(), 6000u);
  EXPECT_NEAR(static_cast<double>(lossy.dropped()) / 6000.0, 0.3, 0.03);
}

TEST(PeopleOracle, BadConfigNamesTheKeys) {
  PeopleOracleConfig c;
  c.sigma_xy = -1.0;
  c.range = std::numeric_limits<double>::infinity();
  c.dropout_probability = 1.5;
  try {
    PeopleOracle o(c, 1);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("sigma_xy = -1: must be in [0, 10] m"), std::string::npos) << m;
    EXPECT_NE(m.find("range = inf: must be finite and > 0 (m)"), std::string::npos) << m;
    EXPECT_NE(m.find("dropout_probability = 1.5: must be a probability in [0, 1]"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace carenav::hal::sim
