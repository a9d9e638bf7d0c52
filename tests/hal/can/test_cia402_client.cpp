#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "test_cia402_harness.hpp"

namespace carenav::hal::can {
namespace {

using testing::Harness;
using testing::test_bus_config;
using testing::test_drive_configs;

bool is_sdo_request(const can_frame& f) { return (f.can_id & 0x780u) == 0x600u; }

TEST(Cia402Client, ConfigValidationNamesKeyValueAndRule) {
  DriveBusConfig c;
  c.right_node_id = c.left_node_id;
  c.operation_mode = 4;
  c.sync_rate = 0.0;
  c.drive_heartbeat_timeout_ms = 10;  // shorter than the 50 ms producer period
  try {
    Cia402Client client(c);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("right_node_id = 1: must differ from left_node_id"), std::string::npos) << msg;
    EXPECT_NE(msg.find("operation_mode = 4: must be 3"), std::string::npos) << msg;
    EXPECT_NE(msg.find("sync_rate = 0"), std::string::npos) << msg;
    EXPECT_NE(msg.find("drive_heartbeat_timeout_ms = 10"), std::string::npos) << msg;
  }
  EXPECT_EQ(DriveBusConfig{}.heartbeat_timeout_ms(), 150);
  EXPECT_EQ(DriveBusConfig{}.consumer_time_ms(), 150);
}

TEST(Cia402Client, StartUpReachesOperationEnabled) {
  Harness h;
  ASSERT_TRUE(h.start_and_wait_operational()) << to_string(h.client.phase()) << ": " << h.client.safe_reason_text();
  EXPECT_LT(to_seconds(h.now), 1.0);  // 50 ms boot + ~70 SDO round trips + 3 state changes
  for (std::size_t i = 0; i < h.drives.size(); ++i) {
    const DriveEmulator& d = h.drives[i];
    EXPECT_EQ(d.drive_state(), DriveState::kOperationEnabled);
    EXPECT_EQ(d.nmt_state(), NmtState::kOperational);
    EXPECT_EQ(d.od().get(0x6061, 0), 3u);
    EXPECT_EQ(d.od().get(0x1600, 0), 2u);
    EXPECT_EQ(d.od().get(0x1A00, 2), 0x606C0020u);
    EXPECT_EQ(d.od().get(0x1A01, 1), 0x60640020u);
    EXPECT_EQ(d.od().get(0x1017, 0), 50u);
    EXPECT_EQ(d.od().get(0x1016, 1), (127u << 16) | 150u);
  }
  const Cia402Status& s = h.client.status();
  EXPECT_EQ(s.drives[0].state, DriveState::kOperationEnabled);
  EXPECT_EQ(s.drives[1].state, DriveState::kOperationEnabled);
  EXPECT_GT(s.syncs, 0u);
  EXPECT_GT(s.rpdos, 0u);
  EXPECT_GT(s.tpdos, 0u);
  EXPECT_EQ(s.sdo_retries, 0u);
  EXPECT_EQ(s.malformed, 0u);
  EXPECT_EQ(s.reason, SafeReason::kNone);
  // SYNC at 100 Hz from here on.
  const std::uint64_t syncs = s.syncs;
  h.run_for(1.0);
  EXPECT_NEAR(static_cast<double>(h.client.status().syncs - syncs), 100.0, 1.0);
}

TEST(Cia402Client, SdoTimeoutIsRetried) {
  Harness h;
  int dropped = 0;
  h.to_drives_filter = [&dropped](can_frame& f) {
    if (is_sdo_request(f) && dropped < 5 && f.data[1] == 0x60 && f.data[2] == 0x60) {  // 0x6060 writes
      ++dropped;
      return false;
    }
    return true;
  };
  ASSERT_TRUE(h.start_and_wait_operational()) << h.client.safe_reason_text();
  EXPECT_EQ(dropped, 5);
  EXPECT_EQ(h.client.status().sdo_retries, 5u);
}

TEST(Cia402Client, SdoTimeoutAfterRetriesLatchesConfigFailure) {
  DriveBusConfig c = test_bus_config();
  c.sdo_retries = 2;
  Harness h(c);
  h.to_drives_filter = [](can_frame& f) { return !(is_sdo_request(f) && f.can_id == 0x602u && f.data[1] == 0x83); };
  h.client.start(h.now);
  ASSERT_TRUE(h.run_until([&h] { return h.client.in_safe_state(); }, 3.0));
  EXPECT_EQ(h.client.safe_reason(), SafeReason::kSdoConfigFailed);
  EXPECT_EQ(h.client.safe_abort_code(), sdo_abort::kTimeout);
  const std::string text = h.client.safe_reason_text();
  EXPECT_NE(text.find("0x6083:0 of node 2 timed out after 3 attempts"), std::string::npos) << text;
  EXPECT_EQ(h.client.status().drives[1].sdo_retries, 2u);
}

TEST(Cia402Client, SdoAbortLatchesConfigFailureWithCode) {
  Harness h;
  // The drive answers the mode write with "value range exceeded".
  h.to_client_filter = [](can_frame& f) {
    if (f.can_id == 0x581u && f.data[0] == 0x60 && f.data[1] == 0x60 && f.data[2] == 0x60) {
      f.data[0] = 0x80;
      put_le(&f.data[4], sdo_abort::kValueRange, 4);
    }
    return true;
  };
  h.client.start(h.now);
  ASSERT_TRUE(h.run_until([&h] { return h.client.in_safe_state(); }, 3.0));
  EXPECT_EQ(h.client.safe_reason(), SafeReason::kSdoConfigFailed);
  EXPECT_EQ(h.client.safe_abort_code(), sdo_abort::kValueRange);
  const std::string text = h.client.safe_reason_text();
  EXPECT_NE(text.find("0x6060:0 of node 1 aborted: 0x06090030"), std::string::npos) << text;
  // Nothing is enabled.
  h.run_for(0.5);
  EXPECT_NE(h.drives[0].drive_state(), DriveState::kOperationEnabled);
  EXPECT_NE(h.drives[1].drive_state(), DriveState::kOperationEnabled);
}

TEST(Cia402Client, ReadBackMismatchOfEncoderResolution) {
  DriveBusConfig c = test_bus_config();
  c.counts_per_rev = 2048;  // the drives have 4096
  Harness h(c);
  h.client.start(h.now);
  ASSERT_TRUE(h.run_until([&h] { return h.client.in_safe_state(); }, 3.0));
  EXPECT_EQ(h.client.safe_reason(), SafeReason::kSdoConfigFailed);
  const std::string text = h.client.safe_reason_text();
  EXPECT_NE(text.find("read-back of 0x608F:1"), std::string::npos) << text;
  EXPECT_NE(text.find("0x1000, expected 0x800"), std::string::npos) << text;
}

TEST(Cia402Client, BootTimeoutWhenADriveIsSilent) {
  Harness h;
  h.to_client_filter = [](can_frame& f) { return f.can_id != 0x702u; };
  h.client.start(h.now);
  ASSERT_TRUE(h.run_until([&h] { return h.client.in_safe_state(); }, 5.0));
  EXPECT_EQ(h.client.safe_reason(), SafeReason::kBootTimeout);
  EXPECT_NEAR(to_seconds(h.now), 2.0, 0.01);
}

TEST(Cia402Client, ProfileVelocityTracksWithRampAndTimeConstant) {
  Harness h;
  ASSERT_TRUE(h.start_and_wait_operational());
  h.client.set_wheel_velocity(6.0, -4.0);
  // The 20 rad/s² profile ramp limits the rise: after 0.15 s at most 3 rad/s.
  h.run_for(0.15);
  EXPECT_LE(h.drives[0].wheel_velocity(), 3.0 + 1e-6);
  EXPECT_GT(h.drives[0].wheel_velocity(), 1.0);
  h.run_for(1.0);
  EXPECT_NEAR(h.drives[0].wheel_velocity(), 6.0, 0.02);
  EXPECT_NEAR(h.drives[1].wheel_velocity(), -4.0, 0.02);
  // Feedback through TPDO1.
  EXPECT_NEAR(h.client.feedback(0).velocity, 6.0, 0.02);
  EXPECT_NEAR(h.client.feedback(1).velocity, -4.0, 0.02);
  WheelState ws;
  ASSERT_TRUE(h.client.poll_wheel_state(ws));
  EXPECT_NEAR(ws.left_velocity, 6.0, 0.02);
  EXPECT_NEAR(ws.right_velocity, -4.0, 0.02);
  EXPECT_FALSE(h.client.poll_wheel_state(ws));  // once per sample
  // Commands are clamped.
  h.client.set_wheel_velocity(100.0, std::nan(""));
  h.run_for(2.0);
  EXPECT_NEAR(h.drives[0].wheel_velocity(), 20.0, 0.05);
  EXPECT_NEAR(h.drives[1].wheel_velocity(), 0.0, 0.02);
}

TEST(Cia402Client, CyclicSynchronousVelocityFollowsTheMotorLag) {
  DriveBusConfig c = test_bus_config();
  c.operation_mode = 9;
  auto drives = test_drive_configs();
  for (auto& d : drives) {
    d.motor_time_constant = 0.1;
    d.max_acceleration = 1000.0;
  }
  Harness h(c, drives);
  ASSERT_TRUE(h.start_and_wait_operational());
  EXPECT_EQ(h.drives[0].od().get(0x6061, 0), 9u);
  EXPECT_EQ(h.drives[0].od().get(0x1400, 2), 1u);  // synchronous RPDO in CSV
  h.client.set_wheel_velocity(5.0, 5.0);
  // The RPDO goes out after the next SYNC and takes effect at the one after it.
  const TimeNs t0 = h.now;
  ASSERT_TRUE(h.run_until([&h] { return h.drives[0].wheel_velocity() > 0.0; }, 0.1));
  EXPECT_LE(h.now - t0, from_millis(21));
  h.run_for(0.1);
  EXPECT_NEAR(h.drives[0].wheel_velocity(), 5.0 * (1.0 - std::exp(-1.0)), 0.25);
  h.run_for(1.0);
  EXPECT_NEAR(h.client.feedback(0).velocity, 5.0, 0.01);
}

TEST(Cia402Client, OdometryFromEncoderCountsMatchesMotorMotion) {
  Harness h;
  ASSERT_TRUE(h.start_and_wait_operational());
  WheelState ws;
  h.client.poll_wheel_state(ws);
  const double l0 = ws.left_position, r0 = ws.right_position;
  const double el0 = h.drives[0].wheel_angle(), er0 = h.drives[1].wheel_angle();
  std::uint64_t samples = 0;
  TimeNs last_stamp = ws.stamp;
  for (int phase = 0; phase < 3; ++phase) {
    h.client.set_wheel_velocity(phase == 1 ? -3.0 : 8.0, phase == 2 ? 2.0 : 5.0);
    for (int i = 0; i < 1500; ++i) {
      h.tick();
      if (h.client.poll_wheel_state(ws)) {
        ++samples;
        EXPECT_GT(ws.stamp, last_stamp);
        EXPECT_EQ(ws.stamp - last_stamp, from_millis(10));  // one per SYNC, stamped at the SYNC
        last_stamp = ws.stamp;
      }
    }
  }
  h.client.set_wheel_velocity(0.0, 0.0);
  h.run_for(1.5);
  while (h.client.poll_wheel_state(ws)) {
  }
  EXPECT_GT(samples, 440u);
  const double res = 1.0 / h.client.config().counts_per_radian();
  EXPECT_NEAR(ws.left_position - l0, h.drives[0].wheel_angle() - el0, 2 * res);
  EXPECT_NEAR(ws.right_position - r0, h.drives[1].wheel_angle() - er0, 2 * res);
  EXPECT_GT(std::fabs(h.drives[0].wheel_angle() - el0), 10.0);
}

TEST(Cia402Client, InvertedWheelReportsInWheelDirection) {
  DriveBusConfig c = test_bus_config();
  c.invert_right = true;
  Harness h(c);
  ASSERT_TRUE(h.start_and_wait_operational());
  h.client.set_wheel_velocity(2.0, 2.0);
  h.run_for(1.0);
  EXPECT_NEAR(h.drives[1].wheel_velocity(), -2.0, 0.02);  // the motor turns the other way
  EXPECT_NEAR(h.client.feedback(1).velocity, 2.0, 0.02);
  EXPECT_GT(h.client.feedback(1).position, 0.5);
}

TEST(Cia402Client, DriveHeartbeatLossDetectedWithinThreePeriods) {
  Harness h;
  ASSERT_TRUE(h.start_and_wait_operational());
  h.client.set_wheel_velocity(3.0, 3.0);
  h.run_for(0.5);
  const TimeNs t0 = h.now;
  h.drives[1].set_heartbeat_enabled(false);
  ASSERT_TRUE(h.run_until([&h] { return h.client.in_safe_state(); }, 1.0));
  const TimeNs detected = h.now - t0;
  EXPECT_LE(detected, 3 * from_millis(50) + from_millis(1));
  EXPECT_GE(detected, 2 * from_millis(50));
  EXPECT_EQ(h.client.safe_reason(), SafeReason::kDriveLost);
  EXPECT_NE(std::string(h.client.safe_reason_text()).find("drive node 2 lost"), std::string::npos);
  // The healthy drive is quick-stopped; both targets are zero.
  h.run_for(1.0);
  EXPECT_NEAR(h.drives[0].wheel_velocity(), 0.0, 0.05);
  EXPECT_NEAR(h.drives[1].wheel_velocity(), 0.0, 0.05);
  // Heartbeat back + fault_reset → full bring-up again.
  h.drives[1].set_heartbeat_enabled(true);
  ASSERT_TRUE(h.client.fault_reset());
  ASSERT_TRUE(h.run_until([&h] { return h.client.operational(); }, 3.0)) << h.client.safe_reason_text();
}

TEST(Cia402Client, EmulatorStopsMotorWhenControllerFallsSilent) {
  Harness h;
  ASSERT_TRUE(h.start_and_wait_operational());
  h.client.set_wheel_velocity(8.0, 8.0);
  h.run_for(1.0);
  ASSERT_NEAR(h.drives[0].wheel_velocity(), 8.0, 0.05);
  h.client_silent = true;  // controller crashed / cable cut: no heartbeat, no SYNC, no RPDO
  const TimeNs t0 = h.now;
  ASSERT_TRUE(h.run_until([&h] { return h.drives[0].controller_heartbeat_lost(); }, 1.0));
  EXPECT_LE(h.now - t0, from_millis(151));
  // Quick stop at 40 rad/s²: 8 rad/s stops in 0.2 s (+ lag).
  h.run_for(0.5);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_LT(std::fabs(h.drives[i].wheel_velocity()), 0.05);
    EXPECT_EQ(h.drives[i].drive_state(), DriveState::kSwitchOnDisabled);
  }
  // The client, still listening, saw the drives' EMCY 0x8130 and latched.
  EXPECT_TRUE(h.client.in_safe_state());
  EXPECT_EQ(h.client.safe_reason(), SafeReason::kEmcy);
  EXPECT_NE(std::string(h.client.safe_reason_text()).find("0x8130"), std::string::npos);
  // Controller back: explicit fault reset re-enables.
  h.client_silent = false;
  h.run_for(0.2);
  ASSERT_TRUE(h.client.fault_reset());
  ASSERT_TRUE(h.run_until([&h] { return h.client.operational(); }, 2.0)) << h.client.safe_reason_text();
}

