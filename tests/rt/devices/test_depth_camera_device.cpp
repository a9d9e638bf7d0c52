// DepthCameraDevice against OpenNI2's Dummy device in a driver repository of its
// own (the approach of tests/hal/camera/test_openni2_depth.cpp): the probe
// (depth_device_probe.cpp) runs the device in a child process whose
// LD_LIBRARY_PATH points OpenNI2 at a temporary directory with symlinks to the
// real libOpenNI2 and the Dummy driver. The Dummy device streams 320 x 240 at
// 30 Hz: row 0 at 2000 mm and a moving disc near 1000 mm.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../../hal/camera/temp_dir.hpp"
#include "carenav/rt/devices/depth_camera_device.hpp"

extern char** environ;

namespace carenav::rt {
namespace {

namespace fs = std::filesystem;

struct ProbeResult {
  int exit_code = -1;
  std::string out;
  std::map<std::string, std::string> kv;
  std::vector<std::string> samples;
};

ProbeResult run_probe(const std::vector<std::string>& args, const std::string& lib_dir) {
  ProbeResult r;
  std::vector<std::string> env_store;
  for (char** e = environ; *e != nullptr; ++e) {
    if (std::strncmp(*e, "LD_LIBRARY_PATH=", 16) != 0) env_store.emplace_back(*e);
  }
  if (!lib_dir.empty()) env_store.push_back("LD_LIBRARY_PATH=" + lib_dir);
  std::vector<char*> envp;
  for (auto& s : env_store) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::vector<std::string> argv_store{CARENAV_DEPTH_DEVICE_PROBE};
  argv_store.insert(argv_store.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : argv_store) argv.push_back(s.data());
  argv.push_back(nullptr);
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return r;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], STDOUT_FILENO);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    ADD_FAILURE() << "cannot start " << argv[0] << ": " << std::strerror(rc);
    return r;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(90);
  bool killed = false;
  char buf[4096];
  for (;;) {
    pollfd p{fds[0], POLLIN, 0};
    if (poll(&p, 1, 200) > 0) {
      const ssize_t got = read(fds[0], buf, sizeof buf);
      if (got <= 0) break;
      r.out.append(buf, static_cast<std::size_t>(got));
    }
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      killed = true;
      break;
    }
  }
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_FALSE(killed) << "probe timed out; output so far:\n" << r.out;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("sample ", 0) == 0) r.samples.push_back(line);
    else if (line.rfind("health ", 0) == 0) r.kv["health"] = line.substr(7);
    else if (const auto eq = line.find('='); eq != std::string::npos) r.kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return r;
}

long long field(const std::string& line, const std::string& key) {
  const std::string l = " " + line;
  const auto p = l.find(" " + key + "=");
  if (p == std::string::npos) {
    ADD_FAILURE() << "no " << key << " in: " << line;
    return -1;
  }
  return std::atoll(l.c_str() + p + key.size() + 2);
}

class DepthDeviceDummy : public ::testing::Test {
 protected:
  void SetUp() override {
    const ProbeResult where = run_probe({"where"}, "");
    const auto it = where.kv.find("openni2_library");
    ASSERT_TRUE(it != where.kv.end() && it->second != "?") << "probe cannot locate libOpenNI2:\n" << where.out;
    const fs::path lib = fs::canonical(it->second);
    const fs::path dummy = lib.parent_path() / "OpenNI2" / "Drivers" / "libDummyDevice.so.0";
    if (!fs::exists(dummy)) GTEST_SKIP() << "OpenNI2's Dummy driver is not installed at " << dummy;
    fs::create_directories(repo_.path() / "OpenNI2" / "Drivers");
    fs::create_symlink(lib, repo_.path() / "libOpenNI2.so.0");
    fs::create_symlink(dummy, repo_.path() / "OpenNI2" / "Drivers" / "libDummyDevice.so.0");
  }
  ProbeResult run(const std::vector<std::string>& args) {
    ProbeResult r = run_probe(args, repo_.path().string());
    EXPECT_EQ(r.exit_code, 0) << r.out;
    EXPECT_EQ(r.kv["openni2_library"], (repo_.path() / "libOpenNI2.so.0").string()) << r.out;
    return r;
  }
  carenav::testing::TempDir repo_{"depth_device"};
};

