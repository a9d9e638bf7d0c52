#include "carenav/hal/sim/crowd.hpp"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "carenav/hal/sim/sim_world.hpp"
#include "test_helpers.hpp"

namespace carenav::hal::sim {
namespace {

constexpr TimeNs kMs = kNsPerMillisecond;

// 10 m x 6 m box of 0.05 m cells; free inside [0.05, 9.95] x [0.05, 5.95].
OccupancyGrid box() { return test::box_grid(200, 120, 0.05); }

OccupancyGrid open_grid() {
  OccupancyGrid g;
  g.geometry = {0.05, -20.0, -20.0, 800, 800};
  g.cells.assign(g.geometry.size(), kCellFree);
  return g;
}

CrowdAgentConfig agent(Eigen::Vector2d start, Eigen::Vector2d goal, double speed = 1.0) {
  CrowdAgentConfig a;
  a.start = start;
  a.goal = goal;
  a.speed = speed;
  return a;
}

void advance(SocialForceCrowd& c, double seconds) {
  c.advance_to(c.model_time() + from_seconds(seconds), Eigen::Vector2d(1e3, 1e3), Eigen::Vector2d::Zero(), 0.3);
}

TEST(SocialForceCrowd, RepulsionOfAStandingAgentIsTheCircularPotential) {
  CrowdConfig cfg;
  const SocialForceCrowd c(cfg, open_grid());
  // v_b = 0: b = |r|, force V0/σ exp(−(|r| − radii)/σ) along r.
  const Eigen::Vector2d f = c.repulsion({1.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}, 0.0);
  EXPECT_NEAR(f.x(), 2.1 / 0.3 * std::exp(-1.0 / 0.3), 1e-12);
  EXPECT_NEAR(f.y(), 0.0, 1e-15);
  const Eigen::Vector2d g = c.repulsion({3.0, 4.0}, {3.0, 3.4}, {0.0, 0.0}, 0.0);
  EXPECT_NEAR(g.y(), 7.0 * std::exp(-2.0), 1e-12);
  // Two bodies of 0.3 m touching (centres 0.6 m apart) feel the potential's full V0/σ.
  const Eigen::Vector2d touching = c.repulsion({3.0, 4.0}, {3.0, 3.4}, {0.0, 0.0}, 0.6);
  EXPECT_NEAR(touching.y(), 7.0, 1e-12);
}

TEST(SocialForceCrowd, RepulsionOfAMovingAgentByHand) {
  CrowdConfig cfg;  // Δt = 0.4 s
  const SocialForceCrowd c(cfg, open_grid());
  // b at 0 moving +x at 1 m/s, a at (0, 0.3): r = (0, 0.3), s = 0.4, u = (−0.4, 0.3),
  // |r| + |u| = 0.8, b = ½ sqrt(0.64 − 0.16) = sqrt(0.12),
  // ∇b = 0.8 / (4 sqrt(0.12)) · ((0, 1) + (−0.8, 0.6)).
  const double b = std::sqrt(0.12);
  const double k = 7.0 * std::exp(-b / 0.3) * 0.8 / (4.0 * b);
  const Eigen::Vector2d f = c.repulsion({0.0, 0.3}, {0.0, 0.0}, {1.0, 0.0}, 0.0);
  EXPECT_NEAR(f.x(), k * -0.8, 1e-12);
  EXPECT_NEAR(f.y(), k * 1.6, 1e-12);
  // The force is minus the gradient of V = V0 exp(−b/σ): check it numerically elsewhere.
  auto potential = [&](const Eigen::Vector2d& r, const Eigen::Vector2d& step) {
    const double s = step.norm();
    const double sum = r.norm() + (r - step).norm();
    return 2.1 * std::exp(-0.5 * std::sqrt(sum * sum - s * s) / 0.3);
  };
  const double h = 1e-6;
  for (const Eigen::Vector2d& pa : {Eigen::Vector2d(0.7, -0.4), Eigen::Vector2d(-0.5, 0.9), Eigen::Vector2d(1.2, 0.2)}) {
    const Eigen::Vector2d vb(0.6, -0.8);
    const Eigen::Vector2d fa = c.repulsion(pa, {0.0, 0.0}, vb, 0.0);
    const Eigen::Vector2d step = 0.4 * vb;
    const double gx = (potential(pa + Eigen::Vector2d(h, 0), step) - potential(pa - Eigen::Vector2d(h, 0), step)) / (2 * h);
    const double gy = (potential(pa + Eigen::Vector2d(0, h), step) - potential(pa - Eigen::Vector2d(0, h), step)) / (2 * h);
    EXPECT_NEAR(fa.x(), -gx, 1e-7) << pa.transpose();
    EXPECT_NEAR(fa.y(), -gy, 1e-7) << pa.transpose();
  }
  // Beyond the cut-off (|r| − s > 20 σ) nothing.
  EXPECT_EQ(c.repulsion({7.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}, 0.0), Eigen::Vector2d::Zero());
}

TEST(SocialForceCrowd, WallForceFromTheDistanceField) {
  CrowdConfig cfg;
  cfg.agents.push_back(agent({5.0, 3.0}, {6.0, 3.0}));
  const SocialForceCrowd c(cfg, box());
  // The bottom wall's boundary is y = 0.05; (5, 0.55) lies halfway between two cell
  // centres, so the bilinear field is exact there: 0.5 m.
  EXPECT_NEAR(c.wall_distance({5.0, 0.55}), 0.5, 1e-6);
  const Eigen::Vector2d f = c.wall_force({5.0, 0.55}, 0.0);
  EXPECT_NEAR(f.y(), 10.0 / 0.2 * std::exp(-0.5 / 0.2), 1e-4);
  EXPECT_NEAR(f.x(), 0.0, 1e-9);
  // A body of 0.3 m there is 0.2 m from the wall.
  EXPECT_NEAR(c.wall_force({5.0, 0.55}, 0.3).y(), 10.0 / 0.2 * std::exp(-0.2 / 0.2), 1e-3);
  // Near the west wall it pushes east.
  const Eigen::Vector2d w = c.wall_force({0.35, 3.0}, 0.0);
  EXPECT_NEAR(w.x(), 10.0 / 0.2 * std::exp(-0.3 / 0.2), 1e-3);
  EXPECT_NEAR(c.wall_distance({0.35, 3.0}), 0.3, 1e-6);
  // Without occupied cells no wall.
  const SocialForceCrowd open(cfg, open_grid());
  EXPECT_EQ(open.wall_force({0.0, 0.0}, 0.3), Eigen::Vector2d::Zero());
  EXPECT_TRUE(std::isinf(open.wall_distance({0.0, 0.0})));
}

TEST(SocialForceCrowd, FreeAgentRelaxesToItsSpeedBySemiImplicitEuler) {
  CrowdConfig cfg;  // τ = 0.5 s, h = 0.01 s
  cfg.agents.push_back(agent({0.0, 0.0}, {30.0, 0.0}, 1.0));
  SocialForceCrowd c(cfg, open_grid());
  advance(c, 1.0);
  ASSERT_EQ(c.model_time(), kNsPerSecond);
  // v_k = 1 − 0.98^k, x_k = h Σ_{j=1..k} v_j = h (k − 0.98 (1 − 0.98^k) / 0.02).
  const double q = std::pow(0.98, 100);
  const MotionSample m = c.at(0, c.model_time());
  EXPECT_NEAR(m.v.x(), 1.0 - q, 1e-12);
  EXPECT_NEAR(m.p.x(), 0.01 * (100.0 - 0.98 * (1.0 - q) / 0.02), 1e-12);
  EXPECT_NEAR(m.p.y(), 0.0, 1e-15);
  EXPECT_NEAR(m.distance, m.p.x(), 1e-12);
  // Between internal steps the position moves on with the velocity.
  const MotionSample mid = c.at(0, c.model_time() + 4 * kMs);
  EXPECT_NEAR(mid.p.x(), m.p.x() + 0.004 * m.v.x(), 1e-12);
  // The speed never exceeds max_speed_factor × speed and settles at the preferred speed.
  advance(c, 5.0);
  EXPECT_NEAR(c.at(0, c.model_time()).v.x(), 1.0, 1e-4);
}

TEST(SocialForceCrowd, StartDelayStopReturnAndLoop) {
  CrowdConfig cfg;
  CrowdAgentConfig stop = agent({0.0, 0.0}, {3.0, 0.0});
  stop.start_delay_s = 2.0;
  CrowdAgentConfig ret = agent({0.0, 5.0}, {3.0, 5.0});
  ret.then = CrowdGoalAction::Return;
  CrowdAgentConfig loop = agent({0.0, 10.0}, {3.0, 10.0});
  loop.then = CrowdGoalAction::Loop;
  cfg.agents = {stop, ret, loop};
  SocialForceCrowd c(cfg, open_grid());
  advance(c, 2.0);
  EXPECT_EQ(c.at(0, c.model_time()).p, Eigen::Vector2d(0.0, 0.0));  // still waiting
  EXPECT_GT(c.at(1, c.model_time()).p.x(), 1.0);
  double loop_min = 1e9, loop_max = -1e9;
  int loop_turns = 0;
  double last_vx = 1.0;
  for (int k = 0; k < 3000; ++k) {  // 30 s
    advance(c, 0.01);
    const MotionSample l = c.at(2, c.model_time());
    if (k > 500) {
      loop_min = std::min(loop_min, l.p.x());
      loop_max = std::max(loop_max, l.p.x());
    }
    if ((l.v.x() > 0) != (last_vx > 0)) ++loop_turns;
    last_vx = l.v.x();
  }
  const MotionSample s = c.at(0, c.model_time()), r = c.at(1, c.model_time());
  EXPECT_NEAR((s.p - Eigen::Vector2d(3.0, 0.0)).norm(), 0.0, 0.05);  // stopped at the goal
  EXPECT_LT(s.v.norm(), 0.01);
  EXPECT_NEAR((r.p - Eigen::Vector2d(0.0, 5.0)).norm(), 0.0, 0.05);  // went to the goal and came back
  EXPECT_LT(r.v.norm(), 0.01);
  EXPECT_GT(r.distance, 5.4);
  EXPECT_LT(loop_min, 0.4);  // back and forth between the turning points
  EXPECT_GT(loop_max, 2.6);
  EXPECT_GE(loop_turns, 6);
}

TEST(SocialForceCrowd, TwoAgentsHeadOnAvoidEachOther) {
  auto min_gap = [](double strength) {
    CrowdConfig cfg;
    cfg.repulsion_strength = strength;
    cfg.agents = {agent({-4.0, 0.0}, {4.0, 0.0}), agent({4.0, 0.1}, {-4.0, 0.1})};
    SocialForceCrowd c(cfg, open_grid());
    double gap = 1e9;
    for (int k = 0; k < 1500; ++k) {
      advance(c, 0.01);
      gap = std::min(gap, (c.at(0, c.model_time()).p - c.at(1, c.model_time()).p).norm());
    }
    EXPECT_NEAR((c.at(0, c.model_time()).p - Eigen::Vector2d(4.0, 0.0)).norm(), 0.0, 0.1);
    EXPECT_NEAR((c.at(1, c.model_time()).p - Eigen::Vector2d(-4.0, 0.1)).norm(), 0.0, 0.1);
    return gap;
  };
  EXPECT_LT(min_gap(0.0), 0.11);  // without the potential they walk through each other
  EXPECT_GT(min_gap(2.1), 0.6);   // with it they step aside, their 0.3 m bodies apart, and still arrive
}

TEST(SocialForceCrowd, ResultsDoNotDependOnTheCallersStep) {
  CrowdConfig cfg;
  cfg.agents = {agent({1.0, 1.0}, {8.0, 5.0}), agent({8.0, 5.0}, {1.0, 1.2}), agent({1.0, 5.0}, {9.0, 1.0}, 1.3)};
  SocialForceCrowd a(cfg, box()), b(cfg, box());
  const Eigen::Vector2d far(100.0, 100.0), zero(0.0, 0.0);
  for (TimeNs t = kMs; t <= 7000 * kMs; t += kMs) a.advance_to(t, far, zero, 0.3);
  for (TimeNs t = 7 * kMs; t <= 7000 * kMs; t += 7 * kMs) b.advance_to(t, far, zero, 0.3);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(a.at(i, 7000 * kMs).p, b.at(i, 7000 * kMs).p) << i;
    EXPECT_EQ(a.at(i, 7000 * kMs).v, b.at(i, 7000 * kMs).v) << i;
  }
}

TEST(SocialForceCrowd, Validation) {
  CrowdConfig cfg;
  CrowdAgentConfig a = agent({0.0, std::nan("")}, {1.0, 0.0}, -1.0);
  a.start_delay_s = -1.0;
  cfg.agents.push_back(a);
  cfg.relaxation_time_s = 0.0;
  cfg.repulsion_range = 0.0;
  cfg.max_speed_factor = 0.5;
  cfg.time_step_s = 1.0;
  cfg.out_of_view_factor = 2.0;
  Validator v;
  cfg.validate(v);
  test::expect_config_error([&] { throw_if_invalid(v, "crowd"); },
                            {"agents[0].start", "agents[0].speed = -1", "agents[0].start_delay_s = -1",
                             "relaxation_time_s = 0", "repulsion.range = 0", "max_speed_factor = 0.5",
                             "time_step_s = 1", "out_of_view_factor = 2"});
}

WorldConfig quiet_config() {
  WorldConfig c;
  c.laser.noise_sigma = 0.0;
  c.laser.dropout_probability = 0.0;
  c.robot.encoder_noise = 0.0;
  c.localisation.sigma_xy = 0.0;
  c.localisation.sigma_yaw = 0.0;
  return c;
}

void run(SimWorld& w, double seconds, TimeNs dt = kMs) {
  const auto n = static_cast<int>(std::llround(seconds * 1e9 / static_cast<double>(dt)));
  for (int i = 0; i < n; ++i) w.step(dt);
}

TEST(SimWorldCrowd, AgentsAreMorePeopleAfterWalkers) {
  WorldConfig cfg = quiet_config();
  WalkerConfig w;
  w.waypoints = {{2.0, 1.0}};
  cfg.walkers.push_back(w);
  cfg.crowd.agents = {agent({1.0, 4.8}, {9.0, 4.8}), agent({9.0, 3.0}, {1.0, 3.0})};
  cfg.crowd.agents[1].radius = 0.35;
  SimWorld world(box(), cfg, {5.0, 1.5, 0.0}, 3);
  ASSERT_EQ(world.people().size(), 3u);
  EXPECT_FALSE(world.people()[0].crowd);
  const PersonState& p = world.people()[2];
  EXPECT_EQ(p.id, 3u);
  EXPECT_TRUE(p.crowd);
  EXPECT_TRUE(p.active);
  EXPECT_FALSE(p.replayed);
  EXPECT_DOUBLE_EQ(p.radius, 0.35);
  EXPECT_EQ(p.p_map, Eigen::Vector2d(9.0, 3.0));
  run(world, 2.0, 5 * kMs);
  const PersonState& q = world.people()[2];
  EXPECT_LT(q.p_map.x(), 8.0);
  EXPECT_LT(q.v_map.x(), -0.5);
  EXPECT_NEAR(q.heading_map.x(), -1.0, 0.05);
  // Legs hip_half_width (0.1 m) either side of the body across the heading (walking
  // −x, the left leg is on the −y side), swinging at most swing_amplitude along it.
  EXPECT_NEAR(q.left_leg.y(), q.p_map.y() - 0.1, 0.02);
  EXPECT_NEAR(q.right_leg.y(), q.p_map.y() + 0.1, 0.02);
  EXPECT_LE(std::abs(q.left_leg.x() - q.p_map.x()), 0.2 + 1e-9);
  EXPECT_NEAR(q.left_leg.x() - q.p_map.x(), q.p_map.x() - q.right_leg.x(), 1e-9);
}

TEST(SimWorldCrowd, TheLaserSeesAgentsAndContactsCountThem) {
  WorldConfig cfg = quiet_config();
  cfg.laser.X_base_laser = {};
  // Walks at the robot from the east along its line; the robot does not move.
  cfg.crowd.agents = {agent({9.0, 3.0}, {1.0, 3.0})};
  SimWorld world(box(), cfg, {3.0, 3.0, 0.0}, 1);
  LaserScan scan = world.make_scan_prototype();
  world.scan(scan);
  // Around straight ahead: the legs near x = 9 (5.94 m), not the wall at 9.95 (6.95 m).
  const std::size_t mid = scan.ranges.size() / 2;
  float nearest = 100.0f;
  for (std::size_t i = mid - 20; i <= mid + 20; ++i) nearest = std::min(nearest, scan.ranges[i]);
  EXPECT_NEAR(nearest, 5.94f, 0.02f);
  run(world, 8.0, 5 * kMs);
  ASSERT_GE(world.collision_count(), 1u);
  EXPECT_EQ(world.collisions()[0].kind, CollisionKind::Person);
  EXPECT_EQ(world.collisions()[0].person_id, 1u);
}

TEST(SimWorldCrowd, AgentsAvoidTheRobotOnlyWhenTheySeeIt) {
  auto gap = [](bool sees) {
    WorldConfig cfg = quiet_config();
    cfg.crowd.sees_robot = sees;
    cfg.crowd.agents = {agent({9.0, 3.1}, {1.0, 3.1})};
    SimWorld world(box(), cfg, {5.0, 3.0, 0.0}, 1);
    run(world, 14.0, 5 * kMs);
    EXPECT_EQ(world.collision_count(), sees ? 0u : 1u) << sees;
    EXPECT_LT(world.people()[0].p_map.x(), 2.0) << sees;  // and it still gets past
    return world.min_person_distance();
  };
  EXPECT_LT(gap(false), -0.4);
  EXPECT_GT(gap(true), 0.0);
}

TEST(SimWorldCrowd, AddingACrowdLeavesTheOtherPeopleAndStreamsAlone) {
  WorldConfig a = quiet_config();
  a.laser.noise_sigma = 0.01;
  a.robot.encoder_noise = 0.01;
  a.localisation.sigma_xy = 0.05;
  WalkerConfig w;
  w.waypoints = {{1.0, 1.0}, {1.0, 5.0}};
  w.loop = true;
  a.walkers = {w, w};
  a.walkers[1].offset = {0.5, 0.0};
  WorldConfig b = a;
  b.crowd.agents = {agent({8.0, 1.0}, {8.0, 5.0})};
  SimWorld wa(box(), a, {5.0, 3.0, 0.3}, 9), wb(box(), b, {5.0, 3.0, 0.3}, 9);
  wa.set_wheel_command({2.0, 3.0});
  wb.set_wheel_command({2.0, 3.0});
  for (int k = 0; k < 40; ++k) {
    run(wa, 0.025);
    run(wb, 0.025);
    EXPECT_EQ(wa.wheel_state().left_position, wb.wheel_state().left_position);
    EXPECT_EQ(wa.localisation_fix().X_map_base.x, wb.localisation_fix().X_map_base.x);
    for (std::size_t i = 0; i < 2; ++i) {
      EXPECT_EQ(wa.people()[i].p_map, wb.people()[i].p_map);
      EXPECT_EQ(wa.people()[i].left_leg, wb.people()[i].left_leg);  // same gait phase stream
    }
  }
  EXPECT_EQ(wb.people().size(), 3u);
}

TEST(SimWorldCrowd, MaxPeopleCountsTheCrowd) {
  WorldConfig cfg = quiet_config();
  cfg.crowd.agents = {agent({1.0, 1.0}, {2.0, 2.0}), agent({2.0, 1.0}, {3.0, 2.0})};
  cfg.max_people = 1;
  test::expect_config_error([&] { SimWorld w(box(), cfg, {5.0, 3.0, 0.0}, 1); }, {"max_people (1)"});
}

}  // namespace
}  // namespace carenav::hal::sim
