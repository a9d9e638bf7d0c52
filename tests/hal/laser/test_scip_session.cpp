// The protocol session against the device model, with no sockets: deterministic
// time, segmentation chosen by the test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "carenav/core/random.hpp"
#include "carenav/hal/laser/scip_device.hpp"
#include "carenav/hal/laser/scip_session.hpp"
#include "scip_test_util.hpp"

namespace carenav::hal::laser {
namespace {

constexpr TimeNs kMs = kNsPerMillisecond;

ScipDeviceProfile urg04() {
  ScipDeviceProfile p;
  p.model = "URG-04LX";
  p.geometry = ScipGeometry{20, 5600, 1024, 44, 725, 384, 600};
  p.serial = "H0000042";
  return p;
}

/// Range of step s at scan k: deterministic and different per scan.
std::uint32_t source_mm(int step, std::uint64_t k) { return static_cast<std::uint32_t>(100 + step * 7) + static_cast<std::uint32_t>(k % 50); }

struct Collect : ScanSink {
  std::vector<LaserScan> scans;
  void on_scan(const LaserScan& s) override { scans.push_back(s); }
};

struct Loop {
  explicit Loop(ScipDeviceProfile profile = urg04(), ScipFaults faults = {}, ScipClientConfig cfg = {},
                std::uint32_t clock_start_ms = 0)
      : dev(profile, make_source(profile.geometry), faults, 0, clock_start_ms), ses(cfg) {}

  ScipDevice::ScanSource make_source(const ScipGeometry& g) {
    return [this, g](TimeNs, std::span<std::uint32_t> mm) {
      for (std::size_t i = 0; i < mm.size(); ++i) mm[i] = source_mm(g.amin + static_cast<int>(i), produced);
      ++produced;
    };
  }
  /// Moves commands to the device, due scans to the session (in random chunks), at `now`.
  void pump(TimeNs now, TimeNs latency = 0) {
    // Scans first, then commands: the first scan after MD comes with the next pump.
    while (dev.tick(now, wire)) {
    }
    const std::string cmds(ses.output());
    ses.consumed(cmds.size());
    std::size_t start = 0;
    for (std::size_t i = 0; i < cmds.size(); ++i)
      if (cmds[i] == '\n') {
        dev.handle(std::string_view(cmds).substr(start, i - start), now, wire);
        start = i + 1;
      }
    std::size_t pos = 0;
    while (pos < wire.size()) {
      const std::size_t n = std::min<std::size_t>(wire.size() - pos, 1 + rng.next_u64() % 300);
      ses.receive(std::string_view(wire).substr(pos, n), now + latency, sink);
      pos += n;
    }
    wire.clear();
    ses.check(now + latency);
  }
  /// Runs start-up at t = 0 (a few pumps: one command per reply).
  void connect() {
    ses.start(0);
    for (int i = 0; i < 8 && !ses.streaming() && !ses.failed(); ++i) pump(0);
  }