TEST_F(DepthDeviceDummy, FramesBecomeBaseLinkPointsInTheQueue) {
  const ProbeResult r = run({"Dummy", "10"});
  ASSERT_GE(r.samples.size(), 10u) << r.out;
  long long prev_id = -1;
  for (const auto& s : r.samples) {
    EXPECT_EQ(field(s, "cam"), 1) << s;
    EXPECT_GE(field(s, "n"), 160) << s;  // at least row 0 (320 px, stride 2); the rest is 0 = no reading
    EXPECT_LE(field(s, "n"), std::atoll(r.kv.at("capacity").c_str()));
    EXPECT_EQ(field(s, "truncated"), 0) << s;
    // Camera 0.1 m ahead of base_link looking along x: the disc near 1.0 m,
    // row 0 at 2.0 m (depth along the optical axis = x here).
    EXPECT_GE(field(s, "xmin_mm"), 1000 + 100 - 150) << s;
    EXPECT_LE(field(s, "xmax_mm"), 2000 + 100 + 5) << s;
    EXPECT_GE(field(s, "xmax_mm"), 2000 + 100 - 5) << s;
    EXPECT_GT(field(s, "id"), prev_id) << s;
    prev_id = field(s, "id");
  }
  EXPECT_EQ(r.kv.at("state"), "streaming") << r.out;
  EXPECT_EQ(std::atoll(r.kv.at("period_ns").c_str()), 33'333'333);
  const std::string h = r.kv.at("health");
  EXPECT_GE(field(h, "frames"), 10) << h;
  EXPECT_EQ(field(h, "errors"), 0) << h;
  EXPECT_GT(std::atoll(r.kv.at("doorbell").c_str()), 0);
  ASSERT_GT(std::atoll(r.kv.at("measured_polls").c_str()), 3) << r.out;
  // libOpenNI2 itself allocates 24 bytes in VideoFrameRef::release() (one per
  // frame, seen in gdb: openni2_depth.cpp's read()); the device's own work —
  // conversion, push, health, publish — must add nothing.
  const long long frames_measured = std::atoll(r.kv.at("measured_frames").c_str());
  ASSERT_GT(frames_measured, 3) << r.out;
  EXPECT_LE(std::atoll(r.kv.at("allocations").c_str()), frames_measured)
      << "more than OpenNI2's one allocation per frame\n" << r.out;
  EXPECT_EQ(r.kv.at("pop_allocations"), "0") << "no allocation per pop\n" << r.out;
}

TEST_F(DepthDeviceDummy, UnknownDeviceStaysConnectingWithTheError) {
  const ProbeResult r = run({"carenav-no-such-camera", "0"});
  EXPECT_TRUE(r.samples.empty()) << r.out;
  EXPECT_EQ(r.kv.at("state"), "connecting") << r.out;
  EXPECT_NE(r.kv.at("error").find("carenav-no-such-camera"), std::string::npos) << r.out;
  const std::string h = r.kv.at("health");
  // Reopened every 0.2 s for 3 s: some attempts, not a busy loop.
  EXPECT_GE(field(h, "errors"), 2) << h;
  EXPECT_LE(field(h, "errors"), 40) << h;
}

TEST(DepthCameraDevice, ConfigErrorsNameTheCamera) {
  DepthCameraConfig cfg;
  cfg.camera.width = 0;
  cfg.camera.camera_index = 2;
  DepthPointsQueue q(DepthPoints{});
  Mailbox<DeviceHealthSnapshot> mb;
  try {
    DepthCameraDevice d(cfg, q, nullptr, mb);
    FAIL() << "accepted width 0";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("depth_cameras[2].camera.width = 0"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace carenav::rt
