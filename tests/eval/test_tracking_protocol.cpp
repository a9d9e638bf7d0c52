// The tracking evaluation's scoring (bench/eval tracking_eval.hpp) on hand-made
// frames: what it adds to ClearMot/ospa (tests/tracking): annotated scans with
// nobody, one-person recall and MOTP, moving false positives, OSPA by people count
// and range ring; and the whole evaluator on a generated recording with a moving
// robot, where a frame mistake would show as misses.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include "carenav/core/validation.hpp"
#include "carenav/eval/tracking_cli.hpp"
#include "carenav/eval/tracking_eval.hpp"
#include "scratch_dir.hpp"

namespace carenav::eval {
namespace {

using tracking_metrics::LabelledPoint;
Eigen::Vector2d V(double x, double y) { return {x, y}; }

TEST(TrackingScorer, AnnotatedScanWithNobodyScoresTracksAsFalsePositives) {
  TrackingScorer s{TrackingEvalOptions{}};
  const std::vector<LabelledPoint> tracks{{1, V(2, 0)}, {2, V(4, 1)}};
  const std::vector<double> speed{0.0, 1.2};
  const TrackingFrame f = s.add({}, tracks, speed);
  EXPECT_EQ(f.mot.false_positives, 2u);
  EXPECT_EQ(f.fp_moving, 1u);  // only the walking one
  EXPECT_DOUBLE_EQ(f.ospa[0].ospa, 1.0);  // all cardinality, c = 1 m
  EXPECT_DOUBLE_EQ(f.ospa[0].cardinality, 1.0);
  EXPECT_DOUBLE_EQ(f.ospa[1].ospa, 0.75);
  TrackerRun run;
  s.finish(run);
  EXPECT_EQ(run.totals.objects, 0u);
  EXPECT_TRUE(std::isnan(run.totals.mota()));
  ASSERT_EQ(run.ospa_by_people.size(), 1u);
  EXPECT_EQ(run.ospa_by_people[0][0].frames, 1u);
}

TEST(TrackingScorer, OnePersonRecallAndMotp) {
  TrackingScorer s{TrackingEvalOptions{}};
  const std::vector<LabelledPoint> person{{42, V(3, 0)}};
  // Matched at 0.1 m, matched at 0.3 m, missed (0.8 m > gate), missed (no track).
  s.add(person, std::vector<LabelledPoint>{{5, V(3.1, 0)}}, std::vector<double>{0.0});
  s.add(person, std::vector<LabelledPoint>{{5, V(3.0, 0.3)}}, std::vector<double>{0.0});
  const TrackingFrame miss = s.add(person, std::vector<LabelledPoint>{{5, V(3.8, 0)}}, std::vector<double>{0.0});
  EXPECT_EQ(miss.mot.misses, 1u);
  EXPECT_EQ(miss.mot.false_positives, 1u);
  s.add(person, {}, {});
  TrackerRun run;
  s.finish(run);
  ASSERT_EQ(run.people.size(), 1u);
  EXPECT_EQ(run.people[0].id, 42);
  EXPECT_EQ(run.people[0].annotated, 4u);
  EXPECT_EQ(run.people[0].matched, 2u);
  EXPECT_DOUBLE_EQ(run.people[0].recall(), 0.5);
  EXPECT_NEAR(run.people[0].motp(), 0.2, 1e-12);
  EXPECT_NEAR(run.totals.motp(), 0.2, 1e-12);
}

TEST(TrackingScorer, IdSwitchIsFlaggedOnTheMatchAndPerPersonCountsFollowTheMatches) {
  TrackingScorer s{TrackingEvalOptions{}};
  const std::vector<LabelledPoint> two{{1, V(1, 0)}, {2, V(1, 2)}};
  s.add(two, std::vector<LabelledPoint>{{10, V(1, 0.1)}, {11, V(1, 2.1)}}, std::vector<double>{0, 0});
  // Track 10 dies, track 12 takes person 1 over: one switch; person 2 unmatched.
  const TrackingFrame f = s.add(two, std::vector<LabelledPoint>{{12, V(1, -0.1)}}, std::vector<double>{0});
  EXPECT_EQ(f.mot.id_switches, 1u);
  EXPECT_EQ(f.mot.misses, 1u);
  TrackerRun run;
  s.finish(run);
  ASSERT_EQ(run.people.size(), 2u);
  EXPECT_EQ(run.people[0].matched, 2u);
  EXPECT_EQ(run.people[1].matched, 1u);
  EXPECT_EQ(run.totals.id_switches, 1u);
  EXPECT_NEAR(run.totals.mota(), 1.0 - 2.0 / 4.0, 1e-12);
}

TEST(TrackingScorer, OspaByPeopleAndByRange) {
  TrackingScorer s{TrackingEvalOptions{}};
  // Near person tracked exactly, far person (12 m) missed: near ring 0, far ring c.
  s.add(std::vector<LabelledPoint>{{1, V(1, 0)}, {2, V(12, 0)}}, std::vector<LabelledPoint>{{7, V(1, 0)}},
        std::vector<double>{0});
  // One person at 4 m, track 0.5 m off: ring 3–6 m gets 0.5.
  s.add(std::vector<LabelledPoint>{{1, V(4, 0)}}, std::vector<LabelledPoint>{{7, V(4.5, 0)}}, std::vector<double>{0});
  TrackerRun run;
  s.finish(run);
  ASSERT_EQ(run.ospa_by_people.size(), 3u);
  EXPECT_EQ(run.ospa_by_people[0][0].frames, 0u);
  EXPECT_NEAR(run.ospa_by_people[1][0].ospa, 0.5, 1e-12);
  EXPECT_NEAR(run.ospa_by_people[2][0].ospa, 0.5, 1e-12);  // (0 + 1) / 2
  EXPECT_NEAR(run.ospa_by_people[2][0].cardinality, 0.5, 1e-12);
  ASSERT_EQ(run.ospa_by_range.size(), 4u);
  EXPECT_EQ(run.ospa_by_range[0][0].frames, 1u);
  EXPECT_NEAR(run.ospa_by_range[0][0].ospa, 0.0, 1e-12);
  EXPECT_EQ(run.ospa_by_range[1][0].frames, 1u);
  EXPECT_NEAR(run.ospa_by_range[1][0].ospa, 0.5, 1e-12);
  EXPECT_EQ(run.ospa_by_range[2][0].frames, 0u);
  EXPECT_TRUE(std::isnan(run.ospa_by_range[2][0].ospa));
  EXPECT_NEAR(run.ospa_by_range[3][0].ospa, 1.0, 1e-12);
  EXPECT_NEAR(run.ospa[0].ospa, 0.5, 1e-12);
}

/// A recording generated here: the robot drives and turns, the laser is mounted
/// off-centre and rotated, one person walks in the odometry frame with two legs;
/// a wall closes the scene. Annotations in the laser frame, as the format says.
class GeneratedRecording : public test_support::ScratchDirTest {
 protected:
  GeneratedRecording() : ScratchDirTest("carenav_trk_generated") {}
  void SetUp() override {
    const int beams = 541, scans = 120;
    const double amin = -std::numbers::pi * 0.75, inc = 1.5 * std::numbers::pi / (beams - 1), dt = 0.1;
    const Pose2 mount{0.4, -0.2, 0.5};
    std::ofstream g(dir_ / "scan_geometry.txt");
    g << "frame_id: laser\nnum_ranges: " << beams << "\nangle_min: " << amin << "\nangle_increment: " << inc
      << "\nrange_min: 0.05\nrange_max: 20\nscan_time: 0.1\n";
    std::ofstream f(dir_ / "frames.txt");
    f << "parent child x y z qx qy qz qw roll pitch yaw\nbase_link laser 0.4 -0.2 0 0 0 0 1 0 0 0.5\n";
    std::ofstream o(dir_ / "odom.csv");
    o << "t_s,stamp_s,x,y,yaw,vx,wz\n";
    auto base = [](double t) { return Pose2{10.0 + 0.4 * t, 5.0 + 0.1 * t * t, 0.3 + 0.15 * t}; };
    for (int k = -2; k <= scans * 10 + 2; ++k) {
      const double t = 0.01 * k;
      const Pose2 X = base(t);
      o << 100.0 + t << "," << 100.0 + t << "," << X.x << "," << X.y << "," << X.yaw << ",0,0\n";
    }
    std::ofstream s(dir_ / "scans.csv");
    s << "t_s,stamp_s";
    for (int b = 0; b < beams; ++b) s << ",r" << b;
    s << "\n";
    std::ofstream p(dir_ / "people_gt.csv");
    p << "t_s,id,x,y,frame,scan_index\n";
    std::ofstream a(dir_ / "annotated_scans.csv");
    a << "scan_index\n";
    for (int i = 0; i < scans; ++i) {
      const double t = dt * i;
      const Pose2 X_odom_laser = base(t).compose(mount);
      // Person walking at 0.8 m/s, legs ±0.12 m apart across the walking direction, swinging.
      const Eigen::Vector2d c(13.0 + 0.8 * t * 0.6, 8.0 - 0.8 * t * 0.8);
      const Eigen::Vector2d along(0.6, -0.8), across(0.8, 0.6);
      const double swing = 0.15 * std::sin(2.0 * std::numbers::pi * 0.9 * t);
      const Eigen::Vector2d legs[2] = {c + 0.12 * across + swing * along, c - 0.12 * across - swing * along};
      s << 100.0 + t + 0.05 << "," << 100.0 + t;
      for (int b = 0; b < beams; ++b) {
        const double ang = X_odom_laser.yaw + amin + inc * b;
        const Eigen::Vector2d o0(X_odom_laser.x, X_odom_laser.y), d(std::cos(ang), std::sin(ang));
        double r = 15.0;  // a circular wall around the scene, 15 m from the laser
        for (const auto& l : legs) {
          const Eigen::Vector2d q = l - o0;
          const double tc = q.dot(d), h2 = q.squaredNorm() - tc * tc, rr = 0.06 * 0.06;
          if (tc > 0 && h2 < rr) r = std::min(r, tc - std::sqrt(rr - h2));
        }
        s << "," << std::round(r * 1000.0) / 1000.0;
      }
      s << "\n";
      a << i << "\n";
      if (i >= 10) {  // the first second: listed as annotated with nobody clicked, so its tracks are FPs
        const Eigen::Vector2d pl = X_odom_laser.inverse_transform(c);
        p << 100.0 + t + 0.05 << ",1," << pl.x() << "," << pl.y() << ",laser," << i << "\n";
      }
    }
  }
};

TEST_F(GeneratedRecording, TrackersFollowThePersonThroughTheFrames) {
  const TrackingDataset d = load_tracking_dataset(dir_);
  ASSERT_TRUE(d.has_odom());
  ASSERT_EQ(d.annotated_scans.size(), 120u);
  const DatasetRun r = evaluate_tracking(d, read_tracking_config({}), TrackingEvalOptions{});
  EXPECT_EQ(r.frame, "odom");
  ASSERT_EQ(r.trackers.size(), 3u);
  for (const TrackerRun& t : r.trackers) {
    SCOPED_TRACE(estimation::people::to_string(t.mode));
    EXPECT_EQ(t.scans, 120u);
    EXPECT_EQ(t.frames.size(), 120u);
    EXPECT_EQ(t.totals.objects, 110u);
    ASSERT_EQ(t.people.size(), 1u);
    // A frame mistake (mount, odometry, annotation frame) leaves nothing inside the
    // 0.75 m gate; every tracker must follow the person for a good part of the run.
    EXPECT_GT(t.people[0].recall(), 0.3);
    EXPECT_LT(t.totals.motp(), 0.3);
    EXPECT_LE(t.totals.id_switches, 2u);
    if (t.mode == TrackerMode::kPhdLegs) {  // leg detections centre on the person
      EXPECT_GT(t.people[0].recall(), 0.8);
      EXPECT_LT(t.totals.motp(), 0.1);
    }
  }
}

// --scans: the halves of a recording score disjoint frames that add up to the whole,
// and the tracker still runs over every scan (the second half starts with tracks).
TEST_F(GeneratedRecording, ScoredSpansPartitionTheAnnotatedScans) {
  const TrackingDataset d = load_tracking_dataset(dir_);
  TrackingEvalOptions all, first, second;
  all.trackers = first.trackers = second.trackers = {TrackerMode::kPhdLegs};
  first.score_first = 0;
  first.score_last = 59;
  second.score_first = 60;
  second.score_last = 119;
  const TrackerRun wa = evaluate_tracking(d, read_tracking_config({}), all).trackers.at(0);
  const TrackerRun w1 = evaluate_tracking(d, read_tracking_config({}), first).trackers.at(0);
  const TrackerRun w2 = evaluate_tracking(d, read_tracking_config({}), second).trackers.at(0);
  EXPECT_EQ(w1.frames.size(), 60u);
  EXPECT_EQ(w2.frames.size(), 60u);
  EXPECT_EQ(w1.frames.back().scan, 59u);
  EXPECT_EQ(w2.frames.front().scan, 60u);
  EXPECT_EQ(w1.scans, 120u);
  EXPECT_EQ(w2.scans, 120u);
  EXPECT_EQ(w1.totals.objects, 50u);  // annotations from scan 10 on
  EXPECT_EQ(w2.totals.objects, 60u);
  EXPECT_EQ(w1.totals.matches + w2.totals.matches, wa.totals.matches);
  EXPECT_EQ(w1.totals.false_positives + w2.totals.false_positives, wa.totals.false_positives);
  EXPECT_GT(w2.people.at(0).recall(), 0.9);  // tracked from the first scored scan on
}

TEST(TrackingCli, ScansOption) {
  std::string e;
  auto c = parse_tracking_args({"--scans", "133:270"}, "d", "c", e);
  ASSERT_TRUE(c) << e;
  EXPECT_EQ(c->options.score_first, 133u);
  EXPECT_EQ(c->options.score_last, 270u);
  c = parse_tracking_args({}, "d", "c", e);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->options.score_first, 0u);
  EXPECT_EQ(c->options.score_last, static_cast<std::size_t>(-1));
  for (const char* bad : {"270:133", "133", "a:b", "-1:5", "1:", ":4"}) {
    e.clear();
    EXPECT_FALSE(parse_tracking_args({"--scans", bad}, "d", "c", e)) << bad;
    EXPECT_NE(e.find("--scans: needs FROM:TO"), std::string::npos) << bad << ": " << e;
  }
}

// --sector: the benchmark scores only the bearings its launch file names
// (general_tracking_moving_*: -80 to 12 degrees in the laser frame); annotations
// and tracks outside are not scored at all.
TEST(TrackingCli, SectorOption) {
  std::string e;
  auto c = parse_tracking_args({"--sector", "-80:12"}, "d", "c", e);
  ASSERT_TRUE(c) << e;
  EXPECT_EQ(c->options.sector, TrackingEvalOptions::Sector::kGiven);
  EXPECT_EQ(scored_sector_deg(c->options, "any"), (std::array<double, 2>{-80.0, 12.0}));
  c = parse_tracking_args({"--sector", "all"}, "d", "c", e);
  ASSERT_TRUE(c) << e;
  EXPECT_FALSE(scored_sector_deg(c->options, "general_tracking_moving_1"));
  c = parse_tracking_args({}, "d", "c", e);
  ASSERT_TRUE(c) << e;
  EXPECT_EQ(c->options.sector, TrackingEvalOptions::Sector::kBenchmark);
  EXPECT_EQ(scored_sector_deg(c->options, "general_tracking_moving_1"), (std::array<double, 2>{-80.0, 12.0}));
  EXPECT_FALSE(scored_sector_deg(c->options, "demo_stationary_simple_environment"));
  for (const char* bad : {"12:-80", "-200:0", "0:181", "x:1", "5", "", "benchmarks"}) {
    e.clear();
    EXPECT_FALSE(parse_tracking_args({"--sector", bad}, "d", "c", e)) << bad;
    EXPECT_NE(e.find("--sector: needs"), std::string::npos) << bad << ": " << e;
  }
}

TEST_F(GeneratedRecording, SectorScoresOnlyTheBearingsInside) {
  const TrackingDataset d = load_tracking_dataset(dir_);
  TrackingEvalOptions all, none, half;
  all.trackers = none.trackers = half.trackers = {TrackerMode::kPhdLegs};
  none.sector = half.sector = TrackingEvalOptions::Sector::kGiven;
  std::vector<double> bearings;
  for (const auto& a : d.people) bearings.push_back(std::atan2(a.y, a.x) * 180.0 / std::numbers::pi);
  std::sort(bearings.begin(), bearings.end());
  std::size_t gap = 0;  // the widest gap between the annotations' bearings holds none of them
  for (std::size_t i = 1; i + 1 < bearings.size(); ++i)
    if (bearings[i + 1] - bearings[i] > bearings[gap + 1] - bearings[gap]) gap = i;
  ASSERT_GT(bearings[gap + 1] - bearings[gap], 2.0);
  none.sector_deg = {bearings[gap] + 0.5, bearings[gap + 1] - 0.5};
  const DatasetRun ra = evaluate_tracking(d, read_tracking_config({}), all);
  const DatasetRun rn = evaluate_tracking(d, read_tracking_config({}), none);
  EXPECT_FALSE(ra.sector_deg);
  EXPECT_EQ(ra.annotations_outside_sector, 0u);
  EXPECT_EQ(rn.annotations_outside_sector, 110u);
  EXPECT_EQ(rn.trackers.at(0).totals.objects, 0u);
  EXPECT_LT(rn.trackers.at(0).totals.false_positives, ra.trackers.at(0).totals.false_positives + 1);
  EXPECT_EQ(rn.trackers.at(0).frames.size(), ra.trackers.at(0).frames.size());  // still scored, empty
  // A window that splits the person's bearings: the scored annotations are those inside.
  half.sector_deg = {-180.0, bearings[bearings.size() / 2]};
  const DatasetRun rh = evaluate_tracking(d, read_tracking_config({}), half);
  const auto inside = static_cast<std::uint64_t>(
      std::count_if(bearings.begin(), bearings.end(), [&](double b) { return b <= half.sector_deg[1]; }));
  EXPECT_EQ(rh.trackers.at(0).totals.objects, inside);
  EXPECT_EQ(rh.annotations_outside_sector, 110u - inside);
  EXPECT_LT(rh.trackers.at(0).totals.matches, ra.trackers.at(0).totals.matches);
}

// --trace: one CSV per tracker with every stage of every scan in the laser frame.
TEST_F(GeneratedRecording, TraceWritesEveryStagePerScan) {
  const TrackingDataset d = load_tracking_dataset(dir_);
  TrackingEvalOptions o;
  o.trackers = {TrackerMode::kPhdLegsClusters};
  o.trace_dir = dir_ / "trace";
  const DatasetRun r = evaluate_tracking(d, read_tracking_config({}), o);
  std::ifstream f(o.trace_dir / ("trace_" + d.name + "_phd_legs_clusters.csv"));
  ASSERT_TRUE(f) << "no trace file";
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "scan,kind,id,x,y,value,extra");
  std::map<std::string, int> kinds;
  std::set<int> scans;
  std::map<int, std::vector<Eigen::Vector2d>> truth, tracks;
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string scan, kind, id, x, y;
    std::getline(ss, scan, ',');
    std::getline(ss, kind, ',');
    std::getline(ss, id, ',');
    std::getline(ss, x, ',');
    std::getline(ss, y, ',');
    ++kinds[kind];
    scans.insert(std::stoi(scan));
    if (kind == "truth") truth[std::stoi(scan)].emplace_back(std::stod(x), std::stod(y));
    if (kind == "track") tracks[std::stoi(scan)].emplace_back(std::stod(x), std::stod(y));
  }
  EXPECT_EQ(kinds["truth"], 110);
  EXPECT_GT(kinds["leg"], 30);
  EXPECT_GT(kinds["cluster"], 50);
  EXPECT_GT(kinds["component"], 50);
  EXPECT_GT(kinds["track"], 30);
  EXPECT_EQ(scans.size(), 120u);
  // Same frame as the scoring: an annotation with a track within the gate is a match.
  std::size_t near = 0;
  for (const auto& [s, ts] : truth) {
    for (const auto& g : ts) {
      double best = 1e9;
      for (const auto& t : tracks[s]) best = std::min(best, (t - g).norm());
      if (best < 0.75) ++near;
    }
  }
  EXPECT_EQ(near, r.trackers.at(0).totals.matches);
}

