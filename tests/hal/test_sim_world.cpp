#include "carenav/hal/sim/sim_world.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "test_helpers.hpp"

namespace carenav::hal::sim {
namespace {

constexpr TimeNs kMs = kNsPerMillisecond;

// 10 m x 6 m box of 0.05 m cells; free inside [0.05, 9.95] x [0.05, 5.95].
OccupancyGrid box() { return test::box_grid(200, 120, 0.05); }

WorldConfig quiet_config() {
  WorldConfig c;
  c.laser.noise_sigma = 0.0;
  c.laser.dropout_probability = 0.0;
  c.robot.encoder_noise = 0.0;
  c.localisation.sigma_xy = 0.0;
  c.localisation.sigma_yaw = 0.0;
  return c;
}

WheelSpeeds forward(double v, const RobotConfig& r) { return twist_to_wheels({v, 0.0}, r.wheels); }

void run(SimWorld& w, double seconds, TimeNs dt = kMs) {
  const auto n = static_cast<int>(std::llround(seconds * 1e9 / static_cast<double>(dt)));
  for (int i = 0; i < n; ++i) w.step(dt);
}

TEST(SimWorld, DrivingIntoAWallIsOneEpisode) {
  const WorldConfig cfg = quiet_config();
  SimWorld w(box(), cfg, {8.0, 3.0, 0.0}, 1);
  w.set_wheel_command(forward(1.0, cfg.robot));
  run(w, 2.0);
  w.set_wheel_command({0.0, 0.0});
  run(w, 1.0);
  ASSERT_EQ(w.collision_count(), 1u);
  ASSERT_EQ(w.collisions().size(), 1u);
  const CollisionEvent& e = w.collisions()[0];
  EXPECT_EQ(e.kind, CollisionKind::Wall);
  EXPECT_EQ(e.person_id, 0u);
  EXPECT_NEAR(e.X_map_base.x, 9.95 - 0.30, 0.002);  // first step whose footprint reaches the wall
  // Contact started after the 0.625 s ramp (0.3125 m) plus 1.3375 m at 1 m/s.
  EXPECT_NEAR(to_seconds(e.t), 0.625 + 1.3375, 0.002);
  // Backing out ends the episode; driving in again starts a second one.
  w.set_wheel_command(forward(-1.0, cfg.robot));
  run(w, 1.5);
  EXPECT_EQ(w.collision_count(), 1u);
  w.set_wheel_command(forward(1.0, cfg.robot));
  run(w, 2.5);
  EXPECT_EQ(w.collision_count(), 2u);
}

TEST(SimWorld, APersonWalkingIntoTheRobotIsOneEpisode) {
  WorldConfig cfg = quiet_config();
  WalkerConfig walker;
  walker.waypoints = {{2.0, 3.0}, {8.0, 3.0}};
  walker.speed = 1.0;
  cfg.walkers.push_back(walker);
  SimWorld w(box(), cfg, {5.0, 3.0, 0.0}, 1);
  ASSERT_EQ(w.people().size(), 1u);
  EXPECT_EQ(w.people()[0].id, 1u);
  run(w, 8.0);
  ASSERT_EQ(w.collision_count(), 1u);
  const CollisionEvent& e = w.collisions()[0];
  EXPECT_EQ(e.kind, CollisionKind::Person);
  EXPECT_EQ(e.person_id, 1u);
  EXPECT_NEAR(to_seconds(e.t), 5.0 - 0.55 - 2.0, 0.0015);  // centres 0.55 m apart
  EXPECT_NEAR(w.min_person_distance(), -0.55, 1e-3);  // walked straight through the centre
}

TEST(SimWorld, ATriggeredWalkerStartsWhenTheRobotComesWithinItsDistance) {
  WorldConfig cfg = quiet_config();
  WalkerConfig walker;
  walker.waypoints = {{4.0, 3.0}, {4.0, 4.5}};
  walker.offset = {1.0, 1.0};  // first waypoint (5, 4), 1 m beside the robot's line y = 3
  walker.speed = 1.0;
  walker.trigger_distance = 2.0;
  cfg.walkers.push_back(walker);
  SimWorld w(box(), cfg, {1.0, 3.0, 0.0}, 1);
  w.set_wheel_command(forward(1.0, cfg.robot));
  // The robot is within 2 m of (5, 4) once x >= 5 − √3, i.e. after 2.268 m: the
  // 0.625 s ramp covers 0.3125 m, the rest at 1 m/s, so at t = 2.5805 s.
  run(w, 2.5);
  EXPECT_EQ(w.people()[0].p_map, Eigen::Vector2d(5.0, 4.0));
  EXPECT_EQ(w.people()[0].v_map, Eigen::Vector2d(0.0, 0.0));
  run(w, 0.1);
  ASSERT_GE(w.people()[0].p_map.y(), 4.0);
  // 0.5 s after the trigger it has walked 0.5 m.
  run(w, 2.5805 + 0.5 - 2.6);
  EXPECT_NEAR(w.people()[0].p_map.x(), 5.0, 1e-12);
  EXPECT_NEAR(w.people()[0].p_map.y(), 4.5, 0.002);
  EXPECT_NEAR(w.people()[0].v_map.y(), 1.0, 1e-12);
  EXPECT_EQ(w.collision_count(), 0u);
}

TEST(SimWorld, CollisionStorageIsCappedButCounted) {
  WorldConfig cfg = quiet_config();
  cfg.max_collision_events = 1;
  for (double y : {2.0, 4.0}) {  // two walkers crossing the robot's position one after the other
    WalkerConfig walker;
    walker.waypoints = {{5.0, y}, {5.0, 3.0}, {5.0, 6.0 - y}};
    walker.start_delay_s = y;
    cfg.walkers.push_back(walker);
  }
  SimWorld w(box(), cfg, {5.0, 3.0, 0.0}, 1);
  run(w, 8.0, 10 * kMs);
  EXPECT_EQ(w.collision_count(), 2u);
  EXPECT_EQ(w.collisions().size(), 1u);
}

TEST(SimWorld, MinPersonDistanceForAPassingWalker) {
  WorldConfig cfg = quiet_config();
  WalkerConfig walker;
  walker.waypoints = {{1.0, 4.5}, {9.0, 4.5}};
  cfg.walkers.push_back(walker);
  SimWorld w(box(), cfg, {5.0, 3.0, 0.0}, 1);
  run(w, 8.0, 10 * kMs);
  EXPECT_EQ(w.collision_count(), 0u);
  EXPECT_NEAR(w.min_person_distance(), 1.5 - 0.25 - 0.30, 1e-4);  // sampled every 10 ms
}

TEST(SimWorld, RobotMovesAndSensorsReportIt) {
  const WorldConfig cfg = quiet_config();
  SimWorld w(box(), cfg, {2.0, 3.0, 0.0}, 1);
  w.set_wheel_command(forward(0.5, cfg.robot));
  run(w, 2.0);
  EXPECT_EQ(w.now(), 2 * kNsPerSecond);
  EXPECT_NEAR(w.robot_twist().v, 0.5, 1e-12);
  const double angle = 0.5 / 0.08;                         // rad/s
  const double wheel = 0.5 * 20.0 * std::pow(angle / 20.0, 2) + angle * (2.0 - angle / 20.0);
  const WheelState ws = w.wheel_state();
  EXPECT_NEAR(ws.left_position, wheel, 1e-9);
  EXPECT_EQ(ws.stamp, w.now());
  const LocalisationFix fix = w.localisation_fix();
  EXPECT_EQ(fix.X_map_base.x, w.robot_pose().x);
  EXPECT_NEAR(w.robot_pose().x, 2.0 + 0.08 * wheel, 1e-9);
  LaserScan scan = w.make_scan_prototype();
  w.scan(scan);
  EXPECT_EQ(scan.stamp, w.now());
  EXPECT_NEAR(scan.ranges[540], 9.95 - w.robot_pose().x - 0.2, 1e-5);
  w.scan(scan);
  EXPECT_EQ(scan.seq, 1u);
}

TEST(SimWorld, LocalisationNoiseAndCovariance) {
  WorldConfig cfg;
  cfg.localisation.sigma_xy = 0.1;
  cfg.localisation.sigma_yaw = 0.05;
  SimWorld w(box(), cfg, {5.0, 3.0, 0.2}, 3);
  double sx = 0.0, syaw = 0.0;
  constexpr int kN = 5000;
  for (int i = 0; i < kN; ++i) {
    const LocalisationFix f = w.localisation_fix();
    sx += std::pow(f.X_map_base.x - 5.0, 2);
    syaw += std::pow(f.X_map_base.yaw - 0.2, 2);
    if (i == 0) {
      EXPECT_DOUBLE_EQ(f.cov(0, 0), 0.01);
      EXPECT_DOUBLE_EQ(f.cov(1, 1), 0.01);
      EXPECT_DOUBLE_EQ(f.cov(2, 2), 0.0025);
      EXPECT_EQ(f.cov(0, 1), 0.0);
    }
  }
  EXPECT_NEAR(std::sqrt(sx / kN), 0.1, 0.005);
  EXPECT_NEAR(std::sqrt(syaw / kN), 0.05, 0.0025);
}

WorldConfig noisy_with_walkers(int walkers) {
  WorldConfig cfg;
  cfg.laser.dropout_probability = 0.01;
  for (int i = 0; i < walkers; ++i) {
    WalkerConfig walker;
    walker.waypoints = {{1.0 + 0.5 * i, 1.0}, {1.0 + 0.5 * i, 5.0}};
    walker.loop = true;
    cfg.walkers.push_back(walker);
  }
  return cfg;
}

struct Trace {
  std::vector<std::vector<float>> scans;
  std::vector<WheelState> wheels;
  std::vector<Pose2> fixes;
};

Trace record(const WorldConfig& cfg, std::uint64_t seed) {
  SimWorld w(box(), cfg, {6.0, 3.0, 0.4}, seed);
  Trace t;
  LaserScan scan = w.make_scan_prototype();
  w.set_wheel_command({3.0, 4.0});
  for (int k = 0; k < 20; ++k) {
    run(w, 0.025);
    w.scan(scan);
    t.scans.push_back(scan.ranges);
    t.wheels.push_back(w.wheel_state());
    t.fixes.push_back(w.localisation_fix().X_map_base);
  }
  return t;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i])))) return false;
  }
  return true;
}

