// The learnt single-segment leg classifier: features of hand-made segments, the
// flat forest read from an OpenCV RTrees file (separable data separated, the
// same votes as OpenCV), model-file and configuration errors, and the detector
// with a forest trained on synthetic legs and walls.
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <system_error>

#include <gtest/gtest.h>

#include "carenav/estimation/people/leg_detector.hpp"
#include "carenav/estimation/people/leg_features.hpp"
#include "carenav/estimation/people/leg_forest.hpp"
#include "synthetic_scan.hpp"

namespace carenav::estimation::people {
namespace {

namespace fs = std::filesystem;
using carenav::testing::Scene;

std::vector<Eigen::Vector2d> arc(const Eigen::Vector2d& c, double r, double a0, double a1, int n) {
  std::vector<Eigen::Vector2d> p;
  for (int i = 0; i < n; ++i) {
    const double a = a0 + (a1 - a0) * i / (n - 1);
    p.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a));
  }
  return p;
}

/// This process's scratch folder, removed when the test program exits.
struct ScratchRoot {
  fs::path dir = fs::temp_directory_path() / ("carenav-legclf-" + std::to_string(::getpid()));
  ~ScratchRoot() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

fs::path scratch(const std::string& name) {
  static const ScratchRoot root;
  fs::create_directories(root.dir);
  return root.dir / name;
}

/// Trains and saves an OpenCV forest on (x, y); returns the file.
fs::path train_save(const std::vector<std::vector<float>>& x, const std::vector<int>& y, const std::string& name,
                    int trees = 10) {
  cv::Mat X(static_cast<int>(x.size()), static_cast<int>(x[0].size()), CV_32F), Y(static_cast<int>(y.size()), 1, CV_32S);
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (std::size_t j = 0; j < x[i].size(); ++j) X.at<float>(static_cast<int>(i), static_cast<int>(j)) = x[i][j];
    Y.at<int>(static_cast<int>(i)) = y[i];
  }
  auto rt = cv::ml::RTrees::create();
  rt->setMaxDepth(6);
  rt->setMinSampleCount(2);
  rt->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, trees, 0.0));
  rt->train(cv::ml::TrainData::create(X, cv::ml::ROW_SAMPLE, Y));
  const fs::path f = scratch(name);
  rt->save(f.string());
  return f;
}

TEST(LegFeatures, ArcOfALegFitsItsCircle) {
  // The near half of a 6 cm leg 2 m ahead of the laser, seen as 8 points.
  const Eigen::Vector2d c(2.0, 0.3);
  const double towards = std::atan2(-c.y(), -c.x());
  const auto p = arc(c, 0.06, towards - 1.2, towards + 1.2, 8);
  LegFeatures f;
  CircleFit fit;
  leg_features(p, false, true, f, fit);
  ASSERT_TRUE(fit.ok);
  EXPECT_NEAR(fit.radius, 0.06, 1e-6);
  EXPECT_NEAR((fit.centre - c).norm(), 0.0, 1e-6);
  EXPECT_EQ(f[kFeatPoints], 8.0f);
  EXPECT_NEAR(f[kFeatWidth], (p.front() - p.back()).norm(), 1e-6);
  EXPECT_NEAR(f[kFeatRadius], 0.06, 1e-5);
  EXPECT_LT(f[kFeatCircularity], 1e-5);
  EXPECT_GT(f[kFeatLinearity], 0.005);
  EXPECT_GT(f[kFeatBulge], 0.01);  // bulges towards the laser
  EXPECT_GT(f[kFeatCentreBehind], 0.0f);  // the centre lies behind the surface
  EXPECT_NEAR(f[kFeatMeanCurvature], 1.0 / 0.06, 0.1);
  EXPECT_NEAR(f[kFeatDistance], (c + 0.06 * 0.8 * (-c.normalized())).norm(), 0.03);
  EXPECT_EQ(f[kFeatOccludedLeft], 0.0f);
  EXPECT_EQ(f[kFeatOccludedRight], 1.0f);
  // A leg's centre is known to a few mm from a clean arc; the fit says so.
  EXPECT_LT(fit.centre_cov.trace(), 1e-3);
}

