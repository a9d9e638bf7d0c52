#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <numbers>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "carenav/estimation/estimation_pipeline.hpp"


namespace carenav::estimation {
namespace {

constexpr double kPi = std::numbers::pi;

LaserScan wall_scan(int beams, double wall_x_laser, TimeNs stamp) {
  LaserScan s;
  s.stamp = stamp;
  s.angle_min = static_cast<float>(-0.75 * kPi);
  s.angle_increment = static_cast<float>(1.5 * kPi / (beams - 1));
  s.range_min = 0.05f;
  s.range_max = 30.0f;
  s.ranges.resize(static_cast<std::size_t>(beams));
  for (std::size_t i = 0; i < s.ranges.size(); ++i) {
    const double a = s.angle(i);
    // A wall across the laser's x axis; beams that miss it see nothing.
    s.ranges[i] = std::cos(a) > 0.3 ? static_cast<float>(wall_x_laser / std::cos(a))
                                    : std::numeric_limits<float>::infinity();
  }
  return s;
}

EstimationConfig config() {
  EstimationConfig c;
  c.costmap.scans_to_clear = 1;
  return c;
}

TEST(AllocationCounter, SeesAnAllocation) {
  const std::uint64_t before = carenav::testing::thread_allocations();
  std::vector<int> v;
  v.reserve(10);
  volatile int* keep = v.data();
  (void)keep;
  EXPECT_GT(carenav::testing::thread_allocations(), before);
}

TEST(EstimationPipeline, RejectsScansBeforeAPose) {
  EstimationPipeline p(config());
  EXPECT_FALSE(p.on_scan(wall_scan(1081, 2.0, 1)));
  EXPECT_EQ(p.stats().rejected_no_pose, 1u);
  p.set_initial_pose({});
  EXPECT_TRUE(p.on_scan(wall_scan(1081, 2.0, 2)));
  EXPECT_EQ(p.stats().scans_folded, 1u);
}

TEST(EstimationPipeline, FoldsTheScanAtTheLaserPose) {
  EstimationPipeline p(config());  // laser 0.2 m ahead of base_link
  p.set_initial_pose({1.0, 0.5, kPi / 2});
  ASSERT_TRUE(p.on_scan(wall_scan(1081, 1.5, 10)));
  // The wall is 1.5 m ahead of the laser, i.e. at y = 0.5 + 0.2 + 1.5 in the map.
  const ObstacleLayer& o = p.obstacles();
  EXPECT_EQ(o.occupancy_at(1.0, 2.22), Occupancy::kOccupied);
  EXPECT_EQ(o.occupancy_at(1.0, 2.1), Occupancy::kFree);
  EXPECT_EQ(o.occupancy_at(1.0, 2.3), Occupancy::kUnknown);
  // The window follows the robot, and the footprint is cleared.
  EXPECT_EQ(o.geometry().cell(1.0, 0.5), Eigen::Vector2i(80, 80));
  EXPECT_EQ(o.occupancy_at(1.0, 0.4), Occupancy::kFree);  // behind the laser, under the robot
}

TEST(EstimationPipeline, DepthPointsMarkAtTheRobotPoseAndNeverClear) {
  EstimationPipeline p(config());
  const std::vector<Eigen::Vector3f> table{{1.0f, 0.5f, 0.7f}, {1.0f, -0.5f, 0.7f}};
  EXPECT_EQ(p.on_depth_points(table, 1), 0u);  // no pose yet
  EXPECT_EQ(p.stats().depth_rejected_no_pose, 1u);
  p.set_initial_pose({2.0, 3.0, kPi / 2});
  // base_link x = 1 ahead is map +y; base_link y = +0.5 (left) is map −x.
  EXPECT_EQ(p.on_depth_points(table, 2), 2u);
  const ObstacleLayer& o = p.obstacles();
  EXPECT_EQ(o.occupancy_at(1.5, 4.0), Occupancy::kOccupied);
  EXPECT_EQ(o.occupancy_at(2.5, 4.0), Occupancy::kOccupied);
  EXPECT_EQ(o.occupancy_at(2.0, 4.0), Occupancy::kUnknown);  // between: not cleared, not marked
  // The costmap is rebuilt for the next snapshot.
  WorldSnapshot snap = p.make_snapshot_prototype();
  p.snapshot(snap);
  EXPECT_EQ(snap.costmap.cost_at(1.5, 4.0), kCostLethal);
}

TEST(EstimationPipeline, NonFiniteDepthPointsAreCountedAndSkipped) {
  EstimationPipeline p(config());
  p.set_initial_pose({});
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Eigen::Vector3f> pts{{nan, 0.0f, 0.5f}, {1.0f, 0.0f, 0.5f}, {0.0f, INFINITY, 0.5f}};
  EXPECT_EQ(p.on_depth_points(pts, 1), 1u);
  EXPECT_EQ(p.stats().depth_points_rejected, 2u);
  EXPECT_EQ(p.obstacles().occupancy_at(1.0, 0.0), Occupancy::kOccupied);
}

TEST(EstimationPipeline, ExtrapolatesThePoseToTheScanStamp) {
  EstimationConfig c = config();
  c.X_base_laser = {0.0, 0.0, 0.0};
  c.odometry.wheels = {0.1, 0.5};
  EstimationPipeline p(c);
  WheelState w;
  w.stamp = from_seconds(1.0);
  w.left_velocity = w.right_velocity = 10.0;  // 1 m/s
  ASSERT_TRUE(p.on_wheel_state(w));
  p.set_initial_pose({0.025, 0.025, 0.0});
  // The scan is 0.1 s newer than the odometry: the robot is 0.1 m further on.
  ASSERT_TRUE(p.on_scan(wall_scan(1081, 1.5, w.stamp + from_millis(100))));
  EXPECT_EQ(p.obstacles().occupancy_at(0.025 + 0.1 + 1.5 + 0.01, 0.025), Occupancy::kOccupied);
  EXPECT_EQ(p.obstacles().occupancy_at(0.025 + 1.5 + 0.01, 0.025), Occupancy::kFree);
}

TEST(EstimationPipeline, RejectsABeamCountChange) {
  EstimationPipeline p(config());
  p.set_initial_pose({});
  ASSERT_TRUE(p.on_scan(wall_scan(1081, 2.0, 1)));
  EXPECT_FALSE(p.on_scan(wall_scan(1080, 2.0, 2)));
  EXPECT_EQ(p.stats().rejected_beam_count, 1u);
  EXPECT_TRUE(p.on_scan(wall_scan(1081, 2.0, 3)));
  // More beams than the costmap's scratch can take is refused too.
  EstimationConfig c = config();
  c.costmap.max_beams = 500;
  EstimationPipeline small(c);
  small.set_initial_pose({});
  EXPECT_FALSE(small.on_scan(wall_scan(1081, 2.0, 1)));
  EXPECT_EQ(small.stats().rejected_beam_count, 1u);
}

TEST(EstimationPipeline, RejectsBadGeometryAndOldStamps) {
  EstimationPipeline p(config());
  p.set_initial_pose({});
  LaserScan s = wall_scan(1081, 2.0, 100);
  s.angle_increment = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(p.on_scan(s));
  s = wall_scan(1081, 2.0, 100);
  s.range_max = s.range_min;
  EXPECT_FALSE(p.on_scan(s));
  EXPECT_EQ(p.stats().rejected_geometry, 2u);
  ASSERT_TRUE(p.on_scan(wall_scan(1081, 2.0, 100)));
  EXPECT_FALSE(p.on_scan(wall_scan(1081, 2.0, 100)));  // same stamp
  EXPECT_FALSE(p.on_scan(wall_scan(1081, 2.0, 50)));   // backwards
  EXPECT_EQ(p.stats().rejected_stamp, 2u);
  EXPECT_EQ(p.rejected_scans(), 4u);
}

TEST(EstimationPipeline, SnapshotFillsTheCallersBuffersWithoutAllocating) {
  EstimationPipeline p(config());
  WorldSnapshot snap = p.make_snapshot_prototype();
  EXPECT_EQ(snap.people.capacity(), 64u);
  EXPECT_EQ(snap.costmap.cost.size(), 160u * 160u);
  PeopleObservation seen(64);
  seen.stamp = from_seconds(1.9);
  seen.count = 1;
  seen.people[0].id = 7;
  ASSERT_TRUE(p.on_people(seen));
  const auto* cost = snap.costmap.cost.data();
  const auto* dist = snap.costmap.distance.data();
  snap.people.push_back(PersonEstimate{});  // so that data() is the reserved buffer
  const auto* people = snap.people.data();

  p.set_initial_pose({0.3, 0.1, 0.2});
  LaserScan s = wall_scan(1081, 2.0, from_seconds(2.0));
  s.seq = 42;
  const std::uint64_t before = carenav::testing::thread_allocations();
  ASSERT_TRUE(p.on_scan(s));
  p.snapshot(snap);
  LocalisationFix f;
  f.stamp = from_seconds(2.0);
  f.X_map_base = {0.31, 0.1, 0.2};
  EXPECT_TRUE(p.on_fix(f));
  p.snapshot(snap);
  EXPECT_EQ(carenav::testing::thread_allocations(), before) << "on_scan / on_fix / snapshot allocated";

  EXPECT_EQ(snap.costmap.cost.data(), cost);
  EXPECT_EQ(snap.costmap.distance.data(), dist);
  EXPECT_EQ(snap.people.data(), people);
  ASSERT_EQ(snap.people.size(), 1u);  // the newest people observation
  EXPECT_EQ(snap.people[0].id, 7u);
  EXPECT_EQ(snap.people_stamp, from_seconds(1.9));
  EXPECT_TRUE(snap.pose_valid);
  EXPECT_EQ(snap.laser_stamp, from_seconds(2.0));
  EXPECT_EQ(snap.stamp, from_seconds(2.0));
  EXPECT_EQ(snap.scan_seq, 42u);
  EXPECT_NEAR(snap.X_map_base.x, p.pose().X_map_base().x, 1e-12);
  EXPECT_TRUE(snap.pose_cov == p.pose().covariance());
  EXPECT_EQ(snap.costmap.cost, p.obstacles().costmap().cost);
  EXPECT_DOUBLE_EQ(snap.costmap.geometry.origin_x, p.obstacles().geometry().origin_x);
}

TEST(EstimationPipeline, ASequenceOfScansDoesNotAllocate) {
  EstimationPipeline p(config());
  WorldSnapshot snap = p.make_snapshot_prototype();
  p.set_initial_pose({});
  WheelState w;
  ASSERT_TRUE(p.on_wheel_state(w));
  LaserScan s = wall_scan(1081, 2.0, 0);
  const std::uint64_t before = carenav::testing::thread_allocations();
  for (int k = 1; k <= 40; ++k) {
    w.stamp = from_millis(25 * k);
    w.left_position += 0.2;  // driving and turning: the window scrolls
    w.right_position += 0.3;
    w.left_velocity = 8.0;
    w.right_velocity = 12.0;
    ASSERT_TRUE(p.on_wheel_state(w));
    s.stamp = w.stamp;
    for (std::size_t i = 0; i < s.ranges.size(); i += 7) s.ranges[i] = static_cast<float>(1.0 + 0.01 * k);
    ASSERT_TRUE(p.on_scan(s));
    p.snapshot(snap);
  }
  EXPECT_EQ(carenav::testing::thread_allocations(), before);
}

TEST(EstimationConfig, ValidationNamesNestedKeys) {
  EstimationConfig c;
  c.costmap.resolution = 0.0;
  c.pose.max_fix_age_s = -1.0;
  c.max_people = -1;
  try {
    EstimationPipeline p(c);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("EstimationConfig: pose.max_fix_age_s = -1: must be >= 0"), std::string::npos) << what;
    EXPECT_NE(what.find("EstimationConfig: costmap.resolution = 0: must be > 0"), std::string::npos) << what;
    EXPECT_NE(what.find("max_people = -1"), std::string::npos) << what;
  }
  Validator v;
  EstimationConfig{}.validate(v);
  EXPECT_TRUE(v.ok());
}

TEST(EstimationPipeline, PeopleObservationsReachTheSnapshotNewestFirstAndAreBounded) {
  EstimationConfig c = config();
  c.max_people = 3;
  EstimationPipeline p(c);
  WorldSnapshot snap = p.make_snapshot_prototype();
  p.snapshot(snap);
  EXPECT_TRUE(snap.people.empty());  // pipeline perception: no people until the tracker lands
  EXPECT_EQ(snap.people_stamp, 0);

  PeopleObservation o(5);
  o.count = 5;  // more than max_people
  for (std::uint32_t i = 0; i < 5; ++i) {
    o.people[i].id = i + 1;
    o.people[i].p_map = {1.0 * i, 2.0};
    o.people[i].v_map = {0.5, 0.0};
  }
  o.stamp = from_seconds(3.0);
  const std::uint64_t before = carenav::testing::thread_allocations();
  ASSERT_TRUE(p.on_people(o));
  p.snapshot(snap);
  EXPECT_EQ(carenav::testing::thread_allocations(), before) << "on_people / snapshot allocated";
  ASSERT_EQ(snap.people.size(), 3u);
  EXPECT_EQ(snap.people[2].id, 3u);
  EXPECT_EQ(snap.people[2].p_map.x(), 2.0);
  EXPECT_EQ(snap.people_stamp, from_seconds(3.0));
  EXPECT_EQ(p.stats().people_truncated, 2u);

  o.stamp = from_seconds(2.0);  // older: rejected, counted, the snapshot keeps the newer
  o.count = 1;
  EXPECT_FALSE(p.on_people(o));
  EXPECT_EQ(p.stats().people_rejected_stamp, 1u);
  p.snapshot(snap);
  EXPECT_EQ(snap.people.size(), 3u);

  o.stamp = from_seconds(3.1);  // nobody in view now: the snapshot empties
  o.count = 0;
  EXPECT_TRUE(p.on_people(o));
  p.snapshot(snap);
  EXPECT_TRUE(snap.people.empty());
  EXPECT_EQ(snap.people_stamp, from_seconds(3.1));
  EXPECT_EQ(p.stats().people_observations, 2u);

  o.count = 99;  // a corrupt count never reads past the buffer
  o.stamp = from_seconds(3.2);
  EXPECT_TRUE(p.on_people(o));
  p.snapshot(snap);
  EXPECT_EQ(snap.people.size(), 3u);
}

}  // namespace
}  // namespace carenav::estimation

