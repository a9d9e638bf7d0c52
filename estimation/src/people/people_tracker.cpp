#include "carenav/estimation/people/people_tracker.hpp"

#include <algorithm>
#include <cmath>

namespace carenav::estimation::people {
namespace {

PeopleTrackerConfig validated(const PeopleTrackerConfig& c) {
  Validator v;
  c.validate(v);
  throw_if_invalid(v, "people");
  return c;
}

bool finite_pose(const Pose2& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw); }

bool finite_track(const PersonTrack& t) {
  return t.p.allFinite() && t.v.allFinite() && t.cov.allFinite() && std::isfinite(t.weight);
}

}  // namespace

const char* to_string(TrackerMode m) {
  switch (m) {
    case TrackerMode::kPhdLegsClusters: return "phd_legs_clusters";
    case TrackerMode::kPhdLegs: return "phd_legs";
    case TrackerMode::kNnKalman: return "nn_kalman";
  }
  return "?";
}

bool parse_tracker_mode(const std::string& s, TrackerMode& out) {
  for (auto m : {TrackerMode::kPhdLegsClusters, TrackerMode::kPhdLegs, TrackerMode::kNnKalman}) {
    if (s == to_string(m)) {
      out = m;
      return true;
    }
  }
  return false;
}

const char* to_string(ScanReject r) {
  switch (r) {
    case ScanReject::kNone: return "none";
    case ScanReject::kBeamCount: return "beam count differs from the configuration";
    case ScanReject::kTimeBackwards: return "timestamp earlier than the previous scan";
    case ScanReject::kTimeRepeated: return "timestamp equal to the previous scan";
    case ScanReject::kBadGeometry: return "scan geometry not finite (angle increment, range limits)";
    case ScanReject::kBadPose: return "pose not finite";
  }
  return "?";
}

void PeopleTrackerConfig::validate(Validator& v) const {
  v.check(beams >= 1 && beams <= 1 << 16, "beams", beams, "must be in [1, 65536]");
  v.check(std::isfinite(laser_x) && std::isfinite(laser_y) && std::isfinite(laser_yaw), "laser_x", laser_x,
          "laser_x, laser_y and laser_yaw must be finite");
  v.check(std::isfinite(detection_range) && detection_range > 0.0, "detection_range", detection_range,
          "must be > 0");
  v.check(std::isfinite(p_detect_occluded) && p_detect_occluded >= 0.0 && p_detect_occluded <= 1.0,
          "p_detect_occluded", p_detect_occluded, "must be in [0, 1]");
  v.check(std::isfinite(occlusion_margin) && occlusion_margin >= 0.0, "occlusion_margin", occlusion_margin,
          "must be >= 0");
  v.check(std::isfinite(person_radius) && person_radius > 0.0 && person_radius <= 2.0, "person_radius",
          person_radius, "must be in (0, 2] m");
  v.check(mode == TrackerMode::kPhdLegsClusters || mode == TrackerMode::kPhdLegs || mode == TrackerMode::kNnKalman,
          "mode", static_cast<int>(mode), "must be phd_legs_clusters, phd_legs or nn_kalman");
  v.nested("legs", legs);
  v.nested("clusters", clusters);
  v.nested("static_grid", static_grid);
  v.nested("phd", phd);
  v.nested("nn", nn);
}

PeopleTracker::PeopleTracker(const PeopleTrackerConfig& config)
    : config_(validated(config)),
      X_base_laser_{config.laser_x, config.laser_y, config.laser_yaw},
      points_(static_cast<std::size_t>(config.beams)),
      legs_(config.legs, static_cast<std::size_t>(config.beams)),
      clusters_(config.clusters, static_cast<std::size_t>(config.beams)),
      grid_(config.static_grid),
      phd_(config.phd),
      nn_(config.nn),
      measurements_(static_cast<std::size_t>(std::max(config.phd.max_measurements, config.legs.max_detections))),
      births_(static_cast<std::size_t>(config.legs.max_detections)),
      p_detect_(static_cast<std::size_t>(config.phd.max_components)),
      tracks_(static_cast<std::size_t>(std::max(config.phd.max_components, config.nn.max_tracks))) {}

void PeopleTracker::set_map(const OccupancyGrid& map) { map_.set_map(map); }
void PeopleTracker::clear_map() { map_.clear(); }

void PeopleTracker::reset() {
  phd_.reset();
  nn_.reset();
  grid_.reset();
  track_count_ = 0;
  started_ = false;
  stats_ = {};
}

ScanReject PeopleTracker::check(const LaserScan& scan, const Pose2& X, TimeNs t) const {
  if (scan.ranges.size() != static_cast<std::size_t>(config_.beams)) return ScanReject::kBeamCount;
  if (!std::isfinite(scan.angle_min) || !std::isfinite(scan.angle_increment) || scan.angle_increment == 0.0f ||
      !std::isfinite(scan.range_min) || !(scan.range_max > 0.0f))
    return ScanReject::kBadGeometry;
  if (!finite_pose(X)) return ScanReject::kBadPose;
  if (started_ && t < last_t_) return ScanReject::kTimeBackwards;
  if (started_ && t == last_t_) return ScanReject::kTimeRepeated;
  return ScanReject::kNone;
}

