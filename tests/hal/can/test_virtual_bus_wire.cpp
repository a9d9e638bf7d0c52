#include "carenav/hal/can/virtual_bus_wire.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <vector>

#include "carenav/hal/can/can_frame_util.hpp"

namespace carenav::hal::can::wire {
namespace {

using Buffer = std::array<std::uint8_t, kMaxPacket>;

std::span<const std::uint8_t> view(const Buffer& b, std::size_t n) { return {b.data(), n}; }

TEST(VirtualBusWire, FrameRoundTrip) {
  Buffer b{};
  const can_frame f = make_frame(0x1234 | CAN_EFF_FLAG, {1, 2, 3});
  const std::size_t n = encode_frame(b, f, 123456789);
  ASSERT_EQ(n, kFrameSize);
  Packet p;
  ASSERT_EQ(decode(view(b, n), p), DecodeStatus::kOk);
  EXPECT_EQ(p.type, Type::kFrame);
  can_frame g{};
  TimeNs ts = 0;
  ASSERT_TRUE(decode_frame(p.payload, g, ts));
  EXPECT_EQ(ts, 123456789);
  EXPECT_EQ(g.can_id, f.can_id);
  EXPECT_EQ(g.len, 3);
  EXPECT_EQ(std::memcmp(g.data, f.data, 8), 0);
}

TEST(VirtualBusWire, HeaderErrorsAreDetected) {
  Buffer b{};
  const std::size_t n = encode_frame(b, make_frame(1, {}), 0);
  Packet p;
  EXPECT_EQ(decode(view(b, 5), p), DecodeStatus::kTooShort);
  EXPECT_EQ(decode(view(b, n - 1), p), DecodeStatus::kBadLength);
  Buffer c = b;
  c[0] ^= 0xFF;
  EXPECT_EQ(decode(view(c, n), p), DecodeStatus::kBadMagic);
  c = b;
  c[4] = kVersion + 1;
  EXPECT_EQ(decode(view(c, n), p), DecodeStatus::kBadVersion);
  c = b;
  c[5] = 99;
  EXPECT_EQ(decode(view(c, n), p), DecodeStatus::kUnknownType);
  c[5] = 0;
  EXPECT_EQ(decode(view(c, n), p), DecodeStatus::kUnknownType);
}

TEST(VirtualBusWire, FrameWithDlcAbove8IsRejected) {
  Buffer b{};
  const std::size_t n = encode_frame(b, make_frame(1, {}), 0);
  b[kHeaderSize + 12] = 9;  // len field after the 8-byte timestamp and 4-byte id
  Packet p;
  ASSERT_EQ(decode(view(b, n), p), DecodeStatus::kOk);
  can_frame f{};
  TimeNs ts = 0;
  EXPECT_FALSE(decode_frame(p.payload, f, ts));
}

TEST(VirtualBusWire, FiltersRoundTripAndCountMustMatchSize) {
  Buffer b{};
  const std::vector<can_filter> in{{0x181, 0x7FF}, {0x200 | CAN_INV_FILTER, 0x700}};
  const std::size_t n = encode_filters(b, in);
  Packet p;
  ASSERT_EQ(decode(view(b, n), p), DecodeStatus::kOk);
  std::array<can_filter, kMaxFilters> out{};
  std::size_t count = 0;
  ASSERT_TRUE(decode_filters(p.payload, out, count));
  ASSERT_EQ(count, 2U);
  EXPECT_EQ(out[1].can_id, 0x200U | CAN_INV_FILTER);
  EXPECT_EQ(out[1].can_mask, 0x700U);
  EXPECT_FALSE(decode_filters(p.payload.first(p.payload.size() - 1), out, count));
  std::vector<can_filter> too_many(kMaxFilters + 1);
  EXPECT_EQ(encode_filters(b, too_many), 0U);
}

TEST(VirtualBusWire, HelloAndCommandRoundTrip) {
  Buffer b{};
  std::size_t n = encode_hello(b, Role::kControl, true, "a-very-long-node-name-that-is-cut-at-32");
  Packet p;
  ASSERT_EQ(decode(view(b, n), p), DecodeStatus::kOk);
  Hello h;
  ASSERT_TRUE(decode_hello(p.payload, h));
  EXPECT_EQ(h.role, Role::kControl);
  EXPECT_TRUE(h.recv_own_msgs);
  EXPECT_EQ(std::string(h.name), "a-very-long-node-name-that-is-cu");

  Command c{CommandOp::kErrorFrame, CAN_ERR_CRTL, -5, {1, 2, 3, 4, 5, 6, 7, 8}};
  n = encode_command(b, c);
  ASSERT_EQ(decode(view(b, n), p), DecodeStatus::kOk);
  Command d;
  ASSERT_TRUE(decode_command(p.payload, d));
  EXPECT_EQ(d.op, CommandOp::kErrorFrame);
  EXPECT_EQ(d.arg32, CAN_ERR_CRTL);
  EXPECT_EQ(d.arg64, -5);
  EXPECT_EQ(d.data[7], 8);
  Buffer bad = b;
  bad[kHeaderSize] = 77;  // unknown op
  ASSERT_EQ(decode(view(bad, n), p), DecodeStatus::kOk);
  EXPECT_FALSE(decode_command(p.payload, d));
}

TEST(VirtualBusWire, StatsReplyRoundTrip) {
  Buffer b{};
  HubStats h;
  h.frames_in = 7;
  h.bus_off = 1;
  std::vector<HubNodeStats> nodes(2);
  nodes[0].name = "a";
  nodes[0].connected = true;
  nodes[0].frames_to = 3;
  nodes[1].name = "ctl";
  nodes[1].control = true;
  nodes[1].malformed = 9;
  const std::size_t n = encode_stats_reply(b, h, nodes);
  Packet p;
  ASSERT_EQ(decode(view(b, n), p), DecodeStatus::kOk);
  HubStats h2;
  std::vector<HubNodeStats> n2;
  ASSERT_TRUE(decode_stats_reply(p.payload, h2, n2));
  EXPECT_EQ(h2.frames_in, 7U);
  EXPECT_EQ(h2.bus_off, 1U);
  ASSERT_EQ(n2.size(), 2U);
  EXPECT_EQ(n2[0].name, "a");
  EXPECT_TRUE(n2[0].connected);
  EXPECT_EQ(n2[0].frames_to, 3U);
  EXPECT_TRUE(n2[1].control);
  EXPECT_EQ(n2[1].malformed, 9U);
  EXPECT_FALSE(decode_stats_reply(p.payload.first(p.payload.size() - 3), h2, n2));
}

TEST(VirtualBusWire, SmallPayloadsValidateTheirValues) {
  Buffer b{};
  Packet p;
  std::size_t n = encode_bus_state(b, true);
  ASSERT_EQ(decode(view(b, n), p), DecodeStatus::kOk);
  bool off = false;
  ASSERT_TRUE(decode_bus_state(p.payload, off));
  EXPECT_TRUE(off);
  b[kHeaderSize] = 2;
  EXPECT_FALSE(decode_bus_state(p.payload, off));
  n = encode_err_mask(b, CAN_ERR_BUSOFF);
  ASSERT_EQ(decode(view(b, n), p), DecodeStatus::kOk);
  can_err_mask_t m = 0;
  ASSERT_TRUE(decode_err_mask(p.payload, m));
  EXPECT_EQ(m, CAN_ERR_BUSOFF);
  EXPECT_FALSE(decode_err_mask(p.payload.first(2), m));
}

}  // namespace
}  // namespace carenav::hal::can::wire
