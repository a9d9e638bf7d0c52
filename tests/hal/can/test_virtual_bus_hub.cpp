// The virtual bus hub in deterministic (pump) mode with in-process nodes.
#include "carenav/hal/can/virtual_bus_hub.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstring>
#include <tuple>
#include <vector>

#include "carenav/hal/can/can_frame_util.hpp"

namespace carenav::hal::can {
namespace {

std::vector<RxFrame> drain(VirtualBusTransport& node) {
  std::vector<RxFrame> out;
  RxFrame rx;
  while (node.receive(rx) == IoStatus::kOk) out.push_back(rx);
  return out;
}

void send_ok(VirtualBusTransport& node, canid_t id, std::initializer_list<std::uint8_t> data = {}) {
  ASSERT_EQ(node.send(make_frame(id, data)), IoStatus::kOk);
}

class HubTest : public ::testing::Test {
 protected:
  void SetUp() override {
    a = hub.connect_inprocess("a");
    b = hub.connect_inprocess("b");
    c = hub.connect_inprocess("c");
  }
  VirtualBusHub hub;
  std::unique_ptr<VirtualBusTransport> a, b, c;
};

TEST_F(HubTest, DeliversToEveryOtherNodeNotTheSender) {
  send_ok(*a, 0x181, {0x0F});
  hub.pump(1000);
  const auto rb = drain(*b);
  const auto rc = drain(*c);
  ASSERT_EQ(rb.size(), 1U);
  ASSERT_EQ(rc.size(), 1U);
  EXPECT_TRUE(drain(*a).empty());
  EXPECT_EQ(rb[0].frame.can_id, 0x181U);
  EXPECT_EQ(rb[0].frame.data[0], 0x0F);
  EXPECT_EQ(rb[0].timestamp, 1000);  // delivery time on the pump's clock
  const HubStats s = hub.stats();
  EXPECT_EQ(s.frames_in, 1U);
  EXPECT_EQ(s.frames_delivered, 2U);
  EXPECT_EQ(s.nodes_connected, 3U);
  EXPECT_EQ(a->stats().tx_frames, 1U);
  EXPECT_EQ(b->stats().rx_frames, 1U);
  const auto ns = hub.node_stats();
  ASSERT_EQ(ns.size(), 3U);
  EXPECT_EQ(ns[0].name, "a");
  EXPECT_EQ(ns[0].frames_from, 1U);
  EXPECT_EQ(ns[1].frames_to, 1U);
}

TEST_F(HubTest, RecvOwnMsgsEchoesToTheSender) {
  auto d = hub.connect_inprocess("d", true);
  send_ok(*d, 0x10);
  hub.pump(0);
  EXPECT_EQ(drain(*d).size(), 1U);
  d->set_recv_own_msgs(false);
  send_ok(*d, 0x11);
  hub.pump(0);
  EXPECT_TRUE(drain(*d).empty());
  EXPECT_EQ(drain(*a).size(), 2U);
}

TEST_F(HubTest, FiltersAreAppliedAtTheHub) {
  const std::array<can_filter, 1> flt{{{0x181, CAN_SFF_MASK}}};
  b->set_filters(flt);
  hub.pump(0);  // the hub reads the filter
  send_ok(*a, 0x181);
  send_ok(*a, 0x182);
  hub.pump(0);
  const auto rb = drain(*b);
  ASSERT_EQ(rb.size(), 1U);
  EXPECT_EQ(rb[0].frame.can_id, 0x181U);
  EXPECT_EQ(drain(*c).size(), 2U);
  EXPECT_EQ(hub.stats().filtered_out, 1U);
  EXPECT_EQ(hub.node_stats()[1].filtered_out, 1U);
}

TEST_F(HubTest, InvertedFilter) {
  const std::array<can_filter, 1> flt{{{0x700 | CAN_INV_FILTER, 0x780}}};  // not NMT heartbeats
  b->set_filters(flt);
  hub.pump(0);
  send_ok(*a, 0x701);
  send_ok(*a, 0x181);
  hub.pump(0);
  const auto rb = drain(*b);
  ASSERT_EQ(rb.size(), 1U);
  EXPECT_EQ(rb[0].frame.can_id, 0x181U);
}

TEST_F(HubTest, NewFiltersApplyAtOnceToFramesInFlight) {
  send_ok(*a, 0x181);  // read by the hub before b's new filter (slot order)
  const std::array<can_filter, 1> flt{{{0x200, CAN_SFF_MASK}}};
  b->set_filters(flt);
  hub.pump(0);
  EXPECT_TRUE(drain(*b).empty());
  EXPECT_EQ(drain(*c).size(), 1U);
}

TEST_F(HubTest, EmptyFilterListReceivesOnlyErrorFrames) {
  b->set_filters({});
  b->set_error_mask(CAN_ERR_CRTL);
  hub.pump(0);
  send_ok(*a, 0x181);
  hub.pump(0);
  hub.inject_error_frame(CAN_ERR_CRTL, {0, CAN_ERR_CRTL_RX_WARNING}, 5);
  const auto rb = drain(*b);
  ASSERT_EQ(rb.size(), 1U);
  EXPECT_TRUE(is_error_frame(rb[0].frame));
}

TEST_F(HubTest, ErrorFrameInjectionHonoursErrorMasks) {
  b->set_error_mask(CAN_ERR_CRTL);
  c->set_error_mask(CAN_ERR_BUSOFF);
  hub.pump(0);
  hub.inject_error_frame(CAN_ERR_CRTL, {0, CAN_ERR_CRTL_RX_WARNING}, 42);
  const auto rb = drain(*b);
  ASSERT_EQ(rb.size(), 1U);
  EXPECT_EQ(rb[0].frame.can_id, CAN_ERR_FLAG | CAN_ERR_CRTL);
  EXPECT_EQ(rb[0].frame.len, CAN_ERR_DLC);
  EXPECT_EQ(rb[0].frame.data[1], CAN_ERR_CRTL_RX_WARNING);
  EXPECT_EQ(rb[0].timestamp, 42);
  EXPECT_EQ(b->stats().rx_error_frames, 1U);
  EXPECT_TRUE(drain(*c).empty());  // asked for bus-off only
  EXPECT_TRUE(drain(*a).empty());  // default error mask is 0, as CAN_RAW
  EXPECT_EQ(hub.stats().error_frames, 1U);
}

TEST_F(HubTest, BusOffRefusesSendsUntilRecovery) {
  b->set_error_mask(CAN_ERR_BUSOFF | CAN_ERR_RESTARTED);
  hub.pump(0);
  hub.set_bus_off(100);
  EXPECT_TRUE(hub.bus_off());
  auto rb = drain(*b);
  ASSERT_EQ(rb.size(), 1U);
  EXPECT_EQ(rb[0].frame.can_id & CAN_ERR_BUSOFF, static_cast<canid_t>(CAN_ERR_BUSOFF));
  EXPECT_TRUE(b->bus_off());
  EXPECT_EQ(b->send(make_frame(0x181, {})), IoStatus::kBusOff);
  EXPECT_EQ(b->stats().tx_failed, 1U);
  // a has not read the announcement yet: its frame is discarded by the hub.
  send_ok(*a, 0x182);
  hub.pump(200);
  EXPECT_TRUE(drain(*c).empty());  // c learns bus-off (no error frame: mask 0)
  EXPECT_TRUE(c->bus_off());
  EXPECT_EQ(hub.stats().dropped_bus_off, 1U);
  EXPECT_EQ(hub.stats().bus_off, 1U);
  // A node that joins during bus-off is told at once.
  auto late = hub.connect_inprocess("late");
  EXPECT_TRUE(drain(*late).empty());
  EXPECT_TRUE(late->bus_off());

  hub.recover(300);
  rb = drain(*b);
  ASSERT_EQ(rb.size(), 1U);
  EXPECT_EQ(rb[0].frame.can_id & CAN_ERR_RESTARTED, static_cast<canid_t>(CAN_ERR_RESTARTED));
  EXPECT_FALSE(b->bus_off());
  send_ok(*b, 0x183);
  hub.pump(400);
  const auto rc = drain(*c);
  ASSERT_EQ(rc.size(), 1U);
  EXPECT_EQ(rc[0].frame.can_id, 0x183U);
}

TEST(VirtualBusHub, DelayIsMeasuredInPumpTime) {
  VirtualBusConfig cfg;
  cfg.delay = from_millis(5);
  VirtualBusHub hub(cfg);
  auto a = hub.connect_inprocess("a");
  auto b = hub.connect_inprocess("b");
  send_ok(*a, 0x181);
  hub.pump(0);
  EXPECT_TRUE(drain(*b).empty());
  EXPECT_EQ(hub.stats().pending, 1U);
  hub.pump(from_millis(5) - 1);
  EXPECT_TRUE(drain(*b).empty());
  hub.pump(from_millis(5));
  const auto rb = drain(*b);
  ASSERT_EQ(rb.size(), 1U);
  EXPECT_EQ(rb[0].timestamp, from_millis(5));
  EXPECT_EQ(hub.stats().pending, 0U);
}

TEST(VirtualBusHub, BusOffLosesDelayedFrames) {
  VirtualBusConfig cfg;
  cfg.delay = from_millis(1);
  VirtualBusHub hub(cfg);
  auto a = hub.connect_inprocess("a");
  auto b = hub.connect_inprocess("b");
  send_ok(*a, 0x181);
  hub.pump(0);
  hub.set_bus_off(10);
  hub.recover(20);
  hub.pump(from_millis(2));
  EXPECT_TRUE(drain(*b).empty());
  EXPECT_EQ(hub.stats().dropped_bus_off, 1U);
}

TEST(VirtualBusHub, DelayQueueOverflowIsCounted) {
  VirtualBusConfig cfg;
  cfg.delay = from_millis(1);
  cfg.delay_queue_capacity = 4;
  VirtualBusHub hub(cfg);
  auto a = hub.connect_inprocess("a");
  auto b = hub.connect_inprocess("b");
  for (int i = 0; i < 6; ++i) send_ok(*a, static_cast<canid_t>(i));
  hub.pump(0);
  hub.pump(from_millis(1));
  EXPECT_EQ(drain(*b).size(), 4U);
  EXPECT_EQ(hub.stats().queue_overflow, 2U);
}

TEST(VirtualBusHub, DropProbabilityIsStatisticallyRight) {
  VirtualBusConfig cfg;
  cfg.drop_probability = 0.3;
  cfg.seed = 42;
  VirtualBusHub hub(cfg);
  auto a = hub.connect_inprocess("a");
  auto b = hub.connect_inprocess("b");
  constexpr int kFrames = 20000;
  std::size_t received = 0;
  for (int i = 0; i < kFrames; i += 100) {
    for (int k = 0; k < 100; ++k) send_ok(*a, 0x181);
    hub.pump(i);
    received += drain(*b).size();
  }
  // Binomial(20000, 0.7): sd = 64.8; 5 sd either side.
  EXPECT_NEAR(static_cast<double>(received), 0.7 * kFrames, 5 * std::sqrt(kFrames * 0.3 * 0.7));
  const HubStats s = hub.stats();
  EXPECT_EQ(s.frames_in, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(s.dropped_injected + received, static_cast<std::uint64_t>(kFrames));
}

TEST(VirtualBusHub, DropOneLosesEverythingAndZeroNothing) {
  VirtualBusHub hub;
  auto a = hub.connect_inprocess("a");
  auto b = hub.connect_inprocess("b");
  hub.set_drop_probability(1.0);
  for (int k = 0; k < 50; ++k) send_ok(*a, 0x181);
  hub.pump(0);
  EXPECT_TRUE(drain(*b).empty());
  hub.set_drop_probability(0.0);
  for (int k = 0; k < 50; ++k) send_ok(*a, 0x181);
  hub.pump(0);
  EXPECT_EQ(drain(*b).size(), 50U);
}

// A run with drops, delay, three talkers and pumps at uneven times; returns what
// each node received (id, first data byte, timestamp) in order.
using Trace = std::vector<std::vector<std::tuple<canid_t, int, TimeNs>>>;
Trace scripted_run(std::uint64_t seed) {
  VirtualBusConfig cfg;
  cfg.drop_probability = 0.2;
  cfg.delay = 700 * kNsPerMicrosecond;
  cfg.seed = seed;
  VirtualBusHub hub(cfg);
  std::vector<std::unique_ptr<VirtualBusTransport>> nodes;
  for (int i = 0; i < 3; ++i) nodes.push_back(hub.connect_inprocess("n" + std::to_string(i)));
  Trace trace(3);
  for (int step = 0; step < 300; ++step) {
    for (int i = 0; i < 3; ++i) {
      if ((step + i) % (i + 1) == 0) {
        EXPECT_EQ(nodes[static_cast<std::size_t>(i)]->send(
                      make_frame(static_cast<canid_t>(0x100 * (i + 1) + step % 16), {static_cast<std::uint8_t>(step)})),
                  IoStatus::kOk);
      }
    }
    hub.pump(step * 250 * kNsPerMicrosecond + (step % 3) * 10);
    for (int i = 0; i < 3; ++i) {
      for (const RxFrame& rx : drain(*nodes[static_cast<std::size_t>(i)])) {
        trace[static_cast<std::size_t>(i)].emplace_back(rx.frame.can_id, rx.frame.data[0], rx.timestamp);
      }
    }
  }
  return trace;
}

TEST(VirtualBusHub, SameInputsGiveTheSameDeliveries) {
  const Trace first = scripted_run(7);
  const Trace second = scripted_run(7);
  ASSERT_GT(first[0].size(), 100U);
  EXPECT_EQ(first, second);
  EXPECT_NE(first, scripted_run(8));  // the seed matters, so the comparison can fail
}

TEST(VirtualBusHub, MalformedPacketsFromANodeAreCountedAndSkipped) {
  VirtualBusHub hub;
  auto b = hub.connect_inprocess("b");
  int fds[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, fds), 0);
  ASSERT_TRUE(hub.adopt_connection(fds[0]));
  const int raw = fds[1];
  std::array<std::uint8_t, wire::kMaxPacket> buf{};
  auto send_raw = [&](std::size_t n) { ASSERT_EQ(::send(raw, buf.data(), n, 0), static_cast<ssize_t>(n)); };
  send_raw(wire::encode_hello(buf, wire::Role::kNode, false, "raw"));
  hub.pump(0);
  std::array<std::uint8_t, 64> in{};
  ASSERT_GT(::recv(raw, in.data(), in.size(), MSG_DONTWAIT), 0);  // HelloAck

  const std::uint8_t junk[3] = {1, 2, 3};
  ASSERT_EQ(::send(raw, junk, 3, 0), 3);                             // shorter than a header
  std::size_t n = wire::encode_frame(buf, make_frame(0x1, {}), 0);
  buf[0] ^= 0x55;                                                     // bad magic
  send_raw(n);
  n = wire::encode_frame(buf, make_frame(0x2, {}), 0);
  send_raw(n - 2);                                                    // length mismatch
  n = wire::encode_frame(buf, make_frame(0x3, {}), 0);
  buf[wire::kHeaderSize + 12] = 12;                                   // DLC 12
  send_raw(n);
  send_raw(wire::encode_frame(buf, make_error_frame(CAN_ERR_BUSOFF), 0));  // nodes cannot send error frames
  send_raw(wire::encode_bus_state(buf, true));                        // hub-to-node type
  send_raw(wire::encode_frame(buf, make_frame(0x4, {9}), 0));          // the good one
  hub.pump(0);
  const auto rb = drain(*b);
  ASSERT_EQ(rb.size(), 1U);
  EXPECT_EQ(rb[0].frame.can_id, 0x4U);
  EXPECT_EQ(hub.stats().malformed, 6U);
  EXPECT_EQ(hub.node_stats()[1].malformed, 6U);
  EXPECT_FALSE(hub.bus_off());
  ::close(raw);
  hub.pump(0);
  EXPECT_EQ(hub.stats().nodes_connected, 1U);
}

TEST(VirtualBusHub, WrongPeerIsRejected) {
  VirtualBusHub hub;
  int fds[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, fds), 0);
  ASSERT_TRUE(hub.adopt_connection(fds[0]));
  const char hello[] = "GET / HTTP/1.0\r\n\r\n";
  ASSERT_GT(::send(fds[1], hello, sizeof hello, 0), 0);
  hub.pump(0);
  EXPECT_EQ(hub.stats().rejected_peers, 1U);
  EXPECT_EQ(hub.stats().nodes_connected, 0U);
  char c = 0;
  EXPECT_EQ(::recv(fds[1], &c, 1, 0), 0);  // closed by the hub
  ::close(fds[1]);
}

TEST(VirtualBusHub, MalformedPacketsToANodeAreCountedAndSkipped) {
  int fds[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, fds), 0);
  auto node = VirtualBusTransport::adopt(fds[1], "n");
  std::array<std::uint8_t, wire::kMaxPacket> buf{};
  const std::uint8_t junk[2] = {0xFF, 0xFF};
  ASSERT_EQ(::send(fds[0], junk, 2, 0), 2);
  std::size_t n = wire::encode_frame(buf, make_frame(0x1, {}), 0);
  buf[4] = 9;  // version
  ASSERT_GT(::send(fds[0], buf.data(), n, 0), 0);
  n = wire::encode_frame(buf, make_frame(0x2, {}), 0);
  buf[wire::kHeaderSize + 12] = 200;
  ASSERT_GT(::send(fds[0], buf.data(), n, 0), 0);
  n = wire::encode_filters(buf, {});  // node-to-hub type
  ASSERT_GT(::send(fds[0], buf.data(), n, 0), 0);
  n = wire::encode_frame(buf, make_frame(0x5, {7}), 99);
  ASSERT_GT(::send(fds[0], buf.data(), n, 0), 0);
  RxFrame rx;
  ASSERT_EQ(node->receive(rx), IoStatus::kOk);
  EXPECT_EQ(rx.frame.can_id, 0x5U);
  EXPECT_EQ(rx.timestamp, 99);
  EXPECT_EQ(node->stats().rx_malformed, 4U);
  EXPECT_EQ(node->receive(rx), IoStatus::kWouldBlock);
  ::close(fds[0]);
  EXPECT_EQ(node->receive(rx), IoStatus::kClosed);
  EXPECT_EQ(node->send(make_frame(1, {})), IoStatus::kClosed);
}

