// Same configuration and seed → byte-identical command stream; another seed → another.
#include <gtest/gtest.h>

#include "carenav/rt/config_loader.hpp"
#include "carenav/rt/controller.hpp"
#include "carenav/rt/report.hpp"

namespace carenav {
namespace {

rt::RunResult run_sim(std::uint64_t seed, double duration_s) {
  rt::ControllerConfig cfg = rt::load_controller_config(std::string(CARENAV_SOURCE_DIR) + "/config/sim.yaml");
  cfg.seed = seed;
  cfg.duration_s = duration_s;
  rt::Controller c(cfg);
  return c.run({});
}

TEST(Determinism, SameSeedGivesIdenticalCommandStream) {
  const auto a = run_sim(7, 20.0);
  const auto b = run_sim(7, 20.0);
  EXPECT_GT(a.planner_cycles, 100u);
  EXPECT_EQ(a.command_hash, b.command_hash) << rt::hex64(a.command_hash) << " vs " << rt::hex64(b.command_hash);
  EXPECT_EQ(a.planner_cycles, b.planner_cycles);
  EXPECT_EQ(a.path_length_m, b.path_length_m);  // bit-identical, not just close
  ASSERT_EQ(a.recording.robot.size(), b.recording.robot.size());
  for (std::size_t i = 0; i < a.recording.robot.size(); ++i) {
    ASSERT_EQ(a.recording.robot[i].x, b.recording.robot[i].x) << "sample " << i;
    ASSERT_EQ(a.recording.robot[i].y, b.recording.robot[i].y) << "sample " << i;
  }
}

// gdwa-mo on the people tracker's tracks (`pipeline` perception): the tracker is
// in the command path now, and deterministic too.
TEST(Determinism, PeopleTrackerWithGdwaMoIsDeterministic) {
  auto run = [](std::uint64_t seed) {
    rt::ControllerConfig cfg = rt::load_controller_config(std::string(CARENAV_SOURCE_DIR) + "/config/sim.yaml");
    cfg.seed = seed;
    cfg.duration_s = 20.0;
    cfg.planner.variant = "gdwa-mo";
    rt::Controller c(cfg);
    return c.run({});
  };
  const auto a = run(3);
  const auto b = run(3);
  ASSERT_TRUE(a.people_tracker.enabled);
  EXPECT_GT(a.people_tracker.max_tracks, 0u);
  EXPECT_EQ(a.command_hash, b.command_hash) << rt::hex64(a.command_hash) << " vs " << rt::hex64(b.command_hash);
  EXPECT_EQ(a.people_tracker.phd.births, b.people_tracker.phd.births);
  EXPECT_EQ(a.people_tracker.legs.detections, b.people_tracker.legs.detections);
}

TEST(Determinism, DifferentSeedGivesDifferentCommandStream) {
  const auto a = run_sim(7, 20.0);
  const auto b = run_sim(8, 20.0);
  EXPECT_NE(a.command_hash, b.command_hash);
}

}  // namespace
}  // namespace carenav
