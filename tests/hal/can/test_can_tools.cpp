// carenav-canbus and carenav-candump started as separate processes.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "carenav/hal/can/can_frame_util.hpp"
#include "carenav/hal/can/virtual_bus_control.hpp"
#include "carenav/hal/can/virtual_bus_transport.hpp"

extern char** environ;

namespace carenav::hal::can {
namespace {

bool exists(const std::string& p) {
  struct stat st{};
  return ::lstat(p.c_str(), &st) == 0;
}

// A child process with its stdout (and stderr) in a pipe; killed if still running
// when the test ends.
class Child {
 public:
  explicit Child(std::vector<std::string> args) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) return;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 2);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
    ::close(fds[1]);
    out_fd_ = fds[0];
  }
  ~Child() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (out_fd_ >= 0) ::close(out_fd_);
  }
  bool started() const { return pid_ > 0; }
  /// Exit status after waiting up to `timeout_s`, or -1.
  int wait(double timeout_s = 20.0) {
    for (double t = 0; t < timeout_s; t += 0.01) {
      int status = 0;
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1;
  }
  void signal(int sig) { ::kill(pid_, sig); }
  /// Reads output until `needle` appears or the timeout passes.
  bool read_until(const std::string& needle, double timeout_s = 20.0) {
    for (double t = 0; t < timeout_s && output_.find(needle) == std::string::npos; t += 0.05) {
      pollfd p{out_fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) == 1) {
        char buf[4096];
        const ssize_t n = ::read(out_fd_, buf, sizeof buf);
        if (n <= 0) break;
        output_.append(buf, static_cast<std::size_t>(n));
      }
    }
    return output_.find(needle) != std::string::npos;
  }
  const std::string& output() const { return output_; }

 private:
  pid_t pid_ = -1;
  int out_fd_ = -1;
  std::string output_;
};

int run(std::vector<std::string> args, std::string* output = nullptr) {
  Child c(std::move(args));
  if (!c.started()) return -1;
  c.read_until("\x01never", 20.0);  // reads to EOF (the child exits) or the timeout
  if (output != nullptr) *output = c.output();
  return c.wait();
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
    ::unlink(path.c_str());
    ::rmdir(dir.c_str());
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
};

