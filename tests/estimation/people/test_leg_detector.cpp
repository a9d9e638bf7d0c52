#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "carenav/estimation/people/cluster_extractor.hpp"
#include "carenav/estimation/people/leg_detector.hpp"
#include "carenav/estimation/people/static_structure.hpp"
#include "synthetic_scan.hpp"

namespace carenav::estimation::people {
namespace {

using carenav::testing::Scene;

constexpr std::size_t kBeams = 1081;
const double kFov = 270.0 * M_PI / 180.0;

std::span<const LegDetection> detect_in(const Scene& scene, LegDetector& det, ScanPoints& pts,
                                        const Pose2& X = {}) {
  LaserScan scan = carenav::testing::make_scan(kBeams, kFov);
  carenav::testing::cast(scene, X, scan);
  EXPECT_TRUE(pts.fill(scan, X));
  return det.detect(pts);
}

TEST(LegDetector, TwoLegsApartWithWallBehind) {
  Scene s;
  s.add_person({2.0, 0.5}, 0.0, 0.30);  // legs 0.3 apart across the beam
  s.walls.push_back({{4.0, -5.0}, {4.0, 5.0}});
  LegDetector det({}, kBeams);
  ScanPoints pts(kBeams);
  const auto d = detect_in(s, det, pts);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].pattern, LegPattern::kLegsApart);
  EXPECT_LT((d[0].m.z - Eigen::Vector2d(2.0, 0.5)).norm(), 0.05);
  EXPECT_GT(d[0].m.R.determinant(), 0.0);
}

TEST(LegDetector, TwoLegsApartNothingBehindInTheMapFrame) {
  Scene s;
  s.add_person({13.0, 7.0}, 0.3, 0.25);
  const Pose2 X{10.0, 5.0, 0.4};  // laser pose in the map
  LegDetector det({}, kBeams);
  ScanPoints pts(kBeams);
  const auto d = detect_in(s, det, pts, X);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].pattern, LegPattern::kLegsApart);
  EXPECT_LT((d[0].m.z - Eigen::Vector2d(13.0, 7.0)).norm(), 0.06);
}

// Single legs (optional): a lone leg is found only when enabled, with the wider
// covariance; a flat piece of leg width (a short piece of wall) has no bulge and is not.
TEST(LegDetector, SingleLegOnlyWhenEnabledAndConvex) {
  Scene s;
  s.discs.push_back({{2.0, 0.0}, 0.06});
  s.walls.push_back({{2.0, 1.0}, {2.0, 1.12}});  // flat, 0.12 m wide, facing the laser
  s.walls.push_back({{5.0, -5.0}, {5.0, 5.0}});
  ScanPoints pts(kBeams);
  LegDetector off({}, kBeams);
  EXPECT_EQ(detect_in(s, off, pts).size(), 0u);
  LegDetectorConfig c;
  c.single_leg = true;
  LegDetector on(c, kBeams);
  const auto d = detect_in(s, on, pts);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].pattern, LegPattern::kSingleLeg);
  EXPECT_LT((d[0].m.z - Eigen::Vector2d(2.0, 0.0)).norm(), 0.05);
  EXPECT_NEAR(d[0].m.R.trace(), 2.0 * c.single_leg_sigma * c.single_leg_sigma, 1e-9);
  EXPECT_EQ(on.stats().single_legs, 1u);
  // A person's two legs apart are still one legs-apart detection, not two single legs.
  Scene p;
  p.add_person({2.0, 0.5}, 0.0, 0.30);
  p.walls.push_back({{4.0, -5.0}, {4.0, 5.0}});
  const auto d2 = detect_in(p, on, pts);
  ASSERT_EQ(d2.size(), 1u);
  EXPECT_EQ(d2[0].pattern, LegPattern::kLegsApart);
}

