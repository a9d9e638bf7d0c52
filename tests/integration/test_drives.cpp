// The controller's drive path end to end, deterministically: the CiA 402 client on
// the in-process virtual CAN bus with the emulated drives, and each fault the
// safety rules of DESIGN §3 name, scheduled at a known controller time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "carenav/rt/config_loader.hpp"
#include "carenav/rt/controller.hpp"
#include "scenario_util.hpp"

namespace carenav {
namespace {

using testing::TempDir;

constexpr const char* kMission =
    "start: {x: 1.5, y: 1.3, yaw_deg: 0}\n"
    "goals: [{x: 12.0, y: 1.3}]\n";

rt::RunResult run(const TempDir& dir, const std::string& body) {
  hal::save_map_server(testing::walled_box(14.0, 2.6), dir.path() / "map.yaml");
  const auto file = testing::write_text(dir.path() / "run.yaml", testing::base_config("map.yaml", body));
  rt::Controller c(rt::load_controller_config(file));
  return c.run({});
}

const rt::DeviceReport* device(const rt::RunResult& r, const std::string& prefix) {
  for (const auto& d : r.devices) {
    if (d.name.rfind(prefix, 0) == 0) return &d;
  }
  return nullptr;
}

TEST(Drives, TheDefaultConfigurationDrivesThroughCanAndDisablesAtTheEnd) {
  TempDir dir("drives-ok");
  const auto r = run(dir, std::string(kMission) + "duration_s: 40\n");
  ASSERT_EQ(r.outcome, rt::Outcome::Goal) << rt::to_string(r.outcome);
  EXPECT_TRUE(r.safe_reason.empty()) << r.safe_detail;
  const auto* left = device(r, "left drive");
  const auto* bus = device(r, "CAN bus");
  ASSERT_NE(left, nullptr);
  ASSERT_NE(bus, nullptr);
  // Orderly end: wheels ramped to zero, then shutdown (Ready to switch on).
  EXPECT_EQ(left->state, "ready to switch on");
  EXPECT_EQ(bus->state, "disabled");
  // Two TPDOs per drive per SYNC at 100 Hz, and no losses on a clean bus.
  EXPECT_NEAR(left->rate_hz, 200.0, 10.0);
  EXPECT_EQ(left->drops, 0u);
  EXPECT_EQ(bus->errors, 0u);
}

TEST(Drives, HeartbeatStopIsDetectedWithinThreeHeartbeatPeriods) {
  TempDir dir("drives-hb");
  const auto r = run(dir, std::string(kMission) +
                              "duration_s: 40\n"
                              "drives: {faults: [{at_s: 4.0, kind: heartbeat_stop, node: 2}]}\n");
  EXPECT_EQ(r.outcome, rt::Outcome::SafeStop) << rt::to_string(r.outcome);
  EXPECT_EQ(r.safe_reason, "drive_lost");
  EXPECT_NE(r.safe_detail.find("node 2"), std::string::npos) << r.safe_detail;
  // The last heartbeat came at most one 50 ms period before 4.0 s; 3 periods later
  // (plus one 10 ms CAN cycle) the loss is latched.
  EXPECT_GT(r.safe_time_s, 4.0 + 0.10);
  EXPECT_LE(r.safe_time_s, 4.0 + 0.150 + 0.011);
}

TEST(Drives, OverCurrentLatchesAndTheDriveIsNeverReEnabled) {
  TempDir dir("drives-oc");
  // The run goes on in the safe state (as on the robot) until duration_s.
  const auto r = run(dir, std::string(kMission) +
                              "duration_s: 10\n"
                              "runtime: {end_on_safe_state: false}\n"
                              "drives: {faults: [{at_s: 3.0, kind: overcurrent, node: 1}]}\n");
  EXPECT_EQ(r.outcome, rt::Outcome::Timeout) << rt::to_string(r.outcome);
  EXPECT_EQ(r.safe_reason, "drive_fault");
  EXPECT_NE(r.safe_detail.find("EMCY 0x2310"), std::string::npos) << r.safe_detail;
  EXPECT_NEAR(r.safe_time_s, 3.0, 0.02);
  const auto* left = device(r, "left drive");
  const auto* right = device(r, "right drive");
  ASSERT_NE(left, nullptr);
  ASSERT_NE(right, nullptr);
  EXPECT_EQ(left->state, "fault");  // 7 s later: still faulted, no reset was sent
  EXPECT_NE(right->state, "operation enabled");
  EXPECT_EQ(left->last_error, "EMCY 0x2310");
  // The robot stopped within 0.5 s of the fault and stayed put: the faulted wheel
  // is dead and the healthy one was quick-stopped.
  const auto& rec = r.recording;
  std::size_t k = 0;
  while (k < rec.times.size() && rec.times[k] < from_seconds(3.5)) ++k;
  ASSERT_LT(k + 10, rec.times.size());
  double moved = 0.0;
  for (std::size_t i = k; i < rec.robot.size(); ++i) {
    moved = std::max(moved, std::hypot(rec.robot[i].x - rec.robot[k].x, rec.robot[i].y - rec.robot[k].y));
  }
  EXPECT_LT(moved, 0.02);
}

TEST(Drives, BusOffLatchesTheSafeState) {
  TempDir dir("drives-busoff");
  const auto r = run(dir, std::string(kMission) +
                              "duration_s: 40\n"
                              "drives: {faults: [{at_s: 2.5, kind: bus_off}]}\n");
  EXPECT_EQ(r.outcome, rt::Outcome::SafeStop) << rt::to_string(r.outcome);
  EXPECT_EQ(r.safe_reason, "bus_off");
  EXPECT_NEAR(r.safe_time_s, 2.5, 0.011);
}

TEST(Drives, TenPercentFrameLossStillReachesTheGoal) {
  TempDir dir("drives-loss");
  // Lossy-bus margins (as an engineer would set them): 10 heartbeat periods before
  // a drive counts as lost, and more SDO attempts.
  const auto r = run(dir, std::string(kMission) +
                              "duration_s: 40\n"
                              "drives:\n"
                              "  drive_heartbeat_ms: 50\n  drive_heartbeat_timeout_ms: 500\n"
                              "  controller_heartbeat_ms: 50\n  drive_consumer_time_ms: 500\n"
                              "  sdo_retries: 10\n"
                              "  faults: [{at_s: 0.0, kind: drop, value: 0.1}]\n");
  EXPECT_EQ(r.outcome, rt::Outcome::Goal) << rt::to_string(r.outcome) << " " << r.safe_detail;
  const auto* left = device(r, "left drive");
  ASSERT_NE(left, nullptr);
  EXPECT_GT(left->drops, 100u);  // TPDOs really were lost
}

TEST(Drives, FaultRunsAreDeterministic) {
  TempDir a("drives-det-a"), b("drives-det-b");
  const std::string body = std::string(kMission) +
                           "duration_s: 20\n"
                           "drives: {sdo_retries: 10, faults: [{at_s: 0.0, kind: drop, value: 0.05}]}\n";
  const auto ra = run(a, body);
  const auto rb = run(b, body);
  EXPECT_EQ(ra.command_hash, rb.command_hash);
  EXPECT_EQ(ra.outcome, rb.outcome);
}

TEST(Drives, TheDirectBackendStillDrivesTheSimulatedWheels) {
  TempDir dir("drives-direct");
  const auto r = run(dir, std::string(kMission) + "duration_s: 40\ndrives: {backend: direct}\n");
  EXPECT_EQ(r.outcome, rt::Outcome::Goal) << rt::to_string(r.outcome);
  EXPECT_EQ(device(r, "CAN bus"), nullptr);
}

void expect_config_error(const std::string& body, const std::string& needle) {
  TempDir dir("drives-cfg");
  hal::save_map_server(testing::walled_box(14.0, 2.6), dir.path() / "map.yaml");
  const auto file = testing::write_text(dir.path() / "run.yaml", testing::base_config("map.yaml", body));
  try {
    rt::Controller c(rt::load_controller_config(file));
    ADD_FAILURE() << "no error for:\n" << body;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Drives, ConfigurationErrorsNameTheKeyTheValueAndTheRule) {
  const std::string m = kMission;
  expect_config_error(m + "drives: {bus: can0}\n", "drives.bus = can0: must be inprocess, virtual:<socket path>");
  expect_config_error(m + "drives: {backend: ethercat}\n", "drives.backend = ethercat: must be \"can\" or \"direct\"");
  expect_config_error(m + "drives: {left_node_id: 300}\n", "drives.left_node_id = 300: must be an integer in [0, 255]");
  expect_config_error(m + "drives: {faults: [{at_s: 1, kind: fire}]}\n", "drives.faults[0].kind = fire: must be one of");
  expect_config_error(m + "drives: {faults: [{at_s: 1, kind: overcurrent, node: 9}]}\n",
                      "drives.faults[0].node = 9: must be the left or the right drive's node id");
  expect_config_error(m + "drives: {bus: virtual:/nonexistent/canbus.sock}\n", "drives.bus = virtual:/nonexistent/canbus.sock");
  expect_config_error(m + "drives: {sync_rate: 500}\n", "drives.sync_rate = 500");
}

}  // namespace
}  // namespace carenav