TEST(LegFeatures, StraightPieceIsLinearAndFlat) {
  std::vector<Eigen::Vector2d> p;
  for (int i = 0; i < 10; ++i) p.emplace_back(3.0, -0.2 + 0.04 * i);
  LegFeatures f;
  CircleFit fit;
  leg_features(p, false, false, f, fit);
  EXPECT_NEAR(f[kFeatWidth], 0.36, 1e-6);
  EXPECT_NEAR(f[kFeatBoundaryLength], 0.36, 1e-6);
  EXPECT_NEAR(f[kFeatBoundaryRegularity], 0.0, 1e-6);
  EXPECT_NEAR(f[kFeatLinearity], 0.0, 1e-6);
  EXPECT_NEAR(f[kFeatBulge], 0.0, 1e-6);
  EXPECT_NEAR(f[kFeatMeanCurvature], 0.0, 1e-6);
  EXPECT_FALSE(fit.ok);  // collinear: no circle
  EXPECT_EQ(f[kFeatRadius], static_cast<float>(kMaxFitRadius));
}

TEST(LegFeatures, TinySegmentsGiveFiniteFeatures) {
  for (int n = 1; n <= 3; ++n) {
    std::vector<Eigen::Vector2d> p;
    for (int i = 0; i < n; ++i) p.emplace_back(1.0, 0.01 * i);
    if (n == 3) p[2] = p[1];  // a repeated point
    LegFeatures f;
    CircleFit fit;
    leg_features(p, true, true, f, fit);
    for (const float v : f) EXPECT_TRUE(std::isfinite(v)) << "n = " << n;
    EXPECT_EQ(f[kFeatPoints], static_cast<float>(n));
  }
}

TEST(LegForest, SeparatesSeparableDataAndVotesAsOpenCv) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<std::vector<float>> x;
  std::vector<int> y;
  for (int i = 0; i < 400; ++i) {
    std::vector<float> f(kLegFeatureCount);
    for (float& v : f) v = u(rng);
    const bool leg = i % 2 == 0;
    f[kFeatRadius] = leg ? 0.03f + 0.05f * u(rng) : 0.3f + u(rng);  // separable on one feature
    x.push_back(f);
    y.push_back(leg ? 1 : 0);
  }
  const fs::path file = train_save(x, y, "sep.yml.gz");
  const LegForest forest = LegForest::load(file, kLegFeatureCount);
  EXPECT_EQ(forest.trees(), 10u);
  const auto rt = cv::ml::RTrees::load(file.string());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double p = forest.probability(x[i]);
    EXPECT_EQ(p >= 0.5, y[i] == 1) << i << ": p " << p;
    // OpenCV's votes for class 1 over the trees.
    cv::Mat votes;
    rt->getVotes(cv::Mat(1, static_cast<int>(kLegFeatureCount), CV_32F, x[i].data()), votes, 0);
    int col = -1;
    for (int c = 0; c < votes.cols; ++c)
      if (votes.at<int>(0, c) == 1) col = c;
    ASSERT_GE(col, 0);
    EXPECT_DOUBLE_EQ(p, votes.at<int>(1, col) / 10.0) << i;
  }
}

TEST(LegForest, ModelFileErrors) {
  auto message = [](const fs::path& f, std::size_t n = kLegFeatureCount) {
    try {
      (void)LegForest::load(f, n);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("/nonexistent/leg.yml.gz").find("/nonexistent/leg.yml.gz: no such file"), std::string::npos);
  const fs::path bad = scratch("corrupt.yml");
  std::ofstream(bad) << "%YAML:1.0\n---\nopencv_ml_rtrees: [1, 2\n";
  EXPECT_NE(message(bad).find("corrupt.yml: cannot be read"), std::string::npos) << message(bad);
  const fs::path empty = scratch("empty.yml");
  std::ofstream(empty) << "%YAML:1.0\n---\nsomething: 1\n";
  const std::string m = message(empty);  // OpenCV throws or loads an untrained model, depending on the file
  EXPECT_TRUE(m.find("empty.yml: cannot be read") != std::string::npos ||
              m.find("empty.yml: not a trained OpenCV RTrees classifier") != std::string::npos)
      << m;
  // A model of 3 features for the detector's 15.
  const fs::path three = train_save({{0, 0, 0}, {1, 1, 1}, {0, 1, 0}, {1, 0, 1}}, {0, 1, 0, 1}, "three.yml", 2);
  EXPECT_NE(message(three).find("the model has 3 features, the detector computes 15"), std::string::npos)
      << message(three);
  // Hand-made nodes: a child before its parent (a cycle) is refused.
  std::vector<LegForest::Node> nodes(3);
  nodes[0] = {0.5f, 0, 1, 2, 0.0f};
  nodes[1].value = 1.0f;
  EXPECT_NO_THROW(LegForest::from_nodes(nodes, {0}, 1));
  nodes[1] = {0.5f, 0, 0, 2, 0.0f};
  EXPECT_THROW(LegForest::from_nodes(nodes, {0}, 1), ConfigError);
  EXPECT_THROW(LegForest::from_nodes(nodes, {5}, 1), ConfigError);
}

TEST(LegClassifierConfig, ErrorsNameKeyValueAndRule) {
  LegDetectorConfig c;
  c.classifier.model = "/nonexistent/forest.yml.gz";
  c.classifier.threshold = 0.0;
  c.classifier.min_points = 2;
  try {
    LegDetector d(c, 100);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("classifier.model = /nonexistent/forest.yml.gz: no such file"), std::string::npos) << m;
    EXPECT_NE(m.find("classifier.threshold = 0: must be in (0, 1]"), std::string::npos) << m;
    EXPECT_NE(m.find("classifier.min_points = 2: must be in [3, 10000]"), std::string::npos) << m;
  }
  const fs::path bad = scratch("corrupt2.yml.gz");
  std::ofstream(bad) << "not gzip at all";
  LegDetectorConfig k;
  k.classifier.model = bad.string();
  EXPECT_THROW(LegDetector(k, 100), ConfigError);
}

