#include <gtest/gtest.h>

#include <cmath>

#include "carenav/hal/can/drive_emulator.hpp"

namespace carenav::hal::can {
namespace {

constexpr std::uint8_t kNode = 3;

/// One emulator driven by hand: requests in, responses collected.
struct Bench {
  explicit Bench(DriveEmulatorConfig c = make_config()) : drive(c) {}
  static DriveEmulatorConfig make_config() {
    DriveEmulatorConfig c;
    c.node_id = kNode;
    return c;
  }
  DriveEmulator drive;
  FrameSink out{512};
  TimeNs now = 0;

  void advance(double seconds) {
    const TimeNs end = now + from_seconds(seconds);
    while (now < end) {
      now += kNsPerMillisecond;
      drive.step(now, out);
    }
  }
  void send(const can_frame& f) { drive.on_frame(f, now, out); }
  /// The single SDO response to a request.
  SdoMessage sdo(const SdoMessage& req) {
    out.clear();
    send(encode_sdo_request(kNode, req));
    SdoMessage r;
    std::uint8_t node = 0;
    EXPECT_EQ(out.size(), 1u);
    if (out.size() != 1) return r;
    EXPECT_EQ(decode_sdo_response(out[0], node, r), DecodeError::kOk);
    EXPECT_EQ(node, kNode);
    out.clear();
    return r;
  }
  SdoMessage read(std::uint16_t index, std::uint8_t sub) {
    SdoMessage m;
    m.kind = SdoKind::kUpload;
    m.index = index;
    m.subindex = sub;
    return sdo(m);
  }
  SdoMessage write(std::uint16_t index, std::uint8_t sub, std::uint8_t size, std::uint32_t value) {
    SdoMessage m;
    m.kind = SdoKind::kDownload;
    m.index = index;
    m.subindex = sub;
    m.size = size;
    m.value = value;
    return sdo(m);
  }
  void boot() {
    advance(0.1);
    ASSERT_TRUE(drive.booted());
    out.clear();
  }
  /// Mode, PDO-free enable through SDO controlword writes.
  void enable(std::int8_t mode) {
    ASSERT_EQ(write(0x6060, 0, 1, static_cast<std::uint8_t>(mode)).kind, SdoKind::kDownload);
    for (std::uint16_t cw : {std::uint16_t{0x06}, std::uint16_t{0x07}, std::uint16_t{0x0F}}) ASSERT_EQ(write(0x6040, 0, 2, cw).kind, SdoKind::kDownload);
    ASSERT_EQ(drive.drive_state(), DriveState::kOperationEnabled);
  }
  std::int32_t raw_velocity(double rad_s) const {
    return static_cast<std::int32_t>(std::lround(rad_s * drive.counts_per_radian() / drive.config().velocity_unit));
  }
};

std::size_t count_id(const FrameSink& s, std::uint32_t id) {
  std::size_t n = 0;
  for (const can_frame& f : s) n += (f.can_id == id) ? 1 : 0;
  return n;
}

TEST(DriveEmulator, BootsAfterBootTimeWithBootUpMessage) {
  Bench b;
  b.advance(0.02);
  EXPECT_FALSE(b.drive.booted());
  // Not listening while initialising.
  b.send(encode_sdo_request(kNode, SdoMessage{}));
  EXPECT_EQ(count_id(b.out, 0x580u + kNode), 0u);
  b.advance(0.05);
  ASSERT_TRUE(b.drive.booted());
  ASSERT_EQ(count_id(b.out, 0x700u + kNode), 1u);
  Heartbeat hb;
  for (const can_frame& f : b.out) {
    if (f.can_id == 0x700u + kNode) {
      ASSERT_EQ(decode_heartbeat(f, hb), DecodeError::kOk);
    }
  }
  EXPECT_EQ(hb.state, NmtState::kBootUp);
  EXPECT_EQ(b.drive.nmt_state(), NmtState::kPreOperational);
  EXPECT_EQ(b.drive.drive_state(), DriveState::kSwitchOnDisabled);
}

TEST(DriveEmulator, SdoServerReadsAndAbortCodes) {
  Bench b;
  b.boot();
  SdoMessage r = b.read(0x1000, 0);
  EXPECT_EQ(r.kind, SdoKind::kUpload);
  EXPECT_EQ(r.value, 0x00020192u);
  EXPECT_EQ(r.size, 4);
  EXPECT_EQ(b.read(0x6041, 0).size, 2);
  EXPECT_EQ(b.read(0x2000, 0).abort_code, sdo_abort::kNoObject);
  EXPECT_EQ(b.read(0x6091, 7).abort_code, sdo_abort::kNoSubindex);
  EXPECT_EQ(b.write(0x6041, 0, 2, 0).abort_code, sdo_abort::kReadOnly);
  EXPECT_EQ(b.write(0x1000, 0, 4, 0).abort_code, sdo_abort::kReadOnly);
  EXPECT_EQ(b.write(0x6083, 0, 2, 5).abort_code, sdo_abort::kLength);
  EXPECT_EQ(b.write(0x6060, 0, 1, 5).abort_code, sdo_abort::kValueRange);
  EXPECT_EQ(b.write(0x6091, 1, 4, 0).abort_code, sdo_abort::kValueRange);
  EXPECT_EQ(b.write(0x1800, 2, 1, 250).abort_code, sdo_abort::kValueRange);
  // The mode display follows the mode.
  EXPECT_EQ(b.write(0x6060, 0, 1, 9).kind, SdoKind::kDownload);
  EXPECT_EQ(b.read(0x6061, 0).value, 9u);
  // Malformed request (unknown command specifier): answered with an abort.
  can_frame bad = encode_sdo_request(kNode, SdoMessage{});
  bad.data[0] = 0xE0;
  b.out.clear();
  b.send(bad);
  ASSERT_EQ(b.out.size(), 1u);
  std::uint8_t node = 0;
  SdoMessage abort;
  ASSERT_EQ(decode_sdo_response(b.out[0], node, abort), DecodeError::kOk);
  EXPECT_EQ(abort.abort_code, sdo_abort::kCommandSpecifier);
  EXPECT_GE(b.drive.stats().malformed, 1u);
  // Wrong DLC: counted, not answered.
  bad.len = 5;
  b.out.clear();
  b.send(bad);
  EXPECT_TRUE(b.out.empty());
}

TEST(DriveEmulator, PdoMappingRules) {
  Bench b;
  b.boot();
  // Mapping changes need the PDO disabled first, and sub 0 at zero.
  EXPECT_EQ(b.write(0x1A00, 0, 1, 0).abort_code, sdo_abort::kDeviceState);
  ASSERT_EQ(b.write(0x1800, 1, 4, 0x80000000u | (0x180 + kNode)).kind, SdoKind::kDownload);
  EXPECT_EQ(b.write(0x1A00, 1, 4, 0x60410010).abort_code, sdo_abort::kDeviceState);  // sub 0 still 1
  ASSERT_EQ(b.write(0x1A00, 0, 1, 0).kind, SdoKind::kDownload);
  ASSERT_EQ(b.write(0x1A00, 1, 4, 0x60410010).kind, SdoKind::kDownload);
  ASSERT_EQ(b.write(0x1A00, 2, 4, 0x20000020).kind, SdoKind::kDownload);
  EXPECT_EQ(b.write(0x1A00, 0, 1, 2).abort_code, sdo_abort::kNotMappable);  // no such object
  ASSERT_EQ(b.write(0x1A00, 2, 4, 0x60640020).kind, SdoKind::kDownload);
  ASSERT_EQ(b.write(0x1A00, 3, 4, 0x606C0020).kind, SdoKind::kDownload);
  EXPECT_EQ(b.write(0x1A00, 0, 1, 3).abort_code, sdo_abort::kPdoLength);  // 80 bits
  EXPECT_EQ(b.write(0x1A00, 0, 1, 2).kind, SdoKind::kDownload);
  // An RPDO cannot map a read-only object.
  ASSERT_EQ(b.write(0x1400, 1, 4, 0x80000000u | (0x200 + kNode)).kind, SdoKind::kDownload);
  ASSERT_EQ(b.write(0x1600, 0, 1, 0).kind, SdoKind::kDownload);
  ASSERT_EQ(b.write(0x1600, 1, 4, 0x60410010).kind, SdoKind::kDownload);
  EXPECT_EQ(b.write(0x1600, 0, 1, 1).abort_code, sdo_abort::kNotMappable);
  // The COB-ID of a valid PDO cannot change.
  ASSERT_EQ(b.write(0x1800, 1, 4, 0x180u + kNode).kind, SdoKind::kDownload);
  EXPECT_EQ(b.write(0x1800, 1, 4, 0x190u).abort_code, sdo_abort::kValueRange);
}

TEST(DriveEmulator, NmtStatesGatePdosAndSdos) {
  DriveEmulatorConfig c = Bench::make_config();
  c.default_heartbeat_ms = 100;
  Bench b(c);
  b.boot();
  // Pre-operational: no TPDO on SYNC.
  b.send(encode_sync());
  EXPECT_EQ(count_id(b.out, 0x180u + kNode), 0u);
  b.send(encode_nmt(NmtCommand::kStart, kNode));
  EXPECT_EQ(b.drive.nmt_state(), NmtState::kOperational);
  b.send(encode_sync());
  EXPECT_EQ(count_id(b.out, 0x180u + kNode), 1u);  // default TPDO1: statusword
  for (const can_frame& f : b.out) {
    if (f.can_id == 0x180u + kNode) {
      EXPECT_EQ(f.len, 2);
    }
  }
  // Heartbeat carries the state.
  b.out.clear();
  b.advance(0.11);
  Heartbeat hb;
  bool seen = false;
  for (const can_frame& f : b.out)
    if (f.can_id == 0x700u + kNode && decode_heartbeat(f, hb) == DecodeError::kOk) seen = true;
  ASSERT_TRUE(seen);
  EXPECT_EQ(hb.state, NmtState::kOperational);
  // Stopped: no SDO answers. Broadcast (node 0) NMT applies too.
  b.send(encode_nmt(NmtCommand::kStop, 0));
  EXPECT_EQ(b.drive.nmt_state(), NmtState::kStopped);
  b.out.clear();
  b.send(encode_sdo_request(kNode, SdoMessage{SdoKind::kUpload, 0x1000, 0, 0, 0, 0}));
  EXPECT_TRUE(b.out.empty());
  // Another node's NMT is ignored.
  b.send(encode_nmt(NmtCommand::kStart, kNode + 1));
  EXPECT_EQ(b.drive.nmt_state(), NmtState::kStopped);
  // Reset communication: comm objects back to defaults, boot-up again.
  b.send(encode_nmt(NmtCommand::kPreOperational, kNode));
  ASSERT_EQ(b.write(0x1017, 0, 2, 20).kind, SdoKind::kDownload);
  ASSERT_EQ(b.write(0x6083, 0, 4, 1234).kind, SdoKind::kDownload);
  b.send(encode_nmt(NmtCommand::kResetCommunication, kNode));
  EXPECT_FALSE(b.drive.booted());
  b.advance(0.1);
  EXPECT_TRUE(b.drive.booted());
  EXPECT_EQ(b.read(0x1017, 0).value, 100u);
  EXPECT_EQ(b.read(0x6083, 0).value, 1234u);  // application object kept by a comm reset
  b.send(encode_nmt(NmtCommand::kResetNode, kNode));
  b.advance(0.1);
  EXPECT_EQ(b.read(0x6083, 0).value, 100000u);
}

TEST(DriveEmulator, FirstOrderResponseInCyclicSynchronousVelocity) {
  DriveEmulatorConfig c = Bench::make_config();
  c.motor_time_constant = 0.1;
  c.max_acceleration = 1000.0;  // so the lag alone shapes the response
  Bench b(c);
  b.boot();
  b.enable(9);
  const double target = 5.0;
  ASSERT_EQ(b.write(0x60FF, 0, 4, static_cast<std::uint32_t>(b.raw_velocity(target))).kind, SdoKind::kDownload);
  b.advance(0.1);  // one time constant
  EXPECT_NEAR(b.drive.wheel_velocity(), target * (1.0 - std::exp(-1.0)), 0.05);
  b.advance(0.5);
  EXPECT_NEAR(b.drive.wheel_velocity(), target * (1.0 - std::exp(-6.0)), 0.005);
  // 0x606C reports it in drive units.
  const auto reported = static_cast<std::int32_t>(b.read(0x606C, 0).value);
  EXPECT_NEAR(reported, b.raw_velocity(b.drive.wheel_velocity()), 2);
}

TEST(DriveEmulator, ProfileRampAndAccelerationLimit) {
  DriveEmulatorConfig c = Bench::make_config();
  c.motor_time_constant = 0.01;
  c.max_acceleration = 30.0;
  Bench b(c);
  b.boot();
  // Profile acceleration 10 rad/s² in drive units.
  const auto acc = static_cast<std::uint32_t>(std::lround(10.0 * b.drive.counts_per_radian()));
  ASSERT_EQ(b.write(0x6083, 0, 4, acc).kind, SdoKind::kDownload);
  b.enable(3);
  ASSERT_EQ(b.write(0x60FF, 0, 4, static_cast<std::uint32_t>(b.raw_velocity(8.0))).kind, SdoKind::kDownload);
  b.advance(0.4);
  EXPECT_NEAR(b.drive.demand_velocity(), 4.0, 0.02);
  EXPECT_NEAR(b.drive.wheel_velocity(), 4.0, 0.15);  // lags the ramp by about τ
  b.advance(0.6);
  EXPECT_NEAR(b.drive.wheel_velocity(), 8.0, 0.05);
  // The current limit caps the slope even in mode 9.
  ASSERT_EQ(b.write(0x6060, 0, 1, 9).kind, SdoKind::kDownload);
  ASSERT_EQ(b.write(0x60FF, 0, 4, static_cast<std::uint32_t>(b.raw_velocity(-8.0))).kind, SdoKind::kDownload);
  const double w0 = b.drive.wheel_velocity();
  b.advance(0.1);
  EXPECT_NEAR(w0 - b.drive.wheel_velocity(), 3.0, 0.05);
}

TEST(DriveEmulator, EncoderIntegratesWheelAngle) {
  Bench b;
  b.boot();
  b.enable(9);
  ASSERT_EQ(b.write(0x60FF, 0, 4, static_cast<std::uint32_t>(b.raw_velocity(3.0))).kind, SdoKind::kDownload);
  b.advance(2.0);
  const double angle = b.drive.wheel_angle();
  EXPECT_GT(angle, 4.0);
  const auto counts = static_cast<std::int32_t>(b.read(0x6064, 0).value);
  EXPECT_NEAR(counts / b.drive.counts_per_radian(), angle, 1e-3);
}

TEST(DriveEmulator, QuickStopsWhenControllerHeartbeatStops) {
  Bench b;
  b.boot();
  ASSERT_EQ(b.write(0x1016, 1, 4, (127u << 16) | 100u).kind, SdoKind::kDownload);
  b.enable(9);
  ASSERT_EQ(b.write(0x60FF, 0, 4, static_cast<std::uint32_t>(b.raw_velocity(5.0))).kind, SdoKind::kDownload);
  // Heartbeats every 30 ms for 1 s: running.
  for (int i = 0; i < 33; ++i) {
    b.send(encode_heartbeat(127, NmtState::kOperational));
    b.advance(0.03);
  }
  EXPECT_NEAR(b.drive.wheel_velocity(), 5.0, 0.05);
  EXPECT_FALSE(b.drive.controller_heartbeat_lost());
  b.out.clear();
  b.advance(0.12);  // > 100 ms of silence
  EXPECT_TRUE(b.drive.controller_heartbeat_lost());
  bool emcy = false;
  for (const can_frame& f : b.out) {
    Emcy e;
    if (decode_emcy(f, e) == DecodeError::kOk && e.error_code == emcy_code::kHeartbeatError) emcy = true;
  }
  EXPECT_TRUE(emcy);
  b.advance(1.0);
  EXPECT_LT(std::fabs(b.drive.wheel_velocity()), 0.05);
  EXPECT_EQ(b.drive.drive_state(), DriveState::kSwitchOnDisabled);
  // Cannot be enabled again while the controller is silent.
  for (std::uint16_t cw : {std::uint16_t{0x06}, std::uint16_t{0x07}, std::uint16_t{0x0F}}) b.write(0x6040, 0, 2, cw);
  EXPECT_NE(b.drive.drive_state(), DriveState::kOperationEnabled);
}

TEST(DriveEmulator, OvercurrentFaultAndReset) {
  Bench b;
  b.boot();
  b.enable(9);
  b.out.clear();
  b.drive.inject_overcurrent(b.now, b.out);
  ASSERT_EQ(b.out.size(), 1u);
  Emcy e;
  ASSERT_EQ(decode_emcy(b.out[0], e), DecodeError::kOk);
  EXPECT_EQ(e.error_code, emcy_code::kOverCurrent);
  EXPECT_EQ(e.error_register & 0x02, 0x02);
  b.advance(0.05);
  EXPECT_EQ(b.drive.drive_state(), DriveState::kFault);
  EXPECT_EQ(b.read(0x603F, 0).value, 0x2310u);
  // Enable commands do nothing in Fault; the rising edge of bit 7 resets.
  b.write(0x6040, 0, 2, 0x0F);
  EXPECT_EQ(b.drive.drive_state(), DriveState::kFault);
  b.write(0x6040, 0, 2, 0x00);
  b.out.clear();
  b.send(encode_sdo_request(kNode, SdoMessage{SdoKind::kDownload, 0x6040, 0, 2, 0x80, 0}));
  EXPECT_EQ(b.drive.drive_state(), DriveState::kSwitchOnDisabled);
  // The "error reset" EMCY (code 0) announces the cleared fault, then the SDO answer.
  ASSERT_EQ(b.out.size(), 2u);
  ASSERT_EQ(decode_emcy(b.out[0], e), DecodeError::kOk);
  EXPECT_EQ(e.error_code, emcy_code::kNoError);
  b.out.clear();
  EXPECT_EQ(b.read(0x1001, 0).value, 0u);
}

TEST(DriveEmulator, InjectedDropAndDelay) {
  DriveEmulatorConfig c = Bench::make_config();
  c.drop_probability = 0.3;
  c.seed = 7;
  Bench b(c);
  b.boot();
  b.send(encode_nmt(NmtCommand::kStart, kNode));
  std::size_t got = 0;
  for (int i = 0; i < 1000; ++i) {
    b.out.clear();
    b.send(encode_sync());
    got += count_id(b.out, 0x180u + kNode);
  }
  EXPECT_NEAR(static_cast<double>(got) / 1000.0, 0.7, 0.05);
  EXPECT_EQ(b.drive.stats().dropped + got, 1000u);

  b.drive.set_drop_probability(0.0);
  b.drive.set_delay(from_millis(20));
  b.out.clear();
  b.send(encode_sync());
  EXPECT_TRUE(b.out.empty());
  b.advance(0.015);
  EXPECT_EQ(count_id(b.out, 0x180u + kNode), 0u);
  b.advance(0.01);
  EXPECT_EQ(count_id(b.out, 0x180u + kNode), 1u);
}

TEST(DriveEmulator, ConfigValidationNamesTheKey) {
  DriveEmulatorConfig c;
  c.node_id = 0;
  c.motor_time_constant = -1.0;
  try {
    DriveEmulator d(c);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("node_id = 0"), std::string::npos) << msg;
    EXPECT_NE(msg.find("motor_time_constant = -1"), std::string::npos) << msg;
  }
}

TEST(DriveEmulatorSet, DispatchesByNode) {
  std::vector<DriveEmulatorConfig> cs(3);
  for (std::size_t i = 0; i < 3; ++i) cs[i].node_id = static_cast<std::uint8_t>(i + 1);
  DriveEmulatorSet set(cs);
  FrameSink out(64);
  set.step(0, out);
  set.step(from_millis(100), out);
  EXPECT_EQ(out.size(), 3u);  // three boot-ups
  out.clear();
  set.on_frame(encode_nmt(NmtCommand::kStart, 2), from_millis(100), out);
  EXPECT_EQ(set.find(2)->nmt_state(), NmtState::kOperational);
  EXPECT_EQ(set.find(1)->nmt_state(), NmtState::kPreOperational);
  EXPECT_EQ(set.find(9), nullptr);
}

}  // namespace
}  // namespace carenav::hal::can
