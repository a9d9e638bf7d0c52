#pragma once
// Depth image → obstacle points in base_link (DESIGN §4.7's input from the depth
// cameras): pinhole back-projection, the camera's mounting pose, decimation, a
// depth range and a height band that drops the floor and the ceiling.
//
// Frames: the image is in the camera's optical frame (x right, y down, z along
// the optical axis); depth_N is the camera body frame of REP-103 (x forward,
// y left, z up) and X_base_depth places it on the robot.
#include <cstddef>
#include <cstdint>
#include <span>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "carenav/core/camera_samples.hpp"
#include "carenav/core/validation.hpp"

namespace carenav::estimation {

/// A rigid pose in 3-D: translation in m, then intrinsic Z-Y-X angles (yaw about
/// z, pitch about the new y, roll about the newest x) in rad.
struct Pose3 {
  double x = 0.0, y = 0.0, z = 0.0;
  double roll = 0.0, pitch = 0.0, yaw = 0.0;

  Eigen::Isometry3d isometry() const;
};

struct DepthPointsConfig {
  Pose3 X_base_depth{0.25, 0.0, 0.80, 0.0, 0.35, 0.0};  ///< camera body frame in base_link (pitched down)
  int stride = 2;             ///< use every stride-th pixel in u and v (decimation)
  double range_min = 0.3;     ///< m, depth along the optical axis; nearer readings dropped
  double range_max = 4.0;     ///< m, farther readings dropped
  double z_min = 0.05;        ///< m in base_link; lower points are floor
  double z_max = 1.80;        ///< m in base_link; higher points are ceiling (or above the robot)

  void validate(Validator& v) const;
};

struct DepthPointsStats {
  std::size_t points = 0;        ///< written to the buffer
  std::size_t invalid = 0;       ///< sampled pixels with depth 0 (no reading)
  std::size_t out_of_range = 0;  ///< outside [range_min, range_max]
  std::size_t out_of_band = 0;   ///< outside [z_min, z_max] in base_link
  std::size_t overflow = 0;      ///< valid points that did not fit the buffer
  bool bad_frame = false;        ///< frame unusable (no intrinsics, size/storage mismatch): nothing done
};

class DepthPointCloud {
 public:
  /// Precomputes the optical → base_link transform. Not real-time safe.
  explicit DepthPointCloud(const DepthPointsConfig& cfg);

  /// Upper bound of the points one frame can give; size the caller's buffer with it.
  std::size_t max_points(int width, int height) const;

  /// Writes the frame's points (m, base_link) into `out` from the start and
  /// returns the statistics; stats.points of them are valid. Real-time safe
  /// (no allocation).
  DepthPointsStats convert(const DepthFrame& frame, std::span<Eigen::Vector3f> out) const;

  const DepthPointsConfig& config() const { return cfg_; }

 private:
  DepthPointsConfig cfg_;
  Eigen::Matrix3d R_base_optical_;
  Eigen::Vector3d t_base_optical_;
};

}  // namespace carenav::estimation