TEST_F(GeneratedRecording, SameDataAndSettingsGiveByteIdenticalJson) {
  const TrackingDataset d = load_tracking_dataset(dir_);
  const TrackingEvalOptions o;
  const std::string a = tracking_json({evaluate_tracking(d, read_tracking_config({}), o)}, o);
  const std::string b = tracking_json({evaluate_tracking(d, read_tracking_config({}), o)}, o);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.find("cpu_"), std::string::npos);  // timings live in tracking_run.json
}

class TrackingConfigFile : public test_support::ScratchDirTest {
 protected:
  TrackingConfigFile() : ScratchDirTest("carenav_trk_config") {}
  std::filesystem::path file_ = dir_ / "tracking.yaml";
  std::string error(const std::string& yaml) {
    std::ofstream(file_) << yaml;
    try {
      (void)read_tracking_config(file_);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(TrackingConfigFile, CommonKeysAndPerTrackerOverrides) {
  std::ofstream(file_) << "phd:\n  clutter_intensity: 0.5\nlegs:\n  min_points: 3\n"
                          "nn_kalman:\n  nn:\n    min_hits: 7\n  legs:\n    min_points: 4\n";
  const TrackingConfigSet s = read_tracking_config(file_);
  EXPECT_DOUBLE_EQ(s.of(TrackerMode::kPhdLegs).phd.clutter_intensity, 0.5);
  EXPECT_EQ(s.of(TrackerMode::kPhdLegsClusters).legs.min_points, 3);
  EXPECT_EQ(s.of(TrackerMode::kNnKalman).legs.min_points, 4);
  EXPECT_EQ(s.of(TrackerMode::kNnKalman).nn.min_hits, 7);
  EXPECT_EQ(s.of(TrackerMode::kPhdLegs).nn.min_hits, estimation::people::NnKalmanConfig{}.min_hits);
  EXPECT_EQ(s.of(TrackerMode::kNnKalman).mode, TrackerMode::kNnKalman);
}

TEST_F(TrackingConfigFile, TuningKeysAreRead) {
  std::ofstream(file_) << "confirm_distance: 0.4\ngrid_track_radius: 0.3\ngrid_skip_legs: true\n"
                          "single_leg_birth_weight: 0.02\nphd:\n  velocity_decay_time: 1.5\n"
                          "legs:\n  single_leg: true\n  single_leg_min_points: 5\n  single_leg_min_bulge: 0.004\n"
                          "  single_leg_max_bulge: 0.07\n  single_leg_sigma: 0.2\n";
  const TrackingConfigSet set = read_tracking_config(file_);
  const auto& c = set.of(TrackerMode::kPhdLegsClusters);
  EXPECT_DOUBLE_EQ(c.confirm_distance, 0.4);
  EXPECT_DOUBLE_EQ(c.grid_track_radius, 0.3);
  EXPECT_TRUE(c.grid_skip_legs);
  EXPECT_DOUBLE_EQ(c.single_leg_birth_weight, 0.02);
  EXPECT_DOUBLE_EQ(c.phd.velocity_decay_time, 1.5);
  EXPECT_TRUE(c.legs.single_leg);
  EXPECT_EQ(c.legs.single_leg_min_points, 5);
  EXPECT_DOUBLE_EQ(c.legs.single_leg_min_bulge, 0.004);
  EXPECT_DOUBLE_EQ(c.legs.single_leg_max_bulge, 0.07);
  EXPECT_DOUBLE_EQ(c.legs.single_leg_sigma, 0.2);
  std::ofstream(file_) << "free_cluster_fraction: 0.5\nfree_cluster_birth_weight: 0.2\nconfirm_leg_distance: 0.35\n"
                          "free_cluster_clutter_scale: 0.05\nclusters:\n  free_log_odds: 0.4\n";
  const PeopleTrackerConfig f = read_tracking_config(file_).of(TrackerMode::kPhdLegsClusters);
  EXPECT_DOUBLE_EQ(f.free_cluster_fraction, 0.5);
  EXPECT_DOUBLE_EQ(f.free_cluster_birth_weight, 0.2);
  EXPECT_DOUBLE_EQ(f.free_cluster_clutter_scale, 0.05);
  EXPECT_DOUBLE_EQ(f.clusters.free_log_odds, 0.4);
  EXPECT_DOUBLE_EQ(f.confirm_leg_distance, 0.35);
  EXPECT_NE(error("free_cluster_clutter_scale: 0\n").find("free_cluster_clutter_scale = 0"), std::string::npos)
      << error("free_cluster_clutter_scale: 0\n");
  EXPECT_NE(error("free_cluster_fraction: 1.5\n").find("free_cluster_fraction = 1.5"), std::string::npos);
  EXPECT_NE(error("confirm_distance: -1\n").find("confirm_distance = -1"), std::string::npos)
      << error("confirm_distance: -1\n");
}

TEST_F(TrackingConfigFile, BadKeysTypesAndValuesNameFileAndKey) {
  // The controller's reader (estimation.people_tracker), so the messages are its own.
  const auto has = [&](const std::string& yaml, const std::string& part) {
    const std::string e = error(yaml);
    EXPECT_NE(e.find(part), std::string::npos) << "message: " << e << "\nexpected: " << part;
  };
  has("phd:\n  clutter: 1\n", ":2: phd.clutter = clutter: unknown key");
  has("sensor:\n  x: 1\n", ":1: sensor = sensor: unknown key");
  has("legs:\n  min_points: many\n", ":2: legs.min_points = many: must be an integer");
  has("phd_legs:\n  legs:\n    bogus: 1\n", ":3: phd_legs.legs.bogus = bogus: unknown key");
  has("mode: nn_kalman\n", ":1: mode: not a key here");
  has("nn_kalman: 3\n", "nn_kalman: must be a map of overrides");
  has("phd_legs:\n  phd:\n    p_detect: 1.5\n", "(phd_legs)");
  has("phd_legs:\n  phd:\n    p_detect: 1.5\n", "phd.p_detect = 1.5");
}

}  // namespace
}  // namespace carenav::eval
