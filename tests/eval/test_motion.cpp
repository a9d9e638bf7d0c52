// `carenav-eval motion` (issue 6): the likelihood and coverage arithmetic on
// hand-made cases, the filter + prediction chain on synthetic tracks (exact
// constant velocity; Ornstein–Uhlenbeck velocity with a known q), the bad-row
// error, and the horizons the tables report.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <unistd.h>

#include "scratch_dir.hpp"
#include "carenav/eval/cli.hpp"
#include "carenav/eval/motion.hpp"
#include "carenav/eval/motion_cli.hpp"
#include "carenav/eval/motion_output.hpp"

namespace carenav::eval {
namespace {

namespace fs = std::filesystem;
using hal::sim::Trajectory;

const double kLog2Pi = std::log(2.0 * std::numbers::pi);

const ModelResult& model(const FileResult& f, const std::string& name) {
  for (const auto& m : f.models) {
    if (m.spec.name == name) return m;
  }
  throw std::runtime_error("no model " + name);
}

TEST(MotionMetrics, NllAndMahalanobisOnHandMadeCases) {
  EXPECT_NEAR(gaussian_nll({0.0, 0.0}, Eigen::Matrix2d::Identity()), kLog2Pi, 1e-14);
  Eigen::Matrix2d S;
  S << 4.0, 0.0, 0.0, 1.0;
  EXPECT_NEAR(mahalanobis2({2.0, 0.0}, S), 1.0, 1e-14);
  EXPECT_NEAR(gaussian_nll({2.0, 0.0}, S), 0.5 + 0.5 * std::log(4.0) + kLog2Pi, 1e-14);
  // Correlated: S⁻¹ = [[2, −1], [−1, 2]] / 3, so (1, 1) has d²= 2/3 and (1, −1) has 2.
  S << 2.0, 1.0, 1.0, 2.0;
  EXPECT_NEAR(mahalanobis2({1.0, 1.0}, S), 2.0 / 3.0, 1e-14);
  EXPECT_NEAR(mahalanobis2({1.0, -1.0}, S), 2.0, 1e-14);
  EXPECT_NEAR(gaussian_nll({1.0, -1.0}, S), 1.0 + 0.5 * std::log(3.0) + kLog2Pi, 1e-14);
  // Not positive definite: an infinite NLL, never a NaN.
  S << 1.0, 2.0, 2.0, 1.0;
  EXPECT_TRUE(std::isinf(gaussian_nll({0.1, 0.0}, S)));
  EXPECT_TRUE(std::isinf(mahalanobis2({0.1, 0.0}, Eigen::Matrix2d::Zero())));
  EXPECT_NEAR(ellipse_mass(1.0), 0.3934693402873666, 1e-15);
  EXPECT_NEAR(ellipse_mass(2.0), 0.8646647167633873, 1e-15);
}

TEST(MotionMetrics, CoverageOfSamplesFromTheGaussianIsTheEllipseMass) {
  Eigen::Matrix2d S;
  S << 0.5, 0.3, 0.3, 0.4;
  const Eigen::Matrix2d L = S.llt().matrixL();
  std::mt19937_64 rng(11);
  std::normal_distribution<double> z;
  constexpr int kN = 40000;
  int in1 = 0, in2 = 0;
  for (int i = 0; i < kN; ++i) {
    const double m2 = mahalanobis2(L * Eigen::Vector2d(z(rng), z(rng)), S);
    in1 += m2 <= 1.0 ? 1 : 0;
    in2 += m2 <= 4.0 ? 1 : 0;
  }
  // Binomial standard error ≈ 0.0025 (1σ) and 0.0017 (2σ): four of them.
  EXPECT_NEAR(in1 / double(kN), ellipse_mass(1.0), 0.01);
  EXPECT_NEAR(in2 / double(kN), ellipse_mass(2.0), 0.007);
}

TEST(MotionMetrics, FitLogQFindsTheMinimum) {
  // NLL of n zero-mean residuals with variance q s under a 1-D Gaussian: the
  // minimum is at q = mean(d²)/s.
  const auto f = [](double q) { return 0.5 * (2.5 / q) + 0.5 * std::log(q); };  // minimum at 2.5
  EXPECT_NEAR(fit_log_q(f, 1e-4, 1e2), 2.5, 2.5e-3);
  // At the edge of the range: the edge.
  EXPECT_NEAR(fit_log_q(f, 1e-4, 1.0), 1.0, 1e-3);
}

TEST(MotionEval, ConstantVelocityTrackHasNoDisplacementErrorForTheCvModel) {
  Trajectory tr;
  tr.id = 1;
  for (int i = 0; i < 120; ++i) {
    tr.t.push_back(0.4 * i);
    tr.p.emplace_back(1.0 + 1.3 * 0.4 * i, -2.0 + 0.5 * 0.4 * i);
  }
  MotionEvalConfig cfg;
  const FileResult f = evaluate_tracks({tr}, "cv", cfg);
  EXPECT_NEAR(f.dt, 0.4, 1e-12);
  ASSERT_EQ(model(f, "cv").at_fit.size(), 12u);
  const auto& cv = model(f, "cv").at_fit;
  // Noise-free data: the filter's velocity converges to the true one after a
  // few samples, so the mean error over all origins is small at every horizon.
  EXPECT_LT(cv[0].ade, 0.01);
  EXPECT_LT(cv[11].ade, 0.05);
  EXPECT_LT(cv[11].fde, 0.08);
  EXPECT_EQ(cv[0].n, 117u);   // origins 2..118 have a truth one step ahead
  EXPECT_EQ(cv[11].n, 106u);  // origins 2..107 twelve steps ahead
  // The decaying-velocity models fall behind a walker who keeps going.
  EXPECT_GT(model(f, "beta-1.59").at_fit[11].ade, 1.0);
  EXPECT_GT(model(f, "stationary").at_fit[11].fde, 6.0);
  EXPECT_DOUBLE_EQ(cv[0].ade, cv[0].fde);  // one step: average = final
}

/// Tracks of an OU velocity dv = −β v dt + √q dW, sampled every dt.
std::vector<Trajectory> ou_tracks(double beta, double q, double dt, int tracks, int samples, double obs_sigma,
                                  std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> z;
  std::uniform_real_distribution<double> heading(-std::numbers::pi, std::numbers::pi);
  std::vector<Trajectory> out;
  constexpr int kSub = 40;
  const double h = dt / kSub;
  for (int n = 0; n < tracks; ++n) {
    Trajectory tr;
    tr.id = n;
    const double th = heading(rng);
    Eigen::Vector2d p(z(rng) * 5.0, z(rng) * 5.0), v(1.3 * std::cos(th), 1.3 * std::sin(th));
    for (int i = 0; i < samples; ++i) {
      tr.t.push_back(dt * i);
      tr.p.push_back(p + obs_sigma * Eigen::Vector2d(z(rng), z(rng)));
      for (int s = 0; s < kSub; ++s) {
        const double a = beta > 0.0 ? std::exp(-beta * h) : 1.0;
        const double sd = beta > 0.0 ? std::sqrt(q * (1.0 - a * a) / (2.0 * beta)) : std::sqrt(q * h);
        const Eigen::Vector2d v1 = a * v + sd * Eigen::Vector2d(z(rng), z(rng));
        p += 0.5 * (v + v1) * h;
        v = v1;
      }
    }
    out.push_back(std::move(tr));
  }
  return out;
}

TEST(MotionEval, FittedQRecoversTheGeneratingQOfAnOrnsteinUhlenbeckWalker) {
  // β = 0.61, q = 0.3: the matching fixed-β model's maximum-likelihood q must
  // come back near 0.3. The filter is the tracker's constant-velocity filter,
  // so its velocity estimate is slightly mis-specified: ±12 % allowed (seed 7
  // gives 0.289).
  const double q = 0.3;
  const auto tracks = ou_tracks(0.61, q, 0.4, 300, 30, 0.01, 7);
  MotionEvalConfig cfg;
  cfg.obs_sigma = 0.01;
  cfg.filter_q = q;
  cfg.fit_filter_q = false;
  const FileResult f = evaluate_tracks(tracks, "ou", cfg);
  const ModelResult& m = model(f, "beta-0.61");
  RecordProperty("q_fit", std::to_string(m.q_fit));
  EXPECT_NEAR(m.q_fit, q, 0.12 * q);
  // And it explains the data better than the wrong-β models at their own best q.
  EXPECT_LT(m.nll_fit, model(f, "cv").nll_fit);
  EXPECT_LT(m.nll_fit, model(f, "stationary").nll_fit);
}

TEST(MotionEval, MatchedConstantVelocityModelIsCalibrated) {
  // A Wiener-velocity walker (β = 0) through a matched filter: the cv model at
  // its fitted q puts ~39 % / ~86 % of the truths inside the 1σ / 2σ ellipses.
  const double q = 0.3;
  const auto tracks = ou_tracks(0.0, q, 0.4, 300, 30, 0.01, 9);
  MotionEvalConfig cfg;
  cfg.obs_sigma = 0.01;
  cfg.filter_q = q;
  cfg.fit_filter_q = false;
  const FileResult f = evaluate_tracks(tracks, "wiener", cfg);
  const ModelResult& cv = model(f, "cv");
  RecordProperty("q_fit", std::to_string(cv.q_fit));
  RecordProperty("cover", std::to_string(cv.at_fit[11].cover1) + " " + std::to_string(cv.at_fit[11].cover2));
  EXPECT_NEAR(cv.q_fit, q, 0.1 * q);
  for (std::size_t k : {0u, 5u, 11u}) {
    EXPECT_NEAR(cv.at_fit[k].cover1, ellipse_mass(1.0), 0.05) << "k = " << k + 1;
    EXPECT_NEAR(cv.at_fit[k].cover2, ellipse_mass(2.0), 0.04) << "k = " << k + 1;
  }
}

TEST(MotionEval, MixtureAndMomentMatchedNllAreCloseButDistinct) {
  const auto tracks = ou_tracks(1.0, 0.3, 0.4, 40, 20, 0.02, 3);
  const FileResult f = evaluate_tracks(tracks, "ou", MotionEvalConfig{});
  const auto& m = model(f, "marginal").at_fit;
  const auto& cv = model(f, "cv").at_fit;
  for (std::size_t k = 0; k < m.size(); ++k) {
    ASSERT_GT(m[k].n, 0u);
    EXPECT_TRUE(std::isfinite(m[k].nll_mixture));
    EXPECT_LT(std::abs(m[k].nll_mixture - m[k].nll), 1.0);
    EXPECT_EQ(cv[k].nll_mixture, cv[k].nll);  // a single Gaussian: the same number
  }
  EXPECT_NE(m.back().nll_mixture, m.back().nll);
}

TEST(MotionEval, HistoryTellsWalkersThatKeepGoingFromThoseThatStop) {
  // Half the people keep their velocity (β = 0), half lose it at β = 2 /s: the
  // prior's one marginal fits neither; the posterior, from the velocity a second
  // before, tells them apart and explains both better.
  const double q = 0.05;
  auto tracks = ou_tracks(0.0, q, 0.4, 150, 30, 0.01, 21);
  for (auto& t : ou_tracks(2.0, q, 0.4, 150, 30, 0.01, 22)) {
    t.id += 1000;
    tracks.push_back(std::move(t));
  }
  MotionEvalConfig cfg;
  cfg.obs_sigma = 0.01;
  const FileResult f = evaluate_tracks(tracks, "two-kinds", cfg);
  const ModelResult& prior = model(f, "marginal");
  const ModelResult& post = model(f, "marginal-history");
  RecordProperty("nll", std::to_string(prior.nll_fit) + " " + std::to_string(post.nll_fit));
  EXPECT_LT(post.nll_fit, prior.nll_fit - 0.2);
  EXPECT_LT(post.at_fit[11].fde, prior.at_fit[11].fde);
  for (const auto& h : post.at_fit) EXPECT_TRUE(std::isfinite(h.nll_mixture));
  // With a history longer than every track, nobody is conditioned: the prior's numbers.
  cfg.history_s = 100.0;
  const FileResult g = evaluate_tracks(tracks, "two-kinds", cfg);
  // (Equal up to the summation order of the weighted moments.)
  EXPECT_NEAR(model(g, "marginal-history").nll_fit, model(g, "marginal").nll_fit, 1e-9);
  EXPECT_NEAR(model(g, "marginal-history").q_fit, model(g, "marginal").q_fit, 1e-6 * model(g, "marginal").q_fit);
}

TEST(MotionEval, TracksTooShortGiveNoPairsAndNoCrash) {
  Trajectory a;
  a.t = {0.0, 0.4};
  a.p = {{0.0, 0.0}, {0.5, 0.0}};
  const FileResult f = evaluate_tracks({a}, "short", MotionEvalConfig{});
  EXPECT_EQ(f.pairs, 0u);
  EXPECT_EQ(f.origins, 0u);
  for (const auto& m : f.models) {
    for (const auto& h : m.at_fit) EXPECT_EQ(h.n, 0u);
  }
}

TEST(MotionEval, ReportHorizonsAreTheNearestSampleTimes) {
  EXPECT_EQ(report_horizons(0.4, 12), (std::vector<int>{1, 2, 4, 6, 8, 12}));
  EXPECT_EQ(report_horizons(2.0 / 3.0, 7), (std::vector<int>{1, 2, 4, 5, 7}));
}

class MotionFiles : public carenav::eval::test_support::ScratchDirTest {
 protected:
  MotionFiles() : ScratchDirTest("carenav-motion") {}
};

TEST_F(MotionFiles, BadRowNamesFileAndLine) {
  const fs::path p = write("bad.csv",
                           "# a comment\n"
                           "t_s,id,x_m,y_m\n"
                           "0.0,1,0.0,0.0\n"
                           "0.4,1,0.5,zero\n");
  try {
    (void)evaluate_motion({p}, MotionEvalConfig{});
    FAIL() << "no error for a bad row";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string() + ":4:"), std::string::npos) << e.what();
  }
  // Through the command: exit 2, the same message, nothing written.
  std::ostringstream out, err;
  const int rc = run_motion_command({"--data", p.string(), "--out", (dir_ / "out").string(), "--quiet"}, out, err);
  EXPECT_EQ(rc, kExitUsage);
  EXPECT_NE(err.str().find(p.string() + ":4:"), std::string::npos) << err.str();
  EXPECT_FALSE(fs::exists(dir_ / "out" / "motion.json"));
}

