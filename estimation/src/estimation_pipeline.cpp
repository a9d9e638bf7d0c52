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
  // Checked whether or not the tracker runs: a typo in the section is an error in any mode.
  v.nested("people_tracker", tracker_config());
}

people::PeopleTrackerConfig EstimationConfig::tracker_config() const {
  people::PeopleTrackerConfig c = people_tracker;
  c.laser_x = X_base_laser.x;
  c.laser_y = X_base_laser.y;
  c.laser_yaw = X_base_laser.yaw;
  return c;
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
  if (config_.track_people) {
    const auto tc = config_.tracker_config();
    tracker_ = std::make_unique<people::PeopleTracker>(tc);
    // The tracker's output capacity: every track it can emit in any mode.
    const auto n = static_cast<std::size_t>(std::max(tc.phd.max_components, tc.nn.max_tracks));
    track_order_.resize(n);
    track_distance_.resize(n);
  }
}

void EstimationPipeline::set_people_map(const OccupancyGrid& map) {
  if (tracker_) tracker_->set_map(map);
}

void EstimationPipeline::publish_tracks(std::span<const people::PersonTrack> tracks, const Pose2& X_map_base,
                                        TimeNs stamp) {
  const std::size_t cap = people_.capacity();
  std::size_t n = std::min(tracks.size(), track_order_.size());
  for (std::size_t i = 0; i < n; ++i) {
    track_order_[i] = static_cast<std::uint32_t>(i);
    track_distance_[i] = (tracks[i].p - X_map_base.translation()).squaredNorm();
  }
  if (n > cap) {
    // More tracks than the snapshot holds: the nearest matter to the planner. The
    // kept ones stay in the tracker's (label) order, so the result is deterministic.
    const auto first = track_order_.begin();
    std::nth_element(first, first + static_cast<std::ptrdiff_t>(cap), first + static_cast<std::ptrdiff_t>(n),
                     [&](std::uint32_t a, std::uint32_t b) {
                       return track_distance_[a] < track_distance_[b] || (track_distance_[a] == track_distance_[b] && a < b);
                     });
    std::sort(first, first + static_cast<std::ptrdiff_t>(cap));
    stats_.people_truncated += n - cap;
    n = cap;
  }
  people_.resize(n);  // within the reserved capacity: no allocation
  for (std::size_t k = 0; k < n; ++k) {
    const people::PersonTrack& t = tracks[track_order_[k]];
    PersonEstimate& e = people_[k];
    e.id = t.label;
    e.p_map = t.p;
    e.v_map = t.v;
    e.cov = t.cov;
    e.radius = config_.people_tracker.person_radius;
    e.weight = t.weight;
    e.p_standing = t.p_standing;
  }
  people_stamp_ = stamp;
  have_people_ = true;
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

  if (tracker_) {
    // The people tracker in the map frame, at the pose the costmap used.
    const auto tracks = tracker_->update(scan, X_map_base, scan.stamp);
    if (tracker_->last_reject() == people::ScanReject::kNone) {
      ++stats_.tracker_updates;
      stats_.max_tracks = std::max(stats_.max_tracks, tracks.size());
      stats_.max_components = std::max(stats_.max_components, tracker_->components().size());
      publish_tracks(tracks, X_map_base, scan.stamp);
    } else {
      ++stats_.tracker_rejected;
    }
  }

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