// A forest trained on the detector's own segments of synthetic legs and wall
// pieces finds a lone leg that no two-leg pattern accepts, and not the wall.
TEST(LegDetectorClassifier, FindsALoneLegNotAWallPiece) {
  const std::size_t beams = 768;
  const double fov = 767 * 0.3515625 * M_PI / 180.0;
  LegDetectorConfig lc;
  std::vector<std::vector<float>> x;
  std::vector<int> y;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  {
    LegDetector det(lc, beams);
    ScanPoints pts(beams);
    for (int k = 0; k < 300; ++k) {
      Scene s;
      const double r = 1.0 + 5.0 * u(rng), a = -1.5 + 3.0 * u(rng);
      const Eigen::Vector2d at(r * std::cos(a), r * std::sin(a));
      const bool leg = k % 2 == 0;
      if (leg) {
        s.discs.push_back({at, 0.05 + 0.02 * u(rng)});
      } else {
        const double len = 0.08 + 0.2 * u(rng), t = 3.0 * u(rng);
        const Eigen::Vector2d d(std::cos(t), std::sin(t));
        s.walls.push_back({at - 0.5 * len * d, at + 0.5 * len * d});
      }
      LaserScan scan = carenav::testing::make_scan(beams, fov, 11.0f);
      carenav::testing::cast(s, {}, scan, 0.005, nullptr);
      pts.fill(scan, {});
      det.detect(pts);
      for (std::size_t i = 0; i < det.segments().size(); ++i) {
        if (det.segments()[i].n < 3) continue;
        LegFeatures f;
        CircleFit fit;
        det.segment_features(pts, i, f, fit);
        x.emplace_back(f.begin(), f.end());
        y.push_back(leg ? 1 : 0);
      }
    }
  }
  lc.classifier.model = train_save(x, y, "synthetic_legs.yml.gz", 20).string();
  lc.classifier.threshold = 0.5;
  LegDetector det(lc, beams);
  ScanPoints pts(beams);
  Scene s;
  s.discs.push_back({{2.5, 0.8}, 0.06});
  s.walls.push_back({{3.0, -1.2}, {3.0, -1.08}});  // narrower than legs together: no pattern takes it
  LaserScan scan = carenav::testing::make_scan(beams, fov, 11.0f);
  carenav::testing::cast(s, {}, scan);
  pts.fill(scan, {});
  const auto d = det.detect(pts);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].pattern, LegPattern::kClassifiedLeg);
  EXPECT_GE(d[0].probability, 0.5);
  EXPECT_LT((d[0].m.z - Eigen::Vector2d(2.5, 0.8)).norm(), 0.02);  // the fitted centre, not the surface
  EXPECT_GT(d[0].m.R(0, 0), lc.classifier.sigma * lc.classifier.sigma * 0.99);
  EXPECT_EQ(det.stats().classified_legs, 1u);
  EXPECT_EQ(det.stats().classified_segments, 2u);
}

}  // namespace
}  // namespace carenav::estimation::people