void PeopleTracker::detection_probabilities(const ScanPoints& pts) {
  const auto comps = phd_.components();
  const Pose2& X = pts.X_frame_laser();
  const double inc = pts.angle_increment();
  for (std::size_t i = 0; i < comps.size() && i < p_detect_.size(); ++i) {
    const Eigen::Vector2d p = X.inverse_transform(comps[i].m.head<2>());
    const double r = p.norm();
    double pd = 0.0;
    if (r > 1e-3 && r <= config_.detection_range) {
      const double k = (std::atan2(p.y(), p.x()) - pts.angle_min()) / inc;
      if (k >= -0.5 && k < static_cast<double>(pts.size()) - 0.5) {
        const auto b = static_cast<std::size_t>(std::lround(std::max(0.0, k)));
        const auto& beam = pts[b];
        const bool occluded = beam.valid && beam.range < r - config_.occlusion_margin;
        pd = occluded ? config_.p_detect_occluded : config_.phd.p_detect;
      }
    }
    p_detect_[i] = pd;
  }
}

void PeopleTracker::publish(std::span<const PersonTrack> in) {
  track_count_ = 0;
  for (const PersonTrack& t : in) {
    if (!finite_track(t)) {
      ++stats_.non_finite_tracks_dropped;
      continue;
    }
    if (track_count_ < tracks_.size()) tracks_[track_count_++] = t;
  }
}

std::span<const PersonTrack> PeopleTracker::update(const LaserScan& scan, const Pose2& X_frame_base, TimeNs t) {
  const ScanReject r = check(scan, X_frame_base, t);
  stats_.last_reject = r;
  switch (r) {
    case ScanReject::kNone: break;
    case ScanReject::kBeamCount: ++stats_.rejected_beam_count; return tracks();
    case ScanReject::kTimeBackwards: ++stats_.rejected_time_backwards; return tracks();
    case ScanReject::kTimeRepeated: ++stats_.rejected_time_repeated; return tracks();
    case ScanReject::kBadGeometry: ++stats_.rejected_bad_geometry; return tracks();
    case ScanReject::kBadPose: ++stats_.rejected_bad_pose; return tracks();
  }
  const double dt = started_ ? to_seconds(t - last_t_) : 0.0;
  started_ = true;
  last_t_ = t;
  ++stats_.scans_accepted;

  const Pose2 X_frame_laser = X_frame_base.compose(X_base_laser_);
  points_.fill(scan, X_frame_laser);  // cannot fail: the beam count was checked
  stats_.beams += points_.counts();
  const auto legs = legs_.detect(points_);
  // Optionally, leg detections on the online grid's structure (as of the previous
  // scans) are dropped in every mode: chair and table legs in an unmapped room.
  const bool grid_legs = config_.use_online_static_grid && !map_.has_map() && config_.legs_off_static_grid;
  auto on_grid = [&](const LegDetection& d) { return grid_legs && grid_.is_static(d.m.z.x(), d.m.z.y()); };

  if (config_.mode == TrackerMode::kNnKalman) {
    std::size_t n = 0;
    for (const LegDetection& d : legs)
      if (!on_grid(d)) measurements_[n++] = d.m;
    if (grid_legs) grid_.integrate(points_, t);
    publish(nn_.step(dt, {measurements_.data(), n}));
    return tracks();
  }

  // Births: leg detections, except those on static structure (chair and table legs).
  std::size_t nb = 0;
  for (const LegDetection& d : legs) {
    if (map_.has_map() && map_.distance(d.m.z) < config_.clusters.static_margin) continue;
    if (on_grid(d)) continue;
    births_[nb++] = d.m;
  }
  if (grid_legs && config_.mode == TrackerMode::kPhdLegs) grid_.integrate(points_, t);
  std::size_t nz = 0;
  if (config_.mode == TrackerMode::kPhdLegsClusters) {
    const OnlineStaticGrid* grid = config_.use_online_static_grid && !map_.has_map() ? &grid_ : nullptr;
    const auto cl = clusters_.extract(points_, &map_, grid);
    if (grid != nullptr) grid_.integrate(points_, t);
    for (const Cluster& c : cl) {
      if (nz >= measurements_.size()) break;
      measurements_[nz++] = c.m;
    }
  } else {
    for (std::size_t i = 0; i < nb && nz < measurements_.size(); ++i) measurements_[nz++] = births_[i];
  }
  phd_.predict(dt);
  detection_probabilities(points_);
  phd_.update({measurements_.data(), nz}, {births_.data(), nb},
              {p_detect_.data(), std::min(p_detect_.size(), phd_.components().size())});
  publish(phd_.extract());
  return tracks();
}

}  // namespace carenav::estimation::people
