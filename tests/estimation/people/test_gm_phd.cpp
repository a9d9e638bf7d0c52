#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "carenav/estimation/people/gm_phd_filter.hpp"
#include "carenav/estimation/people/hungarian.hpp"
#include "carenav/estimation/people/nn_kalman_tracker.hpp"

namespace carenav::estimation::people {
namespace {

constexpr double kDt = 1.0 / 15.0;

Measurement meas(const Eigen::Vector2d& z, double sigma = 0.08) {
  return {z, Eigen::Matrix2d::Identity() * sigma * sigma};
}

const PersonTrack* find_near(std::span<const PersonTrack> tracks, const Eigen::Vector2d& p, double tol) {
  const PersonTrack* best = nullptr;
  double bd = tol;
  for (const auto& t : tracks) {
    const double d = (t.p - p).norm();
    if (d < bd) { bd = d; best = &t; }
  }
  return best;
}

struct Walker {
  Eigen::Vector2d p0, v;
  Eigen::Vector2d at(double t) const { return p0 + v * t; }
};

// Runs the filter on people measured every step (with noise and clutter) and legs for births.
struct Sim {
  GmPhdFilter f;
  std::mt19937 rng{42};
  explicit Sim(const PhdConfig& c = {}) : f(c) {}
  std::span<const PersonTrack> step(const std::vector<Eigen::Vector2d>& truth, int clutter = 0, double p_miss = 0.0) {
    std::normal_distribution<double> n(0.0, 0.05);
    std::uniform_real_distribution<double> u(-10.0, 10.0), coin(0.0, 1.0);
    std::vector<Measurement> z;
    for (const auto& p : truth) {
      if (coin(rng) < p_miss) continue;
      z.push_back(meas(p + Eigen::Vector2d(n(rng), n(rng))));
    }
    for (int k = 0; k < clutter; ++k) z.push_back(meas({u(rng), u(rng)}));
    f.predict(kDt);
    f.update(z, z);
    return f.extract();
  }
};

TEST(GmPhd, BirthConfirmationTrackingAndDeath) {
  Sim sim;
  const Walker w{{0.0, 0.0}, {1.2, 0.3}};
  std::span<const PersonTrack> tr = sim.step({w.at(0)});
  EXPECT_EQ(tr.size(), 0u);  // a newborn needs the next scan to be confirmed
  tr = sim.step({w.at(kDt)});
  ASSERT_EQ(tr.size(), 1u);
  const std::uint32_t label = tr[0].label;
  for (int k = 2; k < 60; ++k) {
    tr = sim.step({w.at(k * kDt)});
    ASSERT_EQ(tr.size(), 1u) << k;
    EXPECT_EQ(tr[0].label, label);
  }
  EXPECT_LT((tr[0].p - w.at(59 * kDt)).norm(), 0.1);
  EXPECT_LT((tr[0].v - w.v).norm(), 0.3);
  EXPECT_GT(tr[0].weight, 0.9);
  // The person leaves: the track dies within a few scans.
  int k = 0;
  for (; k < 30 && !sim.step({}).empty(); ++k) {}
  EXPECT_LT(k, 10);
  for (int j = 0; j < 10; ++j) sim.step({});
  EXPECT_NEAR(sim.f.stats().total_weight, 0.0, 0.05);
}

// velocity_decay_time: an unsupported component slows down as exp(-t/τ) (and
// its velocity covariance with it); without it, it keeps its velocity.
TEST(GmPhd, UnsupportedComponentsVelocityDecays) {
  double pvv_no_decay = 0.0;
  for (const double tau : {0.0, 0.5}) {
    PhdConfig c;
    c.velocity_decay_time = tau;
    c.p_survival = 1.0;
    c.p_detect = 0.0;  // unseen (occluded): the missed copy keeps the whole weight
    GmPhdFilter f(c);
    Vector4 m;
    m << 0.0, 0.0, 1.0, 0.0;
    ASSERT_TRUE(f.add_component(1.0, m, Matrix4::Identity() * 0.01));
    for (int k = 0; k < 15; ++k) {
      f.predict(kDt);
      f.update({}, {});
    }
    ASSERT_EQ(f.components().size(), 1u);
    const auto& q = f.components()[0];
    const double expected = tau > 0.0 ? std::exp(-15 * kDt / tau) : 1.0;
    EXPECT_NEAR(q.m(2), expected, 1e-9) << tau;
    if (tau > 0.0) {
      EXPECT_LT(q.m.x(), 0.5);  // decayed while moving: less than 15 * kDt * 1 m/s = 1 m
      EXPECT_LT(q.P(2, 2), 0.5 * pvv_no_decay);
    } else {
      EXPECT_NEAR(q.m.x(), 1.0, 1e-9);
      pvv_no_decay = q.P(2, 2);
    }
  }
  PhdConfig bad;
  bad.velocity_decay_time = -1.0;
  EXPECT_THROW(GmPhdFilter{bad}, ConfigError);
}

// Per-candidate birth weights: weaker evidence, a lighter newborn.
TEST(GmPhd, BirthWeightsPerCandidate) {
  GmPhdFilter f({});
  const std::vector<Measurement> b = {meas({0.0, 0.0}), meas({3.0, 0.0})};
  const std::vector<double> w = {0.02, 0.3};
  f.predict(kDt);
  f.update({}, b, {}, w);
  ASSERT_EQ(f.components().size(), 2u);
  for (const auto& c : f.components()) EXPECT_NEAR(c.w, c.m.x() < 1.0 ? 0.02 : 0.3, 1e-12);
  GmPhdFilter g({});
  g.update({}, b);  // no weights: birth_weight
  for (const auto& c : g.components()) EXPECT_NEAR(c.w, PhdConfig{}.birth_weight, 1e-12);
}

// A measurement's clutter_scale is κ(z)/κ: where clutter is unlikely the same
// evidence weighs more. Unusable scales fall back to 1.
TEST(GmPhd, ClutterScalePerMeasurement) {
  auto updated_weight = [](double scale) {
    PhdConfig c;
    c.clutter_intensity = 1.0;
    GmPhdFilter f(c);
    f.update({}, std::vector<Measurement>{meas({1.0, 0.0})}, {}, std::vector<double>{0.3});
    f.predict(kDt);
    Measurement z = meas({1.02, 0.0});
    z.clutter_scale = scale;
    f.update(std::vector<Measurement>{z}, {});
    double w = 0.0;
    for (const auto& comp : f.components()) w += comp.w;
    return w;
  };
  const double w1 = updated_weight(1.0), w01 = updated_weight(0.1), w001 = updated_weight(0.01);
  EXPECT_GT(w01, w1 + 0.1);
  EXPECT_GT(w001, w01);
  EXPECT_LT(w001, 1.0 + 0.3 * (1.0 - PhdConfig{}.p_detect) + 1e-9);  // one detected copy <= 1, plus the missed
  for (const double bad : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity()})
    EXPECT_DOUBLE_EQ(updated_weight(bad), w1) << bad;
}

TEST(GmPhd, TwoPeopleCrossingKeepTheirLabels) {
  Sim sim;
  // Paths cross at (5, 0) at right angles, 0.4 s apart.
  const Walker a{{0.0, 0.0}, {1.0, 0.0}};
  const Walker b{{5.0, -5.4}, {0.0, 1.0}};
  std::uint32_t la = 0, lb = 0;
  for (int k = 0; k < 150; ++k) {
    const double t = k * kDt;
    const auto tr = sim.step({a.at(t), b.at(t)}, 2);
    if (k == 10) {
      ASSERT_EQ(tr.size(), 2u);
      la = find_near(tr, a.at(t), 0.3)->label;
      lb = find_near(tr, b.at(t), 0.3)->label;
      ASSERT_NE(la, lb);
    }
    if (k > 10) {
      const PersonTrack* ta = find_near(tr, a.at(t), 0.4);
      const PersonTrack* tb = find_near(tr, b.at(t), 0.4);
      ASSERT_NE(ta, nullptr) << "step " << k;
      ASSERT_NE(tb, nullptr) << "step " << k;
      EXPECT_EQ(ta->label, la) << "step " << k;
      EXPECT_EQ(tb->label, lb) << "step " << k;
    }
  }
}

TEST(GmPhdFilter, CardinalityWithMissesAndClutter) {
  Sim sim;
  std::vector<Walker> w;
  for (int i = 0; i < 6; ++i) w.push_back({{1.5 * i - 4.0, 2.0 * (i % 3) - 2.0}, {0.5 * std::cos(i), 0.5 * std::sin(i)}});
  double sum_card = 0.0, sum_tracks = 0.0;
  int n = 0;
  for (int k = 0; k < 200; ++k) {
    std::vector<Eigen::Vector2d> truth;
    for (const auto& x : w) truth.push_back(x.at(k * kDt));
    const auto tr = sim.step(truth, 3, 0.1);
    if (k >= 50) {
      sum_card += sim.f.stats().total_weight;
      sum_tracks += static_cast<double>(tr.size());
      ++n;
    }
  }
  EXPECT_NEAR(sum_card / n, 6.0, 0.8);
  EXPECT_NEAR(sum_tracks / n, 6.0, 0.5);
}

TEST(GmPhdFilter, NonPdCovarianceIsRepairedAndNanRefused) {
  GmPhdFilter f({});
  Matrix4 bad = Matrix4::Identity();
  bad(0, 0) = -1.0;  // not PD
  bad(1, 2) = 5.0;   // not symmetric
  EXPECT_TRUE(f.add_component(0.8, Vector4(1.0, 1.0, 0.0, 0.0), bad, 7));
  EXPECT_EQ(f.stats().covariance_repairs, 1u);
  const Matrix4 P = f.components()[0].P;
  EXPECT_TRUE(P.isApprox(P.transpose()));
  EXPECT_EQ(Eigen::LLT<Matrix4>(P).info(), Eigen::Success);
  Matrix4 nanP = Matrix4::Identity();
  nanP(2, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(f.add_component(0.8, Vector4(3.0, 1.0, 0.0, 0.0), nanP));
  EXPECT_EQ(f.stats().covariance_repairs, 2u);
  EXPECT_TRUE(f.components()[1].P.allFinite());
  EXPECT_FALSE(f.add_component(std::numeric_limits<double>::quiet_NaN(), Vector4::Zero(), Matrix4::Identity()));
  EXPECT_FALSE(f.add_component(0.5, Vector4::Constant(std::numeric_limits<double>::infinity()), Matrix4::Identity()));
  EXPECT_EQ(f.stats().non_finite_dropped, 2u);
  // NaN measurements are ignored; the filter keeps running finite.
  const std::vector<Measurement> z{meas({1.0, 1.0}), meas({std::numeric_limits<double>::quiet_NaN(), 0.0})};
  for (int k = 0; k < 10; ++k) {
    f.predict(kDt);
    f.update(z, z);
    for (const auto& t : f.extract()) {
      EXPECT_TRUE(t.p.allFinite());
      EXPECT_TRUE(t.cov.allFinite());
    }
  }
  ASSERT_FALSE(f.tracks().empty());
  EXPECT_EQ(f.tracks()[0].label, 7u);
}

TEST(GmPhdFilter, MorePeopleThanTheCapDegradesAndSaysSo) {
  PhdConfig c;
  c.max_components = 8;
  Sim sim(c);
  std::vector<Eigen::Vector2d> truth;
  for (int i = 0; i < 20; ++i) truth.push_back({1.0 * i, 0.0});
  std::span<const PersonTrack> tr;
  for (int k = 0; k < 20; ++k) tr = sim.step(truth);
  EXPECT_TRUE(sim.f.stats().cap_active);
  EXPECT_GT(sim.f.stats().capped, 0u);
  EXPECT_LE(sim.f.components().size(), 8u);
  EXPECT_GE(tr.size(), 6u);  // the heaviest survive and are still tracked
  EXPECT_LE(tr.size(), 8u);
}

TEST(GmPhdFilter, ConfigValidation) {
  PhdConfig c;
  Validator ok;
  c.validate(ok);
  EXPECT_TRUE(ok.ok());
  c.p_detect = 1.5;
  c.max_components = 0;
  c.prune_threshold = 0.5;  // above birth_weight
  Validator bad;
  c.validate(bad);
  EXPECT_EQ(bad.issues().size(), 3u);
  EXPECT_THROW(GmPhdFilter{c}, ConfigError);
}

// --- Standing mode (jump-Markov, stop_rate > 0) ----------------------------

PhdConfig standing_config() {
  PhdConfig c;
  c.stop_rate = 0.2;
  c.start_rate = 0.5;
  return c;
}

double velocity_sigma(const PersonTrack& t) {
  return std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(t.cov.bottomRightCorner<2, 2>()).eigenvalues().maxCoeff());
}

// One prediction gives each component a copy in the other mode, with the
// switching probability over dt; the standing copy's velocity decays.
TEST(GmPhdStanding, PredictionSplitsEveryComponentIntoBothModes) {
  const PhdConfig c = standing_config();
  GmPhdFilter f(c);
  Vector4 m;
  m << 1.0, 2.0, 0.8, 0.0;
  ASSERT_TRUE(f.add_component(0.9, m, Matrix4::Identity() * 0.01, 3));
  f.predict(0.1);
  ASSERT_EQ(f.components().size(), 2u);
  const PhdComponent& walk = f.components()[0];
  const PhdComponent& stand = f.components()[1];
  const double p_stop = 1.0 - std::exp(-0.2 * 0.1);
  EXPECT_EQ(walk.mode, 0u);
  EXPECT_EQ(stand.mode, 1u);
  EXPECT_EQ(stand.label, 3u);
  EXPECT_NEAR(walk.w, 0.9 * c.p_survival * (1.0 - p_stop), 1e-12);
  EXPECT_NEAR(stand.w, 0.9 * c.p_survival * p_stop, 1e-12);
  EXPECT_NEAR(walk.m.x(), 1.08, 1e-12);
  const double a = std::exp(-0.1 / c.standing_decay_time);
  EXPECT_NEAR(stand.m(2), 0.8 * a, 1e-12);
  EXPECT_NEAR(stand.m.x(), 1.0 + 0.8 * c.standing_decay_time * (1.0 - a), 1e-12);
  EXPECT_LT(stand.P(2, 2), walk.P(2, 2));
  // Without the standing mode nothing splits.
  GmPhdFilter one({});
  ASSERT_TRUE(one.add_component(0.9, m, Matrix4::Identity() * 0.01));
  one.predict(0.1);
  EXPECT_EQ(one.components().size(), 1u);
  EXPECT_EQ(GmPhdFilter::predicted_capacity(c), 2u * static_cast<std::size_t>(c.max_components));
}

// Two predictions without an update between: the second finds the storage full
// of both modes' copies and only moves them (no overflow, no third copy).
TEST(GmPhdStanding, ASecondPredictionWithoutAnUpdateOnlyMoves) {
  PhdConfig c = standing_config();
  c.max_components = 2;
  GmPhdFilter f(c);
  Vector4 m;
  m << 0.0, 0.0, 1.0, 0.0;
  ASSERT_TRUE(f.add_component(0.9, m, Matrix4::Identity() * 0.01));
  ASSERT_TRUE(f.add_component(0.8, m + Vector4(3.0, 0.0, 0.0, 0.0), Matrix4::Identity() * 0.01));
  f.predict(0.1);
  ASSERT_EQ(f.components().size(), 4u);
  const double w0 = f.components()[0].w;
  f.predict(0.1);
  ASSERT_EQ(f.components().size(), 4u);
  EXPECT_NEAR(f.components()[0].w, w0 * c.p_survival, 1e-12);
  EXPECT_NEAR(f.components()[0].m.x(), 0.2, 1e-12);  // walking at 1 m/s for 0.2 s
  f.update({}, {});
  EXPECT_LE(f.components().size(), 2u);
}

// The reason for the mode: a person standing still gets a velocity uncertainty
// a fraction of the walking-only filter's, and the track says it is standing.
TEST(GmPhdStanding, AStandingPersonsVelocityIsCertain) {
  const Eigen::Vector2d at(2.0, 1.0);
  double sigma_walking_only = 0.0;
  for (const bool standing : {false, true}) {
    Sim sim(standing ? standing_config() : PhdConfig{});
    std::span<const PersonTrack> tr;
    for (int k = 0; k < 90; ++k) tr = sim.step({at});
    ASSERT_EQ(tr.size(), 1u) << standing;
    const double sigma = velocity_sigma(tr[0]);
    EXPECT_LT((tr[0].p - at).norm(), 0.1) << standing;
    if (!standing) {
      sigma_walking_only = sigma;
      EXPECT_EQ(tr[0].p_standing, 0.0);
      EXPECT_GT(sigma, 0.2);
    } else {
      EXPECT_GT(tr[0].p_standing, 0.8);
      EXPECT_LT(sigma, 0.5 * sigma_walking_only);
      EXPECT_LT(tr[0].v.norm(), 0.1);  // the walking-only filter's is noise of about 0.25 m/s here
    }
  }
}

// A walking person stays walking: the velocity is as good as the walking-only
// filter's and the standing share stays small.
TEST(GmPhdStanding, AWalkingPersonStaysWalking) {
  const Walker w{{0.0, 0.0}, {1.2, 0.3}};
  Sim sim(standing_config());
  std::span<const PersonTrack> tr;
  for (int k = 0; k < 60; ++k) tr = sim.step({w.at(k * kDt)});
  ASSERT_EQ(tr.size(), 1u);
  EXPECT_LT((tr[0].p - w.at(59 * kDt)).norm(), 0.1);
  EXPECT_LT((tr[0].v - w.v).norm(), 0.3);
  EXPECT_LT(tr[0].p_standing, 0.1);
}

// Standing, then setting off: the same track follows, and within a second it
// is walking again at the person's velocity.
TEST(GmPhdStanding, APersonSettingOffIsFollowed) {
  Sim sim(standing_config());
  const Eigen::Vector2d p0(1.0, -1.0), v(1.0, 0.0);
  std::span<const PersonTrack> tr;
  for (int k = 0; k < 60; ++k) tr = sim.step({p0});
  ASSERT_EQ(tr.size(), 1u);
  const std::uint32_t label = tr[0].label;
  EXPECT_GT(tr[0].p_standing, 0.8);
  for (int k = 1; k <= 30; ++k) {
    const Eigen::Vector2d p = p0 + v * (k * kDt);
    tr = sim.step({p});
    ASSERT_EQ(tr.size(), 1u) << k;
    EXPECT_EQ(tr[0].label, label) << k;
    EXPECT_LT((tr[0].p - p).norm(), 0.3) << k;
    if (k >= 15) {
      EXPECT_LT(tr[0].p_standing, 0.5) << k;
      EXPECT_LT((tr[0].v - v).norm(), 0.4) << k;
    }
  }
}

// The cap holds over both modes, and the copies do not overflow the storage.
TEST(GmPhdStanding, CapCountsBothModes) {
  PhdConfig c = standing_config();
  c.max_components = 8;
  Sim sim(c);
  std::vector<Eigen::Vector2d> truth;
  for (int i = 0; i < 20; ++i) truth.push_back({1.0 * i, 0.0});
  for (int k = 0; k < 20; ++k) {
    sim.step(truth);
    EXPECT_LE(sim.f.components().size(), 8u);
  }
  EXPECT_TRUE(sim.f.stats().cap_active);
  sim.f.predict(kDt);
  EXPECT_LE(sim.f.components().size(), 16u);
  EXPECT_FALSE(sim.f.extract().empty());
}

TEST(GmPhdStanding, ConfigValidationNamesTheKey) {
  auto issues = [](const PhdConfig& c) {
    Validator v;
    c.validate(v);
    return v.issues();
  };
  PhdConfig c;
  c.start_rate = 0.0;  // unused without the standing mode
  EXPECT_TRUE(issues(c).empty());
  c.stop_rate = -0.1;
  ASSERT_EQ(issues(c).size(), 1u);
  EXPECT_EQ(issues(c)[0].key, "stop_rate");
  c.stop_rate = 0.2;
  c.standing_decay_time = 0.0;
  const auto two = issues(c);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].key, "start_rate");
  EXPECT_EQ(two[0].rule, "must be > 0 with the standing mode (stop_rate > 0)");
  EXPECT_EQ(two[1].key, "standing_decay_time");
  c.start_rate = 0.5;
  c.standing_decay_time = 0.3;
  c.standing_process_noise = std::numeric_limits<double>::quiet_NaN();
  ASSERT_EQ(issues(c).size(), 1u);
  EXPECT_EQ(issues(c)[0].key, "standing_process_noise");
  EXPECT_THROW(GmPhdFilter{c}, ConfigError);
}