TEST(Cia402Client, OvercurrentLatchesUntilFaultReset) {
  Harness h;
  ASSERT_TRUE(h.start_and_wait_operational());
  h.client.set_wheel_velocity(5.0, 5.0);
  h.run_for(1.0);
  h.drives[0].inject_overcurrent(h.now, h.drive_out);
  h.tick();
  ASSERT_TRUE(h.client.in_safe_state());
  EXPECT_EQ(h.client.safe_reason(), SafeReason::kEmcy);
  EXPECT_STREQ(h.client.safe_reason_text(), "EMCY 0x2310 (error register 0x03) from node 1");
  EXPECT_EQ(h.client.status().drives[0].last_emcy_code, 0x2310);
  // No re-enable: commands and enable() are ignored, the other drive quick-stops.
  h.client.set_wheel_velocity(5.0, 5.0);
  EXPECT_FALSE(h.client.enable());
  h.run_for(2.0);
  EXPECT_TRUE(h.client.in_safe_state());
  EXPECT_EQ(h.drives[0].drive_state(), DriveState::kFault);
  EXPECT_NE(h.drives[1].drive_state(), DriveState::kOperationEnabled);
  EXPECT_NEAR(h.drives[1].wheel_velocity(), 0.0, 0.05);
  EXPECT_EQ(h.client.status().drives[0].state, DriveState::kFault);
  // Explicit reset: back to operational, targets start at zero.
  ASSERT_TRUE(h.client.fault_reset());
  EXPECT_FALSE(h.client.fault_reset());  // only from the safe state
  ASSERT_TRUE(h.run_until([&h] { return h.client.operational(); }, 2.0)) << h.client.safe_reason_text();
  EXPECT_EQ(h.drives[0].drive_state(), DriveState::kOperationEnabled);
  h.run_for(0.2);
  EXPECT_NEAR(h.drives[0].wheel_velocity(), 0.0, 1e-6);
  h.client.set_wheel_velocity(2.0, 2.0);
  h.run_for(1.0);
  EXPECT_NEAR(h.drives[0].wheel_velocity(), 2.0, 0.02);
}

