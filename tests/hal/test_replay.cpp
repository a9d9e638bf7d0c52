#include "carenav/hal/sim/replay.hpp"

#include <numbers>

#include <gtest/gtest.h>

#include "test_helpers.hpp"

namespace carenav::hal::sim {
namespace {

Trajectory track() {
  Trajectory t;
  t.id = 4;
  t.t = {10.0, 10.4, 10.8, 11.2};
  t.p = {{0.0, 0.0}, {0.4, 0.0}, {0.4, 0.0}, {0.4, 0.8}};
  return t;
}

TEST(ReplayTrack, InterpolatesAndIsActiveOnlyInItsSpan) {
  ReplayConfig c;
  c.time_start_s = 10.0;  // file time 10 s → sim time 0
  ReplayTrack r(track(), c);
  EXPECT_FALSE(r.at(-0.01).active);
  MotionSample m = r.at(0.2);
  EXPECT_TRUE(m.active);
  EXPECT_NEAR((m.p - Eigen::Vector2d(0.2, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((m.v - Eigen::Vector2d(1.0, 0.0)).norm(), 0.0, 1e-12);
  m = r.at(0.6);  // standing segment: no velocity, keeps facing +x
  EXPECT_NEAR(m.v.norm(), 0.0, 1e-12);
  EXPECT_NEAR(m.heading.x(), 1.0, 1e-12);
  m = r.at(1.0);
  EXPECT_NEAR((m.p - Eigen::Vector2d(0.4, 0.4)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((m.v - Eigen::Vector2d(0.0, 2.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(m.distance, 0.8, 1e-12);
  EXPECT_TRUE(r.at(r.end_s()).active);  // last sample inclusive
  EXPECT_FALSE(r.at(1.2001).active);
  EXPECT_DOUBLE_EQ(r.start_s(), 0.0);
  EXPECT_NEAR(r.end_s(), 1.2, 1e-12);
}

TEST(ReplayTrack, RigidTransformAndTimeOffset) {
  ReplayConfig c;
  c.rotation_rad = std::numbers::pi / 2;
  c.translation = {5.0, -1.0};
  c.time_start_s = 10.4;
  c.time_offset_s = 3.0;  // file 10.4 s → sim 3 s
  ReplayTrack r(track(), c);
  EXPECT_NEAR(r.start_s(), 2.6, 1e-12);
  const MotionSample m = r.at(3.0);  // the sample (0.4, 0) rotated by 90° → (0, 0.4), then translated
  EXPECT_NEAR((m.p - Eigen::Vector2d(5.0, -0.6)).norm(), 0.0, 1e-12);
  const MotionSample m2 = r.at(2.8);  // first segment moving +x in the source → +y in the map
  EXPECT_NEAR((m2.v - Eigen::Vector2d(0.0, 1.0)).norm(), 0.0, 1e-12);
}

TEST(ReplayTrack, BackwardQueriesStillCorrect) {
  ReplayConfig c;
  c.time_start_s = 10.0;
  ReplayTrack r(track(), c);
  const Eigen::Vector2d late = r.at(1.0).p;
  EXPECT_NEAR((r.at(0.2).p - Eigen::Vector2d(0.2, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_EQ(r.at(1.0).p, late);
}

TEST(LoadReplay, SelectsIdsAndRejectsUnknownOnes) {
  const auto dir = test::temp_dir();
  test::write_file(dir / "p.csv", "t_s,id,x_m,y_m\n0,1,0,0\n0,2,1,1\n0.4,1,0.4,0\n0.4,2,1,1.4\n");
  ReplayConfig c;
  c.file = dir / "p.csv";
  EXPECT_EQ(load_replay(c).size(), 2u);
  c.ids = {2};
  const auto one = load_replay(c);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].source_id(), 2);
  c.ids = {3};
  test::expect_config_error([&] { load_replay(c); }, {"p.csv", "ids = 3", "no track"});
  c.file = dir / "missing.csv";
  test::expect_config_error([&] { load_replay(c); }, {"missing.csv", "not found"});
}

TEST(LoadReplay, WindowKeepsTheTracksThatOverlapIt) {
  const auto dir = test::temp_dir();
  // Track 1 spans [0, 2] s, track 2 [5, 6], track 3 [9, 12].
  test::write_file(dir / "p.csv",
                   "t_s,id,x_m,y_m\n0,1,0,0\n2,1,1,0\n5,2,0,0\n6,2,0,1\n9,3,0,0\n12,3,1,1\n");
  ReplayConfig c;
  c.file = dir / "p.csv";
  c.time_start_s = 2.0;
  c.window_s = 3.0;  // [2, 5]: touches track 1 at its end and track 2 at its start
  auto ids = [&] {
    std::vector<int> out;
    for (const auto& t : load_replay(c)) out.push_back(t.source_id());
    return out;
  };
  EXPECT_EQ(ids(), (std::vector<int>{1, 2}));
  c.time_start_s = 5.5;
  c.window_s = 10.0;
  EXPECT_EQ(ids(), (std::vector<int>{2, 3}));
  c.ids = {1, 3};  // with ids: those of them in the window
  EXPECT_EQ(ids(), (std::vector<int>{3}));
  c.ids.clear();
  c.window_s = 0.0;  // off: every track
  EXPECT_EQ(ids(), (std::vector<int>{1, 2, 3}));
}

TEST(ReplayConfig, Validation) {
  ReplayConfig c;
  c.window_s = -1.0;
  c.radius = 0.0;
  c.ids = {1, 1};
  Validator v("replays[1]");
  c.validate(v);
  test::expect_config_error([&] { throw_if_invalid(v, "sim.yaml"); },
                            {"replays[1].file = \"\"", "replays[1].radius = 0: must be in (0, 2) m",
                             "replays[1].ids[1] = 1: must not repeat", "replays[1].window_s = -1"});
}

}  // namespace
}  // namespace carenav::hal::sim