TEST_F(MotionFiles, UsageErrors) {
  std::string error;
  EXPECT_FALSE(parse_motion_args({}, error));
  EXPECT_NE(error.find("--data"), std::string::npos);
  EXPECT_FALSE(parse_motion_args({"--data", "a.csv", "--sigma", "-1"}, error));
  EXPECT_NE(error.find("--sigma -1"), std::string::npos);
  EXPECT_FALSE(parse_motion_args({"--data", "a.csv", "--min-obs", "1"}, error));
  EXPECT_FALSE(parse_motion_args({"--data", "a.csv", "--frobnicate"}, error));
  EXPECT_NE(error.find("--frobnicate"), std::string::npos);
  const auto c = parse_motion_args({"--data", "a.csv", "b.csv", "--samples", "50", "--out", "x"}, error);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->data.size(), 2u);
  EXPECT_EQ(c->config.prior.samples, 50);
  const auto prior = parse_motion_args({"--data", "a.csv", "--prior-shape", "2", "--prior-scale", "0.25"}, error);
  ASSERT_TRUE(prior) << error;
  EXPECT_EQ(prior->config.prior.shape, 2.0);
  EXPECT_EQ(prior->config.prior.scale, 0.25);
  EXPECT_FALSE(parse_motion_args({"--data", "a.csv", "--prior-scale", "0"}, error));
  const auto hist = parse_motion_args({"--data", "a.csv", "--history", "0.8"}, error);
  ASSERT_TRUE(hist) << error;
  EXPECT_EQ(hist->config.history_s, 0.8);
  EXPECT_FALSE(parse_motion_args({"--data", "a.csv", "--history", "-1"}, error));
  const auto bins = parse_motion_args({"--data", "a.csv", "--speed-bins", "0.1,0.5,1.2"}, error);
  ASSERT_TRUE(bins) << error;
  EXPECT_EQ(bins->config.speed_bins, (std::vector<double>{0.1, 0.5, 1.2}));
  for (const char* bad : {"0.5,0.1", "0.1,,0.5", "0,0.5", "0.1,x"}) {
    EXPECT_FALSE(parse_motion_args({"--data", "a.csv", "--speed-bins", bad}, error)) << bad;
    EXPECT_NE(error.find("--speed-bins"), std::string::npos) << error;
  }
  std::ostringstream out, err;
  EXPECT_EQ(run_motion_command({"--data", (dir_ / "missing.csv").string(), "--quiet"}, out, err), kExitUsage);
  EXPECT_NE(err.str().find("missing.csv"), std::string::npos);
}