TEST(Cia402Client, TenPercentFrameLossStillTracksVelocity) {
  DriveBusConfig c = test_bus_config();
  c.sdo_retries = 8;
  c.drive_heartbeat_ms = 20;           // 7 lost heartbeats in a row before the 150 ms timeout
  c.drive_heartbeat_timeout_ms = 150;
  c.controller_heartbeat_ms = 20;
  c.drive_consumer_time_ms = 150;
  Harness h(c);
  h.drop_to_drives = 0.1;
  h.drop_to_client = 0.1;
  ASSERT_TRUE(h.start_and_wait_operational(5.0)) << h.client.safe_reason_text();
  h.client.set_wheel_velocity(7.0, -7.0);
  h.run_for(3.0);
  EXPECT_TRUE(h.client.operational()) << h.client.safe_reason_text();
  EXPECT_NEAR(h.drives[0].wheel_velocity(), 7.0, 0.05);
  EXPECT_NEAR(h.drives[1].wheel_velocity(), -7.0, 0.05);
  EXPECT_NEAR(h.client.feedback(0).velocity, 7.0, 0.05);
  const Cia402Status& s = h.client.status();
  EXPECT_GT(s.lost_tpdos, 50u);
  EXPECT_GT(s.sdo_retries, 0u);
  EXPECT_GT(h.dropped, 100u);
  // Odometry still exact: lost position samples are caught up by the next one.
  h.client.set_wheel_velocity(0.0, 0.0);
  h.drop_to_client = 0.0;
  h.drop_to_drives = 0.0;
  h.run_for(1.0);
  const double res = 1.0 / c.counts_per_radian();
  EXPECT_NEAR(h.client.feedback(0).position, h.drives[0].wheel_angle(), 2 * res);
}