TEST(LegDetector, SingleLegConfigIsValidated) {
  LegDetectorConfig c;
  c.single_leg_min_points = 2;
  EXPECT_THROW(LegDetector(c, kBeams), ConfigError);
  c = {};
  c.single_leg_max_bulge = c.single_leg_min_bulge;
  EXPECT_THROW(LegDetector(c, kBeams), ConfigError);
  c = {};
  c.single_leg_sigma = 0.0;
  EXPECT_THROW(LegDetector(c, kBeams), ConfigError);
}

TEST(LegDetector, LegsTogether) {
  Scene s;
  s.add_person({2.5, 0.0}, 0.0, 0.115);  // touching side by side
  s.walls.push_back({{5.0, -5.0}, {5.0, 5.0}});
  LegDetector det({}, kBeams);
  ScanPoints pts(kBeams);
  const auto d = detect_in(s, det, pts);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].pattern, LegPattern::kLegsTogether);
  EXPECT_LT((d[0].m.z - Eigen::Vector2d(2.5, 0.0)).norm(), 0.06);
}

TEST(LegDetector, OneLegPartlyHidden) {
  Scene s;
  // Walking across the beam with a long stride seen from behind: one leg behind the other.
  s.discs.push_back({{2.0, 0.0}, 0.06});
  s.discs.push_back({{2.18, 0.08}, 0.06});
  s.walls.push_back({{5.0, -5.0}, {5.0, 5.0}});
  LegDetector det({}, kBeams);
  ScanPoints pts(kBeams);
  const auto d = detect_in(s, det, pts);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].pattern, LegPattern::kOneLegHidden);
  EXPECT_LT((d[0].m.z - Eigen::Vector2d(2.09, 0.04)).norm(), 0.1);
}

TEST(LegDetector, WallsAndRoomCornersGiveNothing) {
  Scene s;
  s.add_box(-3.0, -4.0, 6.0, 5.0);
  s.walls.push_back({{1.0, 2.0}, {3.0, 2.0}});  // a free-standing panel
  s.walls.push_back({{2.0, -2.0}, {2.0, -1.0}});
  LegDetector det({}, kBeams);
  ScanPoints pts(kBeams);
  EXPECT_EQ(detect_in(s, det, pts).size(), 0u);
}

TEST(LegDetector, SeveralPeopleInARoom) {
  Scene s;
  s.add_box(-3.0, -6.0, 10.0, 6.0);
  s.add_person({2.0, 1.0}, 0.0, 0.2, 0.0);
  s.add_person({4.0, -2.0}, -0.46, 0.25, 0.0);  // legs across the beam
  s.add_person({5.0, 3.5}, 0.61, 0.115, 0.0);   // legs together
  LegDetector det({}, kBeams);
  ScanPoints pts(kBeams);
  const auto d = detect_in(s, det, pts);
  ASSERT_EQ(d.size(), 3u);
  for (const Eigen::Vector2d& truth : {Eigen::Vector2d(2.0, 1.0), Eigen::Vector2d(4.0, -2.0), Eigen::Vector2d(5.0, 3.5)}) {
    double best = 1e9;
    for (const auto& x : d) best = std::min(best, (x.m.z - truth).norm());
    EXPECT_LT(best, 0.1) << truth.transpose();
  }
}

TEST(LegDetector, InvalidBeamsAreSkippedAndCounted) {
  LaserScan scan = carenav::testing::make_scan(kBeams, kFov, 20.0f);
  Scene s;
  s.add_person({2.0, 0.0}, 0.0, 0.3);
  carenav::testing::cast(s, {}, scan);
  scan.ranges[10] = std::numeric_limits<float>::quiet_NaN();
  scan.ranges[11] = std::numeric_limits<float>::infinity();
  scan.ranges[12] = -std::numeric_limits<float>::infinity();
  scan.ranges[13] = 0.0f;
  scan.ranges[14] = 0.01f;  // below range_min
  ScanPoints pts(kBeams);
  ASSERT_TRUE(pts.fill(scan, {}));
  EXPECT_EQ(pts.counts().nan, 1u);
  EXPECT_EQ(pts.counts().inf, 2u);
  EXPECT_EQ(pts.counts().below_min, 2u);
  EXPECT_GT(pts.counts().max_range, 1000u);  // nothing but the person: the rest are no-returns
  EXPECT_EQ(pts.counts().valid + pts.counts().nan + pts.counts().inf + pts.counts().below_min +
                pts.counts().max_range,
            kBeams);
  LegDetector det({}, kBeams);
  const auto d = det.detect(pts);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_TRUE(d[0].m.z.allFinite());
  // All NaN: nothing detected, nothing crashes.
  for (auto& r : scan.ranges) r = std::numeric_limits<float>::quiet_NaN();
  ASSERT_TRUE(pts.fill(scan, {}));
  EXPECT_EQ(det.detect(pts).size(), 0u);
  // More beams than the capacity: refused.
  scan.ranges.resize(kBeams + 1, 1.0f);
  EXPECT_FALSE(pts.fill(scan, {}));
}

