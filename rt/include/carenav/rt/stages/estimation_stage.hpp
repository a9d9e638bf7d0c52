#pragma once
// Drains the HAL queues into the estimation pipeline (DESIGN §1: driven by laser
// scans) and publishes a snapshot for the planner at most every snapshot_period of
// scan time: the planner reads at 10 Hz, so finalising the costmap for every 40 Hz
// scan would be work nobody reads (Nav2's local costmap publishes at 5 Hz).
#include <cstdint>

#include "carenav/core/people_sample.hpp"
#include "carenav/estimation/estimation_pipeline.hpp"
#include "carenav/rt/stage.hpp"
#include "carenav/rt/wiring.hpp"

namespace carenav::rt {

/// Sees every input the estimation stage consumes, in the order it consumes them
/// (the log records them for replay). Called on the stage's thread; must be
/// real-time safe.
class EstimationTap {
 public:
  virtual ~EstimationTap() = default;
  virtual void begin_tick(TimeNs now) = 0;
  virtual void on_wheel_state(const WheelState&) {}
  virtual void on_fix(const LocalisationFix&) {}
  virtual void on_scan(const LaserScan&) {}
  virtual void on_people(const PeopleObservation&) {}
  /// After a scan the people tracker accepted (`pipeline` perception): its
  /// detections, clusters and tracks of that scan, taken at `stamp`.
  virtual void on_people_tracked(const estimation::people::PeopleTracker&, TimeNs /*stamp*/) {}
};

class EstimationStage final : public Stage {
 public:
  EstimationStage(estimation::EstimationPipeline& pipeline, Wiring& wiring, const LaserScan& scan_prototype,
                  TimeNs snapshot_period);  // allocates
  const char* name() const override { return "estimation"; }
  /// Real-time safe: copies into preallocated buffers only.
  void tick(TimeNs now) override;

  struct Stats {
    std::uint64_t scans = 0, wheel_states = 0, fixes = 0, snapshots = 0, depth_frames = 0, people = 0;
    std::uint64_t rejected_scans = 0, rejected_wheel_states = 0, rejected_fixes = 0, rejected_people = 0;
  };
  const Stats& stats() const { return stats_; }
  /// Optional observer of the consumed inputs (nullptr: none). Set before the run.
  void set_tap(EstimationTap* tap) { tap_ = tap; }

 private:
  estimation::EstimationPipeline& pipeline_;
  Wiring& wiring_;
  LaserScan scan_;
  WheelState wheel_;
  LocalisationFix fix_;
  TimeNs snapshot_period_;
  TimeNs last_published_scan_ = 0;
  bool published_ = false;
  Stats stats_;
  EstimationTap* tap_ = nullptr;
};

}  // namespace carenav::rt
