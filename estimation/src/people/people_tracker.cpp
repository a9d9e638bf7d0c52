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
  v.check(std::isfinite(single_leg_birth_weight) && single_leg_birth_weight > phd.prune_threshold &&
              single_leg_birth_weight <= 1.0,
          "single_leg_birth_weight", single_leg_birth_weight, "must be in (phd.prune_threshold, 1]");
  v.check(std::isfinite(classified_leg_birth_weight) && classified_leg_birth_weight > phd.prune_threshold &&
              classified_leg_birth_weight <= 1.0,
          "classified_leg_birth_weight", classified_leg_birth_weight, "must be in (phd.prune_threshold, 1]");
  v.check(std::isfinite(free_cluster_fraction) && free_cluster_fraction >= 0.0 &&
              free_cluster_fraction <= 1.0,
          "free_cluster_fraction", free_cluster_fraction, "must be in [0, 1] (0: off)");
  v.check(std::isfinite(free_cluster_clutter_scale) && free_cluster_clutter_scale > 0.0,
          "free_cluster_clutter_scale", free_cluster_clutter_scale, "must be > 0 (1: as elsewhere)");
  v.check(std::isfinite(free_cluster_birth_weight) && free_cluster_birth_weight > phd.prune_threshold &&
              free_cluster_birth_weight <= 1.0,
          "free_cluster_birth_weight", free_cluster_birth_weight, "must be in (phd.prune_threshold, 1]");
  v.check(std::isfinite(confirm_distance) && confirm_distance >= 0.0, "confirm_distance", confirm_distance,
          "must be >= 0 (0: no confirmation)");
  v.check(std::isfinite(confirm_leg_distance) && confirm_leg_distance >= 0.0, "confirm_leg_distance",
          confirm_leg_distance, "must be >= 0 (0: off)");
  v.check(std::isfinite(grid_track_radius) && grid_track_radius >= 0.0, "grid_track_radius", grid_track_radius,
          "must be >= 0 (0: off)");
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
      births_(static_cast<std::size_t>(config.legs.max_detections + config.clusters.max_clusters)),
      birth_weights_(births_.size()),
      no_hit_(static_cast<std::size_t>(config.beams), 0),
      p_detect_(GmPhdFilter::predicted_capacity(config.phd)),
      tracks_(static_cast<std::size_t>(std::max(config.phd.max_components, config.nn.max_tracks))),
      candidates_(tracks_.size()),
      candidates_next_(tracks_.size()) {}

void PeopleTracker::set_map(const OccupancyGrid& map) { map_.set_map(map); }
void PeopleTracker::clear_map() { map_.clear(); }