  std::uint64_t produced = 0;
  ScipDevice dev;
  ScipSession ses;
  std::string wire;
  Collect sink;
  Rng rng{7};
};

TEST(ScipSession, StartsUpWithGeometryFromPpAndStreams) {
  Loop l;
  l.connect();
  ASSERT_TRUE(l.ses.streaming()) << l.ses.counters().last_error.data();
  EXPECT_EQ(l.ses.geometry().amin, 44);
  EXPECT_EQ(l.ses.geometry().ares, 1024);
  EXPECT_EQ(l.ses.scan_period(), 100 * kMs);
  EXPECT_STREQ(l.ses.device_info().serial.data(), "H0000042");
  EXPECT_STREQ(l.ses.device_info().protocol.data(), "SCIP 2.0");
  EXPECT_EQ(l.ses.scan_command().start, 44);
  EXPECT_EQ(l.ses.scan_command().end, 725);
  for (int k = 0; k <= 10; ++k) l.pump(k * 100 * kMs);
  ASSERT_EQ(l.sink.scans.size(), 11u);
  for (std::size_t k = 0; k < l.sink.scans.size(); ++k) {
    const LaserScan& s = l.sink.scans[k];
    ASSERT_EQ(s.ranges.size(), 682u);
    EXPECT_EQ(s.seq, k);
    EXPECT_EQ(s.stamp, static_cast<TimeNs>(k) * 100 * kMs);
    EXPECT_NEAR(s.angle_min, (44 - 384) * 2.0 * std::numbers::pi / 1024.0, 1e-6);
    for (std::size_t i = 0; i < s.ranges.size(); i += 97)
      EXPECT_FLOAT_EQ(s.ranges[i], static_cast<float>(source_mm(44 + static_cast<int>(i), k)) * 0.001f);
  }
  EXPECT_EQ(l.ses.counters().corrupt_replies, 0u);
}

TEST(ScipSession, CorruptedScansAreCountedAndSkipped) {
  ScipFaults f;
  f.corrupt_every = 3;
  Loop l(urg04(), f);
  l.connect();
  for (int k = 0; k < 9; ++k) l.pump(k * 100 * kMs);
  EXPECT_EQ(l.sink.scans.size(), 6u);
  EXPECT_EQ(l.ses.counters().checksum_errors, 3u);
  EXPECT_EQ(l.ses.counters().corrupt_replies, 3u);
  EXPECT_TRUE(l.ses.counters().last_decode_error.is_checksum());
  EXPECT_TRUE(l.ses.streaming());
}

TEST(ScipSession, GarbageBetweenRepliesIsCountedAndSkipped) {
  Loop l;
  l.connect();
  ASSERT_TRUE(l.ses.streaming());
  const std::string scan = testref::scan_reply("MD0044072501000", "99", 10, std::vector<std::uint32_t>(682, 777), 3);
  // A whole garbage "reply", then garbage glued in front of a scan (that scan is lost), then a good scan.
  l.ses.receive("\x01\xff noise\n\n" + std::string("xx") + scan + scan, 0, l.sink);
  EXPECT_EQ(l.ses.counters().corrupt_replies, 2u);
  ASSERT_EQ(l.sink.scans.size(), 1u);
  EXPECT_FLOAT_EQ(l.sink.scans[0].ranges[0], 0.777f);
  EXPECT_TRUE(l.ses.streaming());
}

TEST(ScipSession, UnwrapsThe24BitDeviceClock) {
  Loop l(urg04(), {}, {}, (1u << 24) - 250);  // wraps between the 3rd and 4th scan
  l.connect();
  for (int k = 0; k < 8; ++k) l.pump(k * 100 * kMs);
  ASSERT_EQ(l.sink.scans.size(), 8u);
  EXPECT_EQ(l.ses.counters().timestamp_wraps, 1u);
  for (std::size_t k = 1; k < l.sink.scans.size(); ++k)
    EXPECT_EQ(l.sink.scans[k].stamp - l.sink.scans[k - 1].stamp, 100 * kMs) << k;
}

TEST(ScipSession, OffsetFollowsTheFastestDelivery) {
  ScipClientConfig cfg;
  cfg.clock_drift_ppm = 0.0;  // exact figures; the drift allowance is tested below
  Loop l(urg04(), {}, cfg);
  l.connect();
  // Deliveries 30, 12, 25, 0, 17, 9 ms late: from the 0 ms one on, stamps are exact.
  const TimeNs late[] = {30, 12, 25, 0, 17, 9};
  for (int k = 0; k < 6; ++k) l.pump(k * 100 * kMs, late[k] * kMs);
  ASSERT_EQ(l.sink.scans.size(), 6u);
  for (int k = 0; k < 6; ++k) EXPECT_LE(l.sink.scans[static_cast<std::size_t>(k)].stamp, (k * 100 + late[k]) * kMs);
  EXPECT_EQ(l.sink.scans[3].stamp, 300 * kMs);
  EXPECT_EQ(l.sink.scans[5].stamp, 500 * kMs);
  EXPECT_EQ(l.sink.scans[1].stamp, 100 * kMs + 12 * kMs);  // best estimate so far
}

TEST(ScipSession, OffsetMayRiseByTheDriftAllowance) {
  ScipClientConfig cfg;
  cfg.clock_drift_ppm = 1000.0;  // 0.1 ms per 100 ms scan
  Loop l(urg04(), {}, cfg);
  l.connect();
  l.pump(0);
  for (int k = 1; k < 4; ++k) l.pump(k * 100 * kMs, 5 * kMs);  // each later delivery 5 ms late: the offset creeps up
  ASSERT_EQ(l.sink.scans.size(), 4u);
  EXPECT_EQ(l.sink.scans[1].stamp, 100 * kMs + 100'000);
  EXPECT_EQ(l.sink.scans[3].stamp, 300 * kMs + 300'000);
}

TEST(ScipSession, DetectsAStall) {
  ScipFaults f;
  f.stall_after = 3;
  ScipClientConfig cfg;
  cfg.stall_periods = 5;
  Loop l(urg04(), f, cfg);
  l.connect();
  for (int k = 0; k < 7; ++k) l.pump(k * 100 * kMs);
  EXPECT_EQ(l.sink.scans.size(), 3u);
  EXPECT_TRUE(l.ses.streaming());  // last scan at 200 ms; the limit is 500 ms later
  l.pump(701 * kMs);
  EXPECT_TRUE(l.ses.failed());
  EXPECT_EQ(l.ses.counters().stalls, 1u);
}

TEST(ScipSession, StartupReplyTimeout) {
  ScipSession s{ScipClientConfig{}};
  s.start(0);
  EXPECT_EQ(s.output(), "SCIP2.0\n");
  EXPECT_TRUE(s.check(1900 * kMs));
  EXPECT_FALSE(s.check(2100 * kMs));
  EXPECT_EQ(s.counters().timeouts, 1u);
  EXPECT_STREQ(s.counters().last_error.data(), "no reply to SCIP2.0");
}

TEST(ScipSession, ErrorStatusToMdFailsTheSession) {
  ScipSession s{ScipClientConfig{}};
  Collect sink;
  s.start(0);
  std::string wire;
  ScipDevice dev(urg04(), [](TimeNs, std::span<std::uint32_t>) {}, {}, 0);
  for (const char* c : {"SCIP2.0", "QT", "VV", "PP"}) dev.handle(c, 0, wire);
  // A stale scan from an earlier session arrives first: ignored, counted.
  wire = testref::scan_reply("MD0044072501000", "99", 1, std::vector<std::uint32_t>(682, 500), 3) + wire;
  s.receive(wire, 0, sink);
  EXPECT_EQ(s.counters().unexpected_replies, 1u);
  ASSERT_NE(std::string(s.output()).find("PP\nMD0044072501000\n"), std::string::npos) << s.output();
  s.receive("MD0044072501000\n" + testref::line("04") + "\n", 0, sink);
  EXPECT_TRUE(s.failed());
  EXPECT_EQ(s.counters().status_errors, 1u);
  EXPECT_NE(std::string(s.counters().last_error.data()).find("end step is out of range"), std::string::npos)
      << s.counters().last_error.data();
}

TEST(ScipSession, RejectsStepsOutsideTheDevice) {
  ScipClientConfig cfg;
  cfg.start_step = 0;  // URG-04LX starts at 44
  Loop l(urg04(), {}, cfg);
  l.connect();
  EXPECT_TRUE(l.ses.failed());
  EXPECT_STREQ(l.ses.counters().last_error.data(), "configured steps outside the device's AMIN..AMAX");
}

TEST(ScipSession, ClusterAndSubrange) {
  ScipClientConfig cfg;
  cfg.start_step = 100;
  cfg.end_step = 199;
  cfg.cluster = 4;
  cfg.scan_interval = 1;
  Loop l(urg04(), {}, cfg);
  l.connect();
  ASSERT_TRUE(l.ses.streaming());
  EXPECT_EQ(l.ses.scan_period(), 200 * kMs);
  for (int k = 0; k < 5; ++k) l.pump(k * 100 * kMs);
  ASSERT_EQ(l.sink.scans.size(), 3u);  // at 0, 200, 400 ms
  const LaserScan& s = l.sink.scans[0];
  ASSERT_EQ(s.ranges.size(), 25u);
  // The device sends the minimum of each cluster: the first step of it here.
  EXPECT_FLOAT_EQ(s.ranges[1], static_cast<float>(source_mm(104, 0)) * 0.001f);
  EXPECT_NEAR(s.angle_min, (101.5 - 384) * 2.0 * std::numbers::pi / 1024.0, 1e-6);
}

TEST(ScipSession, WholeConversationSplitAtEveryByte) {
  // Record what the device says for start-up and three scans, then feed it to a
  // fresh session split at each position.
  Loop rec;
  rec.connect();
  std::string stream;
  {
    ScipDevice dev(urg04(), rec.make_source(urg04().geometry), {}, 0);
    for (const char* c : {"SCIP2.0", "QT", "VV", "PP", "MD0044072501000"}) dev.handle(c, 0, stream);
    for (int k = 0; k < 3; ++k) dev.tick(k * 100 * kMs, stream);
  }
  for (std::size_t cut = 0; cut <= stream.size(); cut += 1) {
    ScipSession s{ScipClientConfig{}};
    Collect sink;
    s.start(0);
    s.receive(std::string_view(stream).substr(0, cut), 0, sink);
    s.receive(std::string_view(stream).substr(cut), 0, sink);
    ASSERT_EQ(sink.scans.size(), 3u) << "cut " << cut;
    ASSERT_EQ(s.counters().corrupt_replies, 0u) << "cut " << cut;
  }
}

TEST(ScipDeviceModel, FiniteMdCountsDownTheRemainingScans) {
  ScipDevice dev(urg04(), [](TimeNs, std::span<std::uint32_t> mm) { std::fill(mm.begin(), mm.end(), 1000u); }, {}, 0);
  std::string out;
  dev.handle("MD0100010901103;x", 0, out);  // steps 100..109, interval 1, 3 scans, tag "x"
  EXPECT_EQ(out, "MD0100010901103;x\n00P\n\n");
  out.clear();
  std::vector<std::string> echoes;
  for (int k = 0; k < 20; ++k) {
    std::string r;
    if (dev.tick(k * 100 * kMs, r)) echoes.push_back(r.substr(0, r.find('\n')));
  }
  // Every second turn (interval 1), and the echo carries the remaining scans.
  EXPECT_EQ(echoes, (std::vector<std::string>{"MD0100010901102;x", "MD0100010901101;x", "MD0100010901100;x"}));
  EXPECT_EQ(dev.next_due(), std::numeric_limits<TimeNs>::max());
}

TEST(ScipDeviceModel, StatusRepliesForBadCommands) {
  ScipDevice dev(urg04(), [](TimeNs, std::span<std::uint32_t> mm) { std::fill(mm.begin(), mm.end(), 1000u); }, {}, 0);
  auto status = [&](std::string_view cmd) {
    std::string out;
    dev.handle(cmd, 0, out);
    std::vector<std::uint32_t> values(1024);
    ScipReply r;
    EXPECT_TRUE(decode_reply(out, values, r).ok()) << out;
    return std::string(r.status, 2);
  };
  EXPECT_EQ(status("MD0044080001000"), "04");  // beyond AMAX 725
  EXPECT_EQ(status("MD0000072501000"), "04");  // before AMIN 44
  EXPECT_EQ(status("MD0300020001000"), "05");
  EXPECT_EQ(status("MD004407250100"), "0C");
  EXPECT_EQ(status("MD0x44072501000"), "01");
  EXPECT_EQ(status("MD00440725010x0"), "07");
  EXPECT_EQ(status("GD0044072501"), "00");  // one scan, data included
  EXPECT_EQ(status("BM"), "00");
  EXPECT_EQ(status("BM"), "02");  // already on
  EXPECT_EQ(status("XY"), "0E");
  EXPECT_EQ(status("RS"), "00");
}

TEST(ScipSession, ConfigValidation) {
  ScipClientConfig c;
  c.port = 0;
  c.cluster = 0;
  c.backoff_initial_s = 10.0;
  Validator v;
  c.validate(v);
  EXPECT_EQ(v.issues().size(), 3u);
  EXPECT_THROW(ScipSession{c}, ConfigError);
}

}  // namespace
}  // namespace carenav::hal::laser
