#include "carenav/rt/telemetry/telemetry.hpp"

#include <algorithm>
#include <cmath>

namespace carenav::rt::telemetry {
namespace {

ScanRecord scan_slot(const LaserScan& proto) {
  ScanRecord r;
  r.scan = proto;
  return r;
}

GridRecord grid_slot(const estimation::LocalCostmap& costmap, const GridGeometry& nf) {
  GridRecord g;
  g.costmap_geometry = costmap.geometry;
  g.costmap.assign(costmap.geometry.size(), estimation::kCostUnknown);
  g.path.assign(kMaxPathPoints, Point2{});
  g.nf_geometry = nf;
  g.nf.assign(nf.size(), 255);
  return g;
}

GaussianRecord gaussian_of(const estimation::people::Measurement& m) {
  return {m.z.x(), m.z.y(), m.R(0, 0), m.R(0, 1), m.R(1, 1)};
}

PersonRecord person_of(const PersonEstimate& p) {
  return {p.id, p.p_map.x(), p.p_map.y(), p.v_map.x(), p.v_map.y(), p.cov(0, 0), p.cov(0, 1), p.cov(1, 1), p.radius};
}

}  // namespace

TelemetryQueues::TelemetryQueues(const LaserScan& scan_prototype, const estimation::LocalCostmap& costmap_prototype,
                                 const GridGeometry& nf_geometry, std::size_t people_capacity)
    : max_people(people_capacity), people_inputs(PeopleInputRecord(people_capacity)), scans(scan_slot(scan_prototype)),
      grids(grid_slot(costmap_prototype, nf_geometry)) {}

EstimationRecorder::EstimationRecorder(TelemetryQueues& q, const LaserScan& scan_prototype)
    : q_(q), scan_(scan_slot(scan_prototype)), people_(q.max_people) {}

void EstimationRecorder::on_people(const PeopleObservation& o) {
  people_.tick = tick_;
  people_.tick_time = now_;
  // Element-wise into the preallocated slot: never more than its capacity.
  people_.obs.stamp = o.stamp;
  people_.obs.seq = o.seq;
  const auto in = o.observed();
  const std::size_t n = std::min(in.size(), people_.obs.capacity());
  std::copy_n(in.begin(), n, people_.obs.people.begin());
  people_.obs.count = static_cast<std::uint32_t>(n);
  q_.people_inputs.push(people_);
}

void EstimationRecorder::on_people_tracked(const estimation::people::PeopleTracker& t, TimeNs stamp) {
  PeopleTrackerRecord& r = tracker_;
  r.tick = tick_;
  r.tick_time = now_;
  r.stamp = stamp;
  const auto legs = t.detections();
  r.detections_total = static_cast<std::uint32_t>(legs.size());
  r.n_detections = static_cast<std::uint32_t>(std::min(legs.size(), kMaxDetections));
  for (std::uint32_t i = 0; i < r.n_detections; ++i) r.detections[i] = gaussian_of(legs[i].m);
  // Only the cluster module's measurements: in phd_legs and nn_kalman modes the
  // legs are the measurements and no clusters are extracted.
  const bool clusters = t.config().mode == estimation::people::TrackerMode::kPhdLegsClusters;
  const auto cl = clusters ? t.clusters() : std::span<const estimation::people::Cluster>{};
  r.clusters_total = static_cast<std::uint32_t>(cl.size());
  r.n_clusters = static_cast<std::uint32_t>(std::min(cl.size(), kMaxClusters));
  for (std::uint32_t i = 0; i < r.n_clusters; ++i) r.clusters[i] = gaussian_of(cl[i].m);
  q_.people_tracker.push(r);
}

void EstimationRecorder::on_wheel_state(const WheelState& s) {
  input_.tick = tick_;
  input_.tick_time = now_;
  input_.kind = InputKind::kWheelState;
  input_.wheel = s;
  q_.inputs.push(input_);
}

void EstimationRecorder::on_fix(const LocalisationFix& f) {
  input_.tick = tick_;
  input_.tick_time = now_;
  input_.kind = InputKind::kFix;
  input_.fix = f;
  q_.inputs.push(input_);
}

void EstimationRecorder::on_scan(const LaserScan& s) {
  // The record's and the slots' ranges were sized from the prototype, so the
  // copies do not allocate for scans of the configured size.
  scan_.tick = tick_;
  scan_.tick_time = now_;
  scan_.scan = s;
  q_.scans.push(scan_);
}

PlannerTap::PlannerTap(TelemetryQueues& q, const PlannerStage& stage, const planning::Planner& planner, Wiring& wiring,
                       TimeNs grid_period)
    : q_(q),
      stage_(stage),
      planner_(planner),
      wiring_(wiring),
      grid_period_(grid_period),
      grid_(grid_slot(wiring.snapshot.read().costmap, planner.global().nf().geometry())) {}

void PlannerTap::fill_trajectory(TrajectoryRecord& out, int i) const {
  const auto& b = planner_.trajectories();
  const auto idx = static_cast<std::size_t>(i);
  out.v = b.v[idx];
  out.w = b.w[idx];
  out.valid = b.valid[idx] != 0;
  out.cost = out.valid ? b.cost[idx] : 0.0;
  // Every k-th pose so that at most kMaxTrajectoryPoints remain, and the last one.
  const int steps = b.steps;
  const int stride = std::max(1, (steps + static_cast<int>(kMaxTrajectoryPoints) - 2) /
                                     static_cast<int>(kMaxTrajectoryPoints - 1));
  std::uint16_t n = 0;
  for (int k = 0; k < steps && n < kMaxTrajectoryPoints; k += stride) {
    const std::size_t j = b.at(i, k);
    out.points[n++] = {b.x[j], b.y[j]};
  }
  if (steps > 0 && n < kMaxTrajectoryPoints && (steps - 1) % stride != 0) {
    const std::size_t j = b.last(i);
    out.points[n++] = {b.x[j], b.y[j]};
  }
  out.n = n;
}

void PlannerTap::tick(TimeNs now) {
  const auto cycles = stage_.stats().cycles;
  if (cycles == last_cycle_) return;  // the planner did not run at this instant
  last_cycle_ = cycles;
  PlannerRecord& r = rec_;
  const VelocityCommand& c = stage_.last_command();
  r.stamp = c.stamp;
  r.cycle = c.cycle;
  r.cmd = c.twist;
  r.status = stage_.last_status();
  r.planned = stage_.planned_last_cycle();
  r.goals_reached = stage_.stats().goals_reached;
  // The planner's front buffer: this thread's until the planner's next fetch.
  const estimation::WorldSnapshot& w = wiring_.snapshot.read();
  r.pose_valid = w.pose_valid;
  r.X_map_base = w.X_map_base;
  r.pose_cov = w.pose_cov;
  r.velocity = w.velocity;
  r.people_total = static_cast<std::uint32_t>(w.people.size());
  r.n_people = static_cast<std::uint32_t>(std::min(w.people.size(), kMaxPeople));
  for (std::uint32_t i = 0; i < r.n_people; ++i) r.people[i] = person_of(w.people[i]);
  r.best.n = 0;
  r.n_candidates = 0;
  if (r.planned) {
    const auto& res = stage_.last_result();
    r.local_goal = {res.local_goal.x(), res.local_goal.y()};
    if (res.best_index >= 0) fill_trajectory(r.best, res.best_index);
    // A fixed, evenly spread subset of the sampled window (valid or not).
    const int count = planner_.trajectories().count;
    const int n = std::min(count, static_cast<int>(kCandidates));
    for (int k = 0; k < n; ++k) fill_trajectory(r.candidates[static_cast<std::size_t>(k)], (k * count) / n);
    r.n_candidates = static_cast<std::uint16_t>(n);
  }
  q_.planner.push(r);

  if (now < next_grid_) return;
  next_grid_ = now + grid_period_;
  GridRecord& g = grid_;
  g.stamp = now;
  if (w.costmap.cost.size() == g.costmap.size()) {
    g.costmap_geometry = w.costmap.geometry;
    std::copy(w.costmap.cost.begin(), w.costmap.cost.end(), g.costmap.begin());
  }
  const auto path = planner_.global().path();
  g.n_path = std::min(path.size(), g.path.size());
  for (std::size_t i = 0; i < g.n_path; ++i) g.path[i] = {path[i].x(), path[i].y()};
  // The NF only when it changed (new goal, replan, overlay refresh): a full map of bytes.
  const auto& nf = planner_.global().nf();
  const std::uint64_t version = planner_.global().nf_version();
  g.has_nf = version != nf_version_ || nf.goal() != nf_goal_;
  if (g.has_nf) {
    nf_version_ = version;
    nf_goal_ = nf.goal();
    const GridGeometry& geo = nf.geometry();
    double max_v = 0.0;
    for (int cy = 0; cy < geo.height; ++cy) {
      for (int cx = 0; cx < geo.width; ++cx) {
        const double v = nf.value(cx, cy);
        if (std::isfinite(v)) max_v = std::max(max_v, v);
      }
    }
    g.nf_max = max_v > 0.0 ? max_v : 1.0;
    for (int cy = 0; cy < geo.height; ++cy) {
      for (int cx = 0; cx < geo.width; ++cx) {
        const double v = nf.value(cx, cy);
        g.nf[geo.index(cx, cy)] =
            std::isfinite(v) ? static_cast<std::uint8_t>(std::lround(std::min(v / g.nf_max, 1.0) * 254.0)) : 255;
      }
    }
  }
  q_.grids.push(g);
}

void TruthTap::tick(TimeNs now) {
  if (now < next_) return;
  next_ = now + period_;
  TruthRecord& r = rec_;
  r.stamp = now;
  r.X_map_base = world_.robot_pose();
  r.twist = world_.robot_twist();
  const auto people = world_.people();
  r.people_total = 0;
  std::uint32_t n = 0;
  for (const auto& p : people) {
    if (!p.active) continue;
    ++r.people_total;
    if (n < kMaxPeople) {
      r.people[n++] = {p.id, p.p_map.x(), p.p_map.y(), p.v_map.x(), p.v_map.y(), 0.0, 0.0, 0.0, p.radius};
    }
  }
  r.n_people = n;
  q_.truth.push(r);
}

}  // namespace carenav::rt::telemetry
