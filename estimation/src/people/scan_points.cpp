#include <cmath>

#include "carenav/estimation/people/people_types.hpp"

namespace carenav::estimation::people {

ScanPoints::ScanPoints(std::size_t max_beams) : beams_(max_beams) {}

bool ScanPoints::fill(const LaserScan& scan, const Pose2& X_frame_laser) {
  counts_ = {};
  size_ = 0;
  if (scan.ranges.size() > beams_.size()) return false;
  X_frame_laser_ = X_frame_laser;
  angle_min_ = static_cast<double>(scan.angle_min);
  angle_increment_ = static_cast<double>(scan.angle_increment);
  const double c = std::cos(X_frame_laser.yaw), s = std::sin(X_frame_laser.yaw);
  const float rmin = std::max(scan.range_min, 0.0f);
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    Beam& b = beams_[i];
    const float r = scan.ranges[i];
    b.range = static_cast<double>(r);
    b.valid = false;
    if (std::isnan(r)) {
      ++counts_.nan;
    } else if (std::isinf(r)) {
      ++counts_.inf;
    } else if (r <= 0.0f || r < rmin) {
      ++counts_.below_min;
    } else if (r >= scan.range_max) {
      ++counts_.max_range;
    } else {
      b.valid = true;
      ++counts_.valid;
    }
    if (!b.valid) continue;
    const double a = scan.angle(i);
    b.lx = static_cast<double>(r) * std::cos(a);
    b.ly = static_cast<double>(r) * std::sin(a);
    b.fx = X_frame_laser.x + c * b.lx - s * b.ly;
    b.fy = X_frame_laser.y + s * b.lx + c * b.ly;
  }
  size_ = scan.ranges.size();
  return true;
}

Eigen::Matrix2d beam_covariance(double bearing_frame, double sigma_along, double sigma_across) {
  const double c = std::cos(bearing_frame), s = std::sin(bearing_frame);
  Eigen::Matrix2d rot;
  rot << c, -s, s, c;
  const Eigen::Vector2d d(sigma_along * sigma_along, sigma_across * sigma_across);
  return rot * d.asDiagonal() * rot.transpose();
}

}  // namespace carenav::estimation::people
