#include "carenav/estimation/obstacles/depth_points.hpp"

#include <cmath>

namespace carenav::estimation {

Eigen::Isometry3d Pose3::isometry() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

void DepthPointsConfig::validate(Validator& v) const {
  v.check(stride >= 1 && stride <= 64, "stride", stride, "must be in 1..64");
  v.check(range_min >= 0.0, "range_min", range_min, "must be >= 0 m");
  v.check(range_max > range_min && range_max <= 65.535, "range_max", range_max,
          "must be > range_min and <= 65.535 m (16-bit mm)");
  v.check(z_max > z_min, "z_max", z_max, "must be > z_min");
  const bool finite = std::isfinite(X_base_depth.x) && std::isfinite(X_base_depth.y) && std::isfinite(X_base_depth.z) &&
                      std::isfinite(X_base_depth.roll) && std::isfinite(X_base_depth.pitch) &&
                      std::isfinite(X_base_depth.yaw);
  v.check(finite, "X_base_depth", "non-finite", "must be finite");
}

DepthPointCloud::DepthPointCloud(const DepthPointsConfig& cfg) : cfg_(cfg) {
  // Optical axes in the body frame: x_opt = −y_body, y_opt = −z_body, z_opt = x_body.
  Eigen::Matrix3d R_body_optical;
  R_body_optical << 0, 0, 1,
                    -1, 0, 0,
                    0, -1, 0;
  const Eigen::Isometry3d X = cfg_.X_base_depth.isometry();
  R_base_optical_ = X.linear() * R_body_optical;
  t_base_optical_ = X.translation();
}

std::size_t DepthPointCloud::max_points(int width, int height) const {
  const auto s = static_cast<std::size_t>(cfg_.stride);
  return ((static_cast<std::size_t>(width) + s - 1) / s) * ((static_cast<std::size_t>(height) + s - 1) / s);
}

DepthPointsStats DepthPointCloud::convert(const DepthFrame& f, std::span<Eigen::Vector3f> out) const {
  DepthPointsStats st;
  const CameraIntrinsics& K = f.intrinsics;
  if (!K.valid() || !std::isfinite(K.cx) || !std::isfinite(K.cy) || f.width <= 0 || f.height <= 0 ||
      f.depth_mm.size() != static_cast<std::size_t>(f.width) * static_cast<std::size_t>(f.height)) {
    st.bad_frame = true;
    return st;
  }
  const double inv_fx = 1.0 / K.fx, inv_fy = 1.0 / K.fy;
  // Limits in mm so the per-pixel test is on the integer reading.
  const double lo_mm = cfg_.range_min * 1000.0, hi_mm = cfg_.range_max * 1000.0;
  const Eigen::Matrix3d& R = R_base_optical_;
  const Eigen::Vector3d& t = t_base_optical_;
  const int s = cfg_.stride;
  for (int v = 0; v < f.height; v += s) {
    const double ry = (v - K.cy) * inv_fy;
    const std::uint16_t* row = f.depth_mm.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(f.width);
    // base = R * z * (rx, ry, 1) + t; the row's part of it is fixed.
    const Eigen::Vector3d row_dir = R.col(1) * ry + R.col(2);
    for (int u = 0; u < f.width; u += s) {
      const std::uint16_t d = row[u];
      if (d == 0) {
        ++st.invalid;
        continue;
      }
      const double dmm = d;
      if (dmm < lo_mm || dmm > hi_mm) {
        ++st.out_of_range;
        continue;
      }
      const double z = dmm * 1e-3;
      const double rx = (u - K.cx) * inv_fx;
      const Eigen::Vector3d p = (R.col(0) * rx + row_dir) * z + t;
      if (p.z() < cfg_.z_min || p.z() > cfg_.z_max) {
        ++st.out_of_band;
        continue;
      }
      if (st.points >= out.size()) {
        ++st.overflow;
        continue;
      }
      out[st.points++] = p.cast<float>();
    }
  }
  return st;
}

}  // namespace carenav::estimation