TEST(Cia402Client, QuickStopDisableAndEnable) {
  Harness h;
  ASSERT_TRUE(h.start_and_wait_operational());
  h.client.set_wheel_velocity(6.0, 6.0);
  h.run_for(1.0);
  h.client.quick_stop();
  EXPECT_EQ(h.client.phase(), ClientPhase::kQuickStop);
  h.run_for(0.6);
  EXPECT_NEAR(h.drives[0].wheel_velocity(), 0.0, 0.05);
  EXPECT_EQ(h.drives[0].drive_state(), DriveState::kSwitchOnDisabled);
  EXPECT_FALSE(h.client.in_safe_state());  // a commanded stop is not a fault
  ASSERT_TRUE(h.client.enable());
  ASSERT_TRUE(h.run_until([&h] { return h.client.operational(); }, 1.0));
  h.client.set_wheel_velocity(4.0, 4.0);
  h.run_for(1.0);
  EXPECT_NEAR(h.drives[1].wheel_velocity(), 4.0, 0.02);
  // disable(): ramp down with the profile deceleration (20 rad/s²), then shutdown.
  h.client.disable();
  h.run_for(0.1);
  EXPECT_GT(h.drives[1].wheel_velocity(), 1.0);  // still ramping, not a quick stop
  ASSERT_TRUE(h.run_until([&h] { return h.client.phase() == ClientPhase::kDisabled; }, 1.0));
  h.run_for(0.1);
  EXPECT_EQ(h.drives[0].drive_state(), DriveState::kReadyToSwitchOn);
  EXPECT_LT(std::fabs(h.drives[1].wheel_velocity()), 0.05);
  h.client.set_wheel_velocity(4.0, 4.0);  // ignored while disabled
  h.run_for(0.3);
  EXPECT_LT(std::fabs(h.drives[1].wheel_velocity()), 0.05);
  ASSERT_TRUE(h.client.enable());
  ASSERT_TRUE(h.run_until([&h] { return h.client.operational(); }, 1.0));
}