TEST_F(MotionFiles, PooledFitBySpeedSeparatesStandingPeopleFromWalkers) {
  // One file of OU walkers (q = 0.3), one of people standing still (1 mm
  // jitter): the fit per speed bin gives the standing bin a far smaller q than
  // the walkers', and the bins share out every pair of the pooled fit.
  auto csv_of = [](const std::vector<Trajectory>& tracks) {
    std::ostringstream os;
    os << "t_s,id,x_m,y_m\n";
    for (const auto& tr : tracks) {
      for (std::size_t i = 0; i < tr.t.size(); ++i) os << tr.t[i] << "," << tr.id << "," << tr.p[i].x() << "," << tr.p[i].y() << "\n";
    }
    return os.str();
  };
  std::mt19937_64 rng(3);
  std::normal_distribution<double> z;
  std::vector<Trajectory> standing;
  for (int n = 0; n < 40; ++n) {
    Trajectory tr;
    tr.id = n;
    const Eigen::Vector2d at(z(rng) * 4.0, z(rng) * 4.0);
    for (int i = 0; i < 30; ++i) {
      tr.t.push_back(0.4 * i);
      tr.p.push_back(at + 0.001 * Eigen::Vector2d(z(rng), z(rng)));
    }
    standing.push_back(std::move(tr));
  }
  const fs::path walkers = write("walkers.csv", csv_of(ou_tracks(0.61, 0.3, 0.4, 60, 30, 0.01, 11)));
  const fs::path still = write("standing.csv", csv_of(standing));
  MotionEvalConfig cfg;
  cfg.speed_bins = {0.1, 0.6};
  const MotionResult r = evaluate_motion({walkers, still}, cfg);
  const PooledFit* marginal = nullptr;
  for (const auto& p : r.pooled) {
    if (p.model == "marginal") marginal = &p;
  }
  ASSERT_NE(marginal, nullptr);
  ASSERT_EQ(marginal->by_speed.size(), 3u);
  std::size_t n = 0;
  for (const auto& b : marginal->by_speed) n += b.pairs;
  EXPECT_EQ(n, marginal->pairs);
  const SpeedBinFit& slow = marginal->by_speed[0];
  const SpeedBinFit& fast = marginal->by_speed[2];
  EXPECT_EQ(slow.lo, 0.0);
  EXPECT_EQ(slow.hi, 0.1);
  EXPECT_TRUE(std::isinf(fast.hi));
  ASSERT_GT(slow.pairs, 1000u);
  ASSERT_GT(fast.pairs, 1000u);
  EXPECT_LT(slow.q_fit, 0.01 * fast.q_fit) << slow.q_fit << " vs " << fast.q_fit;
  EXPECT_LE(slow.nll_fit, slow.nll_default);
  // The report carries the table.
  EXPECT_NE(motion_markdown(r, {}).find("Pooled q by the filtered speed"), std::string::npos);
}

TEST_F(MotionFiles, AnyFileInTheFormatRunsEndToEnd) {
  // A small hand-written file (two walkers, one stopping) through the command.
  std::string csv = "t_s,id,x_m,y_m\n";
  for (int i = 0; i < 20; ++i) {
    const double t = 0.5 * i;
    csv += std::to_string(t) + ",1," + std::to_string(0.6 * t) + ",0\n";
    csv += std::to_string(t) + ",2.0,3," + std::to_string(std::min(t, 4.0)) + "\n";
  }
  const fs::path p = write("walkers.csv", csv);
  std::ostringstream out, err;
  ASSERT_EQ(run_motion_command({"--data", p.string(), "--out", (dir_ / "o").string(), "--quiet"}, out, err), 0)
      << err.str();
  for (const char* f : {"motion.json", "motion.md", "motion_walkers_ade.png", "motion_walkers_calibration.png"}) {
    EXPECT_TRUE(fs::exists(dir_ / "o" / f)) << f;
  }
}

}  // namespace
}  // namespace carenav::eval
