// The threaded runtime: the same stages on their own threads against the
// monotonic clock. Run under ThreadSanitizer by scripts/run-tests.sh.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "carenav/rt/config_loader.hpp"
#include "carenav/rt/controller.hpp"

namespace carenav {
namespace {

rt::ControllerConfig short_config(double duration_s) {
  auto cfg = rt::load_controller_config(std::string(CARENAV_SOURCE_DIR) + "/config/sim.yaml");
  cfg.duration_s = duration_s;
  // Normal scheduling in tests: a shared CI machine is no place for SCHED_FIFO.
  for (auto* t : {&cfg.runtime.planner_thread, &cfg.runtime.estimation_thread, &cfg.runtime.drive_thread,
                  &cfg.runtime.sim_thread}) {
    t->priority = 0;
  }
  return cfg;
}

TEST(Realtime, ThreadsRunAtTheirRatesAndTheRobotMoves) {
  rt::Controller c(short_config(4.0));
  rt::RunOptions o;
  o.realtime = true;
  const auto r = c.run(o);
  EXPECT_EQ(r.outcome, rt::Outcome::Timeout) << rt::to_string(r.outcome);
  EXPECT_TRUE(r.realtime);
  // 4 s at 10 Hz, give or take the start and the tail: at least 0.3 s of ramp-down,
  // then the drives are disabled over CAN (under 0.3 s more when they stand still).
  EXPECT_GE(r.planner_cycles, 38u);
  EXPECT_LE(r.planner_cycles, 52u);
  for (const auto& d : r.devices) {
    if (d.name.rfind("CAN bus", 0) == 0) {
      EXPECT_EQ(d.state, "disabled") << d.name;
    }
  }
  EXPECT_GT(r.path_length_m, 0.5);
  EXPECT_GT(r.planner_wakeup.count, 30u);
  EXPECT_TRUE(r.collisions.empty());
}

TEST(Realtime, StopRequestEndsTheRunCleanly) {
  rt::Controller c(short_config(60.0));
  std::atomic<bool> stop{false};
  rt::RunOptions o;
  o.realtime = true;
  o.stop = &stop;
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    stop.store(true);
  });
  const auto r = c.run(o);
  stopper.join();
  EXPECT_EQ(r.outcome, rt::Outcome::Stopped);
  EXPECT_LT(r.wall_time_s, 5.0);
}

}  // namespace
}  // namespace carenav
