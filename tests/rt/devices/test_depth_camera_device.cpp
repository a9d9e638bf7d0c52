// DepthCameraDevice against OpenNI2's Dummy device in a driver repository of its
// own (the approach of tests/hal/camera/test_openni2_depth.cpp): the probe
// (depth_device_probe.cpp) runs the device in a child process whose
// LD_LIBRARY_PATH points OpenNI2 at a temporary directory with symlinks to the
// real libOpenNI2 and the Dummy driver. The Dummy device streams 320 x 240 at
// 30 Hz: row 0 at 2000 mm and a moving disc near 1000 mm.
#include <chrono>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "carenav/rt/devices/depth_camera_device.hpp"
#include "openni2_sandbox.hpp"

namespace carenav::rt {
namespace {

using carenav::testing::field;
using carenav::testing::ProbeResult;

class DepthDeviceDummy : public carenav::testing::OpenNI2Sandbox {
 protected:
  DepthDeviceDummy()
      : OpenNI2Sandbox(CARENAV_DEPTH_DEVICE_PROBE, "depth_device", "sample ", std::chrono::seconds(90)) {}
};

TEST_F(DepthDeviceDummy, FramesBecomeBaseLinkPointsInTheQueue) {
  const ProbeResult r = run({"Dummy", "10"});
  ASSERT_GE(r.records.size(), 10u) << r.out;
  long long prev_id = -1;
  for (const auto& s : r.records) {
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
  EXPECT_TRUE(r.records.empty()) << r.out;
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