TEST(VirtualBusHub, NodeThatDoesNotReadOverflowsAlone) {
  VirtualBusHub hub;
  auto a = hub.connect_inprocess("a");
  auto b = hub.connect_inprocess("b");
  auto c = hub.connect_inprocess("c");
  std::size_t c_received = 0;
  constexpr int kFrames = 5000;
  for (int i = 0; i < kFrames; i += 50) {
    for (int k = 0; k < 50; ++k) send_ok(*a, 0x181);
    hub.pump(i);
    c_received += drain(*c).size();  // b never reads
  }
  EXPECT_EQ(c_received, static_cast<std::size_t>(kFrames));
  const auto ns = hub.node_stats();
  EXPECT_GT(ns[1].rx_overflow, 0U);
  EXPECT_EQ(ns[1].frames_to + ns[1].rx_overflow, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(ns[2].rx_overflow, 0U);
}

TEST(VirtualBusHub, DisconnectedNodeFreesItsSlot) {
  VirtualBusConfig cfg;
  cfg.max_nodes = 2;
  VirtualBusHub hub(cfg);
  auto a = hub.connect_inprocess("a");
  auto b = hub.connect_inprocess("b");
  EXPECT_THROW((void)hub.connect_inprocess("c"), ConfigError);
  b.reset();
  hub.pump(0);
  EXPECT_EQ(hub.stats().nodes_connected, 1U);
  auto c = hub.connect_inprocess("c");
  send_ok(*a, 0x181);
  hub.pump(0);
  EXPECT_EQ(drain(*c).size(), 1U);
}

TEST(VirtualBusHub, NodesSeeTheBusCloseWhenTheHubGoes) {
  auto hub = std::make_unique<VirtualBusHub>();
  auto a = hub->connect_inprocess("a");
  hub.reset();
  RxFrame rx;
  EXPECT_EQ(a->receive(rx), IoStatus::kClosed);
}

TEST(VirtualBusHub, InvalidFramesAreNotSent) {
  VirtualBusHub hub;
  auto a = hub.connect_inprocess("a");
  can_frame f = make_frame(0x181, {});
  f.len = 9;
  EXPECT_EQ(a->send(f), IoStatus::kError);
  EXPECT_EQ(a->send(make_error_frame(CAN_ERR_CRTL)), IoStatus::kError);
  EXPECT_EQ(a->stats().tx_failed, 2U);
}

TEST(VirtualBusHub, InvalidConfigurationNamesTheField) {
  VirtualBusConfig cfg;
  cfg.drop_probability = 1.5;
  cfg.delay = -1;
  try {
    VirtualBusHub hub(cfg);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("virtual_bus.drop_probability"), std::string::npos) << msg;
    EXPECT_NE(msg.find("virtual_bus.delay"), std::string::npos) << msg;
  }
}

TEST(VirtualBusHub, TooManyFiltersAreRefusedAndTheOldOnesKept) {
  VirtualBusHub hub;
  auto a = hub.connect_inprocess("a");
  auto b = hub.connect_inprocess("b");
  std::vector<can_filter> many(wire::kMaxFilters + 1, can_filter{0x999, CAN_SFF_MASK});
  b->set_filters(many);
  EXPECT_NE(b->last_error().find("at most 512"), std::string::npos) << b->last_error();
  send_ok(*a, 0x181);
  hub.pump(0);
  EXPECT_EQ(drain(*b).size(), 1U);
  // The maximum is accepted.
  many.pop_back();
  many.back() = can_filter{0x181, CAN_SFF_MASK};
  b->set_filters(many);
  send_ok(*a, 0x181);
  send_ok(*a, 0x182);
  hub.pump(0);
  EXPECT_EQ(drain(*b).size(), 1U);
}

}  // namespace
}  // namespace carenav::hal::can