void PeopleTracker::reset() {
  phd_.reset();
  nn_.reset();
  grid_.reset();
  track_count_ = 0;
  candidate_count_ = 0;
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

std::span<const std::uint8_t> PeopleTracker::people_beams(std::span<const LegDetection> legs) {
  if (config_.grid_track_radius <= 0.0 && !config_.grid_skip_legs) return {};
  std::fill(no_hit_.begin(), no_hit_.end(), std::uint8_t{0});
  if (config_.grid_skip_legs) {
    for (const LegDetection& d : legs)
      for (std::uint32_t b = d.first_beam; b <= d.last_beam && b < no_hit_.size(); ++b) no_hit_[b] = 1;
  }
  const double r2 = config_.grid_track_radius * config_.grid_track_radius;
  if (r2 > 0.0 && track_count_ > 0) {
    for (std::size_t i = 0; i < points_.size(); ++i) {
      const auto& b = points_[i];
      if (!b.valid) continue;
      for (std::size_t k = 0; k < track_count_; ++k) {
        const double dx = b.fx - tracks_[k].p.x(), dy = b.fy - tracks_[k].p.y();
        if (dx * dx + dy * dy <= r2) {
          no_hit_[i] = 1;
          break;
        }
      }
    }
  }
  return {no_hit_.data(), no_hit_.size()};
}

void PeopleTracker::publish(std::span<const PersonTrack> in, std::span<const LegDetection> legs) {
  track_count_ = 0;
  const double d2 = config_.confirm_distance * config_.confirm_distance;
  const double l2 = config_.confirm_leg_distance * config_.confirm_leg_distance;
  auto leg_near = [&](const Eigen::Vector2d& p) {
    for (const LegDetection& d : legs)
      if ((d.m.z - p).squaredNorm() <= l2) return true;
    return false;
  };
  std::size_t next = 0;
  for (const PersonTrack& t : in) {
    if (!finite_track(t)) {
      ++stats_.non_finite_tracks_dropped;
      continue;
    }
    if (config_.confirm_distance > 0.0 && next < candidates_next_.size()) {
      // Labels that are no longer extracted are forgotten (candidates_next_ holds only live ones).
      Candidate c{t.label, t.p, false};
      for (std::size_t i = 0; i < candidate_count_; ++i) {
        if (candidates_[i].label == t.label) {
          c = candidates_[i];
          break;
        }
      }
      c.confirmed = c.confirmed || (t.p - c.origin).squaredNorm() >= d2 || (l2 > 0.0 && leg_near(t.p));
      candidates_next_[next++] = c;
      if (!c.confirmed) {
        ++stats_.tracks_unconfirmed;
        continue;
      }
    }
    if (track_count_ < tracks_.size()) tracks_[track_count_++] = t;
  }
  candidates_.swap(candidates_next_);
  candidate_count_ = next;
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
  const auto no_hit = people_beams(legs);  // before publish(): the previous scan's tracks
  // Optionally, leg detections on the online grid's structure (as of the previous
  // scans) are dropped in every mode: chair and table legs in an unmapped room.
  const bool grid_legs = config_.use_online_static_grid && !map_.has_map() && config_.legs_off_static_grid;
  auto on_grid = [&](const LegDetection& d) { return grid_legs && grid_.is_static(d.m.z.x(), d.m.z.y()); };

  if (config_.mode == TrackerMode::kNnKalman) {
    std::size_t n = 0;
    for (const LegDetection& d : legs)
      if (!on_grid(d)) measurements_[n++] = d.m;
    if (grid_legs) grid_.integrate(points_, t, no_hit);
    publish(nn_.step(dt, {measurements_.data(), n}), legs);
    return tracks();
  }

  // Births: leg detections, except those on static structure (chair and table legs).
  std::size_t nb = 0;
  for (const LegDetection& d : legs) {
    if (map_.has_map() && map_.distance(d.m.z) < config_.clusters.static_margin) continue;
    if (on_grid(d)) continue;
    birth_weights_[nb] = d.pattern == LegPattern::kSingleLeg       ? config_.single_leg_birth_weight
                         : d.pattern == LegPattern::kClassifiedLeg ? config_.classified_leg_birth_weight
                                                                   : config_.phd.birth_weight;
    births_[nb++] = d.m;
  }
  if (grid_legs && config_.mode == TrackerMode::kPhdLegs) grid_.integrate(points_, t, no_hit);
  std::size_t nz = 0;
  if (config_.mode == TrackerMode::kPhdLegsClusters) {
    const OnlineStaticGrid* grid = config_.use_online_static_grid && !map_.has_map() ? &grid_ : nullptr;
    const double free_min = grid != nullptr ? config_.free_cluster_fraction : 0.0;
    const auto cl = clusters_.extract(points_, &map_, grid, free_min > 0.0);
    if (grid != nullptr) grid_.integrate(points_, t, no_hit);
    for (const Cluster& c : cl) {
      const bool in_free = free_min > 0.0 && c.free_fraction >= free_min;
      if (in_free) ++stats_.free_clusters;
      if (in_free && nb < births_.size()) {
        birth_weights_[nb] = config_.free_cluster_birth_weight;
        births_[nb++] = c.m;
      }
      if (nz >= measurements_.size()) continue;
      measurements_[nz] = c.m;
      measurements_[nz++].clutter_scale = in_free ? config_.free_cluster_clutter_scale : 1.0;
    }
    if (config_.classified_legs_update) {
      for (const LegDetection& d : legs) {
        if (d.pattern != LegPattern::kClassifiedLeg || on_grid(d) || nz >= measurements_.size()) continue;
        measurements_[nz++] = d.m;
      }
    }
  } else {
    for (std::size_t i = 0; i < nb && nz < measurements_.size(); ++i) measurements_[nz++] = births_[i];
  }
  phd_.predict(dt);
  detection_probabilities(points_);
  phd_.update({measurements_.data(), nz}, {births_.data(), nb},
              {p_detect_.data(), std::min(p_detect_.size(), phd_.components().size())}, {birth_weights_.data(), nb});
  publish(phd_.extract(), legs);
  return tracks();
}

}  // namespace carenav::estimation::people