TEST(Cia402Client, EnableDuringQuickStopLetsTheRampFinish) {
  Harness h;
  ASSERT_TRUE(h.start_and_wait_operational());
  h.client.set_wheel_velocity(8.0, 8.0);
  h.run_for(1.0);
  h.client.quick_stop();
  h.run_for(0.03);
  ASSERT_EQ(h.drives[0].drive_state(), DriveState::kQuickStopActive);
  ASSERT_TRUE(h.client.enable());
  // 8 rad/s at 40 rad/s² takes 0.2 s: the drive stays in Quick stop active that long
  // (a disable-voltage command would have cut the power and let the wheel coast).
  h.run_for(0.1);
  EXPECT_EQ(h.drives[0].drive_state(), DriveState::kQuickStopActive);
  EXPECT_NEAR(h.drives[0].demand_velocity(), 8.0 - 40.0 * 0.12, 0.45);  // the RPDO waits for the next SYNC
  ASSERT_TRUE(h.run_until([&h] { return h.client.operational(); }, 1.0)) << h.client.safe_reason_text();
  EXPECT_LT(std::fabs(h.drives[0].wheel_velocity()), 0.1);
}

TEST(Cia402Client, RestartWhileDrivesTurnStopsThemFirst) {
  Harness h;
  ASSERT_TRUE(h.start_and_wait_operational());
  h.client.set_wheel_velocity(6.0, 6.0);
  h.run_for(1.0);
  // A new bring-up (controller restart) must not inherit the old target.
  h.client.start(h.now);
  ASSERT_TRUE(h.run_until([&h] { return h.client.operational(); }, 3.0)) << h.client.safe_reason_text();
  EXPECT_LT(std::fabs(h.drives[0].wheel_velocity()), 0.05);
  EXPECT_EQ(h.drives[0].od().get(0x60FF, 0), 0u);
  h.run_for(0.5);
  EXPECT_LT(std::fabs(h.drives[1].wheel_velocity()), 0.05);
}

