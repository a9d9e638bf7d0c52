// LaserDevice::poll does not allocate once streaming (DESIGN §1): scans are
// decoded, copied into the queue's sized slots, the health is published, and
// the consumer pops into a sized scan, all without operator new.
#include <chrono>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "carenav/rt/devices/laser_device.hpp"
#include "laser_emulator_process.hpp"

namespace carenav::rt {
namespace {

TEST(LaserDeviceAllocation, NoAllocationPerPollAfterWarmUp) {
  carenav::testing::LaserEmulatorProcess emu;
  ASSERT_GT(emu.port(), 0) << "emulator did not start";
  LaserSourceConfig cfg;
  cfg.source = "scip";
  cfg.scip.port = emu.port();
  LaserScanQueue queue(LaserDevice::make_prototype(cfg));
  Doorbell bell;
  DeviceHealthMailbox mailbox;
  LaserDevice device(cfg, queue, bell, mailbox);
  LaserScan out = LaserDevice::make_prototype(cfg);

  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (device.health().frames < 5 && std::chrono::steady_clock::now() < deadline) {
    device.poll(50 * kNsPerMillisecond);
    while (queue.pop(out)) {
    }
  }
  ASSERT_GE(device.health().frames, 5u) << device.health().last_error_text();

  const std::uint64_t frames0 = device.health().frames;
  std::uint64_t popped = 0;
  carenav::testing::AllocationScope scope;
  for (int i = 0; i < 60; ++i) {
    device.poll(50 * kNsPerMillisecond);
    while (queue.pop(out)) ++popped;
    (void)mailbox.fetch();
  }
  const std::uint64_t allocations = scope.count();
  EXPECT_EQ(allocations, 0u);
  EXPECT_GE(device.health().frames - frames0, 20u) << "scans kept arriving during the measurement";
  EXPECT_GE(popped, 20u);
  EXPECT_EQ(out.ranges.size(), 1081u);
}

}  // namespace
}  // namespace carenav::rt
