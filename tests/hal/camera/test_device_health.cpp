#include <string>

#include <gtest/gtest.h>

#include "carenav/hal/device_health.hpp"

namespace carenav::hal {
namespace {

TEST(DeviceHealth, StaleBeforeFirstFrameAndAfterNPeriods) {
  DeviceHealth h;
  const TimeNs period = from_millis(25);
  EXPECT_TRUE(h.stale(0, period, 3));
  h.record_frame(from_millis(1000));
  EXPECT_FALSE(h.stale(from_millis(1000), period, 3));
  EXPECT_FALSE(h.stale(from_millis(1075), period, 3));  // exactly 3 periods: not yet
  EXPECT_TRUE(h.stale(from_millis(1075) + 1, period, 3));
}

TEST(DeviceHealth, RateFollowsTheFrameInterval) {
  DeviceHealth h;
  EXPECT_EQ(h.rate_hz(), 0.0);
  for (int i = 0; i < 50; ++i) h.record_frame(from_millis(33) * i);
  EXPECT_NEAR(h.rate_hz(), 1000.0 / 33.0, 1e-6);
  for (int i = 0; i < 200; ++i) h.record_frame(from_millis(33) * 49 + from_millis(100) * (i + 1));
  EXPECT_NEAR(h.rate_hz(), 10.0, 0.01);
  EXPECT_EQ(h.frames, 250u);
}

TEST(DeviceHealth, ErrorTextIsKeptAndTruncated) {
  DeviceHealth h;
  h.record_error(5, "timeout on /dev/ttyACM0");
  EXPECT_EQ(h.errors, 1u);
  EXPECT_EQ(h.last_error_text(), "timeout on /dev/ttyACM0");
  EXPECT_EQ(h.last_error_time, 5);
  const std::string longer(500, 'x');
  h.record_error(6, longer);
  EXPECT_EQ(h.last_error_text().size(), h.last_error.size() - 1);
  h.record_drops(3);
  EXPECT_EQ(h.drops, 3u);
}

}  // namespace
}  // namespace carenav::hal
