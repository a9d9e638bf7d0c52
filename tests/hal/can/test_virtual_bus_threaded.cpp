// The virtual bus hub serving a socket from its own thread, with nodes and control
// clients connected through the socket path. Waits are bounded and generous; no
// assertion depends on how fast this machine is.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <thread>
#include <vector>

#include "carenav/hal/can/can_frame_util.hpp"
#include "carenav/hal/can/can_transport_factory.hpp"
#include "carenav/hal/can/virtual_bus_control.hpp"
#include "carenav/hal/can/virtual_bus_hub.hpp"

namespace carenav::hal::can {
namespace {

TimeNs now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

bool exists(const std::string& p) {
  struct stat st{};
  return ::lstat(p.c_str(), &st) == 0;
}

// A private directory for the socket, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/carenav-can-XXXXXX";
    const char* d = ::mkdtemp(tmpl);
    if (d != nullptr) path_ = d;
  }
  ~TempDir() {
    if (path_.empty()) return;
    for (const char* f : {"/bus.sock", "/other.sock", "/file"}) ::unlink((path_ + f).c_str());
    ::rmdir(path_.c_str());
  }
  std::string file(const char* name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Receives one frame, waiting up to `timeout_s`.
bool receive_within(CanTransport& t, RxFrame& rx, double timeout_s = 10.0) {
  const TimeNs deadline = now_ns() + from_seconds(timeout_s);
  while (now_ns() < deadline) {
    const IoStatus st = t.receive(rx);
    if (st == IoStatus::kOk) return true;
    if (st != IoStatus::kWouldBlock) return false;
    pollfd p{t.poll_fd(), POLLIN, 0};
    (void)::poll(&p, 1, 50);
  }
  return false;
}

void send_blocking(CanTransport& t, const can_frame& f) {
  for (int tries = 0; tries < 100000; ++tries) {
    const IoStatus st = t.send(f);
    if (st == IoStatus::kOk) return;
    ASSERT_EQ(st, IoStatus::kWouldBlock) << to_string(st);
    pollfd p{t.poll_fd(), POLLOUT, 0};
    (void)::poll(&p, 1, 10);
  }
  FAIL() << "send kept blocking";
}

class ThreadedHubTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path = dir.file("bus.sock");
    hub.start(path);
  }
  TempDir dir;
  std::string path;
  VirtualBusHub hub;
};

