#include "carenav/rt/stages/estimation_stage.hpp"

namespace carenav::rt {

EstimationStage::EstimationStage(estimation::EstimationPipeline& pipeline, Wiring& wiring,
                                 const LaserScan& scan_prototype, TimeNs snapshot_period)
    : pipeline_(pipeline), wiring_(wiring), scan_(scan_prototype), snapshot_period_(snapshot_period) {}

void EstimationStage::tick(TimeNs now) {
  if (tap_) tap_->begin_tick(now);
  // Odometry and fixes first so that a scan is folded at the newest pose.
  while (wiring_.wheel_states.pop(wheel_)) {
    ++stats_.wheel_states;
    if (tap_) tap_->on_wheel_state(wheel_);
    if (!pipeline_.on_wheel_state(wheel_)) ++stats_.rejected_wheel_states;
  }
  while (wiring_.fixes.pop(fix_)) {
    ++stats_.fixes;
    if (tap_) tap_->on_fix(fix_);
    if (!pipeline_.on_fix(fix_)) ++stats_.rejected_fixes;
  }
  // People observations (`oracle` perception): the newest reaches the next snapshot.
  while (wiring_.people.pop_with([&](const PeopleObservation& o) {
    ++stats_.people;
    if (tap_) tap_->on_people(o);
    if (!pipeline_.on_people(o)) ++stats_.rejected_people;
  })) {
  }
  // Depth points mark the costmap before the scans of this tick are folded; they
  // reach the planner with the next snapshot.
  for (auto& q : wiring_.depth_points) {
    while (q->pop_with([&](const DepthPoints& d) {
      ++stats_.depth_frames;
      pipeline_.on_depth_points(d.points(), d.stamp);
    })) {
    }
  }
  bool folded = false;
  TimeNs newest = 0;
  while (wiring_.scans.pop(scan_)) {
    ++stats_.scans;
    if (tap_) tap_->on_scan(scan_);
    if (pipeline_.on_scan(scan_)) {
      folded = true;
      newest = scan_.stamp;
      const auto* tracker = pipeline_.people_tracker();
      if (tap_ && tracker && tracker->last_reject() == estimation::people::ScanReject::kNone) {
        tap_->on_people_tracked(*tracker, scan_.stamp);
      }
    } else {
      ++stats_.rejected_scans;
    }
  }
  // Half a millisecond of slack absorbs rounding of the two periods.
  const TimeNs slack = kNsPerMillisecond / 2;
  if (!folded || (published_ && newest - last_published_scan_ < snapshot_period_ - slack)) return;
  last_published_scan_ = newest;
  published_ = true;
  estimation::WorldSnapshot& out = wiring_.snapshot.write_buffer();
  pipeline_.snapshot(out);
  wiring_.snapshot.publish();
  ++stats_.snapshots;
}

}  // namespace carenav::rt