TEST_F(CanToolsTest, HubProcessTakesControlCommandsAndCleansUp) {
  Child hub({CARENAV_CANBUS_EXE, "--socket", path, "--seed", "3"});
  ASSERT_TRUE(hub.started());
  ASSERT_TRUE(hub.read_until("serving")) << hub.output();
  ASSERT_TRUE(wait_for_socket());

  auto a = VirtualBusTransport::connect(path);
  auto b = VirtualBusTransport::connect(path);
  b->set_error_mask(CAN_ERR_BUSOFF);

  std::string out;
  ASSERT_EQ(run({CARENAV_CANBUS_EXE, "--socket", path, "--ctl", "busoff"}, &out), 0) << out;
  RxFrame rx;
  bool got = false;
  for (int i = 0; i < 2000 && !got; ++i) {
    got = b->receive(rx) == IoStatus::kOk;
    if (!got) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(got);
  EXPECT_NE(rx.frame.can_id & CAN_ERR_BUSOFF, 0U);
  EXPECT_EQ(b->send(make_frame(0x181, {})), IoStatus::kBusOff);

  ASSERT_EQ(run({CARENAV_CANBUS_EXE, "--socket", path, "--ctl", "stats"}, &out), 0) << out;
  EXPECT_NE(out.find("bus_off 1"), std::string::npos) << out;
  EXPECT_NE(out.find("error_frames 1"), std::string::npos) << out;
  ASSERT_EQ(run({CARENAV_CANBUS_EXE, "--socket", path, "--ctl", "recover"}, &out), 0) << out;
  ASSERT_EQ(run({CARENAV_CANBUS_EXE, "--socket", path, "--ctl", "stats"}, &out), 0) << out;
  EXPECT_NE(out.find("bus_off 0"), std::string::npos) << out;
  EXPECT_EQ(run({CARENAV_CANBUS_EXE, "--socket", path, "--ctl", "drop", "7"}, &out), 2) << out;
  EXPECT_EQ(run({CARENAV_CANBUS_EXE, "--socket", path, "--ctl", "explode"}, &out), 2) << out;

  hub.signal(SIGTERM);
  EXPECT_EQ(hub.wait(), 0) << hub.output();
  EXPECT_FALSE(exists(path));
  RxFrame gone;
  for (int i = 0; i < 100 && a->receive(gone) == IoStatus::kWouldBlock; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(a->receive(gone), IoStatus::kClosed);
}

TEST_F(CanToolsTest, CandumpPrintsFramesCandumpStyle) {
  Child hub({CARENAV_CANBUS_EXE, "--socket", path});
  ASSERT_TRUE(hub.read_until("serving")) << hub.output();
  ASSERT_TRUE(wait_for_socket());
  Child dump({CARENAV_CANDUMP_EXE, "--count", "2", path, "181:7FF"});
  ASSERT_TRUE(dump.started());
  // candump says when its filters and error mask are sent. It connected first, so
  // it has the hub's lowest slot and its setup packets are read before the control
  // client's command.
  ASSERT_TRUE(dump.read_until("listening on")) << dump.output();
  VirtualBusControl ctl(path);
  auto a = VirtualBusTransport::connect(path);
  ASSERT_EQ(a->send(make_frame(0x182, {0x01})), IoStatus::kOk);  // filtered out
  ASSERT_EQ(a->send(make_frame(0x181, {0x0F, 0, 0, 0, 0, 0, 0, 0})), IoStatus::kOk);
  ctl.error_frame(CAN_ERR_CRTL, {0, CAN_ERR_CRTL_RX_WARNING});
  // Two connections: the hub may hand over the error frame or the data frame first.
  ASSERT_TRUE(dump.read_until("ERRORFRAME")) << dump.output();
  ASSERT_TRUE(dump.read_until(" 181 ")) << dump.output();
  EXPECT_EQ(dump.wait(), 0);
  const std::string& out = dump.output();
  EXPECT_NE(out.find(") vbus  181   [8]  0F 00 00 00 00 00 00 00\n"), std::string::npos) << out;
  EXPECT_EQ(out.find(" 182 "), std::string::npos) << out;
  EXPECT_NE(out.find("20000004   [8]  00 04 00 00 00 00 00 00   ERRORFRAME controller-problem"), std::string::npos)
      << out;
  EXPECT_NE(out.find("\n("), std::string::npos) << out;  // frame lines start with the time
  hub.signal(SIGINT);
  EXPECT_EQ(hub.wait(), 0);
  EXPECT_FALSE(exists(path));
}

TEST_F(CanToolsTest, ErrorsAreReportedWithExitCodes) {
  std::string out;
  EXPECT_EQ(run({CARENAV_CANBUS_EXE, "--socket", path, "--ctl", "stats"}, &out), 1);
  EXPECT_NE(out.find(path), std::string::npos) << out;
  EXPECT_EQ(run({CARENAV_CANBUS_EXE, "--drop", "0.1"}, &out), 2);
  EXPECT_NE(out.find("--socket PATH is required"), std::string::npos) << out;
  EXPECT_EQ(run({CARENAV_CANBUS_EXE, "--socket", path, "--drop", "3"}, &out), 1);
  EXPECT_NE(out.find("drop_probability"), std::string::npos) << out;
  EXPECT_FALSE(exists(path));
  EXPECT_EQ(run({CARENAV_CANDUMP_EXE, path}, &out), 1);
  EXPECT_NE(out.find("connect"), std::string::npos) << out;
  EXPECT_EQ(run({CARENAV_CANDUMP_EXE, path, "zz:1"}, &out), 2);
  EXPECT_EQ(run({CARENAV_CANDUMP_EXE, "socketcan:carenav_nx0"}, &out), 1);
  EXPECT_NE(out.find("carenav_nx0"), std::string::npos) << out;
}

}  // namespace
}  // namespace carenav::hal::can
