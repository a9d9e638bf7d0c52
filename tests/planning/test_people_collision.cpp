// Collision probability of trajectories with predicted people (DESIGN §4.3–4.4).
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "carenav/planning/collision/gaussian_disc.hpp"
#include "carenav/planning/collision/people_collision.hpp"
#include "past_velocity.hpp"

namespace carenav::planning {
namespace {

constexpr int kSteps = 30;
constexpr double kDt = 0.1;

/// Three straight-ish commands from the origin facing +x: ahead, left turn, right turn.
TrajectoryBatch three_commands(double v = 0.8) {
  TrajectoryBatch b(3, kSteps, kDt);
  const Pose2 start{0.0, 0.0, 0.0};
  b.set_arc(0, start, v, 0.0);
  b.set_arc(1, start, v, 1.0);
  b.set_arc(2, start, v, -1.0);
  return b;
}

PersonEstimate person(double x, double y, double vx, double vy, double sigma = 0.05) {
  PersonEstimate p;
  p.id = 1;
  p.p_map = {x, y};
  p.v_map = {vx, vy};
  p.cov = Eigen::Matrix4d::Identity() * sigma * sigma;
  p.radius = 0.25;
  return p;
}

struct Result {
  std::vector<double> step, beyond;
  double trajectory(int i) const {
    double survive = 1.0;
    for (int k = 0; k < kSteps; ++k) survive *= 1.0 - step[static_cast<std::size_t>(i * kSteps + k)];
    return 1.0 - survive;
  }
};

Result run(PeopleCollisionModel& m, const TrajectoryBatch& b, const std::vector<PersonEstimate>& people,
           bool unexplored = false, PoseCovariance P0 = PoseCovariance::Identity() * 1e-4) {
  m.predict(people, 0.0);
  Result r;
  r.step.assign(static_cast<std::size_t>(b.count * b.steps), -1.0);
  r.beyond.assign(static_cast<std::size_t>(b.count), -1.0);
  m.evaluate(b, {0.0, 0.0, 0.0}, P0, 0.3, unexplored, r.step, r.beyond);
  return r;
}

TEST(PeopleCollision, HeadOnPersonMakesTheStraightTrajectoryTheRiskiest) {
  PeopleCollisionModel m(PeopleCollisionConfig{}, kSteps, kDt, 8);
  const auto b = three_commands();
  const Result r = run(m, b, {person(3.0, 0.0, -1.0, 0.0)});
  EXPECT_GT(r.trajectory(0), 0.9);
  EXPECT_LT(r.trajectory(1), r.trajectory(0));
  EXPECT_LT(r.trajectory(2), r.trajectory(0));
  // Symmetric set-up: turning left and right are equally risky.
  EXPECT_NEAR(r.trajectory(1), r.trajectory(2), 1e-9);
  for (double p : r.step) {
    EXPECT_GE(p, 0.0);
    EXPECT_LE(p, 1.0);
  }
}

TEST(PeopleCollision, OnlyTheMaskedTrajectoriesAreEvaluatedAndTheyGetTheSameValues) {
  // The critic passes the trajectories still valid; the others must cost nothing
  // (0) and the rest must not change, whatever the chunking.
  PeopleCollisionModel full(PeopleCollisionConfig{}, kSteps, kDt, 8);
  PeopleCollisionModel masked(PeopleCollisionConfig{}, kSteps, kDt, 8, 2);  // chunks of 2
  const auto b = three_commands();
  const std::vector<PersonEstimate> people{person(3.0, 0.0, -1.0, 0.0), person(1.5, 1.0, 0.0, -0.5)};
  const Result all = run(full, b, people, true);
  masked.predict(people, 0.0);
  Result some;
  some.step.assign(static_cast<std::size_t>(b.count * b.steps), -1.0);
  some.beyond.assign(static_cast<std::size_t>(b.count), -1.0);
  const std::vector<std::uint8_t> only{1, 0, 1};
  masked.evaluate(b, {0.0, 0.0, 0.0}, PoseCovariance::Identity() * 1e-4, 0.3, true, some.step, some.beyond, only);
  for (int i = 0; i < b.count; ++i) {
    for (int k = 0; k < kSteps; ++k) {
      const auto a = static_cast<std::size_t>(i * kSteps + k);
      EXPECT_EQ(some.step[a], only[static_cast<std::size_t>(i)] ? all.step[a] : 0.0) << "trajectory " << i << " step " << k;
    }
    EXPECT_EQ(some.beyond[static_cast<std::size_t>(i)], only[static_cast<std::size_t>(i)] ? all.beyond[static_cast<std::size_t>(i)] : 0.0);
  }
  EXPECT_GT(all.trajectory(0), 0.5);  // the comparison is not between zeros
}

TEST(PeopleCollision, CutTrajectoriesAreLowerBoundsAndResumeToTheFullValues) {
  // The critic's early exit: past the bound a trajectory stops (its values a lower
  // bound, its risk still past the bound); evaluated again (`redo`) it gets the
  // full evaluation's values exactly. A batch larger than the model was sized for
  // (chunks of 2 here) cannot record cuts: it is evaluated in full.
  const auto b = three_commands();
  const std::vector<PersonEstimate> people{person(3.0, 0.0, -1.0, 0.0), person(1.5, 1.0, 0.0, -0.5)};
  const PoseCovariance P0 = PoseCovariance::Identity() * 1e-4;
  for (const int chunk : {8, 2}) {
    for (const bool step_policy : {true, false}) {
      PeopleCollisionModel full(PeopleCollisionConfig{}, kSteps, kDt, 8, chunk);
      PeopleCollisionModel m(PeopleCollisionConfig{}, kSteps, kDt, 8, chunk);
      const Result all = run(full, b, people, true);
      m.predict(people, 0.0);
      Result r;
      r.step.assign(static_cast<std::size_t>(b.count * b.steps), -1.0);
      r.beyond.assign(static_cast<std::size_t>(b.count), -1.0);
      const RiskCutoff cutoff{0.3, step_policy, 0.9, {}};
      m.evaluate(b, {0.0, 0.0, 0.0}, P0, 0.3, true, r.step, r.beyond, {}, cutoff);
      const auto risk = [&](const Result& x, int i) {
        double sum = 0.0, w = 1.0;
        for (int k = 0; k < kSteps; ++k, w *= 0.9) sum += w * x.step[static_cast<std::size_t>(i * kSteps + k)];
        return step_policy ? sum : x.trajectory(i);
      };
      std::vector<std::uint8_t> redo(3, 0);
      for (int i = 0; i < b.count; ++i) {
        const auto ui = static_cast<std::size_t>(i);
        if (!m.was_cut(i)) {
          for (std::size_t k = 0; k < kSteps; ++k) EXPECT_EQ(r.step[ui * kSteps + k], all.step[ui * kSteps + k]);
          EXPECT_EQ(r.beyond[ui], all.beyond[ui]);
          continue;
        }
        redo[ui] = 1;
        EXPECT_GT(risk(r, i), 0.3) << "chunk " << chunk << " trajectory " << i;
        EXPECT_LE(risk(r, i), risk(all, i));
        EXPECT_EQ(r.beyond[ui], 0.0);
      }
      if (chunk == 2) {
        EXPECT_EQ(m.last_cut(), 0);
        continue;
      }
      ASSERT_GE(m.last_cut(), 1) << "the head-on trajectory must be cut";
      EXPECT_TRUE(m.was_cut(0));
      // Resumed from the cuts; and, after a new prediction has invalidated the
      // chunk's arrays, restarted from step 0: the same values either way.
      for (const bool repredict : {false, true}) {
        if (repredict) {
          m.predict(people, 0.0);
          m.evaluate(b, {0.0, 0.0, 0.0}, P0, 0.3, true, r.step, r.beyond, {}, cutoff);
          ASSERT_TRUE(m.was_cut(0));
          m.predict(people, 0.0);
        }
        m.evaluate(b, {0.0, 0.0, 0.0}, P0, 0.3, true, r.step, r.beyond, {}, RiskCutoff{}, redo);
        for (std::size_t a = 0; a < r.step.size(); ++a) {
          EXPECT_EQ(r.step[a], all.step[a]) << "chunk " << chunk << " repredict " << repredict << " " << a;
        }
        for (std::size_t i = 0; i < r.beyond.size(); ++i) EXPECT_EQ(r.beyond[i], all.beyond[i]) << "chunk " << chunk;
        EXPECT_FALSE(m.was_cut(0));
      }
    }
  }
}

TEST(PeopleCollision, OwnBoundsPerTrajectoryAndProbes) {
  // RiskCutoff::each, the critic's score bound: a trajectory whose own bound is
  // below 0 is not evaluated (0 everywhere, cut); one with a low bound stops past
  // it; one without is exact; resumed, all get the full values. A probe (`redo`
  // right after predict()) evaluates just its trajectories, with the full values.
  const auto b = three_commands();
  const std::vector<PersonEstimate> people{person(3.0, 0.0, -1.0, 0.0), person(1.5, 1.0, 0.0, -0.5)};
  const PoseCovariance P0 = PoseCovariance::Identity() * 1e-4;
  PeopleCollisionModel full(PeopleCollisionConfig{}, kSteps, kDt, 8);
  const Result all = run(full, b, people, true);
  const auto sum = [&](const Result& x, int i) {
    double r = 0.0;
    for (int k = 0; k < kSteps; ++k) r += x.step[static_cast<std::size_t>(i * kSteps + k)];
    return r;
  };
  ASSERT_GT(sum(all, 1), 0.02) << "trajectory 1 must be able to pass its bound";
  PeopleCollisionModel m(PeopleCollisionConfig{}, kSteps, kDt, 8);
  Result r;
  r.step.assign(static_cast<std::size_t>(b.count * b.steps), -1.0);
  r.beyond.assign(static_cast<std::size_t>(b.count), -1.0);
  const std::vector<double> each{-1.0, 0.01, std::numeric_limits<double>::infinity()};
  const RiskCutoff cutoff{std::numeric_limits<double>::infinity(), true, 1.0, each};
  m.predict(people, 0.0);
  m.evaluate(b, {0.0, 0.0, 0.0}, P0, 0.3, true, r.step, r.beyond, {}, cutoff);
  EXPECT_TRUE(m.was_cut(0));
  EXPECT_EQ(sum(r, 0), 0.0);
  EXPECT_EQ(r.beyond[0], 0.0);
  EXPECT_TRUE(m.was_cut(1));
  EXPECT_GT(sum(r, 1), 0.01);
  EXPECT_LE(sum(r, 1), sum(all, 1));
  EXPECT_FALSE(m.was_cut(2));
  for (std::size_t k = 0; k < kSteps; ++k) EXPECT_EQ(r.step[2 * kSteps + k], all.step[2 * kSteps + k]);
  EXPECT_EQ(r.beyond[2], all.beyond[2]);
  const std::vector<std::uint8_t> redo{1, 1, 0};
  m.evaluate(b, {0.0, 0.0, 0.0}, P0, 0.3, true, r.step, r.beyond, {}, RiskCutoff{}, redo);
  for (std::size_t a = 0; a < r.step.size(); ++a) EXPECT_EQ(r.step[a], all.step[a]) << a;
  for (std::size_t i = 0; i < r.beyond.size(); ++i) EXPECT_EQ(r.beyond[i], all.beyond[i]) << i;
  // The probe.
  Result p;
  p.step.assign(static_cast<std::size_t>(b.count * b.steps), -1.0);
  p.beyond.assign(static_cast<std::size_t>(b.count), -1.0);
  const std::vector<std::uint8_t> probe{0, 1, 0};
  m.predict(people, 0.0);
  m.evaluate(b, {0.0, 0.0, 0.0}, P0, 0.3, true, p.step, p.beyond, {}, RiskCutoff{}, probe);
  for (int i = 0; i < b.count; ++i) {
    for (int k = 0; k < kSteps; ++k) {
      const auto a = static_cast<std::size_t>(i * kSteps + k);
      EXPECT_EQ(p.step[a], i == 1 ? all.step[a] : -1.0) << i << " " << k;  // the others untouched
    }
  }
}

TEST(PeopleCollision, MixtureIsTheMeanOfTheFixedBetaComponents) {
  // With `mixture` the disc mass per step is the mean over the K β samples of the
  // fixed-β model's; it differs from the moment-matched Gaussian's; a fixed-β
  // model has one component whatever the flag.
  PeopleCollisionConfig cfg;
  cfg.prior.samples = 5;
  cfg.mixture = true;
  PeopleCollisionModel mix(cfg, kSteps, kDt, 4);
  ASSERT_EQ(mix.components(), 5);
  const auto b = three_commands(0.6);
  const std::vector<PersonEstimate> people{person(2.5, 0.4, -0.8, -0.1, 0.1)};
  const Result rm = run(mix, b, people);
  std::vector<double> mean(rm.step.size(), 0.0);
  for (double beta : stratified_beta_samples(cfg.prior)) {
    PeopleCollisionConfig f = cfg;
    f.intention = PeopleCollisionConfig::Intention::kFixedBeta;
    f.beta = beta;
    PeopleCollisionModel one(f, kSteps, kDt, 4);
    EXPECT_EQ(one.components(), 1);
    const Result r1 = run(one, b, people);
    for (std::size_t a = 0; a < mean.size(); ++a) mean[a] += r1.step[a] / 5.0;
  }
  double worst = 0.0, differs = 0.0;
  cfg.mixture = false;
  PeopleCollisionModel mm(cfg, kSteps, kDt, 4);
  const Result rmm = run(mm, b, people);
  for (std::size_t a = 0; a < mean.size(); ++a) {
    worst = std::max(worst, std::abs(rm.step[a] - mean[a]));
    differs = std::max(differs, std::abs(rm.step[a] - rmm.step[a]));
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(differs, 1e-3) << "the mixture must not be the moment-matched Gaussian";
  EXPECT_GT(rm.trajectory(0), 0.1);
}

TEST(PeopleCollision, MixtureUnexploredTimesAreTheComponentsMean) {
  // Beyond the horizon too, a mixture's disc mass is the mean over its components.
  // A standing person has the same mean under every β, so the earliest contact
  // time is the same for each fixed-β model and the mixture.
  PeopleCollisionConfig cfg;
  cfg.prior.samples = 5;
  cfg.mixture = true;
  PeopleCollisionModel mix(cfg, kSteps, kDt, 4);
  const auto b = three_commands(0.6);
  PersonEstimate p = person(3.0, 0.05, 0.0, 0.0, 0.05);
  p.cov.bottomRightCorner<2, 2>() *= 36.0;  // velocity σ 0.3 m/s: the β matter
  const std::vector<PersonEstimate> people{p};
  const Result rm = run(mix, b, people, true);
  double mean = 0.0;
  for (double beta : stratified_beta_samples(cfg.prior)) {
    PeopleCollisionConfig f = cfg;
    f.intention = PeopleCollisionConfig::Intention::kFixedBeta;
    f.beta = beta;
    PeopleCollisionModel one(f, kSteps, kDt, 4);
    mean += run(one, b, people, true).beyond[0] / 5.0;
  }
  cfg.mixture = false;
  PeopleCollisionModel mm(cfg, kSteps, kDt, 4);
  const Result rmm = run(mm, b, people, true);
  EXPECT_GT(rm.beyond[0], 0.01);
  EXPECT_NEAR(rm.beyond[0], mean, 1e-12);
  EXPECT_GT(std::abs(rm.beyond[0] - rmm.beyond[0]), 1e-4) << "the mixture must not be the moment-matched Gaussian";
}

/// A second ago, σ = 0.05 m/s unless given.
PastVelocity past_velocity(double vx, double vy, double age = 1.0, double var = 0.0025) {
  return test::past_velocity(vx, vy, age, var);
}

TEST(PeopleCollision, HistoryConditionsEachPersonsBeta) {
  // history_s > 0: a person with a past velocity gets the β posterior's weights
  // and moments, one without keeps the prior's prediction exactly.
  PeopleCollisionConfig cfg;
  cfg.history_s = 1.0;
  PeopleCollisionModel m(cfg, kSteps, kDt, 4);
  PeopleCollisionConfig plain_cfg;
  plain_cfg.history_s = 0.0;
  PeopleCollisionModel plain(plain_cfg, kSteps, kDt, 4);
  const std::vector<PersonEstimate> people{person(-3.0, 0.5, 1.3, 0.0), person(3.0, -0.5, -1.0, 0.0)};
  PastVelocity none;
  const std::vector<PastVelocity> past{past_velocity(1.3, 0.0), none};
  m.predict(people, 0.0, past);
  plain.predict(people, 0.0);
  EXPECT_EQ(m.conditioned_people(), 1);
  const auto betas = stratified_beta_samples(cfg.prior);
  std::vector<double> w(betas.size());
  PersonState4 x;
  x.p = people[0].p_map;
  x.v = people[0].v_map;
  x.cov = people[0].cov;
  ASSERT_TRUE(intention_posterior_weights(betas, past[0], x.v, x.cov.bottomRightCorner<2, 2>(), cfg.q, w));
  const auto got_w = m.beta_weights(0);
  ASSERT_EQ(got_w.size(), w.size());
  for (std::size_t c = 0; c < w.size(); ++c) EXPECT_DOUBLE_EQ(got_w[c], w[c]);
  for (int k : {0, 14, kSteps - 1}) {
    const Gaussian2 want = predict_position(x, intention_moments_weighted((k + 1) * kDt, betas, w), cfg.q);
    const Gaussian2 got = m.prediction(0, k);
    EXPECT_NEAR((got.mean - want.mean).norm(), 0.0, 1e-12) << k;
    EXPECT_NEAR((got.cov - want.cov).norm(), 0.0, 1e-12) << k;
    EXPECT_EQ(m.prediction(1, k).mean, plain.prediction(1, k).mean) << "no history: the prior, bit for bit";
    EXPECT_EQ(m.prediction(1, k).cov, plain.prediction(1, k).cov);
  }
  for (double b : m.beta_weights(1)) EXPECT_DOUBLE_EQ(b, 1.0 / static_cast<double>(betas.size()));
  // The steady walker is expected about a metre farther on at 3 s than the prior says.
  EXPECT_GT(m.prediction(0, kSteps - 1).mean.x() - plain.prediction(0, kSteps - 1).mean.x(), 1.0);
  // Without history_s the history is ignored.
  PeopleCollisionModel off(plain_cfg, kSteps, kDt, 4);
  off.predict(people, 0.0, past);
  EXPECT_EQ(off.conditioned_people(), 0);
  EXPECT_EQ(off.prediction(0, kSteps - 1).mean, plain.prediction(0, kSteps - 1).mean);
}

TEST(PeopleCollision, HistoryChangesTheRiskOfAWalkerFromBehind) {
  // A person 2 m behind, walking faster than the robot: the prior expects them
  // to slow down (ln(1 + t)), their kept speed says they will not.
  PeopleCollisionConfig cfg;
  cfg.history_s = 1.0;
  PeopleCollisionModel m(cfg, kSteps, kDt, 4);
  const auto b = three_commands(0.5);
  const std::vector<PersonEstimate> people{person(-2.0, 0.0, 1.4, 0.0)};
  m.predict(people, 0.0);
  std::vector<double> prior_step(static_cast<std::size_t>(b.count * b.steps)), beyond(3);
  m.evaluate(b, {0.0, 0.0, 0.0}, PoseCovariance::Identity() * 1e-4, 0.3, true, prior_step, beyond);
  const double prior_beyond = beyond[0];
  m.predict(people, 0.0, std::vector<PastVelocity>{past_velocity(1.4, 0.0)});
  std::vector<double> post_step(prior_step.size());
  m.evaluate(b, {0.0, 0.0, 0.0}, PoseCovariance::Identity() * 1e-4, 0.3, true, post_step, beyond);
  double prior_risk = 1.0, post_risk = 1.0;
  for (int k = 0; k < kSteps; ++k) {
    prior_risk *= 1.0 - prior_step[static_cast<std::size_t>(k)];
    post_risk *= 1.0 - post_step[static_cast<std::size_t>(k)];
  }
  EXPECT_GT(1.0 - post_risk, 1.0 - prior_risk + 0.15) << 1.0 - prior_risk << " " << 1.0 - post_risk;
  // At 3 s the prior's mean is 1.55 m behind the robot, the posterior's 0.4 m.
  EXPECT_GT(post_step[kSteps - 1], 1.5 * prior_step[kSteps - 1]);
  EXPECT_TRUE(std::isfinite(beyond[0]) && beyond[0] >= 0.0 && beyond[0] <= 1.0);
  EXPECT_NE(beyond[0], prior_beyond) << "the unexplored times use the person's own moments";
}

TEST(PeopleCollision, ConditionedMixtureIsTheWeightedMeanOfItsComponents) {
  // With `mixture`, the posterior's weights replace the 1/K within the horizon and
  // beyond it (a standing person: the same geometry for every component).
  PeopleCollisionConfig cfg;
  cfg.prior.samples = 5;
  cfg.mixture = true;
  cfg.history_s = 1.0;
  PeopleCollisionModel mix(cfg, kSteps, kDt, 4);
  const auto b = three_commands(0.6);
  PersonEstimate p = person(3.0, 0.05, 0.0, 0.0, 0.05);
  p.cov.bottomRightCorner<2, 2>() *= 36.0;  // velocity σ 0.3 m/s: the β matter
  const std::vector<PersonEstimate> people{p};
  const std::vector<PastVelocity> past{past_velocity(0.6, 0.0, 1.0, 0.09)};
  mix.predict(people, 0.0, past);
  ASSERT_EQ(mix.conditioned_people(), 1);
  std::vector<double> step(static_cast<std::size_t>(b.count * b.steps)), beyond(3);
  mix.evaluate(b, {0.0, 0.0, 0.0}, PoseCovariance::Identity() * 1e-4, 0.3, true, step, beyond);
  const auto w = mix.beta_weights(0);
  double spread = 0.0;
  for (double x : w) spread = std::max(spread, std::abs(x - 0.2));
  EXPECT_GT(spread, 0.02) << "the history must move the weights off the prior's";
  std::vector<double> mean(step.size(), 0.0);
  double beyond_mean = 0.0;
  const auto betas = stratified_beta_samples(cfg.prior);
  for (std::size_t c = 0; c < betas.size(); ++c) {
    PeopleCollisionConfig f = cfg;
    f.intention = PeopleCollisionConfig::Intention::kFixedBeta;
    f.beta = betas[c];
    PeopleCollisionModel one(f, kSteps, kDt, 4);
    const Result r1 = run(one, b, people, true);
    for (std::size_t a = 0; a < mean.size(); ++a) mean[a] += w[c] * r1.step[a];
    beyond_mean += w[c] * r1.beyond[0];
  }
  double worst = 0.0;
  for (std::size_t a = 0; a < mean.size(); ++a) worst = std::max(worst, std::abs(step[a] - mean[a]));
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(beyond[0], 0.01);
  EXPECT_NEAR(beyond[0], beyond_mean, 1e-12);
}

TEST(PeopleCollision, StepProbabilityIsTheDiscMassOfTheCombinedGaussian) {
  PeopleCollisionConfig cfg;
  cfg.intention = PeopleCollisionConfig::Intention::kFixedBeta;
  cfg.beta = 0.0;
  cfg.q = cfg.q_standing = 0.2;  // the person stands: q_standing applies
  cfg.robot.alpha_trans = 0.0;
  cfg.robot.min_sigma_xy = 0.0;
  PeopleCollisionModel m(cfg, kSteps, kDt, 4);
  const auto b = three_commands(0.5);
  const PersonEstimate p = person(2.0, 0.3, 0.0, 0.0, 0.1);
  PoseCovariance P0 = PoseCovariance::Zero();
  P0(0, 0) = P0(1, 1) = 0.01;
  const Result r = run(m, b, {p}, false, P0);
  const int k = 19;  // t = 2 s, robot at (1, 0)
  const double t = (k + 1) * kDt;
  Eigen::Matrix2d S = 0.01 * Eigen::Matrix2d::Identity() + 0.01 * Eigen::Matrix2d::Identity() * (1.0 + t * t) +
                      cfg.q * t * t * t / 3.0 * Eigen::Matrix2d::Identity();
  const double expected = gaussian_disc_probability(p.p_map - Eigen::Vector2d(b.x[b.at(0, k)], b.y[b.at(0, k)]), S, 0.55);
  EXPECT_NEAR(r.step[static_cast<std::size_t>(k)], expected, 1e-12);
}

TEST(PeopleCollision, NoiseDensityFollowsEachPersonsEstimatedSpeed) {
  // q_standing up to standing_speed, q from walking_speed, linear between; the
  // per-person density enters the predictions and the unexplored-time term.
  PeopleCollisionConfig cfg;
  cfg.intention = PeopleCollisionConfig::Intention::kFixedBeta;
  cfg.beta = 0.61;
  cfg.q = 0.3;
  cfg.q_standing = 0.01;
  cfg.standing_speed = 0.05;
  cfg.walking_speed = 0.3;
  EXPECT_EQ(cfg.q_at_speed(0.0), 0.01);
  EXPECT_EQ(cfg.q_at_speed(0.05), 0.01);
  EXPECT_NEAR(cfg.q_at_speed(0.175), 0.155, 1e-15);
  EXPECT_EQ(cfg.q_at_speed(0.3), 0.3);
  EXPECT_EQ(cfg.q_at_speed(2.0), 0.3);
  PeopleCollisionModel m(cfg, kSteps, kDt, 4);
  const std::vector<PersonEstimate> people{person(3.0, 1.0, 0.0, 0.0), person(3.0, -1.0, 0.0, 0.175),
                                           person(-3.0, 0.0, 1.2, 0.0)};
  m.predict(people, 0.0);
  const double qs[] = {0.01, 0.155, 0.3};
  for (int j = 0; j < 3; ++j) {
    PersonState4 x;
    x.p = people[static_cast<std::size_t>(j)].p_map;
    x.v = people[static_cast<std::size_t>(j)].v_map;
    x.cov = people[static_cast<std::size_t>(j)].cov;
    for (int k : {0, 14, kSteps - 1}) {
      const Gaussian2 want = predict_position_for_beta(x, (k + 1) * kDt, cfg.beta, qs[j]);
      const Gaussian2 got = m.prediction(j, k);
      EXPECT_NEAR((got.cov - want.cov).norm(), 0.0, 1e-12) << "person " << j << " step " << k;
      EXPECT_NEAR((got.mean - want.mean).norm(), 0.0, 1e-12);
    }
  }
  // One density for everyone when q_standing = q: the standing person spreads as the walker's q says.
  PeopleCollisionConfig one = cfg;
  one.q_standing = one.q;
  PeopleCollisionModel m1(one, kSteps, kDt, 4);
  m1.predict(people, 0.0);
  EXPECT_GT(m1.prediction(0, kSteps - 1).cov(0, 0), m.prediction(0, kSteps - 1).cov(0, 0) + 0.1);
  EXPECT_NEAR((m1.prediction(2, kSteps - 1).cov - m.prediction(2, kSteps - 1).cov).norm(), 0.0, 1e-15);
}

TEST(PeopleCollision, AStandingPersonsSmallerDensityLowersTheRiskOfPassingThem) {
  // A person standing 0.9 m beside the straight path: with the walkers' q their
  // spread late in the horizon reaches the path, with a standing q it does not.
  PeopleCollisionConfig walker_q;
  walker_q.q_standing = walker_q.q;
  PeopleCollisionConfig standing_q;
  standing_q.q_standing = 0.0;
  PeopleCollisionModel mw(walker_q, kSteps, kDt, 2), ms(standing_q, kSteps, kDt, 2);
  const auto b = three_commands(0.8);
  const std::vector<PersonEstimate> p{person(1.8, 0.9, 0.0, 0.0)};
  const Result rw = run(mw, b, p, true), rs = run(ms, b, p, true);
  EXPECT_LT(rs.trajectory(0), rw.trajectory(0));
  EXPECT_LT(rs.beyond[0], rw.beyond[0]);
  EXPECT_GT(rs.trajectory(0), 0.0) << "the track's own covariance still spreads them";
}

TEST(PeopleCollision, FarPeopleAreRuledOutWithoutIntegrals) {
  PeopleCollisionModel m(PeopleCollisionConfig{}, kSteps, kDt, 8);
  const auto b = three_commands();
  const Result r = run(m, b, {person(40.0, 0.0, 0.0, 0.0), person(0.0, -35.0, 0.0, 0.2)});
  EXPECT_EQ(m.last_integrals(), 0u);
  for (double p : r.step) EXPECT_EQ(p, 0.0);
}

TEST(PeopleCollision, PruningDoesNotChangeTheAnswer) {
  PeopleCollisionConfig pruned, exhaustive;
  exhaustive.negligible_probability = 1e-300;
  PeopleCollisionModel a(pruned, kSteps, kDt, 8), c(exhaustive, kSteps, kDt, 8);
  const auto b = three_commands();
  const std::vector<PersonEstimate> people{person(3.0, 0.5, -0.8, 0.0), person(1.5, 2.5, 0.0, -1.0),
                                           person(6.0, -2.0, 0.3, 0.3)};
  const Result ra = run(a, b, people), rc = run(c, b, people);
  EXPECT_LT(a.last_integrals(), c.last_integrals());
  // Each skipped pair is provably below negligible_probability (1e-6).
  for (std::size_t i = 0; i < ra.step.size(); ++i) EXPECT_NEAR(ra.step[i], rc.step[i], 3e-6) << i;
}

TEST(PeopleCollision, ConstantVelocityReachesFurtherThanTheMarginalIntention) {
  // A person walking across, ahead of the robot's path end: constant velocity
  // (β = 0) brings them into the path; a person who may slow down (β
  // marginalised) is less likely to be there.
  PeopleCollisionConfig cv, marginal;
  cv.intention = PeopleCollisionConfig::Intention::kFixedBeta;
  cv.beta = 0.0;
  PeopleCollisionModel a(cv, kSteps, kDt, 4), c(marginal, kSteps, kDt, 4);
  const auto b = three_commands();
  const std::vector<PersonEstimate> people{person(2.4, 3.0, 0.0, -1.2)};
  EXPECT_GT(run(a, b, people).trajectory(0), run(c, b, people).trajectory(0));
}

TEST(PeopleCollision, UnexploredTimesSeeContactBeyondTheHorizon) {
  PeopleCollisionModel m(PeopleCollisionConfig{}, kSteps, kDt, 4);
  const auto b = three_commands(0.8);  // straight: ends at x = 2.4 after 3 s
  const std::vector<PersonEstimate> ahead{person(4.0, 0.0, 0.0, 0.0)};
  const Result on = run(m, b, ahead, true), off = run(m, b, ahead, false);
  // Earliest contact: the 1.6 m gap less the 0.55 m contact radius, closing at
  // 0.8 + 1.8 m/s; then the model's probability at that time, robot moved on.
  const double tau = (4.0 - 2.4 - 0.55) / (0.8 + 1.8);
  const PeopleCollisionConfig cfg;
  IntentionPriorConfig prior;
  const auto betas = stratified_beta_samples(prior);
  PersonState4 x;
  x.p = {4.0, 0.0};
  x.cov = ahead[0].cov;
  const Gaussian2 g = predict_position(x, intention_moments(3.0 + tau, betas), cfg.q);
  const double rx = 2.4 + 0.8 * tau;
  const Eigen::Matrix2d Sr = robot_position_covariance(PoseCovariance::Identity() * 1e-4, rx, 0.0, 0.8 * (3.0 + tau), cfg.robot);
  const double expected = gaussian_disc_probability(g.mean - Eigen::Vector2d(rx, 0.0), g.cov + Sr, 0.55);
  EXPECT_NEAR(on.beyond[0], expected, 2e-3);  // the moments are interpolated in 0.05 s steps
  EXPECT_GT(on.beyond[0], 0.01);
  EXPECT_EQ(off.beyond[0], 0.0);
  // The turning trajectories end facing away from the person: less risk later.
  EXPECT_LT(on.beyond[1], on.beyond[0]);
  // Nobody there: nothing beyond either.
  const Result empty = run(m, b, {}, true);
  EXPECT_EQ(empty.beyond[0], 0.0);
}

TEST(PeopleCollision, BadTracksNeverGiveNaN) {
  PeopleCollisionModel m(PeopleCollisionConfig{}, kSteps, kDt, 8);
  const auto b = three_commands();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<PersonEstimate> people;
  people.push_back(person(nan, 0.0, 0.0, 0.0));  // skipped
  people.push_back(person(2.0, 0.0, nan, 0.0));  // standing, wide velocity σ
  PersonEstimate indefinite = person(2.0, 1.0, 0.0, 0.0);
  indefinite.cov(0, 0) = -1.0;
  people.push_back(indefinite);
  PersonEstimate huge = person(1.0, -1.0, 0.0, 0.0);
  huge.cov *= 1e12;
  people.push_back(huge);
  PersonEstimate inf_cov = person(1.0, 1.0, 0.0, 0.0);
  inf_cov.cov(1, 1) = std::numeric_limits<double>::infinity();
  people.push_back(inf_cov);
  PoseCovariance bad_pose = PoseCovariance::Identity();
  bad_pose(2, 2) = nan;
  const Result r = run(m, b, people, true, bad_pose);
  EXPECT_EQ(m.people(), 4);
  EXPECT_EQ(m.skipped_people(), 1u);
  EXPECT_EQ(m.repaired_people(), 3u);
  for (double p : r.step) {
    ASSERT_FALSE(std::isnan(p));
    EXPECT_GE(p, 0.0);
    EXPECT_LE(p, 1.0);
  }
  for (double p : r.beyond) ASSERT_FALSE(std::isnan(p));
}

TEST(PeopleCollision, PersonInsideTheFootprintIsCertainContact) {
  PeopleCollisionModel m(PeopleCollisionConfig{}, kSteps, kDt, 2);
  const auto b = three_commands(0.0);
  const Result r = run(m, b, {person(0.1, 0.0, 0.0, 0.0)});
  EXPECT_GT(r.step[0], 0.999);
  EXPECT_GT(r.trajectory(0), 0.999);
}

TEST(PeopleCollision, MorePeopleThanCapacityAreCountedNotStored) {
  PeopleCollisionModel m(PeopleCollisionConfig{}, kSteps, kDt, 2);
  m.predict(std::vector<PersonEstimate>{person(1, 0, 0, 0), person(2, 0, 0, 0), person(3, 0, 0, 0)}, 0.0);
  EXPECT_EQ(m.people(), 2);
  EXPECT_EQ(m.skipped_people(), 1u);
}

TEST(PeopleCollision, ConfigValidationNamesTheField) {
  PeopleCollisionConfig cfg;
  cfg.q = -1.0;
  cfg.prior.samples = 0;
  EXPECT_THROW(PeopleCollisionModel(cfg, kSteps, kDt, 2), ConfigError);
  const auto keys = [](const PeopleCollisionConfig& c) {
    Validator v;
    c.validate(v);
    std::vector<std::string> out;
    for (const auto& i : v.issues()) out.push_back(i.key);
    return out;
  };
  EXPECT_EQ(keys(cfg), (std::vector<std::string>{"prior.samples", "q"}));
  PeopleCollisionConfig speeds;
  speeds.q_standing = std::numeric_limits<double>::quiet_NaN();
  speeds.standing_speed = 0.4;
  speeds.walking_speed = 0.4;
  EXPECT_EQ(keys(speeds), (std::vector<std::string>{"q_standing", "walking_speed"}));
}

}  // namespace
}  // namespace carenav::planning
