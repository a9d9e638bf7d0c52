#pragma once
// Drains the HAL queues into the estimation pipeline (DESIGN §1: driven by laser
// scans) and publishes a snapshot for the planner at most every snapshot_period of
// scan time: the planner reads at 10 Hz, so finalising the costmap for every 40 Hz
// scan would be work nobody reads (Nav2's local costmap publishes at 5 Hz).
#include <cstdint>

#include "carenav/estimation/estimation_pipeline.hpp"
#include "carenav/rt/stage.hpp"
#include "carenav/rt/wiring.hpp"

namespace carenav::rt {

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
};

}  // namespace carenav::rt
