// LaserDevice against carenav-laser-emulator running as a separate process:
// scans reach the queue with the configured beam count, a killed emulator makes
// the device stale, a restarted one makes it stream again, and a device whose
// beam count differs from expected_beams is refused. Waits are bounded by
// generous deadlines; the stale rule itself is checked with time passed in.
#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "carenav/rt/devices/laser_device.hpp"
#include "laser_emulator_process.hpp"

namespace carenav::rt {
namespace {

using carenav::testing::LaserEmulatorProcess;
constexpr TimeNs kPollWait = 50 * kNsPerMillisecond;

LaserSourceConfig scip_config(int port) {
  LaserSourceConfig c;
  c.source = "scip";
  c.expected_beams = 1081;
  c.stale_periods = 3;
  c.scip.port = port;
  c.scip.backoff_initial_s = 0.05;
  c.scip.backoff_max_s = 0.4;
  return c;
}

struct Rig {
  explicit Rig(const LaserSourceConfig& cfg, TimeNs origin = 0)
      : queue(LaserDevice::make_prototype(cfg)), device(cfg, queue, bell, mailbox, origin) {}
  /// Polls like the device thread until `done` or `seconds` pass.
  bool poll_until(const std::function<bool()>& done, int seconds = 30) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
    while (std::chrono::steady_clock::now() < deadline) {
      device.poll(kPollWait);
      if (done()) return true;
    }
    return false;
  }
  std::size_t drain() {
    std::size_t n = 0;
    while (queue.pop(last)) {
      ++n;
      EXPECT_EQ(last.ranges.size(), 1081u);
    }
    return n;
  }
  LaserScanQueue queue;
  Doorbell bell;
  DeviceHealthMailbox mailbox;
  LaserDevice device;
  LaserScan last = LaserDevice::make_prototype(LaserSourceConfig{});
};

TEST(LaserDevice, ScansArriveWithTheConfiguredBeamCount) {
  LaserEmulatorProcess emu;
  ASSERT_GT(emu.port(), 0) << "emulator did not start";
  const TimeNs origin = hal::laser::ScipClient::now();  // the controller's t0
  Rig rig(scip_config(emu.port()), origin);
  EXPECT_EQ(rig.device.state(), DeviceState::connecting);
  const std::uint32_t bell0 = rig.bell.sequence();
  std::size_t got = 0;
  ASSERT_TRUE(rig.poll_until([&] {
    got += rig.drain();
    return got >= 10;
  })) << rig.device.health().last_error_text();
  EXPECT_NE(rig.bell.sequence(), bell0) << "the doorbell rang";
  EXPECT_EQ(rig.device.state(), DeviceState::streaming);
  // Stamps and health times are in controller time (CLOCK_MONOTONIC − origin).
  const TimeNs since = hal::laser::ScipClient::now() - origin;
  EXPECT_GT(rig.last.stamp, 0);
  EXPECT_LE(rig.last.stamp, since);
  EXPECT_GT(rig.device.health().last_frame_time, 0);
  EXPECT_LE(rig.device.health().last_frame_time, since);
  // The emulator's beams in range: noise-free ranges inside the limits.
  int valid = 0;
  for (std::size_t i = 0; i < rig.last.ranges.size(); ++i) valid += rig.last.valid(i);
  EXPECT_GT(valid, 500);
  ASSERT_TRUE(rig.mailbox.fetch());
  const DeviceHealthSnapshot& s = rig.mailbox.read();
  EXPECT_EQ(s.state, DeviceState::streaming);
  EXPECT_STREQ(to_string(s.state), "streaming");
  EXPECT_GE(s.health.frames, 10u);
  EXPECT_EQ(s.health.errors, 0u);
  EXPECT_EQ(s.period, 25 * kNsPerMillisecond) << "the UTM-30LX's 2400 rpm from PP";
  EXPECT_GT(s.health.rate_hz(), 10.0);  // 40 Hz nominal; loose on a loaded machine
  EXPECT_LT(s.health.rate_hz(), 200.0);
}

TEST(LaserDevice, QueueOverflowCountsAsDrops) {
  LaserEmulatorProcess emu;
  ASSERT_GT(emu.port(), 0);
  Rig rig(scip_config(emu.port()));
  // Nobody consumes: after 8 + k scans, k are dropped (oldest first).
  ASSERT_TRUE(rig.poll_until([&] { return rig.device.health().frames >= 12; }));
  EXPECT_EQ(rig.device.health().drops, rig.queue.drops());
  EXPECT_EQ(rig.queue.drops(), rig.device.health().frames - 8);
  EXPECT_EQ(rig.drain(), 8u);
}

TEST(LaserDevice, KilledEmulatorGoesStaleAndARestartStreamsAgain) {
  auto emu = std::make_unique<LaserEmulatorProcess>();
  ASSERT_GT(emu->port(), 0);
  const int port = emu->port();
  Rig rig(scip_config(port));
  DeviceHealthMailbox planner_view;  // a second reader, as the planner would have
  rig.device.also_publish_to(planner_view);
  ASSERT_TRUE(rig.poll_until([&] {
    rig.drain();
    return rig.device.health().frames >= 5;
  }));
  ASSERT_EQ(rig.device.state(), DeviceState::streaming);

  emu->kill_now();
  const auto killed = std::chrono::steady_clock::now();
  ASSERT_TRUE(rig.poll_until([&] { return rig.device.state() == DeviceState::stale; }, 10));
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  // 3 periods are 75 ms; a poll waits at most 50 ms. Generous for a loaded machine.
  EXPECT_LT(took, 3.0);
  ASSERT_TRUE(rig.mailbox.fetch());
  const DeviceHealthSnapshot s = rig.mailbox.read();
  EXPECT_EQ(s.state, DeviceState::stale);
  EXPECT_FALSE(s.usable());
  EXPECT_GT(s.at - s.health.last_frame_time, 3 * s.period) << "not stale before stale_periods periods";
  ASSERT_TRUE(planner_view.fetch());
  EXPECT_EQ(planner_view.read().state, DeviceState::stale);
  EXPECT_EQ(planner_view.read().health.frames, s.health.frames);
  // The rule at exact times: stale strictly after stale_periods periods.
  const TimeNs last = rig.device.health().last_frame_time;
  rig.device.publish(last + 3 * rig.device.period());
  EXPECT_EQ(rig.device.state(), DeviceState::streaming);
  rig.device.publish(last + 3 * rig.device.period() + 1);
  EXPECT_EQ(rig.device.state(), DeviceState::stale);

  LaserEmulatorProcess again(port);
  ASSERT_EQ(again.port(), port) << "could not restart the emulator on port " << port;
  rig.drain();
  ASSERT_TRUE(rig.poll_until([&] { return rig.device.state() == DeviceState::streaming; }))
      << rig.device.health().last_error_text();
  std::size_t after = 0;
  ASSERT_TRUE(rig.poll_until([&] {
    after += rig.drain();
    return after >= 3;
  }));
  EXPECT_GE(rig.device.client().counters().reconnects, 1u);
  EXPECT_FALSE(rig.device.health().last_error_text().empty()) << "the lost connection was reported";
}

TEST(LaserDevice, ConfiguredStepsWithAnotherBeamCountAreRefusedAtConstruction) {
  LaserSourceConfig cfg = scip_config(10940);
  cfg.scip.start_step = 0;
  cfg.scip.end_step = 99;
  cfg.scip.cluster = 2;  // 50 beams
  LaserScanQueue q(LaserDevice::make_prototype(cfg));
  Doorbell bell;
  DeviceHealthMailbox mb;
  try {
    LaserDevice d(cfg, q, bell, mb);
    FAIL() << "a 50-beam scan for 1081 buffers was accepted";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("laser.expected_beams = 1081"), std::string::npos) << m;
    EXPECT_NE(m.find("(50)"), std::string::npos) << m;
  }
}

