// carenav-canbus and carenav-candump started as separate processes.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "carenav/hal/can/can_frame_util.hpp"
#include "carenav/hal/can/virtual_bus_control.hpp"
#include "carenav/hal/can/virtual_bus_transport.hpp"
#include "child_process.hpp"

namespace carenav::hal::can {
namespace {

using carenav::testing::ChildProcess;

bool exists(const std::string& p) {
  struct stat st{};
  return ::lstat(p.c_str(), &st) == 0;
}

class CanToolsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/carenav-canbus-XXXXXX";
    const char* d = ::mkdtemp(tmpl);
    ASSERT_NE(d, nullptr);
    dir = d;
    path = dir + "/bus.sock";
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);  // the socket (if left) and the output files
  }
  /// Runs a command to its exit (or 20 s): the exit code, its output in `*output`.
  int run(const std::string& program, const std::vector<std::string>& args, std::string* output = nullptr) {
    ChildProcess c(program, args, dir + "/run" + std::to_string(runs_++) + ".out");
    if (!c.started()) return -1;
    const int code = c.wait(20.0);
    if (output != nullptr) *output = c.output();
    return code;
  }
  bool wait_for_socket(double timeout_s = 20.0) const {
    for (double t = 0; t < timeout_s; t += 0.01) {
      if (exists(path)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }
  std::string dir;
  std::string path;

 private:
  int runs_ = 0;
};

TEST_F(CanToolsTest, HubProcessTakesControlCommandsAndCleansUp) {
  ChildProcess hub(CARENAV_CANBUS_EXE, {"--socket", path, "--seed", "3"}, dir + "/hub.out");
  ASSERT_TRUE(hub.started());
  ASSERT_TRUE(hub.wait_for_output("serving", 20.0)) << hub.output();
  ASSERT_TRUE(wait_for_socket());

  auto a = VirtualBusTransport::connect(path);
  auto b = VirtualBusTransport::connect(path);
  b->set_error_mask(CAN_ERR_BUSOFF);

  std::string out;
  ASSERT_EQ(run(CARENAV_CANBUS_EXE, {"--socket", path, "--ctl", "busoff"}, &out), 0) << out;
  RxFrame rx;
  bool got = false;
  for (int i = 0; i < 2000 && !got; ++i) {
    got = b->receive(rx) == IoStatus::kOk;
    if (!got) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(got);
  EXPECT_NE(rx.frame.can_id & CAN_ERR_BUSOFF, 0U);
  EXPECT_EQ(b->send(make_frame(0x181, {})), IoStatus::kBusOff);

  ASSERT_EQ(run(CARENAV_CANBUS_EXE, {"--socket", path, "--ctl", "stats"}, &out), 0) << out;
  EXPECT_NE(out.find("bus_off 1"), std::string::npos) << out;
  EXPECT_NE(out.find("error_frames 1"), std::string::npos) << out;
  ASSERT_EQ(run(CARENAV_CANBUS_EXE, {"--socket", path, "--ctl", "recover"}, &out), 0) << out;
  ASSERT_EQ(run(CARENAV_CANBUS_EXE, {"--socket", path, "--ctl", "stats"}, &out), 0) << out;
  EXPECT_NE(out.find("bus_off 0"), std::string::npos) << out;
  EXPECT_EQ(run(CARENAV_CANBUS_EXE, {"--socket", path, "--ctl", "drop", "7"}, &out), 2) << out;
  EXPECT_EQ(run(CARENAV_CANBUS_EXE, {"--socket", path, "--ctl", "explode"}, &out), 2) << out;

  hub.signal(SIGTERM);
  EXPECT_EQ(hub.wait(20.0), 0) << hub.output();
  EXPECT_FALSE(exists(path));
  RxFrame gone;
  for (int i = 0; i < 100 && a->receive(gone) == IoStatus::kWouldBlock; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(a->receive(gone), IoStatus::kClosed);
}

TEST_F(CanToolsTest, CandumpPrintsFramesCandumpStyle) {
  ChildProcess hub(CARENAV_CANBUS_EXE, {"--socket", path}, dir + "/hub.out");
  ASSERT_TRUE(hub.wait_for_output("serving", 20.0)) << hub.output();
  ASSERT_TRUE(wait_for_socket());
  ChildProcess dump(CARENAV_CANDUMP_EXE, {"--count", "2", path, "181:7FF"}, dir + "/dump.out");
  ASSERT_TRUE(dump.started());
  // candump says when its filters and error mask are sent. It connected first, so
  // it has the hub's lowest slot and its setup packets are read before the control
  // client's command.
  ASSERT_TRUE(dump.wait_for_output("listening on", 20.0)) << dump.output();
  VirtualBusControl ctl(path);
  auto a = VirtualBusTransport::connect(path);
  ASSERT_EQ(a->send(make_frame(0x182, {0x01})), IoStatus::kOk);  // filtered out
  ASSERT_EQ(a->send(make_frame(0x181, {0x0F, 0, 0, 0, 0, 0, 0, 0})), IoStatus::kOk);
  ctl.error_frame(CAN_ERR_CRTL, {0, CAN_ERR_CRTL_RX_WARNING});
  // Two connections: the hub may hand over the error frame or the data frame first.
  ASSERT_TRUE(dump.wait_for_output("ERRORFRAME", 20.0)) << dump.output();
  ASSERT_TRUE(dump.wait_for_output(" 181 ", 20.0)) << dump.output();
  EXPECT_EQ(dump.wait(20.0), 0);
  const std::string out = dump.output();
  EXPECT_NE(out.find(") vbus  181   [8]  0F 00 00 00 00 00 00 00\n"), std::string::npos) << out;
  EXPECT_EQ(out.find(" 182 "), std::string::npos) << out;
  EXPECT_NE(out.find("20000004   [8]  00 04 00 00 00 00 00 00   ERRORFRAME controller-problem"), std::string::npos)
      << out;
  EXPECT_NE(out.find("\n("), std::string::npos) << out;  // frame lines start with the time
  hub.signal(SIGINT);
  EXPECT_EQ(hub.wait(20.0), 0);
  EXPECT_FALSE(exists(path));
}

TEST_F(CanToolsTest, ErrorsAreReportedWithExitCodes) {
  std::string out;
  EXPECT_EQ(run(CARENAV_CANBUS_EXE, {"--socket", path, "--ctl", "stats"}, &out), 1);
  EXPECT_NE(out.find(path), std::string::npos) << out;
  EXPECT_EQ(run(CARENAV_CANBUS_EXE, {"--drop", "0.1"}, &out), 2);
  EXPECT_NE(out.find("--socket PATH is required"), std::string::npos) << out;
  EXPECT_EQ(run(CARENAV_CANBUS_EXE, {"--socket", path, "--drop", "3"}, &out), 1);
  EXPECT_NE(out.find("drop_probability"), std::string::npos) << out;
  EXPECT_FALSE(exists(path));
  EXPECT_EQ(run(CARENAV_CANDUMP_EXE, {path}, &out), 1);
  EXPECT_NE(out.find("connect"), std::string::npos) << out;
  EXPECT_EQ(run(CARENAV_CANDUMP_EXE, {path, "zz:1"}, &out), 2);
  EXPECT_EQ(run(CARENAV_CANDUMP_EXE, {"socketcan:carenav_nx0"}, &out), 1);
  EXPECT_NE(out.find("carenav_nx0"), std::string::npos) << out;
}

}  // namespace
}  // namespace carenav::hal::can