TEST(SimWorldDeterminism, SameSeedSameRunDifferentSeedDifferentNoise) {
  const WorldConfig cfg = noisy_with_walkers(3);
  const Trace a = record(cfg, 11), b = record(cfg, 11), c = record(cfg, 12);
  for (std::size_t k = 0; k < a.scans.size(); ++k) {
    EXPECT_TRUE(same_bits(a.scans[k], b.scans[k])) << k;
    EXPECT_FALSE(same_bits(a.scans[k], c.scans[k])) << k;
    EXPECT_EQ(a.wheels[k].left_position, b.wheels[k].left_position);
    EXPECT_NE(a.wheels[k].left_position, c.wheels[k].left_position);
    EXPECT_EQ(a.fixes[k].x, b.fixes[k].x);
  }
}

TEST(SimWorldDeterminism, AddingAPersonLeavesTheSensorStreamsAlone) {
  // The third walker stays at x = 2: it occludes some beams but must not shift the noise of the others.
  const Trace two = record(noisy_with_walkers(2), 11), three = record(noisy_with_walkers(3), 11);
  for (std::size_t k = 0; k < two.scans.size(); ++k) {
    EXPECT_EQ(two.wheels[k].left_position, three.wheels[k].left_position);
    EXPECT_EQ(two.fixes[k].y, three.fixes[k].y);
    int equal = 0;
    for (std::size_t i = 0; i < two.scans[k].size(); ++i) {
      const float x = two.scans[k][i], y = three.scans[k][i];
      equal += (x == y || (std::isnan(x) && std::isnan(y))) ? 1 : 0;
    }
    EXPECT_GT(equal, 1000) << k;  // all but the beams that hit the extra person
  }
}

