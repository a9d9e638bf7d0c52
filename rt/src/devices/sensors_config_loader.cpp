#include "sensors_config_loader.hpp"

#include <cstdint>
#include <string>

#include <yaml-cpp/yaml.h>

namespace carenav::rt {
namespace {

using detail::YamlMap;

/// An integer key read wide and range-checked before narrowing (yaml-cpp wraps
/// negative numbers into unsigned types).
template <class T>
void get_int(YamlMap& m, const std::string& key, T& out, std::int64_t lo, std::int64_t hi) {
  std::int64_t v = static_cast<std::int64_t>(out);
  m.get(key, v);  // also marks the key as known when absent
  if (!m.has(key)) return;
  if (v < lo || v > hi) {
    m.fail(key, std::to_string(v), "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  out = static_cast<T>(v);
}

void read_scip(YamlMap m, hal::laser::ScipClientConfig& c) {
  m.get("host", c.host);
  m.get("port", c.port);
  m.get("switch_to_scip2", c.switch_to_scip2);
  m.get("query_version", c.query_version);
  m.get("start_step", c.start_step);
  m.get("end_step", c.end_step);
  m.get("cluster", c.cluster);
  m.get("scan_interval", c.scan_interval);
  m.get("max_beams", c.max_beams);
  m.get("buffer_bytes", c.buffer_bytes);
  m.get("connect_timeout_s", c.connect_timeout_s);
  m.get("reply_timeout_s", c.reply_timeout_s);
  m.get("stall_periods", c.stall_periods);
  m.get("backoff_initial_s", c.backoff_initial_s);
  m.get("backoff_factor", c.backoff_factor);
  m.get("backoff_max_s", c.backoff_max_s);
  m.get("clock_drift_ppm", c.clock_drift_ppm);
  m.finish();
}

void read_laser_source(YamlMap m, LaserSourceConfig& c) {
  m.get("source", c.source);
  m.get("expected_beams", c.expected_beams);
  m.get("stale_periods", c.stale_periods);
  m.get("nominal_period_s", c.nominal_period_s);
  read_scip(m.child("scip"), c.scip);
  m.finish();
}

void read_intrinsics(YamlMap m, CameraIntrinsics& k) {
  m.get("fx", k.fx);
  m.get("fy", k.fy);
  m.get("cx", k.cx);
  m.get("cy", k.cy);
  m.finish();
}

void read_openni2(YamlMap m, hal::camera::OpenNI2DepthConfig& c, std::size_t index) {
  m.get("uri", c.uri);
  m.get("width", c.width);
  m.get("height", c.height);
  m.get("fps", c.fps);
  c.camera_index = static_cast<std::uint32_t>(index);  // depth_N follows the list order unless given
  get_int(m, "camera_index", c.camera_index, 0, 255);
  m.get("read_timeout_ms", c.read_timeout_ms);
  m.get("stop_settle_ms", c.stop_settle_ms);
  read_intrinsics(m.child("intrinsics"), c.intrinsics);
  m.finish();
}

void read_pose3(YamlMap m, estimation::Pose3& p) {
  m.get("x", p.x);
  m.get("y", p.y);
  m.get("z", p.z);
  m.get("roll", p.roll);
  m.get("pitch", p.pitch);
  m.get("yaw", p.yaw);
  m.finish();
}

void read_depth_points(YamlMap m, estimation::DepthPointsConfig& c) {
  read_pose3(m.child("X_base_depth"), c.X_base_depth);
  m.get("stride", c.stride);
  m.get("range_min", c.range_min);
  m.get("range_max", c.range_max);
  m.get("z_min", c.z_min);
  m.get("z_max", c.z_max);
  m.finish();
}

void read_depth_camera(YamlMap m, DepthCameraConfig& c, std::size_t index) {
  read_openni2(m.child("camera"), c.camera, index);
  read_depth_points(m.child("points"), c.points);
  m.get("stale_periods", c.stale_periods);
  m.get("reopen_interval_s", c.reopen_interval_s);
  m.finish();
}

void read_pairing(YamlMap m, hal::camera::IrPairingConfig& c) {
  std::string first = c.first_frame == IrIllumination::off_axis ? "off_axis" : "on_axis";
  m.get("first_frame", first);
  if (first == "on_axis") c.first_frame = IrIllumination::on_axis;
  else if (first == "off_axis") c.first_frame = IrIllumination::off_axis;
  else m.fail("first_frame", first, "must be on_axis or off_axis");
  m.get("frame_rate_hz", c.frame_rate_hz);
  double gap_ms = to_seconds(c.max_pair_gap) * 1e3;
  m.get("max_pair_gap_ms", gap_ms);
  if (!(gap_ms > 0.0 && gap_ms <= 1e4)) m.fail("max_pair_gap_ms", std::to_string(gap_ms), "must be in (0, 10000] ms");
  c.max_pair_gap = from_seconds(gap_ms * 1e-3);
  m.get("verify_brightness", c.verify_brightness);
  m.get("brightness_margin", c.brightness_margin);
  m.get("flip_after", c.flip_after);
  m.finish();
}

void read_ir_camera(YamlMap m, hal::camera::IrCameraConfig& c) {
  m.get("source", c.source);
  m.get("width", c.width);
  m.get("height", c.height);
  m.get("fps", c.fps);
  m.get("bits", c.bits);
  read_pairing(m.child("pairing"), c.pairing);
  m.finish();
}

void read_ir_source(YamlMap m, IrSourceConfig& c) {
  m.get("source", c.source);
  m.get("stale_periods", c.stale_periods);
  m.get("reopen_interval_s", c.reopen_interval_s);
  read_ir_camera(m.child("camera"), c.camera);
  if (c.source == "v4l2") c.camera.backend = hal::camera::IrCaptureBackend::v4l2;
  else if (c.source == "images") c.camera.backend = hal::camera::IrCaptureBackend::images;
  m.finish();
}

}  // namespace

void read_sensors(YamlMap m, SensorsConfig& out) {
  read_laser_source(m.child("laser"), out.laser);
  const auto cams = m.sequence("depth_cameras");
  out.depth_cameras.clear();
  for (std::size_t i = 0; i < cams.size(); ++i) {
    DepthCameraConfig c;
    read_depth_camera(m.element(cams[i], "depth_cameras", i), c, i);
    out.depth_cameras.push_back(std::move(c));
  }
  read_ir_source(m.child("ir"), out.ir);
  m.finish();
}

SensorsConfig load_sensors_config_text(const std::string& yaml_text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  SensorsConfig c;
  YamlMap m(root, "", name);
  read_sensors(m.child("sensors"), c);
  m.finish();
  Validator v;
  v.nested("sensors", c);
  throw_if_invalid(v, name);
  return c;
}

}  // namespace carenav::rt