TEST(LegDetector, ConfigValidation) {
  LegDetectorConfig c;
  Validator ok;
  c.validate(ok);
  EXPECT_TRUE(ok.ok());
  c.leg_width_max = 0.01;  // below leg_width_min
  c.jump_distance = std::numeric_limits<double>::quiet_NaN();
  Validator bad;
  c.validate(bad);
  EXPECT_EQ(bad.issues().size(), 3u);  // leg_width_max, hidden_leg_width_min (> max), jump_distance
  EXPECT_THROW(LegDetector(c, 10), ConfigError);
}

// --- cluster module -------------------------------------------------------

TEST(Clusters, MapRemovesStructureAndKeepsPeople) {
  Scene s;
  s.add_box(-2.0, -5.0, 9.0, 5.0);
  s.walls.push_back({{3.0, 2.0}, {3.0, 3.5}});  // a cupboard side
  Scene people = s;
  people.add_person({2.0, 0.0}, 0.0);
  people.add_person({5.0, -2.5}, 0.0, 0.3, 0.2);
  StaticMapField map;
  map.set_map(carenav::testing::wall_map(s, -3.0, -6.0, 10.0, 6.0));
  ASSERT_TRUE(map.has_map());
  EXPECT_LT(map.distance({-2.0, 0.0}), 0.06);
  EXPECT_NEAR(map.distance({0.0, 0.0}), 2.0, 0.06);
  EXPECT_TRUE(std::isinf(map.distance({50.0, 0.0})));

  LaserScan scan = carenav::testing::make_scan(kBeams, kFov);
  const Pose2 X{0.0, 0.5, 0.1};
  carenav::testing::cast(people, X, scan);
  ScanPoints pts(kBeams);
  ASSERT_TRUE(pts.fill(scan, X));
  ClusterExtractor ex({}, kBeams);
  const auto cl = ex.extract(pts, &map, nullptr);
  ASSERT_EQ(cl.size(), 2u);
  EXPECT_LT((cl[0].m.z - Eigen::Vector2d(5.0, -2.5)).norm(), 0.15);  // scan order: right first
  EXPECT_LT((cl[1].m.z - Eigen::Vector2d(2.0, 0.0)).norm(), 0.15);
  EXPECT_GT(ex.stats().points_static, 500u);
  // Without static removal the walls give clusters that are too wide, but the
  // cupboard edge or corners may pass as person-sized: more than two.
  ClusterExtractor raw({}, kBeams);
  EXPECT_GE(raw.extract(pts, nullptr, nullptr).size(), 2u);
  EXPECT_GT(raw.stats().rejected_size, 0u);
}

