#include "carenav/estimation/estimation_pipeline.hpp"

#include <algorithm>
#include <cmath>

namespace carenav::estimation {

void EstimationConfig::validate(Validator& v) const {
  v.nested("odometry", odometry);
  v.nested("pose", pose);
  v.nested("costmap", costmap);
  v.check(std::isfinite(X_base_laser.x) && std::isfinite(X_base_laser.y) && std::isfinite(X_base_laser.yaw),
          "X_base_laser", "(" + std::to_string(X_base_laser.x) + ", " + std::to_string(X_base_laser.y) + ", " +
                              std::to_string(X_base_laser.yaw) + ")",
          "must be finite");
  v.check(max_people >= 0 && max_people <= 100000, "max_people", max_people, "must be in [0, 100000]");
  v.check(std::isfinite(max_scan_extrapolation_s) && max_scan_extrapolation_s >= 0.0, "max_scan_extrapolation_s",
          max_scan_extrapolation_s, "must be >= 0");
}

namespace {
const EstimationConfig& validated(const EstimationConfig& c) {
  Validator v;
  c.validate(v);
  throw_if_invalid(v, "EstimationConfig");
  return c;
}
}  // namespace

EstimationPipeline::EstimationPipeline(const EstimationConfig& config)
    : config_(validated(config)), pose_(config_.pose, config_.odometry), obstacles_(config_.costmap) {
  people_.reserve(static_cast<std::size_t>(config_.max_people));
}

bool EstimationPipeline::on_people(const PeopleObservation& obs) {
  if (have_people_ && obs.stamp < people_stamp_) {
    ++stats_.people_rejected_stamp;
    return false;
  }
  const auto seen = obs.observed();
  const std::size_t n = std::min(seen.size(), people_.capacity());
  stats_.people_truncated += seen.size() - n;
  people_.assign(seen.begin(), seen.begin() + static_cast<std::ptrdiff_t>(n));  // within capacity: no allocation
  people_stamp_ = obs.stamp;
  have_people_ = true;
  ++stats_.people_observations;
  return true;
}

void EstimationPipeline::set_initial_pose(const Pose2& X_map_base) { pose_.set_initial_pose(X_map_base); }

bool EstimationPipeline::on_scan(const LaserScan& scan) {
  const bool geometry_ok = std::isfinite(scan.angle_min) && std::isfinite(scan.angle_increment) &&
                           scan.angle_increment != 0.0f && std::isfinite(scan.range_min) &&
                           std::isfinite(scan.range_max) && scan.range_min >= 0.0f && scan.range_max > scan.range_min;
  if (!geometry_ok) {
    ++stats_.rejected_geometry;
    return false;
  }
  const std::size_t n = scan.ranges.size();
  if (n == 0 || n > static_cast<std::size_t>(config_.costmap.max_beams) || (beams_ != 0 && n != beams_)) {
    ++stats_.rejected_beam_count;
    return false;
  }
  if (have_scan_ && scan.stamp <= laser_stamp_) {
    ++stats_.rejected_stamp;
    return false;
  }
  if (!pose_.valid()) {
    ++stats_.rejected_no_pose;
    return false;
  }

  // The latest pose, carried to the scan stamp at the odometry twist.
  Pose2 X_map_base = pose_.X_map_base();
  if (pose_.odometry().initialised()) {
    const double limit = config_.max_scan_extrapolation_s;
    const double dt = std::clamp(to_seconds(scan.stamp - pose_.odometry().stamp()), -limit, limit);
    X_map_base = integrate_twist(X_map_base, pose_.velocity(), dt);
  }
  const Pose2 X_map_laser = X_map_base.compose(config_.X_base_laser);

  obstacles_.recentre(X_map_base.x, X_map_base.y);
  if (config_.clear_footprint) obstacles_.clear_disc(X_map_base.x, X_map_base.y, config_.costmap.inscribed_radius);
  obstacles_.update(scan, X_map_laser);
  costmap_dirty_ = true;  // inflation and distances are recomputed when a snapshot is taken

  beams_ = n;
  laser_stamp_ = scan.stamp;
  scan_seq_ = scan.seq;
  have_scan_ = true;
  ++stats_.scans_folded;
  return true;
}

void EstimationPipeline::snapshot(WorldSnapshot& out) {
  if (costmap_dirty_) {
    obstacles_.finalise();
    costmap_dirty_ = false;
  }
  out.stamp = std::max(pose_.stamp(), laser_stamp_);
  out.laser_stamp = laser_stamp_;
  out.scan_seq = scan_seq_;
  out.pose_valid = pose_.valid();
  out.X_map_base = pose_.X_map_base();
  out.pose_cov = pose_.covariance();
  out.velocity = pose_.velocity();
  obstacles_.copy_to(out.costmap);
  out.people.assign(people_.begin(), people_.end());
  out.people_stamp = people_stamp_;
}

WorldSnapshot EstimationPipeline::make_snapshot_prototype() const {
  WorldSnapshot s;
  s.costmap = obstacles_.make_prototype();
  s.people.reserve(static_cast<std::size_t>(config_.max_people));
  return s;
}

std::size_t EstimationPipeline::on_depth_points(std::span<const Eigen::Vector3f> points_base, TimeNs stamp) {
  if (!pose_.valid()) {
    ++stats_.depth_rejected_no_pose;
    return 0;
  }
  Pose2 X_map_base = pose_.X_map_base();
  if (pose_.odometry().initialised()) {
    const double limit = config_.max_scan_extrapolation_s;
    const double dt = std::clamp(to_seconds(stamp - pose_.odometry().stamp()), -limit, limit);
    X_map_base = integrate_twist(X_map_base, pose_.velocity(), dt);
  }
  obstacles_.recentre(X_map_base.x, X_map_base.y);  // as a scan would: the window follows the robot
  const double c = std::cos(X_map_base.yaw), s = std::sin(X_map_base.yaw);
  std::size_t marked = 0;
  for (const Eigen::Vector3f& p : points_base) {
    if (!p.allFinite()) {
      ++stats_.depth_points_rejected;
      continue;
    }
    const double px = static_cast<double>(p.x()), py = static_cast<double>(p.y());
    const double x = X_map_base.x + c * px - s * py;
    const double y = X_map_base.y + s * px + c * py;
    obstacles_.mark_point(x, y);  // outside the window: ignored by the layer
    ++marked;
  }
  ++stats_.depth_frames;
  stats_.depth_points_marked += marked;
  if (marked > 0) costmap_dirty_ = true;
  return marked;
}

}  // namespace carenav::estimation
