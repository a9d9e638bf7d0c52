#include "carenav/eval/tracking_eval.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numbers>
#include <set>
#include <stdexcept>

namespace carenav::eval {
namespace {

using tracking_metrics::LabelledPoint;

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
  return v[std::min(k, v.size() - 1)];
}

std::size_t ring_of(double r, const std::vector<double>& edges) {
  std::size_t k = 0;
  while (k < edges.size() && r >= edges[k]) ++k;
  return k;
}

// One scan's stages in the laser frame of the scan (TrackingEvalOptions::trace_dir).
void write_trace(std::ofstream& f, std::size_t scan, const Pose2& X_frame_laser,
                 std::span<const LabelledPoint> truth, const estimation::people::PeopleTracker& tracker) {
  char line[160];
  auto row = [&](const char* kind, std::int64_t id, const Eigen::Vector2d& p, double value, double extra = 0.0) {
    std::snprintf(line, sizeof line, "%zu,%s,%lld,%.3f,%.3f,%.4g,%.3g\n", scan, kind, static_cast<long long>(id),
                  p.x(), p.y(), value, extra);
    f << line;
  };
  for (const auto& g : truth) row("truth", g.id, g.p, 0.0);
  for (const auto& d : tracker.detections())
    row("leg", static_cast<int>(d.pattern), X_frame_laser.inverse_transform(d.m.z), d.probability);
  for (const auto& c : tracker.clusters())
    row("cluster", c.points, X_frame_laser.inverse_transform(c.m.z), c.width, c.free_fraction);
  for (const auto& c : tracker.components())
    row("component", c.label, X_frame_laser.inverse_transform(c.m.head<2>()), c.w);
  for (const auto& t : tracker.tracks())
    row("track", t.label, X_frame_laser.inverse_transform(t.p), t.weight, t.v.norm());
}

bool in_sector(const Eigen::Vector2d& p, const std::optional<std::array<double, 2>>& sector) {
  if (!sector) return true;
  const double a = std::atan2(p.y(), p.x()) * 180.0 / std::numbers::pi;
  return a >= (*sector)[0] && a <= (*sector)[1];
}

}  // namespace

std::optional<std::array<double, 2>> benchmark_sector_deg(const std::string& dataset) {
  // clear_mot/launch/tracking_benchmarks/general_tracking_moving_*.launch
  // (leg_tracker_benchmarks @ 82c2039e): min_angle -80, max_angle 12. The
  // paper's Table III "Moving" figures were scored in this window.
  if (dataset.rfind("general_tracking_moving_", 0) == 0) return std::array<double, 2>{-80.0, 12.0};
  return std::nullopt;
}

std::optional<std::array<double, 2>> scored_sector_deg(const TrackingEvalOptions& o, const std::string& dataset) {
  switch (o.sector) {
    case TrackingEvalOptions::Sector::kBenchmark: return benchmark_sector_deg(dataset);
    case TrackingEvalOptions::Sector::kAll: return std::nullopt;
    case TrackingEvalOptions::Sector::kGiven: return o.sector_deg;
  }
  return std::nullopt;
}

void OspaMean::add(const tracking_metrics::OspaResult& r) {
  ++frames;
  ospa += r.ospa;
  localisation += r.localisation;
  cardinality += r.cardinality;
}

OspaMean OspaMean::mean() const {
  OspaMean m = *this;
  if (frames == 0) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    m.ospa = m.localisation = m.cardinality = nan;
    return m;
  }
  const double n = static_cast<double>(frames);
  m.ospa /= n;
  m.localisation /= n;
  m.cardinality /= n;
  return m;
}

double PersonScore::recall() const {
  return annotated == 0 ? std::numeric_limits<double>::quiet_NaN()
                        : static_cast<double>(matched) / static_cast<double>(annotated);
}
double PersonScore::motp() const {
  return matched == 0 ? std::numeric_limits<double>::quiet_NaN() : distance_sum / static_cast<double>(matched);
}

TrackingScorer::TrackingScorer(const TrackingEvalOptions& o)
    : o_(o), mot_(o.gate), by_range_(o.range_edges.size() + 1) {}

