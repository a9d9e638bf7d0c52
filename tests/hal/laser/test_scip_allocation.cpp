// Decoding a scan does not allocate once the session is streaming (DESIGN §1).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "carenav/hal/laser/scip_codec.hpp"
#include "carenav/hal/laser/scip_device.hpp"
#include "carenav/hal/laser/scip_session.hpp"

namespace carenav::hal::laser {
namespace {

struct CountingSink : ScanSink {
  std::size_t n = 0;
  float sum = 0.0f;
  void on_scan(const LaserScan& s) override {
    ++n;
    sum += s.ranges[s.ranges.size() / 2];
  }
};

TEST(ScipAllocation, NoAllocationPerDecodedScan) {
  ScipDeviceProfile profile;  // UTM-30LX, 1081 beams
  std::uint32_t k = 0;
  ScipDevice dev(
      profile, [&](TimeNs, std::span<std::uint32_t> mm) {
        for (std::size_t i = 0; i < mm.size(); ++i) mm[i] = 500 + static_cast<std::uint32_t>(i) + k;
        ++k;
      },
      {}, 0);
  ScipSession ses{ScipClientConfig{}};
  CountingSink sink;
  ses.start(0);
  std::string wire;
  for (int i = 0; i < 6 && !ses.streaming(); ++i) {
    const std::string cmds(ses.output());
    ses.consumed(cmds.size());
    dev.handle(std::string_view(cmds).substr(0, cmds.size() - 1), 0, wire);
    ses.receive(wire, 0, sink);
    wire.clear();
  }
  ASSERT_TRUE(ses.streaming());
  // Encode 50 scan replies up front (the encoder allocates; the decoder must not).
  std::vector<std::string> replies(50);
  for (int i = 0; i < 50; ++i) dev.tick(i * 25 * kNsPerMillisecond, replies[static_cast<std::size_t>(i)]);
  ses.receive(replies[0], 0, sink);  // warm-up
  ASSERT_EQ(sink.n, 1u);

  testing::AllocationScope scope;
  for (std::size_t i = 1; i < replies.size(); ++i) {
    const std::string_view r = replies[i];
    // In three segments, as TCP might deliver it.
    ses.receive(r.substr(0, 100), static_cast<TimeNs>(i) * 25 * kNsPerMillisecond, sink);
    ses.receive(r.substr(100, 1700), static_cast<TimeNs>(i) * 25 * kNsPerMillisecond, sink);
    ses.receive(r.substr(1800), static_cast<TimeNs>(i) * 25 * kNsPerMillisecond, sink);
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(sink.n, 50u);
  EXPECT_EQ(ses.counters().corrupt_replies, 0u);

  // decode_reply + to_laser_scan alone.
  std::vector<std::uint32_t> values(2048);
  LaserScan scan;
  scan.ranges.reserve(2048);
  ScipReply reply;
  testing::AllocationScope scope2;
  for (const auto& r : replies) {
    ASSERT_TRUE(decode_reply(r, values, reply).ok());
    ASSERT_TRUE(to_laser_scan(profile.geometry, reply.scan,
                              std::span<const std::uint32_t>(values.data(), reply.value_count), scan));
  }
  EXPECT_EQ(scope2.count(), 0u);
}

}  // namespace
}  // namespace carenav::hal::laser