// --- Hungarian --------------------------------------------------------------

double brute_force(const std::vector<double>& c, std::size_t rows, std::size_t cols) {
  // Minimum over all injective maps of the smaller side into the larger.
  const std::size_t n = std::min(rows, cols), m = std::max(rows, cols);
  auto at = [&](std::size_t i, std::size_t j) { return rows <= cols ? c[i * cols + j] : c[j * cols + i]; };
  std::vector<std::size_t> perm(m);
  for (std::size_t i = 0; i < m; ++i) perm[i] = i;
  double best = std::numeric_limits<double>::infinity();
  do {
    double s = 0.0;
    for (std::size_t i = 0; i < n; ++i) s += at(i, perm[i]);
    best = std::min(best, s);
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

TEST(Hungarian, MatchesBruteForceOnRandomMatrices) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  std::uniform_int_distribution<int> coarse(0, 3);  // ties
  HungarianSolver solver(7, 7);
  for (int trial = 0; trial < 400; ++trial) {
    const auto rows = static_cast<std::size_t>(1 + trial % 7);
    const auto cols = static_cast<std::size_t>(1 + (trial / 7) % 7);
    std::vector<double> c(rows * cols);
    for (auto& x : c) x = trial % 2 ? u(rng) : coarse(rng);
    std::vector<int> a(rows);
    const double got = solver.solve(c, rows, cols, a);
    const double want = brute_force(c, rows, cols);
    ASSERT_NEAR(got, want, 1e-9) << rows << "x" << cols << " trial " << trial;
    // The assignment is consistent with the cost and injective.
    double s = 0.0;
    std::vector<int> seen(cols, 0);
    std::size_t assigned = 0;
    for (std::size_t r = 0; r < rows; ++r) {
      if (a[r] < 0) continue;
      ++assigned;
      s += c[r * cols + static_cast<std::size_t>(a[r])];
      ASSERT_EQ(seen[static_cast<std::size_t>(a[r])]++, 0);
    }
    EXPECT_EQ(assigned, std::min(rows, cols));
    EXPECT_NEAR(s, got, 1e-9);
  }
}

TEST(Hungarian, RejectsOversizeAndNonFinite) {
  HungarianSolver solver(2, 2);
  std::vector<int> a(3, 5);
  EXPECT_TRUE(std::isnan(solver.solve(std::vector<double>(9, 1.0), 3, 3, a)));
  std::vector<double> c{1.0, std::numeric_limits<double>::quiet_NaN(), 2.0, 3.0};
  EXPECT_TRUE(std::isnan(solver.solve(c, 2, 2, a)));
  EXPECT_EQ(a[0], -1);
  EXPECT_EQ(solver.solve({}, 0, 2, a), 0.0);
}

// --- nearest-neighbour Kalman baseline ---------------------------------------

TEST(NnKalman, ConfirmsTracksAndKeepsLabels) {
  NnKalmanTracker nn({});
  const Walker a{{0.0, 0.0}, {1.0, 0.0}}, b{{0.0, 3.0}, {1.0, -0.2}};
  std::uint32_t la = 0, lb = 0;
  for (int k = 0; k < 60; ++k) {
    const double t = k * kDt;
    const std::vector<Measurement> z{meas(a.at(t)), meas(b.at(t))};
    const auto tr = nn.step(kDt, z);
    if (k < 2) {
      EXPECT_TRUE(tr.empty());
      continue;
    }
    ASSERT_EQ(tr.size(), 2u) << k;
    if (k == 2) {
      la = find_near(tr, a.at(t), 0.2)->label;
      lb = find_near(tr, b.at(t), 0.2)->label;
    }
    EXPECT_EQ(find_near(tr, a.at(t), 0.2)->label, la);
    EXPECT_EQ(find_near(tr, b.at(t), 0.2)->label, lb);
  }
  for (int k = 0; k < 7; ++k) nn.step(kDt, {});
  EXPECT_TRUE(nn.tracks().empty());
  EXPECT_EQ(nn.stats().deleted, 2u);
}

}  // namespace
}  // namespace carenav::estimation::people