TrackingFrame TrackingScorer::add(std::span<const LabelledPoint> truth, std::span<const LabelledPoint> tracks,
                                  std::span<const double> track_speed) {
  TrackingFrame f;
  f.truths = static_cast<std::uint32_t>(truth.size());
  f.tracks = static_cast<std::uint32_t>(tracks.size());
  f.mot = mot_.add_frame(truth, tracks);
  // False positives: tracks without a match this frame.
  std::set<std::int64_t> matched_tracks;
  for (const auto& m : mot_.last_matches()) matched_tracks.insert(m.track_id);
  for (std::size_t i = 0; i < tracks.size(); ++i)
    if (!matched_tracks.contains(tracks[i].id) && i < track_speed.size() && track_speed[i] > o_.moving_speed)
      ++f.fp_moving;
  fp_moving_ += f.fp_moving;
  // Per person.
  for (const auto& g : truth) {
    auto it = std::find_if(people_.begin(), people_.end(), [&](const PersonScore& s) { return s.id == g.id; });
    if (it == people_.end()) {
      people_.push_back({g.id});
      it = people_.end() - 1;
    }
    ++it->annotated;
    for (const auto& m : mot_.last_matches()) {
      if (m.truth_id != g.id) continue;
      ++it->matched;
      it->distance_sum += m.distance;
    }
  }
  // OSPA over the frame, by people count and by range ring (frames with something in the ring).
  std::vector<Eigen::Vector2d> x, y;
  for (const auto& g : truth) x.push_back(g.p);
  for (const auto& t : tracks) y.push_back(t.p);
  if (by_people_.size() <= truth.size()) by_people_.resize(truth.size() + 1);
  for (std::size_t c = 0; c < o_.ospa_c.size(); ++c) {
    f.ospa[c] = tracking_metrics::ospa(x, y, o_.ospa_c[c], o_.ospa_p);
    ospa_[c].add(f.ospa[c]);
    by_people_[truth.size()][c].add(f.ospa[c]);
  }
  for (std::size_t k = 0; k < by_range_.size(); ++k) {
    std::vector<Eigen::Vector2d> xr, yr;
    for (const auto& p : x)
      if (ring_of(p.norm(), o_.range_edges) == k) xr.push_back(p);
    for (const auto& p : y)
      if (ring_of(p.norm(), o_.range_edges) == k) yr.push_back(p);
    if (xr.empty() && yr.empty()) continue;
    for (std::size_t c = 0; c < o_.ospa_c.size(); ++c)
      by_range_[k][c].add(tracking_metrics::ospa(xr, yr, o_.ospa_c[c], o_.ospa_p));
  }
  return f;
}

void TrackingScorer::finish(TrackerRun& run) const {
  run.totals = mot_.totals();
  run.fp_moving = fp_moving_;
  for (std::size_t c = 0; c < 2; ++c) run.ospa[c] = ospa_[c].mean();
  run.ospa_by_people.clear();
  for (const auto& b : by_people_) run.ospa_by_people.push_back({b[0].mean(), b[1].mean()});
  run.ospa_by_range.clear();
  for (const auto& b : by_range_) run.ospa_by_range.push_back({b[0].mean(), b[1].mean()});
  run.people = people_;
  std::sort(run.people.begin(), run.people.end(), [](const PersonScore& a, const PersonScore& b) { return a.id < b.id; });
}