namespace carenav::estimation {
namespace {

/// A scan from the origin of a wall at x = 6 m with people standing in front of
/// it, each as two legs (discs of radius 0.06 m, 0.2 m apart across the beam).
LaserScan people_scan(const std::vector<Eigen::Vector2d>& people, TimeNs stamp) {
  LaserScan s = wall_scan(1081, 6.0, stamp);
  for (std::size_t i = 0; i < s.ranges.size(); ++i) {
    const Eigen::Vector2d d(std::cos(s.angle(i)), std::sin(s.angle(i)));
    for (const auto& p : people) {
      for (const double side : {-0.1, 0.1}) {
        const Eigen::Vector2d c = p + side * Eigen::Vector2d(-p.y(), p.x()).normalized();
        const double b = d.dot(c), disc = b * b - (c.squaredNorm() - 0.06 * 0.06);
        if (disc < 0.0) continue;
        const double r = b - std::sqrt(disc);
        if (r > 0.0 && r < static_cast<double>(s.ranges[i])) s.ranges[i] = static_cast<float>(r);
      }
    }
  }
  return s;
}

EstimationConfig tracking_config(int max_people) {
  EstimationConfig c = config();
  c.track_people = true;
  c.max_people = max_people;
  c.X_base_laser = {};
  c.people_tracker.beams = 1081;
  // No map here, and people who stand still would become structure in the
  // online grid within half a second.
  c.people_tracker.use_online_static_grid = false;
  return c;
}

TEST(EstimationPipeline, PeopleTrackerTracksFillTheSnapshot) {
  EstimationPipeline p(tracking_config(64));
  ASSERT_NE(p.people_tracker(), nullptr);
  WorldSnapshot snap = p.make_snapshot_prototype();
  snap.people.push_back(PersonEstimate{});  // so that data() is the reserved buffer
  const auto* people = snap.people.data();
  p.set_initial_pose({});
  std::vector<LaserScan> scans;  // one second at 40 Hz, a person walking at 0.5 m/s along y
  for (int k = 0; k < 40; ++k) {
    const double t = 0.025 * k;
    scans.push_back(people_scan({{3.0, -0.25 + 0.5 * t}}, from_seconds(1.0 + t)));
  }
  const std::uint64_t before = carenav::testing::thread_allocations();
  for (const auto& s : scans) ASSERT_TRUE(p.on_scan(s));
  p.snapshot(snap);
  EXPECT_EQ(carenav::testing::thread_allocations(), before) << "the tracker or the snapshot allocated";
  EXPECT_EQ(snap.people.data(), people);
  EXPECT_EQ(p.stats().tracker_updates, 40u);
  ASSERT_EQ(snap.people.size(), 1u);
  const PersonEstimate& e = snap.people[0];
  EXPECT_GT(e.id, 0u) << "the track's label";
  EXPECT_NEAR(e.p_map.x(), 3.0, 0.2);
  EXPECT_NEAR(e.p_map.y(), -0.25 + 0.5 * 0.975, 0.2);
  EXPECT_NEAR(e.v_map.y(), 0.5, 0.3);
  EXPECT_GT(e.weight, 0.5);
  EXPECT_LE(e.weight, 1.0);
  EXPECT_DOUBLE_EQ(e.radius, 0.25);
  EXPECT_GT(e.cov(2, 2), 0.0) << "the 4x4 covariance";
  EXPECT_EQ(snap.people_stamp, from_seconds(1.975)) << "the last scan's time";
}

// With the tracker's standing mode, a person standing still reaches the planner
// with its standing share; without it the share is 0.
TEST(EstimationPipeline, TheStandingShareReachesTheSnapshot) {
  for (const bool standing : {false, true}) {
    EstimationConfig c = tracking_config(64);
    if (standing) c.people_tracker.phd.stop_rate = 0.2;
    EstimationPipeline p(c);
    WorldSnapshot snap = p.make_snapshot_prototype();
    p.set_initial_pose({});
    for (int k = 0; k < 80; ++k) ASSERT_TRUE(p.on_scan(people_scan({{3.0, 0.5}}, from_seconds(1.0 + 0.025 * k))));
    p.snapshot(snap);
    ASSERT_EQ(snap.people.size(), 1u) << standing;
    if (standing) {
      EXPECT_GT(snap.people[0].p_standing, 0.5);
    } else {
      EXPECT_EQ(snap.people[0].p_standing, 0.0);
    }
  }
}

TEST(EstimationPipeline, MoreTracksThanMaxPeopleKeepsTheNearest) {
  EstimationPipeline p(tracking_config(2));
  WorldSnapshot snap = p.make_snapshot_prototype();
  p.set_initial_pose({});
  const std::vector<Eigen::Vector2d> crowd{{4.5, -0.3}, {2.0, -1.0}, {3.0, 1.0}};  // apart in bearing
  for (int k = 0; k < 40; ++k) ASSERT_TRUE(p.on_scan(people_scan(crowd, from_seconds(1.0 + 0.025 * k))));
  p.snapshot(snap);
  ASSERT_EQ(p.people_tracker()->tracks().size(), 3u)
      << p.people_tracker()->leg_stats().detections << " detections, " << p.people_tracker()->cluster_stats().clusters
      << " clusters";
  ASSERT_EQ(snap.people.size(), 2u);
  EXPECT_GT(p.stats().people_truncated, 0u);
  for (const auto& e : snap.people) EXPECT_LT(e.p_map.norm(), 4.0) << "the farthest one (4.5 m) is dropped";
}

TEST(EstimationPipeline, NoTrackerWithoutTrackPeople) {
  EstimationPipeline p(config());
  EXPECT_EQ(p.people_tracker(), nullptr);
  p.set_initial_pose({});
  ASSERT_TRUE(p.on_scan(people_scan({{3.0, 0.0}}, from_seconds(1.0))));
  WorldSnapshot snap = p.make_snapshot_prototype();
  p.snapshot(snap);
  EXPECT_TRUE(snap.people.empty());
}

TEST(EstimationConfig, PeopleTrackerKeysAreValidatedUnderTheirPath) {
  EstimationConfig c;
  c.people_tracker.phd.p_detect = 1.5;
  c.people_tracker.person_radius = 0.0;
  Validator v;
  c.validate(v);
  ASSERT_EQ(v.issues().size(), 2u);
  EXPECT_EQ(v.issues()[0].key, "people_tracker.person_radius");
  EXPECT_EQ(v.issues()[1].key, "people_tracker.phd.p_detect");
  // The mount is the laser's.
  c = EstimationConfig{};
  c.X_base_laser = {0.3, -0.1, 0.5};
  EXPECT_DOUBLE_EQ(c.tracker_config().laser_x, 0.3);
  EXPECT_DOUBLE_EQ(c.tracker_config().laser_y, -0.1);
  EXPECT_DOUBLE_EQ(c.tracker_config().laser_yaw, 0.5);
}

}  // namespace
}  // namespace carenav::estimation
