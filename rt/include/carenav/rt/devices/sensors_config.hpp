#pragma once
// Which real sensors the controller runs and how (issue 3, DESIGN §3): the laser
// (the embedded simulator's, or a SCIP 2.0 device over TCP), any number of
// OpenNI2 depth cameras, and the IR camera. Field names are the YAML keys under
// `sensors:` (rt/src/devices/sensors_config_loader.cpp), so validation messages
// name the key.
#include <string>
#include <vector>

#include "carenav/core/validation.hpp"
#include "carenav/estimation/obstacles/depth_points.hpp"
#include "carenav/hal/camera/openni2_depth.hpp"
#include "carenav/hal/camera/v4l2_ir_camera.hpp"
#include "carenav/hal/laser/scip_session.hpp"

namespace carenav::rt {

struct LaserSourceConfig {
  std::string source = "sim";  ///< "sim" (the embedded simulator's laser) | "scip"
  /// Beams per scan the controller's scan buffers are sized for at start-up. A
  /// device whose geometry gives another count is refused (never resized).
  int expected_beams = 1081;
  int stale_periods = 3;       ///< no scan for this many scan periods → stale (DESIGN §3)
  /// Scan period assumed until the device reports its own (PP's SCAN), s.
  double nominal_period_s = 0.025;
  hal::laser::ScipClientConfig scip;  ///< used when source == "scip"

  bool is_scip() const { return source == "scip"; }
  void validate(Validator& v) const;
};

struct DepthCameraConfig {
  hal::camera::OpenNI2DepthConfig camera;
  estimation::DepthPointsConfig points;  ///< mount pose, decimation, range and height band
  int stale_periods = 5;        ///< no frame for this many frame periods (1 / fps) → stale
  double reopen_interval_s = 1.0;  ///< s between attempts to (re)open the camera

  void validate(Validator& v) const;
};

struct IrSourceConfig {
  std::string source = "none";  ///< "none" | "v4l2" (a device) | "images" (a PNG sequence, tests/replay)
  hal::camera::IrCameraConfig camera;  ///< backend follows source
  int stale_periods = 5;        ///< no pair for this many pair periods (2 / fps) → stale
  double reopen_interval_s = 1.0;  ///< s between attempts to (re)open the camera

  bool enabled() const { return source != "none"; }
  void validate(Validator& v) const;
};

struct SensorsConfig {
  LaserSourceConfig laser;
  std::vector<DepthCameraConfig> depth_cameras;
  IrSourceConfig ir;

  void validate(Validator& v) const;
};

}  // namespace carenav::rt