DatasetRun evaluate_tracking(const TrackingDataset& d, const TrackingConfigSet& cfg, const TrackingEvalOptions& o) {
  DatasetRun out;
  out.name = d.name;
  out.dir = d.dir;
  out.notes = d.notes;
  out.config = cfg.source;
  out.scans = d.size();
  out.annotated_scans = d.annotated_scans.size();
  out.annotations = d.people.size();
  out.person_ids = d.person_ids();
  out.frame = d.map ? "map" : d.has_odom() ? "odom" : d.laser_frame;
  out.sector_deg = scored_sector_deg(o, d.name);
  for (const auto& a : d.people)
    if (!in_sector({a.x, a.y}, out.sector_deg)) ++out.annotations_outside_sector;

  // Pose of the base in the tracking frame per scan (nullopt: no odometry then).
  const Pose2 X_frame_odom = d.map ? d.X_odom_map.inverse() : Pose2{};
  const Pose2 X_base_laser = d.has_odom() ? d.X_base_laser : Pose2{};
  std::vector<std::optional<Pose2>> X_frame_base(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (!d.has_odom()) {
      X_frame_base[i] = Pose2{};
      continue;
    }
    const auto X = d.odom_at(d.scan_stamp[i]);
    if (X) X_frame_base[i] = X_frame_odom.compose(*X);
    else ++out.scans_without_odom;
  }
  if (out.scans_without_odom > 0)
    out.notes.push_back(std::to_string(out.scans_without_odom) + " scans outside the odometry's time span: skipped");

  // The scan points for the plot: every 4th scan, every 2nd valid beam.
  for (std::size_t i = 0; i < d.size(); i += 4) {
    if (!X_frame_base[i]) continue;
    const Pose2 X = X_frame_base[i]->compose(X_base_laser);
    const float* r = d.scan(i);
    for (std::size_t b = 0; b < d.beams; b += 2) {
      const double range = r[b];
      if (!(range > d.range_min && range < d.range_max)) continue;
      const double a = d.angle_min + d.angle_increment * static_cast<double>(b);
      const Eigen::Vector2d p = X.transform({range * std::cos(a), range * std::sin(a)});
      out.cloud.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
    }
  }
  for (const auto& a : d.people) {
    if (!X_frame_base[a.scan]) continue;
    const Eigen::Vector2d p = X_frame_base[a.scan]->compose(X_base_laser).transform({a.x, a.y});
    out.truth_points.push_back({a.scan, static_cast<std::uint32_t>(a.id), p.x(), p.y()});
  }

  LaserScan scan;
  scan.angle_min = static_cast<float>(d.angle_min);
  scan.angle_increment = static_cast<float>(d.angle_increment);
  scan.range_min = static_cast<float>(d.range_min);
  scan.range_max = static_cast<float>(d.range_max);
  scan.ranges.resize(d.beams);

  for (const TrackerMode mode : o.trackers) {
    PeopleTrackerConfig c = cfg.of(mode);
    c.mode = mode;
    c.beams = static_cast<int>(d.beams);
    c.laser_x = X_base_laser.x;
    c.laser_y = X_base_laser.y;
    c.laser_yaw = X_base_laser.yaw;
    estimation::people::PeopleTracker tracker(c);
    if (d.map) tracker.set_map(*d.map);
    TrackerRun run;
    run.mode = mode;
    TrackingScorer scorer(o);
    std::vector<double> cpu_us;
    cpu_us.reserve(d.size());
    std::set<std::uint32_t> labels;
    std::size_t next_annotated = 0;
    std::size_t next_person = 0;
    std::vector<LabelledPoint> truth, tracks;
    std::vector<double> speeds;
    std::ofstream trace;
    if (!o.trace_dir.empty()) {
      std::filesystem::create_directories(o.trace_dir);
      const auto path = o.trace_dir / ("trace_" + d.name + "_" + to_string(mode) + ".csv");
      trace.open(path);
      if (!trace) throw std::runtime_error("cannot write " + path.string());
      // id: truth id | leg pattern | cluster points | label; value: leg probability |
      // cluster width (m) | component weight | track weight; extra: cluster free_fraction |
      // track speed (m/s).
      trace << "scan,kind,id,x,y,value,extra\n";
    }
    for (std::size_t i = 0; i < d.size(); ++i) {
      const bool annotated =
          next_annotated < d.annotated_scans.size() && d.annotated_scans[next_annotated] == i;
      if (annotated) ++next_annotated;
      while (next_person < d.people.size() && d.people[next_person].scan < i) ++next_person;
      if (!X_frame_base[i]) continue;
      std::copy(d.scan(i), d.scan(i) + d.beams, scan.ranges.begin());
      scan.seq = i;
      scan.stamp = from_seconds(d.scan_stamp[i]);
      const double t0 = thread_cpu_s();
      const auto out_tracks = tracker.update(scan, *X_frame_base[i], scan.stamp);
      cpu_us.push_back(1e6 * (thread_cpu_s() - t0));
      ++run.scans;
      if (tracker.last_reject() != estimation::people::ScanReject::kNone) ++run.scans_rejected;
      for (const auto& t : out_tracks) {
        labels.insert(t.label);
        run.track_points.push_back({i, t.label, t.p.x(), t.p.y()});
      }
      const Pose2 X_frame_laser = X_frame_base[i]->compose(X_base_laser);
      truth.clear();
      if (annotated)
        for (std::size_t k = next_person; k < d.people.size() && d.people[k].scan == i; ++k)
          truth.push_back({d.people[k].id, {d.people[k].x, d.people[k].y}});
      if (trace.is_open()) write_trace(trace, i, X_frame_laser, truth, tracker);
      if ((!annotated && !o.every_scan) || i < o.score_first || i > o.score_last) continue;
      // Score in the annotation (laser) frame at this scan, inside the sector.
      std::erase_if(truth, [&](const LabelledPoint& g) { return !in_sector(g.p, out.sector_deg); });
      tracks.clear();
      speeds.clear();
      for (const auto& t : out_tracks) {
        const Eigen::Vector2d p = X_frame_laser.inverse_transform(t.p);
        if (!in_sector(p, out.sector_deg)) continue;
        tracks.push_back({static_cast<std::int64_t>(t.label), p});
        speeds.push_back(t.v.norm());
      }
      TrackingFrame f = scorer.add(truth, tracks, speeds);
      f.scan = i;
      f.t = d.scan_t[i] - d.scan_t.front();
      run.frames.push_back(f);
    }
    scorer.finish(run);
    run.tracks_started = labels.size();
    for (const double us : cpu_us) run.cpu_total_s += 1e-6 * us;
    run.cpu_p50_us = percentile(cpu_us, 0.50);
    run.cpu_p99_us = percentile(cpu_us, 0.99);
    run.cpu_max_us = cpu_us.empty() ? 0.0 : *std::max_element(cpu_us.begin(), cpu_us.end());
    out.trackers.push_back(std::move(run));
  }
  return out;
}

}  // namespace carenav::eval