TEST(LaserDevice, DeviceWithAnotherBeamCountIsRefusedAtFirstConnect) {
  LaserEmulatorProcess emu;
  ASSERT_GT(emu.port(), 0);
  LaserSourceConfig cfg = scip_config(emu.port());
  cfg.expected_beams = 1000;  // the emulator's UTM-30LX gives 1081
  Rig rig(cfg);
  ASSERT_TRUE(rig.poll_until([&] { return rig.device.state() == DeviceState::error; }));
  EXPECT_TRUE(rig.device.refused());
  const std::string err(rig.device.health().last_error_text());
  EXPECT_NE(err.find("laser.expected_beams = 1000"), std::string::npos) << err;
  EXPECT_NE(err.find("1081 beams"), std::string::npos) << err;
  EXPECT_EQ(rig.queue.pushed(), 0u) << "no scan of the wrong size was queued";
  // It stays refused (no resize, no reconnect).
  const auto connects = rig.device.client().counters().connects;
  for (int i = 0; i < 5; ++i) rig.device.poll(10 * kNsPerMillisecond);
  EXPECT_EQ(rig.device.state(), DeviceState::error);
  EXPECT_EQ(rig.device.client().counters().connects, connects);
  ASSERT_TRUE(rig.mailbox.fetch());
  EXPECT_EQ(rig.mailbox.read().state, DeviceState::error);
}

TEST(LaserDevice, CorruptScansAreErrorsAndDrops) {
  LaserEmulatorProcess emu(0, {"--corrupt-every", "4"});
  ASSERT_GT(emu.port(), 0);
  Rig rig(scip_config(emu.port()));
  ASSERT_TRUE(rig.poll_until([&] {
    rig.drain();
    return rig.device.health().errors >= 3;
  }));
  const auto& h = rig.device.health();
  EXPECT_EQ(h.errors, rig.device.client().counters().corrupt_replies);
  EXPECT_GE(h.drops, h.errors) << "a corrupt scan is a lost scan";
  EXPECT_EQ(rig.device.state(), DeviceState::streaming);
}

TEST(LaserDevice, NoDeviceStaysConnectingWithTheReason) {
  LaserSourceConfig cfg = scip_config(1);  // nobody listens on port 1
  Rig rig(cfg);
  ASSERT_TRUE(rig.poll_until([&] { return rig.device.client().counters().connect_failures >= 2; }));
  EXPECT_EQ(rig.device.state(), DeviceState::connecting);
  EXPECT_FALSE(rig.device.health().last_error_text().empty());
}

TEST(DeviceState, ClassifiesFromTheHealth) {
  hal::DeviceHealth h;
  EXPECT_EQ(classify_device(h, 1000, 10, 3, false), DeviceState::connecting);
  EXPECT_EQ(classify_device(h, 1000, 10, 3, true), DeviceState::error);
  h.record_frame(1000);
  EXPECT_EQ(classify_device(h, 1030, 10, 3, false), DeviceState::streaming);
  EXPECT_EQ(classify_device(h, 1031, 10, 3, false), DeviceState::stale);
  EXPECT_EQ(classify_device(h, 1031, 10, 3, true), DeviceState::error);
  EXPECT_STREQ(to_string(DeviceState::connecting), "connecting");
  EXPECT_STREQ(to_string(DeviceState::stale), "stale");
  EXPECT_STREQ(to_string(DeviceState::error), "error");
}

}  // namespace
}  // namespace carenav::rt
