// SocketCAN: the error paths run everywhere; the bus tests need a vcan interface
// (CARENAV_VCAN=<name> or an existing vcan0) and skip with the reason otherwise.
#include "carenav/hal/can/socketcan_transport.hpp"

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <linux/can/raw.h>

#include "carenav/core/validation.hpp"
#include "carenav/hal/can/can_frame_util.hpp"
#include "carenav/hal/can/can_transport_factory.hpp"

namespace carenav::hal::can {
namespace {

bool kernel_has_can(int& err) {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    err = errno;
    return false;
  }
  ::close(fd);
  return true;
}

TEST(SocketCan, MissingSupportOrInterfaceIsAClearConfigError) {
  int err = 0;
  const bool has_can = kernel_has_can(err);
  try {
    SocketCanTransport t("carenav_nx0");
    FAIL() << "opened a CAN interface that cannot exist";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'carenav_nx0'"), std::string::npos) << msg;
    if (has_can) {
      EXPECT_NE(msg.find("no such interface"), std::string::npos) << msg;
    } else {
      EXPECT_NE(msg.find("CAN_RAW socket"), std::string::npos) << msg;
      EXPECT_NE(msg.find(std::strerror(err)), std::string::npos) << msg;
    }
  }
}

TEST(SocketCan, OverlongInterfaceNameIsRejected) {
  EXPECT_THROW(SocketCanTransport("an-interface-name-too-long"), ConfigError);
  EXPECT_THROW(SocketCanTransport(""), ConfigError);
}

TEST(SocketCan, AvailabilityAgreesWithTheKernel) {
  int err = 0;
  std::string why;
  std::string ifname;
  const bool available = socketcan_available(why, &ifname);
  if (!kernel_has_can(err)) {
    EXPECT_FALSE(available);
    EXPECT_NE(why.find("no kernel CAN support"), std::string::npos) << why;
  } else if (available) {
    EXPECT_TRUE(why.empty());
    EXPECT_FALSE(ifname.empty());
  } else {
    EXPECT_NE(why.find("no CAN interface"), std::string::npos) << why;
  }
}

TEST(SocketCan, FactoryReportsTheCause) {
  std::string error;
  EXPECT_EQ(open_can_transport("socketcan:carenav_nx0", error), nullptr);
  EXPECT_NE(error.find("carenav_nx0"), std::string::npos) << error;
  EXPECT_EQ(open_can_transport("serial:/dev/ttyS0", error), nullptr);
  EXPECT_NE(error.find("expected socketcan:<ifname> or virtual:<socket path>"), std::string::npos) << error;
  EXPECT_EQ(open_can_transport("virtual:/nonexistent/carenav.sock", error), nullptr);
  EXPECT_NE(error.find("/nonexistent/carenav.sock"), std::string::npos) << error;
}

class VcanTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    if (!socketcan_available(why, &ifname)) GTEST_SKIP() << "SocketCAN bus tests skipped: " << why;
  }
  static bool receive_within(SocketCanTransport& t, RxFrame& rx, int timeout_ms = 2000) {
    for (int waited = 0; waited < timeout_ms; waited += 10) {
      if (t.receive(rx) == IoStatus::kOk) return true;
      pollfd p{t.poll_fd(), POLLIN, 0};
      (void)::poll(&p, 1, 10);
    }
    return false;
  }
  std::string ifname;
};

TEST_F(VcanTest, FramesReachOtherSocketsWithKernelTimestamps) {
  SocketCanTransport tx(ifname);
  SocketCanTransport rx_node(ifname);
  ASSERT_EQ(tx.send(make_frame(0x181, {1, 2, 3})), IoStatus::kOk);
  RxFrame rx;
  ASSERT_TRUE(receive_within(rx_node, rx));
  EXPECT_EQ(rx.frame.can_id, 0x181U);
  EXPECT_EQ(rx.frame.len, 3);
  EXPECT_GT(rx.timestamp, 0);
  RxFrame own;
  EXPECT_EQ(tx.receive(own), IoStatus::kWouldBlock);  // no recv_own_msgs by default
}

TEST_F(VcanTest, KernelFiltersApply) {
  SocketCanTransport tx(ifname);
  SocketCanTransport rx_node(ifname);
  const std::array<can_filter, 1> flt{{{0x281 | CAN_INV_FILTER, CAN_SFF_MASK}}};
  rx_node.set_filters(flt);
  ASSERT_TRUE(rx_node.last_error().empty()) << rx_node.last_error();
  ASSERT_EQ(tx.send(make_frame(0x281, {})), IoStatus::kOk);
  ASSERT_EQ(tx.send(make_frame(0x181, {})), IoStatus::kOk);
  RxFrame rx;
  ASSERT_TRUE(receive_within(rx_node, rx));
  EXPECT_EQ(rx.frame.can_id, 0x181U);
}

TEST_F(VcanTest, RecvOwnMsgs) {
  SocketCanTransport t(ifname);
  t.set_recv_own_msgs(true);
  ASSERT_EQ(t.send(make_frame(0x7, {})), IoStatus::kOk);
  RxFrame rx;
  ASSERT_TRUE(receive_within(t, rx));
  EXPECT_EQ(rx.frame.can_id, 0x7U);
}

}  // namespace
}  // namespace carenav::hal::can
