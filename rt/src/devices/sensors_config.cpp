#include "carenav/rt/devices/sensors_config.hpp"

#include <string>

namespace carenav::rt {

void LaserSourceConfig::validate(Validator& v) const {
  v.check(source == "sim" || source == "scip", "source", source, "must be \"sim\" or \"scip\"");
  v.check(stale_periods >= 1 && stale_periods <= 1000, "stale_periods", stale_periods, "must be in 1..1000");
  v.check(nominal_period_s > 0.0 && nominal_period_s <= 10.0, "nominal_period_s", nominal_period_s,
          "must be in (0, 10] s");
  if (!is_scip()) return;
  v.check(expected_beams >= 1 && expected_beams <= scip.max_beams, "expected_beams", expected_beams,
          "must be in 1..scip.max_beams (" + std::to_string(scip.max_beams) + ")");
  v.nested("scip", scip);
  // With both steps configured the beam count is known now; otherwise it is
  // checked against the device's geometry at the first connection.
  if (scip.start_step >= 0 && scip.end_step >= scip.start_step && scip.cluster >= 1) {
    const int beams = (scip.end_step - scip.start_step + scip.cluster) / scip.cluster;
    v.check(beams == expected_beams, "expected_beams", expected_beams,
            "must equal the beams of scip.start_step..end_step / cluster (" + std::to_string(beams) +
                "); scan buffers are sized at start-up and never resized");
  }
}

void DepthCameraConfig::validate(Validator& v) const {
  v.nested("camera", camera);
  v.nested("points", points);
  v.check(stale_periods >= 1 && stale_periods <= 1000, "stale_periods", stale_periods, "must be in 1..1000");
  v.check(reopen_interval_s > 0.0 && reopen_interval_s <= 600.0, "reopen_interval_s", reopen_interval_s,
          "must be in (0, 600] s");
}

void IrSourceConfig::validate(Validator& v) const {
  v.check(source == "none" || source == "v4l2" || source == "images", "source", source,
          "must be \"none\", \"v4l2\" or \"images\"");
  v.check(stale_periods >= 1 && stale_periods <= 1000, "stale_periods", stale_periods, "must be in 1..1000");
  v.check(reopen_interval_s > 0.0 && reopen_interval_s <= 600.0, "reopen_interval_s", reopen_interval_s,
          "must be in (0, 600] s");
  if (enabled()) v.nested("camera", camera);
}

void SensorsConfig::validate(Validator& v) const {
  v.nested("laser", laser);
  for (std::size_t i = 0; i < depth_cameras.size(); ++i) {
    v.nested("depth_cameras[" + std::to_string(i) + "]", depth_cameras[i]);
    for (std::size_t j = 0; j < i; ++j) {
      v.check(depth_cameras[j].camera.camera_index != depth_cameras[i].camera.camera_index,
              "depth_cameras[" + std::to_string(i) + "].camera.camera_index", depth_cameras[i].camera.camera_index,
              "must differ from depth_cameras[" + std::to_string(j) + "]'s");
    }
  }
  v.nested("ir", ir);
}

}  // namespace carenav::rt
