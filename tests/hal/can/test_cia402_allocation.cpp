// The client and the emulators do not allocate after construction (DESIGN §1).
#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "test_cia402_harness.hpp"

namespace carenav::hal::can {
namespace {

TEST(Cia402Allocation, NoAllocationFromStartThroughFaultsAndRecovery) {
  testing::Harness h;  // no filters installed: std::function stays empty
  h.drop_to_client = 0.02;
  WheelState ws;
  carenav::testing::AllocationScope scope;
  h.client.start(h.now);
  ASSERT_TRUE(h.run_until([&h] { return h.client.operational(); }, 3.0));
  h.client.set_wheel_velocity(5.0, -5.0);
  for (int i = 0; i < 2000; ++i) {
    h.tick();
    h.client.poll_wheel_state(ws);
  }
  h.drives[0].inject_overcurrent(h.now, h.drive_out);
  h.run_for(0.5);
  ASSERT_TRUE(h.client.in_safe_state());
  ASSERT_TRUE(h.client.fault_reset());
  ASSERT_TRUE(h.run_until([&h] { return h.client.operational(); }, 2.0));
  h.drives[1].set_heartbeat_enabled(false);
  h.run_for(0.5);
  ASSERT_TRUE(h.client.in_safe_state());
  (void)h.client.status();
  EXPECT_EQ(scope.count(), 0u);
}

}  // namespace
}  // namespace carenav::hal::can