TEST(Cia402Client, BusOffAndErrorFrames) {
  Harness h;
  ASSERT_TRUE(h.start_and_wait_operational());
  can_frame err{};
  err.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL;
  err.len = CAN_ERR_DLC;
  err.data[1] = CAN_ERR_CRTL_RX_WARNING;
  h.client.on_frame(RxFrame{err, h.now});
  EXPECT_TRUE(h.client.operational());  // a warning is counted only
  EXPECT_EQ(h.client.status().bus_errors, 1u);
  err.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  h.client.on_frame(RxFrame{err, h.now});
  EXPECT_TRUE(h.client.in_safe_state());
  EXPECT_EQ(h.client.safe_reason(), SafeReason::kBusOff);
  // A later cause does not overwrite the first.
  h.client.on_bus_error(BusError::kClosed, h.now);
  EXPECT_EQ(h.client.safe_reason(), SafeReason::kBusOff);
  bool is_error = true;
  (void)bus_error_from_status(IoStatus::kWouldBlock, is_error);
  EXPECT_FALSE(is_error);
  EXPECT_EQ(bus_error_from_status(IoStatus::kBusOff, is_error), BusError::kBusOff);
  EXPECT_TRUE(is_error);
  EXPECT_EQ(bus_error_from_status(IoStatus::kClosed, is_error), BusError::kClosed);
  EXPECT_EQ(bus_error_from_status(IoStatus::kError, is_error), BusError::kTransportError);
}

