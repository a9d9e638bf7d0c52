// carenav-drive-emulator as a process on the virtual bus (carenav-canbus), driven by
// an in-process Cia402Client through open_can_transport: bring-up, velocity,
// faults over the control socket, status, SIGTERM. Wall-clock based, so every
// wait is generous; the assertions are on outcomes, not on timing.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "carenav/hal/can/can_transport_factory.hpp"
#include "carenav/hal/can/cia402_client.hpp"
#include "child_process.hpp"

namespace carenav::hal::can {
namespace {

using carenav::testing::ChildProcess;

TimeNs monotonic() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

/// Sends one control datagram from a bound client socket and waits for the reply.
std::string control(const std::string& server, const std::string& client_path, const std::string& line) {
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return "socket failed";
  sockaddr_un me{}, to{};
  me.sun_family = to.sun_family = AF_UNIX;
  std::strncpy(me.sun_path, client_path.c_str(), sizeof me.sun_path - 1);
  std::strncpy(to.sun_path, server.c_str(), sizeof to.sun_path - 1);
  ::unlink(client_path.c_str());
  std::string reply = "no reply";
  if (::bind(fd, reinterpret_cast<sockaddr*>(&me), sizeof me) == 0 &&
      ::sendto(fd, line.data(), line.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to) ==
          static_cast<ssize_t>(line.size())) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 10000) == 1) {
      char buf[4096];
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n > 0) reply.assign(buf, static_cast<std::size_t>(n));
    }
  }
  ::close(fd);
  ::unlink(client_path.c_str());
  return reply;
}

class DriveEmulatorApp : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/carenav-drive-emu-XXXXXX";
    const char* d = ::mkdtemp(tmpl);
    ASSERT_NE(d, nullptr);
    dir_ = d;
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);  // sockets left behind and the output files
  }
  std::string dir_;
};

/// Runs the client against the transport until `pred` or the wall-clock timeout.
template <class Pred>
bool pump(Cia402Client& client, CanTransport& bus, FrameSink& sink, Pred pred, double timeout_s) {
  const TimeNs end = monotonic() + from_seconds(timeout_s);
  while (monotonic() < end) {
    RxFrame rx;
    while (bus.receive(rx) == IoStatus::kOk) {
      rx.timestamp = monotonic();  // one clock for the client, whatever the transport stamps
      client.on_frame(rx);
    }
    client.step(monotonic(), sink);
    for (const can_frame& f : sink) (void)bus.send(f);
    sink.clear();
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

TEST_F(DriveEmulatorApp, BringUpVelocityFaultStatusAndSigterm) {
  const std::string bus_path = dir_ + "/bus.sock", ctl = dir_ + "/ctl.sock";
  ChildProcess hub(CARENAV_CANBUS_EXE, {"--socket", bus_path}, dir_ + "/hub.out");
  ASSERT_TRUE(hub.started());
  ASSERT_TRUE(hub.wait_for_output("serving", 20.0)) << hub.output();
  ChildProcess emu(CARENAV_DRIVE_EMULATOR_EXE,
                   {"--bus", "virtual:" + bus_path, "--nodes", "1,2", "--control", ctl, "--time-constant", "0.05",
                    "--fault", "delay:0@0.5"},
                   dir_ + "/emu.out");
  ASSERT_TRUE(emu.started());
  ASSERT_TRUE(emu.wait_for_output("drive emulator ready", 20.0)) << emu.output();

  std::string error;
  std::unique_ptr<CanTransport> bus = open_can_transport("virtual:" + bus_path, error);
  ASSERT_TRUE(bus) << error;
  const can_filter all{0, 0};
  bus->set_filters(std::span<const can_filter>(&all, 1));
  DriveBusConfig cfg;
  // A loaded CI machine may stall either process for a while: generous timeouts.
  cfg.drive_heartbeat_ms = 100;
  cfg.drive_heartbeat_timeout_ms = 2000;
  cfg.controller_heartbeat_ms = 100;
  cfg.drive_consumer_time_ms = 2000;
  cfg.sdo_timeout = 0.5;
  cfg.sdo_retries = 5;
  cfg.boot_timeout = 10.0;
  cfg.enable_timeout = 10.0;
  Cia402Client client(cfg);
  FrameSink sink(64);
  client.start(monotonic());
  ASSERT_TRUE(pump(client, *bus, sink, [&] { return client.operational() || client.in_safe_state(); }, 30.0));
  ASSERT_TRUE(client.operational()) << client.safe_reason_text() << "\n" << emu.output();

  client.set_wheel_velocity(3.0, -2.0);
  EXPECT_TRUE(pump(client, *bus, sink,
                   [&] {
                     return std::fabs(client.feedback(0).velocity - 3.0) < 0.02 &&
                            std::fabs(client.feedback(1).velocity + 2.0) < 0.02;
                   },
                   30.0))
      << client.feedback(0).velocity << " " << client.feedback(1).velocity;

  const std::string status = control(ctl, dir_ + "/me.sock", "status");
  EXPECT_NE(status.find("node 1 nmt=operational state=\"operation enabled\""), std::string::npos) << status;
  EXPECT_NE(status.find("node 2 "), std::string::npos) << status;
  EXPECT_EQ(control(ctl, dir_ + "/me.sock", "bogus 1").rfind("error: unknown command", 0), 0u);
  EXPECT_EQ(control(ctl, dir_ + "/me.sock", "overcurrent 9").rfind("error: no such node", 0), 0u);

  EXPECT_EQ(control(ctl, dir_ + "/me.sock", "overcurrent 2"), "ok overcurrent 2\n");
  ASSERT_TRUE(pump(client, *bus, sink, [&] { return client.in_safe_state(); }, 20.0));
  EXPECT_EQ(client.safe_reason(), SafeReason::kEmcy);
  EXPECT_NE(std::string(client.safe_reason_text()).find("0x2310"), std::string::npos) << client.safe_reason_text();

  EXPECT_TRUE(emu.wait_for_output("scheduled delay 0: ok delay 0", 5.0)) << emu.output();
  emu.signal(SIGTERM);
  EXPECT_EQ(emu.wait(20.0), 0) << emu.output();
  struct stat st{};
  EXPECT_NE(::lstat(ctl.c_str(), &st), 0) << "control socket left behind";
  hub.signal(SIGTERM);
  hub.wait(20.0);
}

TEST_F(DriveEmulatorApp, RejectsBadOptions) {
  ChildProcess a(CARENAV_DRIVE_EMULATOR_EXE, {"--nodes", "1,2"}, dir_ + "/a.out");
  EXPECT_EQ(a.wait(20.0), 2);
  ChildProcess b(CARENAV_DRIVE_EMULATOR_EXE, {"--bus", "virtual:/nonexistent/x.sock", "--nodes", "0"}, dir_ + "/b.out");
  EXPECT_TRUE(b.wait_for_output("bad value for --nodes", 20.0)) << b.output();
  EXPECT_EQ(b.wait(20.0), 2);
  ChildProcess c(CARENAV_DRIVE_EMULATOR_EXE, {"--bus", "virtual:" + dir_ + "/none.sock"}, dir_ + "/c.out");
  EXPECT_EQ(c.wait(20.0), 1);
  ChildProcess d(CARENAV_DRIVE_EMULATOR_EXE, {"--bus", "virtual:x", "--time-constant", "-1"}, dir_ + "/d.out");
  EXPECT_TRUE(d.wait_for_output("motor_time_constant = -1", 20.0)) << d.output();
  EXPECT_EQ(d.wait(20.0), 2);
}

}  // namespace
}  // namespace carenav::hal::can
