// Hardware-in-loop: the controller, the virtual CAN hub and the emulated drives
// as separate processes, as on a bench with real drives. Each fault case asserts
// the safe outcome and the reason the controller reports.
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "carenav/hal/can/socketcan_transport.hpp"
#include "child_process.hpp"

namespace carenav::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// One command to the drive emulator's control socket; returns the reply.
std::string emulator_command(const fs::path& control, const fs::path& reply_path, const std::string& cmd) {
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_un me{}, peer{};
  me.sun_family = peer.sun_family = AF_UNIX;
  std::snprintf(me.sun_path, sizeof me.sun_path, "%s", reply_path.c_str());
  std::snprintf(peer.sun_path, sizeof peer.sun_path, "%s", control.c_str());
  ::unlink(reply_path.c_str());
  if (::bind(fd, reinterpret_cast<sockaddr*>(&me), sizeof me) != 0) {
    ::close(fd);
    return "bind failed";
  }
  timeval tv{2, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  std::string reply;
  if (::sendto(fd, cmd.data(), cmd.size(), 0, reinterpret_cast<sockaddr*>(&peer), sizeof peer) ==
      static_cast<ssize_t>(cmd.size())) {
    char buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n > 0) reply.assign(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  ::unlink(reply_path.c_str());
  return reply;
}

/// The wheel speed a status line reports for `node`, or NaN.
double emulator_velocity(const std::string& status, int node) {
  std::smatch m;
  const std::regex re("node " + std::to_string(node) + " [^\n]*velocity=(-?[0-9.]+)");
  return std::regex_search(status, m, re) ? std::stod(m[1]) : std::nan("");
}

class Hil : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/cnhil-XXXXXX";  // short: Unix socket paths are limited to 107 bytes
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    bus_socket_ = dir_ / "canbus.sock";
    control_ = dir_ / "drives.ctl";
  }
  void TearDown() override {
    controller_.reset();
    emulator_.reset();
    bus_.reset();
    if (::testing::Test::HasFailure()) {
      for (const char* f : {"carenav.out", "emulator.out", "canbus.out"}) {
        std::fprintf(stderr, "---- %s ----\n%s\n", f, slurp(dir_ / f).c_str());
      }
    }
    fs::remove_all(dir_);
  }

  void start_bus(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args{"--socket", bus_socket_.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    bus_ = std::make_unique<ChildProcess>(CANBUS_BIN, args, dir_ / "canbus.out");
    for (int i = 0; i < 200 && !fs::exists(bus_socket_); ++i) std::this_thread::sleep_for(25ms);
    ASSERT_TRUE(fs::exists(bus_socket_)) << slurp(dir_ / "canbus.out");
  }
  void start_emulator(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args{"--bus", "virtual:" + bus_socket_.string(), "--nodes", "1,2", "--control",
                                  control_.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    emulator_ = std::make_unique<ChildProcess>(DRIVE_EMULATOR_BIN, args, dir_ / "emulator.out");
    ASSERT_TRUE(emulator_->wait_for_output("drive emulator ready", 10.0)) << emulator_->output();
  }
  /// config/hil.yaml pointed at this bench's bus, with the goal at x = goal_x and
  /// `drive_overrides` (key, value) set in its drives section.
  fs::path write_config(double goal_x, const std::vector<std::pair<std::string, std::string>>& drive_overrides = {},
                        double duration_s = 60) {
    std::string yaml = slurp(fs::path(CARENAV_SOURCE_DIR) / "config/hil.yaml");
    yaml = std::regex_replace(yaml, std::regex("\nmap: maps/"), "\nmap: " + std::string(CARENAV_SOURCE_DIR) + "/config/maps/");
    yaml = std::regex_replace(yaml, std::regex("bus: virtual:[^ ]+"), "bus: virtual:" + bus_socket_.string());
    yaml = std::regex_replace(yaml, std::regex("- \\{x: 9.0, y: 10.0\\}"), "- {x: " + std::to_string(goal_x) + ", y: 10.0}");
    yaml = std::regex_replace(yaml, std::regex("duration_s: [0-9]+"), "duration_s: " + std::to_string(duration_s));
    for (const auto& [key, value] : drive_overrides) {
      const std::regex existing("\n  " + key + ": [^\n]*");
      if (std::regex_search(yaml, existing)) yaml = std::regex_replace(yaml, existing, "\n  " + key + ": " + value);
      else yaml = std::regex_replace(yaml, std::regex("\nruntime:"), "  " + key + ": " + value + "\n\nruntime:");
    }
    const fs::path p = dir_ / "hil.yaml";
    std::ofstream(p) << yaml;
    return p;
  }
  void start_controller(const fs::path& config) {
    controller_ = std::make_unique<ChildProcess>(
        CARENAV_BIN, std::vector<std::string>{"--config", config.string(), "--realtime", "--summary", summary().string()},
        dir_ / "carenav.out");
  }
  /// Waits until the robot is under way (the emulated wheels turn).
  bool wait_until_driving(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      const double v = emulator_velocity(emulator_command(control_, dir_ / "reply.sock", "status"), 1);
      if (std::isfinite(v) && std::abs(v) > 1.0) return true;
      std::this_thread::sleep_for(100ms);
    }
    return false;
  }
  fs::path summary() const { return dir_ / "summary.json"; }
  nlohmann::json read_summary() const { return nlohmann::json::parse(slurp(summary())); }

  fs::path dir_, bus_socket_, control_;
  std::unique_ptr<ChildProcess> bus_, emulator_, controller_;
};

TEST_F(Hil, DrivesToTheGoalOverTheVirtualBus) {
  start_bus();
  start_emulator();
  start_controller(write_config(9.0));
  ASSERT_EQ(controller_->wait(90.0), 0) << controller_->output();
  const auto s = read_summary();
  EXPECT_EQ(s["outcome"], "goal");
  EXPECT_FALSE(s.contains("safe_state"));
  // The drives were disabled at the end (ramp, then shutdown), not left enabled.
  const std::string status = emulator_command(control_, dir_ / "reply.sock", "status");
  EXPECT_NE(status.find("state=\"ready to switch on\""), std::string::npos) << status;
  EXPECT_NEAR(emulator_velocity(status, 1), 0.0, 0.01) << status;
}

// The production path: the same bench over a kernel vcan interface where the
// kernel has one (CARENAV_VCAN=vcan0, or an existing vcan0).
TEST_F(Hil, DrivesToTheGoalOverKernelVcan) {
  std::string why, ifname;
  if (!hal::can::socketcan_available(why, &ifname)) GTEST_SKIP() << "no kernel vcan here: " << why;
  emulator_ = std::make_unique<ChildProcess>(
      DRIVE_EMULATOR_BIN,
      std::vector<std::string>{"--bus", "socketcan:" + ifname, "--nodes", "1,2", "--control", control_.string()},
      dir_ / "emulator.out");
  ASSERT_TRUE(emulator_->wait_for_output("drive emulator ready", 10.0)) << emulator_->output();
  std::string yaml = slurp(write_config(9.0));
  yaml = std::regex_replace(yaml, std::regex("bus: virtual:[^ ]+"), "bus: socketcan:" + ifname);
  const fs::path cfg = dir_ / "vcan.yaml";
  std::ofstream(cfg) << yaml;
  start_controller(cfg);
  ASSERT_EQ(controller_->wait(90.0), 0) << controller_->output();
  EXPECT_EQ(read_summary()["outcome"], "goal");
}

TEST_F(Hil, EmulatorKilledIsDetectedWithinThreeHeartbeatPeriods) {
  start_bus();
  start_emulator();
  start_controller(write_config(30.0));
  ASSERT_TRUE(wait_until_driving(20.0)) << controller_->output();
  emulator_->signal(SIGKILL);
  ASSERT_EQ(emulator_->wait(5.0), 128 + SIGKILL);
  EXPECT_EQ(controller_->wait(20.0), 1) << controller_->output();
  const auto s = read_summary();
  EXPECT_EQ(s["outcome"], "safe_stop");
  ASSERT_TRUE(s.contains("safe_state")) << s.dump(2);
  EXPECT_EQ(s["safe_state"]["reason"], "drive_lost");
  // The client measures the silence it acted on: 3 periods of 100 ms (hil.yaml)
  // plus one CAN cycle.
  std::smatch m;
  const std::string detail = s["safe_state"]["detail"];
  ASSERT_TRUE(std::regex_search(detail, m, std::regex("no heartbeat for ([0-9.]+) s"))) << detail;
  EXPECT_LE(std::stod(m[1]), 0.300 + 0.011) << detail;
}

TEST_F(Hil, OverCurrentEmcyLatchesTheSafeStateWithoutReEnable) {
  start_bus();
  start_emulator();
  start_controller(write_config(30.0));
  ASSERT_TRUE(wait_until_driving(20.0)) << controller_->output();
  EXPECT_NE(emulator_command(control_, dir_ / "reply.sock", "overcurrent 1").find("ok"), std::string::npos);
  EXPECT_EQ(controller_->wait(20.0), 1) << controller_->output();
  const auto s = read_summary();
  EXPECT_EQ(s["safe_state"]["reason"], "drive_fault") << s.dump(2);
  EXPECT_NE(s["safe_state"]["detail"].get<std::string>().find("EMCY 0x2310"), std::string::npos) << s.dump(2);
  // No re-enable without a fault reset: the faulted drive is still in Fault, the
  // other one was stopped.
  std::this_thread::sleep_for(500ms);
  const std::string status = emulator_command(control_, dir_ / "reply.sock", "status");
  EXPECT_NE(status.find("node 1 nmt=operational state=\"fault\""), std::string::npos) << status;
  EXPECT_NEAR(emulator_velocity(status, 2), 0.0, 0.05) << status;
}

TEST_F(Hil, ControllerKilledTheDrivesStopOnTheirOwn) {
  start_bus();
  start_emulator();
  start_controller(write_config(30.0));
  ASSERT_TRUE(wait_until_driving(20.0)) << controller_->output();
  controller_->signal(SIGKILL);
  ASSERT_EQ(controller_->wait(5.0), 128 + SIGKILL);
  // Consumer time 3 × 100 ms, then a quick stop at 40 rad/s² from at most 10 rad/s.
  std::this_thread::sleep_for(800ms);
  const std::string status = emulator_command(control_, dir_ / "reply.sock", "status");
  EXPECT_NE(status.find("controller_heartbeat=lost"), std::string::npos) << status;
  EXPECT_NEAR(emulator_velocity(status, 1), 0.0, 0.02) << status;
  EXPECT_NEAR(emulator_velocity(status, 2), 0.0, 0.02) << status;
}

TEST_F(Hil, TenPercentFrameLossStillReachesTheGoal) {
  start_bus({"--drop", "0.1", "--seed", "7"});
  start_emulator();
  // A lossy bus needs margins: heartbeats every 50 ms with a 500 ms timeout (10
  // periods: 1e-10 odds of a false loss per beat) and more SDO attempts.
  start_controller(write_config(9.0, {{"drive_heartbeat_ms", "50"},
                                      {"drive_heartbeat_timeout_ms", "500"},
                                      {"controller_heartbeat_ms", "50"},
                                      {"drive_consumer_time_ms", "500"},
                                      {"sdo_retries", "10"}}));
  ASSERT_EQ(controller_->wait(90.0), 0) << controller_->output();
  const auto s = read_summary();
  EXPECT_EQ(s["outcome"], "goal") << s.dump(2);
  // The hub really lost frames on the way.
  ChildProcess stats(CANBUS_BIN, {"--socket", bus_socket_.string(), "--ctl", "stats"}, dir_ / "stats.out");
  ASSERT_EQ(stats.wait(10.0), 0) << stats.output();
  std::smatch m;
  const std::string out = stats.output();
  ASSERT_TRUE(std::regex_search(out, m, std::regex("dropped_injected ([0-9]+)"))) << out;
  EXPECT_GT(std::stoull(m[1]), 100u) << out;
}

TEST_F(Hil, BusOffLatchesTheSafeState) {
  start_bus();
  start_emulator();
  start_controller(write_config(30.0));
  ASSERT_TRUE(wait_until_driving(20.0)) << controller_->output();
  ChildProcess ctl(CANBUS_BIN, {"--socket", bus_socket_.string(), "--ctl", "busoff"}, dir_ / "ctl.out");
  EXPECT_EQ(ctl.wait(10.0), 0) << ctl.output();
  EXPECT_EQ(controller_->wait(20.0), 1) << controller_->output();
  const auto s = read_summary();
  EXPECT_EQ(s["safe_state"]["reason"], "bus_off") << s.dump(2);
}

// The laser over SCIP 2.0 from carenav-laser-emulator (a separate process on
// loopback) instead of the simulator's: scans flow into estimation; when the
// emulator dies the device turns stale and the planner commands zero velocity.
TEST_F(Hil, ScipLaserFeedsEstimationAndAStoppedLaserIsDetected) {
  ChildProcess laser(LASER_EMULATOR_BIN,
                     {"--port", "0", "--map", std::string(CARENAV_SOURCE_DIR) + "/config/maps/ward.yaml", "--pose",
                      "2.2,10.0,0.0"},
                     dir_ / "laser.out");
  ASSERT_TRUE(laser.wait_for_output("listening on port", 10.0)) << laser.output();
  std::smatch m;
  const std::string out = laser.output();
  ASSERT_TRUE(std::regex_search(out, m, std::regex("listening on port ([0-9]+)")));
  std::string yaml = slurp(fs::path(CARENAV_SOURCE_DIR) / "config/sim.yaml");
  yaml = std::regex_replace(yaml, std::regex("\nmap: maps/"), "\nmap: " + std::string(CARENAV_SOURCE_DIR) + "/config/maps/");
  yaml = std::regex_replace(yaml, std::regex("priority: [0-9]+"), "priority: 0");
  yaml = std::regex_replace(yaml, std::regex("duration_s: [0-9]+"), "duration_s: 6");
  yaml += "\nsensors:\n  laser: {source: scip, expected_beams: 1081, scip: {host: 127.0.0.1, port: " + m[1].str() + "}}\n";
  const fs::path cfg = dir_ / "scip.yaml";
  std::ofstream(cfg) << yaml;
  start_controller(cfg);
  ASSERT_TRUE(controller_->wait_for_output("t=2.", 30.0)) << controller_->output();
  laser.signal(SIGKILL);
  ASSERT_EQ(laser.wait(5.0), 128 + SIGKILL);
  EXPECT_EQ(controller_->wait(30.0), 1) << controller_->output();  // timeout: the robot never reached the goal
  const auto s = read_summary();
  const nlohmann::json* dev = nullptr;
  for (const auto& d : s["devices"]) {
    if (d["name"].get<std::string>().rfind("laser (SCIP", 0) == 0) dev = &d;
  }
  ASSERT_NE(dev, nullptr) << s.dump(2);
  EXPECT_EQ((*dev)["state"], "stale") << s.dump(2);
  EXPECT_GT((*dev)["samples"].get<int>(), 40) << s.dump(2);  // > 1 s of scans at 40 Hz before the kill
  EXPECT_GT(s["planner"]["stale_sensing_cycles"].get<int>(), 10) << s.dump(2);  // zero velocity after the kill
  EXPECT_EQ(s["rejected_inputs"]["scans"], 0) << s.dump(2);
}

}  // namespace
}  // namespace carenav::testing