TEST(Cia402Client, TransportClosedLatches) {
  Harness h;
  ASSERT_TRUE(h.start_and_wait_operational());
  h.client.on_bus_error(BusError::kTransportError, h.now);
  EXPECT_TRUE(h.client.operational());  // a single failed send is counted only
  h.client.on_bus_error(BusError::kClosed, h.now);
  EXPECT_EQ(h.client.safe_reason(), SafeReason::kTransportClosed);
  // Recovery repeats the whole bring-up (NMT reset communication first).
  ASSERT_TRUE(h.client.fault_reset());
  EXPECT_EQ(h.client.phase(), ClientPhase::kBooting);
  ASSERT_TRUE(h.run_until([&h] { return h.client.operational(); }, 3.0)) << h.client.safe_reason_text();
}

TEST(Cia402Client, MalformedFramesFromDrivesAreCountedAndSkipped) {
  Harness h;
  ASSERT_TRUE(h.start_and_wait_operational());
  const std::uint64_t before = h.client.status().malformed;
  can_frame tpdo1{};
  tpdo1.can_id = 0x181;
  tpdo1.len = 3;  // must be 6
  h.client.on_frame(RxFrame{tpdo1, h.now});
  can_frame tpdo2{};
  tpdo2.can_id = 0x281;
  tpdo2.len = 8;  // must be 4
  h.client.on_frame(RxFrame{tpdo2, h.now});
  can_frame hb{};
  hb.can_id = 0x701;
  hb.len = 0;
  h.client.on_frame(RxFrame{hb, h.now});
  can_frame emcy{};
  emcy.can_id = 0x081;
  emcy.len = 2;
  h.client.on_frame(RxFrame{emcy, h.now});
  EXPECT_EQ(h.client.status().malformed - before, 4u);
  EXPECT_TRUE(h.client.operational());
  // Frames of nodes that are not ours are ignored, not counted.
  can_frame other{};
  other.can_id = 0x183;
  other.len = 1;
  h.client.on_frame(RxFrame{other, h.now});
  EXPECT_EQ(h.client.status().malformed - before, 4u);
}

TEST(Cia402Client, DriveFaultStatuswordWithoutEmcy) {
  Harness h;
  ASSERT_TRUE(h.start_and_wait_operational());
  // The EMCY is lost; the statusword still reveals the fault.
  h.to_client_filter = [](can_frame& f) { return (f.can_id & 0x780u) != 0x080u || f.can_id == 0x080u; };
  h.drives[1].inject_overcurrent(h.now, h.drive_out);
  ASSERT_TRUE(h.run_until([&h] { return h.client.in_safe_state(); }, 0.1));
  EXPECT_EQ(h.client.safe_reason(), SafeReason::kDriveFault);
  EXPECT_NE(std::string(h.client.safe_reason_text()).find("drive node 2 reports fault"), std::string::npos)
      << h.client.safe_reason_text();
}

}  // namespace
}  // namespace carenav::hal::can
