// The `sensors:` section: defaults, every section read, and errors that name
// the key, the value and the rule (unknown key, wrong type, bad source name,
// validation).
#include <string>

#include <gtest/gtest.h>

#include "carenav/core/depth_points_sample.hpp"
#include "devices/sensors_config_loader.hpp"

namespace carenav::rt {
namespace {

std::string error_of(const std::string& yaml) {
  try {
    (void)load_sensors_config_text(yaml, "test.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

void expect_has(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "\"" << part << "\" not in: " << text;
}

TEST(SensorsConfig, DefaultsAreTheSimulatorAndNoCameras) {
  const SensorsConfig c = load_sensors_config_text("{}", "test.yaml");
  EXPECT_EQ(c.laser.source, "sim");
  EXPECT_FALSE(c.laser.is_scip());
  EXPECT_TRUE(c.depth_cameras.empty());
  EXPECT_EQ(c.ir.source, "none");
  EXPECT_FALSE(c.ir.enabled());
}

TEST(SensorsConfig, ReadsEverySection) {
  const SensorsConfig c = load_sensors_config_text(R"(
sensors:
  laser:
    source: scip
    expected_beams: 682
    stale_periods: 4
    nominal_period_s: 0.1
    scip: {host: 192.168.0.10, port: 10941, start_step: 44, end_step: 725, cluster: 1, backoff_max_s: 2.0}
  depth_cameras:
    - camera: {uri: Dummy, width: 320, height: 240, fps: 30, intrinsics: {fx: 300, fy: 301, cx: 159.5, cy: 119.5}}
      points: {X_base_depth: {x: 0.2, z: 0.9, pitch: 0.4}, stride: 4, z_max: 1.5}
      stale_periods: 6
    - camera: {uri: "1d27/0601@1/2", camera_index: 7}
  ir:
    source: images
    stale_periods: 8
    camera: {source: "ir_%04d.png", width: 24, height: 16, fps: 60, bits: 16,
             pairing: {first_frame: off_axis, max_pair_gap_ms: 30, flip_after: 4}}
)",
                                                   "test.yaml");
  EXPECT_TRUE(c.laser.is_scip());
  EXPECT_EQ(c.laser.expected_beams, 682);  // URG-04LX: steps 44..725
  EXPECT_EQ(c.laser.stale_periods, 4);
  EXPECT_DOUBLE_EQ(c.laser.nominal_period_s, 0.1);
  EXPECT_EQ(c.laser.scip.host, "192.168.0.10");
  EXPECT_EQ(c.laser.scip.port, 10941);
  EXPECT_EQ(c.laser.scip.start_step, 44);
  EXPECT_DOUBLE_EQ(c.laser.scip.backoff_max_s, 2.0);
  ASSERT_EQ(c.depth_cameras.size(), 2u);
  const auto& d0 = c.depth_cameras[0];
  EXPECT_EQ(d0.camera.uri, "Dummy");
  EXPECT_EQ(d0.camera.width, 320);
  EXPECT_EQ(d0.camera.camera_index, 0u) << "the list index by default";
  EXPECT_DOUBLE_EQ(d0.camera.intrinsics.fy, 301.0);
  EXPECT_DOUBLE_EQ(d0.points.X_base_depth.z, 0.9);
  EXPECT_DOUBLE_EQ(d0.points.X_base_depth.pitch, 0.4);
  EXPECT_DOUBLE_EQ(d0.points.X_base_depth.y, 0.0);
  EXPECT_EQ(d0.points.stride, 4);
  EXPECT_DOUBLE_EQ(d0.points.z_max, 1.5);
  EXPECT_EQ(d0.stale_periods, 6);
  EXPECT_EQ(c.depth_cameras[1].camera.camera_index, 7u);
  EXPECT_EQ(c.ir.source, "images");
  EXPECT_EQ(c.ir.camera.backend, hal::camera::IrCaptureBackend::images);
  EXPECT_EQ(c.ir.camera.bits, 16);
  EXPECT_EQ(c.ir.camera.pairing.first_frame, IrIllumination::off_axis);
  EXPECT_EQ(c.ir.camera.pairing.max_pair_gap, 30 * kNsPerMillisecond);
  EXPECT_EQ(c.ir.camera.pairing.flip_after, 4);
  EXPECT_EQ(c.ir.stale_periods, 8);
}

TEST(SensorsConfig, UnknownKeyIsNamed) {
  const std::string e = error_of("sensors:\n  laser:\n    scip:\n      hots: x\n");
  expect_has(e, "sensors.laser.scip.hots");
  expect_has(e, "unknown key");
  expect_has(e, "host");  // the known keys are listed
  expect_has(error_of("sensors:\n  depth_cameras:\n    - camera: {uri: Dummy}\n      mount: {}\n"),
             "sensors.depth_cameras[0].mount");
}

TEST(SensorsConfig, WrongTypeNamesKeyValueAndRule) {
  const std::string e = error_of("sensors:\n  laser:\n    expected_beams: many\n");
  expect_has(e, "sensors.laser.expected_beams");
  expect_has(e, "many");
  expect_has(e, "must be an integer");
  const std::string e2 = error_of("sensors:\n  depth_cameras: {uri: Dummy}\n");
  expect_has(e2, "sensors.depth_cameras");
  expect_has(e2, "must be a list");
  const std::string e3 = error_of("sensors:\n  depth_cameras:\n    - camera: {camera_index: -1}\n");
  expect_has(e3, "sensors.depth_cameras[0].camera.camera_index");
  expect_has(e3, "-1");
}

TEST(SensorsConfig, BadSourceNamesAreRefused) {
  const std::string e = error_of("sensors:\n  laser:\n    source: lidar\n");
  expect_has(e, "sensors.laser.source = lidar");
  expect_has(e, "must be \"sim\" or \"scip\"");
  const std::string e2 = error_of("sensors:\n  ir:\n    source: usb\n");
  expect_has(e2, "sensors.ir.source = usb");
  expect_has(e2, "\"none\", \"v4l2\" or \"images\"");
  const std::string e3 = error_of("sensors:\n  ir:\n    source: v4l2\n    camera: {pairing: {first_frame: both}}\n");
  expect_has(e3, "sensors.ir.camera.pairing.first_frame");
  expect_has(e3, "both");
}

TEST(SensorsConfig, ValidationNamesTheKey) {
  const std::string e = error_of(
      "sensors:\n  laser: {source: scip, expected_beams: 1081, scip: {start_step: 0, end_step: 99}}\n");
  expect_has(e, "sensors.laser.expected_beams = 1081");
  expect_has(e, "(100)");
  const std::string e2 = error_of("sensors:\n  laser: {source: scip, expected_beams: 5000}\n");
  expect_has(e2, "sensors.laser.expected_beams = 5000");
  expect_has(e2, "max_beams");
  const std::string e3 = error_of("sensors:\n  laser: {source: scip, scip: {port: 0}}\n");
  expect_has(e3, "sensors.laser.scip.port = 0");
  const std::string e4 = error_of(
      "sensors:\n  depth_cameras:\n    - camera: {width: 0}\n      points: {stride: 0}\n      stale_periods: 0\n");
  expect_has(e4, "sensors.depth_cameras[0].camera.width = 0");
  expect_has(e4, "sensors.depth_cameras[0].points.stride = 0");
  expect_has(e4, "sensors.depth_cameras[0].stale_periods = 0");
  const std::string e5 =
      error_of("sensors:\n  depth_cameras:\n    - camera: {camera_index: 1}\n    - camera: {camera_index: 1}\n");
  expect_has(e5, "sensors.depth_cameras[1].camera.camera_index = 1");
  // The IR camera is validated only when enabled.
  EXPECT_EQ(error_of("sensors:\n  ir: {source: none, camera: {bits: 12}}\n"), "(no error)");
  expect_has(error_of("sensors:\n  ir: {source: v4l2, camera: {bits: 12}}\n"), "sensors.ir.camera.bits = 12");
}

TEST(DepthPointsSample, CopiesOnlyValidPointsAndNeverGrows) {
  DepthPoints a;
  a.allocate(10);
  for (std::size_t i = 0; i < 6; ++i) a.storage()[i] = Eigen::Vector3f(static_cast<float>(i), 1.0f, 2.0f);
  a.set_size(6);
  a.stamp = 42;
  a.camera_index = 3;
  DepthPoints copy(a);
  EXPECT_EQ(copy.capacity(), 10u);
  ASSERT_EQ(copy.size(), 6u);
  EXPECT_EQ(copy.points()[5], Eigen::Vector3f(5.0f, 1.0f, 2.0f));
  EXPECT_EQ(copy.stamp, 42);
  DepthPoints small;
  small.allocate(4);
  small = a;
  EXPECT_EQ(small.capacity(), 4u) << "assignment never allocates";
  EXPECT_EQ(small.size(), 4u);
  EXPECT_EQ(small.truncated, 2u);
  EXPECT_EQ(small.camera_index, 3u);
  a.set_size(100);
  EXPECT_EQ(a.size(), 10u);
}

}  // namespace
}  // namespace carenav::rt
