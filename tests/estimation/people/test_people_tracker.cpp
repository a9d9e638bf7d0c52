#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "carenav/estimation/people/people_tracker.hpp"
#include "synthetic_scan.hpp"

namespace carenav::estimation::people {
namespace {

using carenav::testing::Scene;
constexpr std::size_t kBeams = 1081;
const double kFov = 270.0 * M_PI / 180.0;
constexpr TimeNs kPeriod = 66'666'667;  // 15 Hz

struct World {
  Scene room;
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> people;  // start, velocity
  World() {
    room.add_box(-3.0, -5.0, 12.0, 5.0);
    room.walls.push_back({{6.0, 3.0}, {7.5, 3.0}});  // furniture
    people.push_back({{1.0, 2.0}, {0.9, -0.3}});
    people.push_back({{8.0, -3.0}, {-0.6, 0.5}});
  }
  Eigen::Vector2d at(std::size_t i, double t) const { return people[i].first + people[i].second * t; }
  Scene scene(double t) const {
    Scene s = room;
    for (std::size_t i = 0; i < people.size(); ++i) {
      const double h = std::atan2(people[i].second.y(), people[i].second.x());
      s.add_person(at(i, t), h, 0.22, 0.3 * std::sin(5.0 * t + static_cast<double>(i)));
    }
    return s;
  }
};

PeopleTrackerConfig config(TrackerMode mode) {
  PeopleTrackerConfig c;
  c.mode = mode;
  c.beams = static_cast<int>(kBeams);
  c.laser_x = 0.2;  // mounted ahead of the base centre
  return c;
}

// Runs `steps` scans of the world with the robot driving slowly; returns the last tracks.
std::vector<PersonTrack> run(PeopleTracker& tr, const World& w, int steps, bool check_labels) {
  LaserScan scan = carenav::testing::make_scan(kBeams, kFov);
  std::mt19937 rng(3);
  std::vector<std::uint32_t> labels(w.people.size(), 0);
  std::vector<PersonTrack> last;
  for (int k = 0; k < steps; ++k) {
    const double t = k * to_seconds(kPeriod);
    const Pose2 X_map_base{0.3 * t, 0.0, 0.05 * t};
    const Pose2 X_map_laser = X_map_base.compose({0.2, 0.0, 0.0});
    carenav::testing::cast(w.scene(t), X_map_laser, scan, 0.01, &rng);
    const auto out = tr.update(scan, X_map_base, k * kPeriod);
    EXPECT_EQ(tr.last_reject(), ScanReject::kNone);
    last.assign(out.begin(), out.end());
    for (const auto& x : out) {
      EXPECT_TRUE(x.p.allFinite() && x.v.allFinite() && x.cov.allFinite() && std::isfinite(x.weight));
    }
    if (check_labels && k >= 15) {
      for (std::size_t i = 0; i < w.people.size(); ++i) {
        const PersonTrack* best = nullptr;
        for (const auto& x : out)
          if ((x.p - w.at(i, t)).norm() < 0.35) best = &x;
        EXPECT_NE(best, nullptr) << "person " << i << " untracked at scan " << k;
        if (best == nullptr) continue;
        if (labels[i] == 0) labels[i] = best->label;
        EXPECT_EQ(best->label, labels[i]) << "person " << i << " changed label at scan " << k;
      }
    }
  }
  return last;
}

TEST(PeopleTracker, PhdLegsClustersWithMapTracksTwoWalkers) {
  const World w;
  PeopleTracker tr(config(TrackerMode::kPhdLegsClusters));
  tr.set_map(carenav::testing::wall_map(w.room, -4.0, -6.0, 13.0, 6.0));
  ASSERT_TRUE(tr.has_map());
  const auto last = run(tr, w, 60, true);
  EXPECT_EQ(last.size(), 2u);
  EXPECT_GT(tr.cluster_stats().points_static, 10000u);
  EXPECT_EQ(tr.stats().scans_accepted, 60u);
}

TEST(PeopleTracker, PhdLegsClustersWithOnlineGrid) {
  const World w;
  PeopleTracker tr(config(TrackerMode::kPhdLegsClusters));
  const auto last = run(tr, w, 60, true);
  EXPECT_EQ(last.size(), 2u);
}

TEST(PeopleTracker, PhdLegsOnly) {
  const World w;
  PeopleTracker tr(config(TrackerMode::kPhdLegs));
  const auto last = run(tr, w, 60, false);
  EXPECT_GE(last.size(), 2u);
}

TEST(PeopleTracker, NnKalmanBaseline) {
  const World w;
  PeopleTracker tr(config(TrackerMode::kNnKalman));
  const auto last = run(tr, w, 60, false);
  EXPECT_GE(last.size(), 2u);
  EXPECT_GT(tr.nn_stats().updates, 60u);
}

// More people than the GM-PHD may hold components for: the filter keeps the
// heaviest, still tracks most people, never emits NaN, and its statistics say so.
TEST(PeopleTracker, MorePeopleThanTheComponentCapDegradesAndSaysSo) {
  World w;
  w.people.clear();
  for (int i = 0; i < 24; ++i) {  // a 6 × 4 grid of slow walkers, 1.4 m apart
    w.people.push_back({{1.5 + 1.4 * (i % 6), -3.0 + 1.6 * (i / 6)}, {0.2, (i % 2 ? 0.1 : -0.1)}});
  }
  PeopleTrackerConfig c = config(TrackerMode::kPhdLegsClusters);
  c.phd.max_components = 12;
  PeopleTracker tr(c);
  tr.set_map(carenav::testing::wall_map(w.room, -4.0, -6.0, 13.0, 6.0));
  LaserScan scan = carenav::testing::make_scan(kBeams, kFov);
  std::mt19937 rng(5);
  std::size_t last_tracks = 0;
  for (int k = 0; k < 30; ++k) {
    const double t = k * to_seconds(kPeriod);
    carenav::testing::cast(w.scene(t), Pose2{0.2, 0.0, 0.0}, scan, 0.01, &rng);
    const auto out = tr.update(scan, Pose2{}, k * kPeriod);
    ASSERT_EQ(tr.last_reject(), ScanReject::kNone);
    for (const auto& x : out) EXPECT_TRUE(x.p.allFinite() && x.cov.allFinite() && std::isfinite(x.weight));
    last_tracks = out.size();
  }
  EXPECT_TRUE(tr.phd_stats().cap_active);
  EXPECT_GT(tr.phd_stats().capped, 0u);
  EXPECT_LE(last_tracks, 12u);
  EXPECT_GE(last_tracks, 8u);  // the heaviest components are people, still tracked
}

// legs_off_static_grid: a chair's two legs seen from a standing laser become static
// in the online grid, so a legs-only baseline stops tracking them; walkers stay.
TEST(PeopleTracker, LegsOffStaticGridDropsAStaticLegPair) {
  World w;
  w.room.discs.push_back({{2.0, -3.1}, 0.03});  // chair legs, 0.2 m apart, away from the walkers
  w.room.discs.push_back({{2.0, -2.9}, 0.03});
  const Eigen::Vector2d chair(2.0, -3.0);
  auto near_chair = [&](const std::vector<PersonTrack>& tracks) {
    for (const auto& t : tracks)
      if ((t.p - chair).norm() < 0.3) return true;
    return false;
  };
  for (const bool off : {false, true}) {
    PeopleTrackerConfig c = config(TrackerMode::kNnKalman);
    c.legs_off_static_grid = off;
    PeopleTracker tr(c);
    LaserScan scan = carenav::testing::make_scan(kBeams, kFov);
    std::vector<PersonTrack> last;
    for (int k = 0; k < 60; ++k) {
      const double t = k * to_seconds(kPeriod);
      carenav::testing::cast(w.scene(t), {0.2, 0.0, 0.0}, scan);
      const auto out = tr.update(scan, {}, k * kPeriod);
      last.assign(out.begin(), out.end());
    }
    EXPECT_EQ(near_chair(last), !off) << "legs_off_static_grid " << off;
    bool walker = false;
    for (const auto& t : last)
      for (std::size_t i = 0; i < w.people.size(); ++i)
        walker = walker || (t.p - w.at(i, 59 * to_seconds(kPeriod))).norm() < 0.35;
    EXPECT_TRUE(walker) << "legs_off_static_grid " << off;
  }
}

// confirm_distance: a track is reported only once it has travelled, so a static
// leg pair (a chair) is never a person, while the walkers are.
TEST(PeopleTracker, ConfirmDistanceWithholdsTracksThatNeverMoved) {
  World w;
  w.room.discs.push_back({{2.0, -3.1}, 0.03});
  w.room.discs.push_back({{2.0, -2.9}, 0.03});
  const Eigen::Vector2d chair(2.0, -3.0);
  // {confirm_distance, confirm_leg_distance}: with the legs rule a leg pair that
  // stands still (a standing person, or this chair) is reported again.
  for (const auto& [cd, cl] : {std::pair{0.0, 0.0}, std::pair{0.5, 0.0}, std::pair{0.5, 0.3}}) {
    SCOPED_TRACE(cl);
    PeopleTrackerConfig c = config(TrackerMode::kNnKalman);
    c.confirm_distance = cd;
    c.confirm_leg_distance = cl;
    PeopleTracker tr(c);
    LaserScan scan = carenav::testing::make_scan(kBeams, kFov);
    std::vector<PersonTrack> last;
    for (int k = 0; k < 60; ++k) {
      carenav::testing::cast(w.scene(k * to_seconds(kPeriod)), {0.2, 0.0, 0.0}, scan);
      const auto out = tr.update(scan, {}, k * kPeriod);
      last.assign(out.begin(), out.end());
    }
    bool at_chair = false, walker = false;
    for (const auto& t : last) {
      at_chair = at_chair || (t.p - chair).norm() < 0.3;
      for (std::size_t i = 0; i < w.people.size(); ++i)
        walker = walker || (t.p - w.at(i, 59 * to_seconds(kPeriod))).norm() < 0.35;
    }
    EXPECT_EQ(at_chair, cd == 0.0 || cl > 0.0) << "confirm_distance " << cd;
    EXPECT_TRUE(walker) << "confirm_distance " << cd;
    EXPECT_EQ(tr.stats().tracks_unconfirmed > 0, cd > 0.0 && cl == 0.0);
  }
  PeopleTrackerConfig bad = config(TrackerMode::kNnKalman);
  bad.confirm_distance = -1.0;
  EXPECT_THROW(PeopleTracker{bad}, ConfigError);
  bad = config(TrackerMode::kNnKalman);
  bad.grid_track_radius = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(PeopleTracker{bad}, ConfigError);
  bad = config(TrackerMode::kNnKalman);
  bad.single_leg_birth_weight = 0.0;
  EXPECT_THROW(PeopleTracker{bad}, ConfigError);
  // The free-space and leg-confirmation keys name themselves.
  auto key_of = [](auto set) {
    PeopleTrackerConfig k = config(TrackerMode::kPhdLegsClusters);
    set(k);
    Validator v;
    k.validate(v);
    return v.issues().size() == 1 ? v.issues()[0].key : std::string("?");
  };
  EXPECT_EQ(key_of([](auto& k) { k.confirm_leg_distance = -0.1; }), "confirm_leg_distance");
  EXPECT_EQ(key_of([](auto& k) { k.free_cluster_fraction = 1.5; }), "free_cluster_fraction");
  EXPECT_EQ(key_of([](auto& k) { k.free_cluster_birth_weight = 0.0; }), "free_cluster_birth_weight");
  EXPECT_EQ(key_of([](auto& k) { k.free_cluster_clutter_scale = 0.0; }), "free_cluster_clutter_scale");
  EXPECT_EQ(key_of([](auto& k) { k.clusters.free_log_odds = -1.0; }), "clusters.free_log_odds");
}

TEST(PeopleTracker, RejectsBadScansWithAReasonAndNeverEmitsNan) {
  const World w;
  PeopleTracker tr(config(TrackerMode::kPhdLegsClusters));
  LaserScan scan = carenav::testing::make_scan(kBeams, kFov);
  carenav::testing::cast(w.scene(0.0), {0.2, 0.0, 0.0}, scan);
  tr.update(scan, {}, 10 * kPeriod);
  EXPECT_EQ(tr.last_reject(), ScanReject::kNone);

  LaserScan short_scan = carenav::testing::make_scan(768, kFov);
  tr.update(short_scan, {}, 11 * kPeriod);
  EXPECT_EQ(tr.last_reject(), ScanReject::kBeamCount);
  tr.update(scan, {}, 9 * kPeriod);
  EXPECT_EQ(tr.last_reject(), ScanReject::kTimeBackwards);
  tr.update(scan, {}, 10 * kPeriod);
  EXPECT_EQ(tr.last_reject(), ScanReject::kTimeRepeated);
  tr.update(scan, {std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0}, 12 * kPeriod);
  EXPECT_EQ(tr.last_reject(), ScanReject::kBadPose);
  LaserScan broken = scan;
  broken.angle_increment = std::numeric_limits<float>::quiet_NaN();
  tr.update(broken, {}, 12 * kPeriod);
  EXPECT_EQ(tr.last_reject(), ScanReject::kBadGeometry);
  EXPECT_STREQ(to_string(ScanReject::kTimeBackwards), "timestamp earlier than the previous scan");

  // Bad beams everywhere: a third NaN, some inf, zeros and max-range.
  for (int k = 0; k < 40; ++k) {
    carenav::testing::cast(w.scene(k * 0.066), {0.2, 0.0, 0.0}, scan);
    for (std::size_t i = 0; i < kBeams; ++i) {
      if (i % 3 == 0) scan.ranges[i] = std::numeric_limits<float>::quiet_NaN();
      if (i % 7 == 0) scan.ranges[i] = std::numeric_limits<float>::infinity();
      if (i % 11 == 0) scan.ranges[i] = 0.0f;
      if (i % 13 == 0) scan.ranges[i] = scan.range_max;
    }
    for (const auto& t : tr.update(scan, {}, (13 + k) * kPeriod)) {
      EXPECT_TRUE(t.p.allFinite() && t.v.allFinite() && t.cov.allFinite() && std::isfinite(t.weight));
    }
    EXPECT_EQ(tr.last_reject(), ScanReject::kNone);
  }
  const auto& s = tr.stats();
  EXPECT_EQ(s.rejected_beam_count, 1u);
  EXPECT_EQ(s.rejected_time_backwards, 1u);
  EXPECT_EQ(s.rejected_time_repeated, 1u);
  EXPECT_EQ(s.rejected_bad_pose, 1u);
  EXPECT_EQ(s.rejected_bad_geometry, 1u);
  EXPECT_EQ(s.scans_accepted, 41u);
  EXPECT_GT(s.beams.nan, 40u * 250u);
  EXPECT_GT(s.beams.inf, 40u * 100u);
  EXPECT_GT(s.beams.below_min, 40u * 50u);
  EXPECT_GT(s.beams.max_range, 40u * 50u);
}

TEST(PeopleTracker, ConfigValidationNamesTheKey) {
  PeopleTrackerConfig c;
  c.phd.p_detect = 2.0;
  c.legs.min_points = 0;
  Validator v;
  c.validate(v);
  ASSERT_EQ(v.issues().size(), 2u);
  EXPECT_EQ(v.issues()[0].key, "legs.min_points");
  EXPECT_EQ(v.issues()[1].key, "phd.p_detect");
  EXPECT_THROW(PeopleTracker{c}, ConfigError);
  TrackerMode m{};
  EXPECT_TRUE(parse_tracker_mode("nn_kalman", m));
  EXPECT_EQ(m, TrackerMode::kNnKalman);
  EXPECT_FALSE(parse_tracker_mode("kalman", m));
}

// Free-space evidence: the laser stands in a room it has seen for a second. A
// walker too narrow for every leg pattern (one disc, 0.14 m: legs together, or one
// leg hiding the other) then walks through space the beams had passed through.
// With births from legs only it is never tracked; with free_cluster_fraction it
// is. A disc that appears beyond raytrace_range (cells never seen through) has
// free_fraction 0 and gives no birth.
TEST(PeopleTracker, FreeSpaceClustersGiveBirthsWhereBeamsHadPassed) {
  Scene room;
  room.add_box(-3.0, -6.0, 14.0, 6.0);
  const Eigen::Vector2d start(3.0, -2.0), v(0.0, 1.0);  // crosses in front of the laser at 1 m/s
  const Eigen::Vector2d far_disc(10.0, 2.0);           // 10 m: beyond raytrace_range (8 m)
  auto scene = [&](int k) {
    Scene s = room;
    if (k >= 15) {
      s.discs.push_back({start + v * ((k - 15) * to_seconds(kPeriod)), 0.07});
      s.discs.push_back({far_disc, 0.07});
    }
    return s;
  };
  for (const double fraction : {0.0, 0.5}) {
    SCOPED_TRACE(fraction);
    PeopleTrackerConfig c = config(TrackerMode::kPhdLegsClusters);
    c.laser_x = 0.0;
    c.free_cluster_fraction = fraction;
    c.free_cluster_birth_weight = 0.2;
    c.free_cluster_clutter_scale = 0.1;
    PeopleTracker tr(c);
    LaserScan scan = carenav::testing::make_scan(kBeams, kFov);
    bool walker = false, far = false;
    double walker_free = 0.0, far_free = 1.0;
    for (int k = 0; k < 45; ++k) {
      carenav::testing::cast(scene(k), {}, scan);
      const auto out = tr.update(scan, {}, k * kPeriod);
      const Eigen::Vector2d p = start + v * ((k - 15) * to_seconds(kPeriod));
      for (const auto& cl : tr.clusters()) {
        if (k == 16 && (cl.m.z - p).norm() < 0.3) walker_free = cl.free_fraction;
        if (k == 16 && (cl.m.z - far_disc).norm() < 0.3) far_free = cl.free_fraction;
      }
      if (k < 35) continue;
      for (const auto& t : out) {
        walker = walker || (t.p - p).norm() < 0.3;
        far = far || (t.p - far_disc).norm() < 0.5;
      }
    }
    if (fraction > 0.0) EXPECT_GT(walker_free, 0.99) << "the walker's first points lie on seen-through cells";
    else EXPECT_EQ(walker_free, 0.0) << "free fractions are not looked up when the option is off";
    EXPECT_LT(far_free, 1e-9) << "cells never seen through are unknown, not free";
    EXPECT_EQ(walker, fraction > 0.0);
    EXPECT_FALSE(far);
    EXPECT_EQ(tr.stats().free_clusters > 0, fraction > 0.0);
  }
}

// Zero heap allocations per scan after the first update, in every mode.
void expect_no_allocation(TrackerMode mode, bool with_map, bool legs_off_static_grid = false, bool tune = false) {
  const World w;
  PeopleTrackerConfig c = config(mode);
  c.legs_off_static_grid = legs_off_static_grid;
  if (tune) {  // every optional stage of the tuning options on
    c.legs.single_leg = true;
    c.confirm_distance = 0.3;
    c.grid_track_radius = 0.4;
    c.grid_skip_legs = true;
    c.phd.velocity_decay_time = 1.0;
    c.phd.stop_rate = 0.2;  // the standing mode doubles the predicted components
    c.free_cluster_fraction = 0.5;
    c.free_cluster_clutter_scale = 0.1;
    c.confirm_leg_distance = 0.3;
  }
  PeopleTracker tr(c);
  if (with_map) tr.set_map(carenav::testing::wall_map(w.room, -4.0, -6.0, 13.0, 6.0));
  // Scans prepared beforehand: the ray caster allocates.
  std::vector<LaserScan> scans;
  for (int k = 0; k < 80; ++k) {
    LaserScan scan = carenav::testing::make_scan(kBeams, kFov);
    carenav::testing::cast(w.scene(k * 0.066), {0.2 + 0.02 * k, 0.0, 0.0}, scan);
    if (k % 10 == 5) scan.ranges[100] = std::numeric_limits<float>::quiet_NaN();
    scans.push_back(std::move(scan));
  }
  tr.update(scans[0], {}, 0);
  const auto before = carenav::testing::thread_allocations();
  ASSERT_GT(before, 0u) << "the counting operator new is not in use";
  for (int k = 1; k < 80; ++k) tr.update(scans[static_cast<std::size_t>(k)], {0.02 * k, 0.0, 0.0}, k * kPeriod);
  tr.update(scans[1], {}, 0);  // rejected: also allocation-free
  const auto during = carenav::testing::thread_allocations() - before;
  EXPECT_EQ(during, 0u) << to_string(mode);
  EXPECT_FALSE(tr.tracks().empty());
}

TEST(PeopleTrackerAllocation, PhdLegsClustersWithMap) { expect_no_allocation(TrackerMode::kPhdLegsClusters, true); }
TEST(PeopleTrackerAllocation, PhdLegsClustersOnlineGrid) { expect_no_allocation(TrackerMode::kPhdLegsClusters, false); }
TEST(PeopleTrackerAllocation, PhdLegs) { expect_no_allocation(TrackerMode::kPhdLegs, false); }
TEST(PeopleTrackerAllocation, NnKalman) { expect_no_allocation(TrackerMode::kNnKalman, false); }
TEST(PeopleTrackerAllocation, NnKalmanLegsOffStaticGrid) { expect_no_allocation(TrackerMode::kNnKalman, false, true); }
TEST(PeopleTrackerAllocation, PhdLegsLegsOffStaticGrid) { expect_no_allocation(TrackerMode::kPhdLegs, false, true); }
TEST(PeopleTrackerAllocation, PhdLegsClustersAllOptions) {
  expect_no_allocation(TrackerMode::kPhdLegsClusters, false, true, true);
}
TEST(PeopleTrackerAllocation, NnKalmanAllOptions) { expect_no_allocation(TrackerMode::kNnKalman, false, true, true); }

}  // namespace
}  // namespace carenav::estimation::people