TEST(Clusters, OnlineStaticGridLearnsWallsNotAWalker) {
  Scene room;
  room.add_box(-2.0, -4.0, 8.0, 4.0);
  OnlineStaticGridConfig gc;
  OnlineStaticGrid grid(gc);
  ClusterExtractor ex({}, kBeams);
  ScanPoints pts(kBeams);
  LaserScan scan = carenav::testing::make_scan(kBeams, kFov);
  std::span<const Cluster> cl;
  for (int k = 0; k < 60; ++k) {  // 4 s at 15 Hz, robot creeping forward
    const double t = k / 15.0;
    const Pose2 X{0.2 * t, 0.0, 0.0};
    Scene s = room;
    s.add_person({1.0 + 1.2 * t, 2.0 - 1.0 * t}, -0.7, 0.25, 0.15 * std::sin(6.0 * t));
    carenav::testing::cast(s, X, scan);
    ASSERT_TRUE(pts.fill(scan, X));
    cl = ex.extract(pts, nullptr, &grid);
    grid.integrate(pts, from_seconds(t));
  }
  const Eigen::Vector2d person(1.0 + 1.2 * 59 / 15.0, 2.0 - 59 / 15.0);
  ASSERT_EQ(cl.size(), 1u);
  EXPECT_LT((cl[0].m.z - person).norm(), 0.2);
  EXPECT_TRUE(grid.is_static(8.0, 0.0));
  EXPECT_TRUE(grid.is_static(3.0, -4.0));
  EXPECT_FALSE(grid.is_static(1.0, 2.0));  // where the walker started
  EXPECT_LT(grid.log_odds(2.0, 0.0), 0.0);  // free space seen through
  // The walker's returns lie where earlier beams passed: free space, when asked for.
  EXPECT_EQ(cl[0].free_fraction, 0.0);
  const auto with_free = ex.extract(pts, nullptr, &grid, true);
  ASSERT_EQ(with_free.size(), 1u);
  EXPECT_GT(with_free[0].free_fraction, 0.5);
}

// Beams flagged as people add no hit: a person standing still is not learnt as
// structure, while the same returns unflagged become static.
TEST(Clusters, OnlineStaticGridSkipsFlaggedBeams) {
  OnlineStaticGrid flagged({}), plain({});
  Scene s;
  s.add_person({2.0, 0.0}, 0.0, 0.25);
  ScanPoints pts(kBeams);
  LaserScan scan = carenav::testing::make_scan(kBeams, kFov);
  carenav::testing::cast(s, {}, scan);
  ASSERT_TRUE(pts.fill(scan, {}));
  std::vector<std::uint8_t> no_hit(kBeams, 0);
  for (std::size_t i = 0; i < kBeams; ++i) no_hit[i] = pts[i].valid ? 1 : 0;
  for (int k = 0; k < 40; ++k) {
    flagged.integrate(pts, from_millis(66 * k), no_hit);
    plain.integrate(pts, from_millis(66 * k));
  }
  EXPECT_TRUE(plain.is_static(1.95, 0.125));
  EXPECT_FALSE(flagged.is_static(1.95, 0.125));
}

TEST(Clusters, OnlineStaticGridRecentresAndDecays) {
  OnlineStaticGridConfig gc;
  gc.size = 10.0;
  OnlineStaticGrid grid(gc);
  Scene room;
  room.walls.push_back({{3.0, -20.0}, {3.0, 20.0}});
  ScanPoints pts(kBeams);
  LaserScan scan = carenav::testing::make_scan(kBeams, kFov);
  for (int k = 0; k < 30; ++k) {
    carenav::testing::cast(room, {}, scan);
    ASSERT_TRUE(pts.fill(scan, {}));
    grid.integrate(pts, from_millis(66 * k));
  }
  EXPECT_TRUE(grid.is_static(3.0, 0.0));
  // Laser moves 4 m along y: the window follows, the wall stays where it is.
  const Pose2 X{0.0, 4.0, 0.0};
  carenav::testing::cast(room, X, scan);
  ASSERT_TRUE(pts.fill(scan, X));
  grid.integrate(pts, from_millis(66 * 30));
  EXPECT_GE(grid.recentres(), 1u);
  EXPECT_TRUE(grid.is_static(3.0, 1.0));
  // Nothing seen for 20 s: the wall's evidence has decayed.
  for (auto& r : scan.ranges) r = scan.range_max;
  ASSERT_TRUE(pts.fill(scan, X));
  grid.integrate(pts, from_seconds(22.0));
  EXPECT_FALSE(grid.is_static(3.0, 1.0));
}

}  // namespace
}  // namespace carenav::estimation::people
