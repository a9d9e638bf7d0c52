// No heap allocation after start-up in the real-time stages (DESIGN §1): every
// operator new is counted while a stage ticks, through the whole simulated run.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <unistd.h>
#include <string>

#include "allocation_counter.hpp"
#include "carenav/rt/config_loader.hpp"
#include "carenav/rt/controller.hpp"

namespace carenav {
namespace {

/// Counts allocations per stage while that stage ticks.
class CountingObserver final : public rt::StageObserver {
 public:
  void before(const rt::Stage&) override { start_ = testing::thread_allocations(); }
  void after(const rt::Stage& s) override {
    const std::uint64_t during = testing::thread_allocations() - start_;  // before the map may allocate
    auto& e = per_stage_[s.name()];
    e.allocations += during;
    ++e.ticks;
  }
  struct Entry {
    std::uint64_t allocations = 0, ticks = 0;
  };
  std::map<std::string, Entry> per_stage_;

 private:
  std::uint64_t start_ = 0;
};

TEST(Allocation, HookCountsAllocations) {
  // The hook must see an allocation, or the test below proves nothing.
  testing::AllocationScope scope;
  auto* p = new std::string(100, 'x');
  const auto seen = scope.count();
  delete p;
  EXPECT_GT(seen, 0u);
}

void expect_no_allocation_after_start(rt::ControllerConfig cfg, const std::filesystem::path& log = {},
                                      rt::RunResult* result = nullptr) {
  cfg.duration_s = 40.0;
  rt::Controller controller(cfg);  // everything is allocated here
  CountingObserver obs;
  rt::RunOptions opts;
  opts.observer = &obs;
  opts.log_file = log;
  const auto r = controller.run(opts);
  if (result) *result = r;
  ASSERT_GT(r.planner_cycles, 300u);
  ASSERT_EQ(obs.per_stage_.count("estimation"), 1u);
  ASSERT_EQ(obs.per_stage_.count("planner"), 1u);
  for (const auto& [name, e] : obs.per_stage_) {
    if (name == "log-writer") continue;  // not real-time (formats JSON, writes the file)
    EXPECT_GT(e.ticks, 0u) << name;
    EXPECT_EQ(e.allocations, 0u) << "stage '" << name << "' allocated " << e.allocations << " times in " << e.ticks
                                 << " ticks";
  }
}

// With --log the stages also copy telemetry into preallocated queue slots, and
// two taps run on their threads; they must not allocate either. The log writer
// itself (formatting JSON, writing the file) is not real-time and is exempt.
TEST(Allocation, NoHeapAllocationInAnyRealTimeStageWithLogging) {
  rt::ControllerConfig cfg = rt::load_controller_config(std::string(CARENAV_SOURCE_DIR) + "/config/sim.yaml");
  cfg.duration_s = 40.0;
  rt::Controller controller(cfg);
  const auto log = std::filesystem::temp_directory_path() / ("carenav-alloc-" + std::to_string(::getpid()) + ".mcap");
  CountingObserver obs;
  rt::RunOptions opts;
  opts.observer = &obs;
  opts.log_file = log;
  const auto r = controller.run(opts);
  std::filesystem::remove(log);
  ASSERT_GT(r.planner_cycles, 300u);
  ASSERT_GT(r.log.messages, 1000u);
  EXPECT_EQ(r.log.telemetry_drops, 0u);
  for (const char* required : {"estimation", "planner", "planner-telemetry", "truth-telemetry", "log-writer"}) {
    ASSERT_EQ(obs.per_stage_.count(required), 1u) << required;
  }
  EXPECT_GT(obs.per_stage_["log-writer"].allocations, 0u) << "the hook must see the writer's allocations";
  for (const auto& [name, e] : obs.per_stage_) {
    if (name == "log-writer") continue;
    EXPECT_GT(e.ticks, 0u) << name;
    EXPECT_EQ(e.allocations, 0u) << "stage '" << name << "' allocated " << e.allocations << " times in " << e.ticks
                                 << " ticks with logging on";
  }
}

TEST(Allocation, NoHeapAllocationInAnyStageAfterStart) {
  expect_no_allocation_after_start(rt::load_controller_config(std::string(CARENAV_SOURCE_DIR) + "/config/sim.yaml"));
}

// The people oracle (sim devices), the people queue, the snapshot's people and the
// moving-obstacle constraint: seven walkers of the ward within range.
TEST(Allocation, NoHeapAllocationWithOraclePerceptionAndGdwaMo) {
  rt::ControllerConfig cfg = rt::load_controller_config(std::string(CARENAV_SOURCE_DIR) + "/config/sim.yaml");
  cfg.perception.mode = "oracle";
  cfg.perception.oracle.dropout_probability = 0.1;
  cfg.planner.variant = "gdwa-mo";
  cfg.stop_on_collision = false;  // the allocation check wants the whole 40 s
  expect_no_allocation_after_start(cfg);
}

// `pipeline` perception with the people tracker on every scan (legs, clusters
// against the registered map, GM-PHD), its tracks in the snapshot, gdwa-mo's
// constraint on them, and the tracker's telemetry (detections, clusters) for
// the log: seven walkers of the ward.
TEST(Allocation, NoHeapAllocationWithPeopleTrackerAndGdwaMo) {
  rt::ControllerConfig cfg = rt::load_controller_config(std::string(CARENAV_SOURCE_DIR) + "/config/sim.yaml");
  ASSERT_EQ(cfg.perception.mode, "pipeline");
  cfg.planner.variant = "gdwa-mo";
  cfg.stop_on_collision = false;  // the allocation check wants the whole 40 s
  const auto log = std::filesystem::temp_directory_path() / ("carenav-alloc-trk-" + std::to_string(::getpid()) + ".mcap");
  rt::RunResult r;
  expect_no_allocation_after_start(cfg, log, &r);
  std::filesystem::remove(log);
  // The tracker did run and found people, and the log got its records.
  ASSERT_TRUE(r.people_tracker.enabled);
  EXPECT_GT(r.people_tracker.stats.scans_accepted, 1000u);
  EXPECT_GT(r.people_tracker.max_tracks, 2u);
  EXPECT_EQ(r.log.telemetry_drops, 0u);
  for (const auto& c : r.log.channels) {
    if (c.topic == "/people/detections" || c.topic == "/people/clusters") {
      EXPECT_EQ(c.message_count, r.people_tracker.stats.scans_accepted) << c.topic;
    }
  }
}

// The same with the learnt leg classifier (the shipped forest) on every scan:
// features and the forest walk use preallocated scratch.
TEST(Allocation, NoHeapAllocationWithLegClassifier) {
  rt::ControllerConfig cfg = rt::load_controller_config(std::string(CARENAV_SOURCE_DIR) + "/config/sim.yaml");
  ASSERT_EQ(cfg.perception.mode, "pipeline");
  cfg.estimation.people_tracker.legs.classifier.model =
      std::string(CARENAV_SOURCE_DIR) + "/config/tracking/leg_forest.yml.gz";
  cfg.stop_on_collision = false;
  rt::RunResult r;
  expect_no_allocation_after_start(cfg, {}, &r);
  ASSERT_TRUE(r.people_tracker.enabled);
  EXPECT_GT(r.people_tracker.stats.scans_accepted, 1000u);
  EXPECT_GT(r.people_tracker.legs.classified_segments, 1000u) << "the forest ran";
}

}  // namespace
}  // namespace carenav
