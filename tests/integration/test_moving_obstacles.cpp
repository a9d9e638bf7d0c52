// Perception modes and planner variants end to end (rt::Controller, deterministic
// virtual-clock mode): a person walks head-on at the robot down a corridor; gdwa-mo,
// fed by the `oracle` perception, predicts them and keeps further away than gdwa,
// which sees them only as laser marks.
#include <gtest/gtest.h>

#include <algorithm>

#include "carenav/rt/config_loader.hpp"
#include "carenav/rt/controller.hpp"
#include "scenario_util.hpp"

namespace carenav {
namespace {

using testing::TempDir;

/// The corridor of the head-on test: 24 m × 4 m, the robot in the middle (y = 2)
/// driving +x, the person walking −x at 1 m/s 0.45 m to its left: gdwa, which sees
/// them as standing legs, steers too late and touches them on every seed tried.
/// (Dead centre, both variants fail: with σv = 0.1 m/s of oracle noise the
/// predicted side flips from cycle to cycle and gdwa-mo dithers, then stops in the
/// person's way — the fallback — and a person who does not react walks into it.)
std::string head_on(std::uint64_t seed, const std::string& variant, const std::string& mode) {
  return "seed: " + std::to_string(seed) + "\n"
         "start: {x: 1.5, y: 2.0, yaw_deg: 0}\n"
         "goals: [{x: 22.0, y: 2.0}]\n"
         "duration_s: 60\n"
         "stop_on_collision: false\n"
         "people:\n"
         "  walkers:\n"
         "    - {waypoints: [[16.0, 2.45], [1.0, 2.45]], speed: 1.0}\n"
         "perception: {mode: " + mode + "}\n"
         "planner: {variant: " + variant + "}\n";
}

rt::RunResult run(const std::string& body) {
  TempDir dir("mo");
  hal::save_map_server(testing::walled_box(24.0, 4.0), dir.path() / "map.yaml");
  const auto file = testing::write_text(dir.path() / "run.yaml", testing::base_config("map.yaml", body));
  rt::Controller c(rt::load_controller_config(file));
  return c.run({});
}

TEST(MovingObstacles, GdwaMoKeepsFurtherFromAPersonWalkingHeadOnThanGdwa) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const auto mo = run(head_on(seed, "gdwa-mo", "oracle"));
    const auto plain = run(head_on(seed, "gdwa", "oracle"));
    std::printf("seed %llu: gdwa-mo %s min %.3f m, %zu collisions; gdwa %s min %.3f m, %zu collisions\n",
                static_cast<unsigned long long>(seed), rt::to_string(mo.outcome), mo.min_person_distance_m,
                mo.collisions.size(), rt::to_string(plain.outcome), plain.min_person_distance_m,
                plain.collisions.size());
    EXPECT_TRUE(mo.collisions.empty()) << "seed " << seed;
    EXPECT_EQ(mo.outcome, rt::Outcome::Goal) << "seed " << seed << ": " << rt::to_string(mo.outcome);
    EXPECT_GE(mo.min_person_distance_m, 0.1) << "seed " << seed;  // 0.24–0.28 m when written
    EXPECT_GT(mo.min_person_distance_m, plain.min_person_distance_m + 0.1) << "seed " << seed;
  }
}

TEST(MovingObstacles, OracleRunsAreDeterministic) {
  const auto a = run(head_on(5, "gdwa-mo", "oracle"));
  const auto b = run(head_on(5, "gdwa-mo", "oracle"));
  EXPECT_EQ(a.command_hash, b.command_hash);
  EXPECT_EQ(a.min_person_distance_m, b.min_person_distance_m);
  const auto c = run(head_on(6, "gdwa-mo", "oracle"));
  EXPECT_NE(a.command_hash, c.command_hash);
}

TEST(MovingObstacles, TheOracleDoesNotDisturbGdwa) {
  // gdwa ignores the people of the snapshot, and the oracle's random stream is its
  // own: the same run in either perception mode gives the same commands.
  const auto oracle = run(head_on(2, "gdwa", "oracle"));
  const auto pipeline = run(head_on(2, "gdwa", "pipeline"));
  EXPECT_EQ(oracle.command_hash, pipeline.command_hash);
}

}  // namespace
}  // namespace carenav