TEST_F(ThreadedHubTest, TenThousandFramesWithoutLoss) {
  VirtualNodeOptions oa;
  oa.name = "a";
  VirtualNodeOptions ob;
  ob.name = "b";
  auto a = VirtualBusTransport::connect(path, oa);
  auto b = VirtualBusTransport::connect(path, ob);
  constexpr std::uint32_t kFrames = 10000;
  // Flow control like a CAN bus's bit rate: at most kWindow frames in flight, so a
  // reader slowed down by a loaded machine is never overrun.
  constexpr std::uint32_t kWindow = 64;
  std::atomic<std::uint32_t> received{0};
  std::atomic<bool> in_order{true};
  std::thread reader([&] {
    RxFrame rx;
    for (std::uint32_t i = 0; i < kFrames; ++i) {
      if (!receive_within(*b, rx, 30.0)) return;
      std::uint32_t v = 0;
      std::memcpy(&v, rx.frame.data, 4);
      if (v != i || rx.frame.can_id != 0x180 + (i % 64)) in_order = false;
      received.store(i + 1, std::memory_order_release);
    }
  });
  const TimeNs deadline = now_ns() + 60 * kNsPerSecond;
  for (std::uint32_t i = 0; i < kFrames; ++i) {
    while (i - received.load(std::memory_order_acquire) >= kWindow && now_ns() < deadline) {
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
    std::uint8_t bytes[8]{};
    std::memcpy(bytes, &i, 4);
    send_blocking(*a, make_frame(0x180 + (i % 64), std::span<const std::uint8_t>(bytes, 8)));
  }
  reader.join();
  EXPECT_EQ(received.load(), kFrames);
  EXPECT_TRUE(in_order.load());
  hub.stop();
  const HubStats s = hub.stats();
  EXPECT_EQ(s.frames_in, kFrames);
  EXPECT_EQ(s.frames_delivered, kFrames);
  EXPECT_EQ(s.rx_overflow, 0U);
  EXPECT_EQ(b->stats().rx_frames, kFrames);
}

TEST_F(ThreadedHubTest, ControlClientAppliesFaultsAndReadsStats) {
  auto a = VirtualBusTransport::connect(path);
  auto b = VirtualBusTransport::connect(path);
  b->set_error_mask(CAN_ERR_MASK);
  VirtualBusControl ctl(path);

  ctl.error_frame(CAN_ERR_PROT, {0, 0, CAN_ERR_PROT_BIT});
  RxFrame rx;
  ASSERT_TRUE(receive_within(*b, rx));
  EXPECT_EQ(rx.frame.can_id, CAN_ERR_FLAG | CAN_ERR_PROT);
  EXPECT_EQ(rx.frame.data[2], CAN_ERR_PROT_BIT);

  ctl.bus_off();
  ASSERT_TRUE(receive_within(*b, rx));
  EXPECT_NE(rx.frame.can_id & CAN_ERR_BUSOFF, 0U);
  EXPECT_EQ(b->send(make_frame(0x181, {})), IoStatus::kBusOff);
  std::vector<HubNodeStats> nodes;
  HubStats s = ctl.stats(&nodes);
  EXPECT_EQ(s.bus_off, 1U);
  EXPECT_EQ(s.nodes_connected, 3U);
  ASSERT_EQ(nodes.size(), 3U);
  EXPECT_TRUE(nodes[2].control);

  ctl.recover();
  ASSERT_TRUE(receive_within(*b, rx));
  EXPECT_NE(rx.frame.can_id & CAN_ERR_RESTARTED, 0U);
  EXPECT_FALSE(b->bus_off());

  // Drop everything, then nothing: the marker is the first frame b sees. The hub
  // orders packets per connection only, so wait until it has read a's frames
  // before the control connection switches dropping off.
  ctl.set_drop_probability(1.0);
  const std::uint64_t in_before = ctl.stats().frames_in;
  for (int i = 0; i < 20; ++i) send_blocking(*a, make_frame(0x100, {}));
  for (int i = 0; i < 1000 && ctl.stats().frames_in < in_before + 20; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ctl.set_drop_probability(0.0);
  send_blocking(*a, make_frame(0x222, {}));
  ASSERT_TRUE(receive_within(*b, rx));
  EXPECT_EQ(rx.frame.can_id, 0x222U);
  s = ctl.stats();
  EXPECT_EQ(s.dropped_injected, 20U);

  // A delay is a lower bound on the transit time (the upper bound is up to the machine).
  ctl.set_delay(from_millis(50));
  const TimeNs sent = now_ns();
  send_blocking(*a, make_frame(0x333, {}));
  ASSERT_TRUE(receive_within(*b, rx));
  EXPECT_EQ(rx.frame.can_id, 0x333U);
  EXPECT_GE(rx.timestamp - sent, from_millis(50));
  EXPECT_GE(now_ns() - sent, from_millis(50));

  EXPECT_THROW(ctl.set_drop_probability(2.0), ConfigError);
  EXPECT_THROW(ctl.error_frame(0), ConfigError);  // the hub refuses an empty class mask
}

TEST_F(ThreadedHubTest, FactoryOpensAVirtualBus) {
  std::string error;
  auto a = open_can_transport("virtual:" + path, error);
  ASSERT_NE(a, nullptr) << error;
  auto b = open_can_transport("virtual:" + path, error);
  ASSERT_NE(b, nullptr) << error;
  send_blocking(*a, make_frame(0x181, {0x0F}));
  RxFrame rx;
  ASSERT_TRUE(receive_within(*b, rx));
  EXPECT_EQ(rx.frame.data[0], 0x0F);
}

TEST_F(ThreadedHubTest, StopClosesNodesAndRemovesTheSocket) {
  auto a = VirtualBusTransport::connect(path);
  EXPECT_TRUE(exists(path));
  hub.stop();
  EXPECT_FALSE(hub.running());
  EXPECT_FALSE(exists(path));
  RxFrame rx;
  EXPECT_EQ(a->receive(rx), IoStatus::kClosed);
  EXPECT_THROW(VirtualBusTransport::connect(path), ConfigError);
}

TEST_F(ThreadedHubTest, SecondHubOnALiveSocketIsRefused) {
  VirtualBusHub other;
  try {
    other.start(path);
    FAIL() << "two hubs on one socket";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("another hub"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(exists(path));  // the first hub's socket is left alone
}

TEST_F(ThreadedHubTest, WrongPeerIsDisconnected) {
  const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strcpy(addr.sun_path, path.c_str());
  ASSERT_EQ(::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
  const char junk[] = "not a hello";
  ASSERT_GT(::send(fd, junk, sizeof junk, 0), 0);
  pollfd p{fd, POLLIN, 0};
  ASSERT_EQ(::poll(&p, 1, 10000), 1);
  char c = 0;
  EXPECT_EQ(::recv(fd, &c, 1, 0), 0);
  ::close(fd);
  VirtualBusControl ctl(path);
  EXPECT_EQ(ctl.stats().rejected_peers, 1U);
}

TEST(VirtualBusThreaded, StaleSocketFileIsReplaced) {
  TempDir dir;
  const std::string path = dir.file("bus.sock");
  {  // a socket file nobody listens on, as a killed hub leaves behind
    const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strcpy(addr.sun_path, path.c_str());
    ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
    ::close(fd);
  }
  ASSERT_TRUE(exists(path));
  VirtualBusHub hub;
  hub.start(path);
  auto a = VirtualBusTransport::connect(path);
  EXPECT_EQ(a->name(), "node");
  hub.stop();
  EXPECT_FALSE(exists(path));
}

TEST(VirtualBusThreaded, RegularFileIsNotReplaced) {
  TempDir dir;
  const std::string path = dir.file("file");
  std::ofstream(path) << "keep me";
  VirtualBusHub hub;
  EXPECT_THROW(hub.start(path), ConfigError);
  EXPECT_TRUE(exists(path));
}

TEST(VirtualBusThreaded, NodeDetectsAPeerThatIsNotAHub) {
  TempDir dir;
  const std::string path = dir.file("other.sock");
  const int server = ::socket(AF_UNIX, SOCK_SEQPACKET, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strcpy(addr.sun_path, path.c_str());
  ASSERT_EQ(::bind(server, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(server, 1), 0);
  std::thread fake([server] {
    const int c = ::accept(server, nullptr, nullptr);
    if (c < 0) return;
    char buf[256];
    (void)::recv(c, buf, sizeof buf, 0);
    const char answer[] = "220 smtp.example ESMTP";
    (void)::send(c, answer, sizeof answer, 0);
    (void)::recv(c, buf, sizeof buf, 0);  // until the node gives up and closes
    ::close(c);
  });
  try {
    (void)VirtualBusTransport::connect(path);
    ADD_FAILURE() << "connected to a peer that is not a hub";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("not a carenav virtual CAN hub"), std::string::npos) << e.what();
  }
  fake.join();
  ::close(server);
}

TEST(VirtualBusThreaded, MissingSocketNamesThePath) {
  try {
    (void)VirtualBusTransport::connect("/nonexistent/dir/bus.sock");
    FAIL() << "connected to nothing";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("/nonexistent/dir/bus.sock"), std::string::npos) << msg;
    EXPECT_NE(msg.find(std::strerror(ENOENT)), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace carenav::hal::can