TEST(SimWorld, ReplayedPeopleFollowTheirTrack) {
  const auto dir = test::temp_dir();
  test::write_file(dir / "p.csv", "# test\nt_s,id,x_m,y_m\n100,5,0,0\n101,5,1,0\n102,5,2,0\n101,9,0,1\n103,9,0,2\n");
  WorldConfig cfg = quiet_config();
  ReplayConfig r;
  r.file = dir / "p.csv";
  r.translation = {3.0, 2.0};
  r.time_start_s = 100.0;
  r.time_offset_s = 1.0;
  cfg.replays.push_back(r);
  SimWorld w(box(), cfg, {8.0, 5.0, 0.0}, 1);
  ASSERT_EQ(w.people().size(), 2u);
  EXPECT_TRUE(w.people()[0].replayed);
  EXPECT_EQ(w.people()[0].source_id, 5);
  EXPECT_EQ(w.people()[1].id, 2u);
  EXPECT_FALSE(w.people()[0].active);  // track 5 spans sim time [1, 3]
  run(w, 1.5, 10 * kMs);
  const PersonState& p = w.people()[0];
  EXPECT_TRUE(p.active);
  EXPECT_NEAR((p.p_map - Eigen::Vector2d(3.5, 2.0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((p.v_map - Eigen::Vector2d(1.0, 0.0)).norm(), 0.0, 1e-9);
  EXPECT_FALSE(w.people()[1].active);  // track 9 starts at 2 s
  run(w, 2.0, 10 * kMs);
  EXPECT_FALSE(w.people()[0].active);
  EXPECT_TRUE(w.people()[1].active);
}

TEST(SimWorld, ConstructionErrors) {
  const auto dir = test::temp_dir();
  test::write_file(dir / "bad.csv", "t_s,id,x_m,y_m\n0,1,0,0\n0.4,1,x,0\n");
  WorldConfig cfg = quiet_config();
  ReplayConfig r;
  r.file = dir / "bad.csv";
  cfg.replays.push_back(r);
  test::expect_config_error([&] { SimWorld w(box(), cfg, {}, 1); }, {"bad.csv:3:", "x_m = 'x'", "must be a number"});

  test::write_file(dir / "many.csv", "t_s,id,x_m,y_m\n0,1,0,0\n0,2,0,0\n0,3,0,0\n");
  cfg.replays[0].file = dir / "many.csv";
  cfg.max_people = 2;
  test::expect_config_error([&] { SimWorld w(box(), cfg, {}, 1); }, {"max_people = 2", "exceed"});

  WorldConfig bad = quiet_config();
  bad.laser.beams = 0;
  bad.robot.max_wheel_speed = -1.0;
  test::expect_config_error([&] { SimWorld w(box(), bad, {}, 1); },
                            {"WorldConfig: laser.beams = 0: must be in [1, 100000]",
                             "WorldConfig: robot.max_wheel_speed = -1: must be > 0"});
  OccupancyGrid broken = box();
  broken.cells.pop_back();
  test::expect_config_error([&] { SimWorld w(std::move(broken), quiet_config(), {}, 1); },
                            {"map.cells.size() = 23999", "width * height"});
  test::expect_config_error([&] { SimWorld w(box(), quiet_config(), {std::nan(""), 0.0, 0.0}, 1); },
                            {"X_map_base_start", "must be finite"});
}

TEST(SimWorld, NonPositiveStepsAreIgnoredAndCounted) {
  SimWorld w(box(), quiet_config(), {5.0, 3.0, 0.0}, 1);
  w.step(0);
  w.step(-5);
  EXPECT_EQ(w.now(), 0);
  EXPECT_EQ(w.rejected_steps(), 2u);
}

}  // namespace
}  // namespace carenav::hal::sim
