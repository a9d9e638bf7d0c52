#pragma once
// The simulated robot as the controller sees it: drives, a laser, and a
// localisation source. One tick advances the physics to `now` and emits every
// sample that fell due. The wheels move either as the drives move them — the
// in-process emulated CiA 402 drives, or the feedback of external drives (HIL) —
// or, with the direct backend, as the actuation stage commands them (then this
// stage also reports the simulated encoders).
#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "carenav/hal/sim/people_oracle.hpp"
#include "carenav/hal/sim/sim_world.hpp"
#include "carenav/rt/emulated_drives.hpp"
#include "carenav/rt/stage.hpp"
#include "carenav/rt/wiring.hpp"

namespace carenav::rt {

struct SimDevicesConfig {
  TimeNs laser_period = 25'000'000;
  TimeNs wheel_period = 10'000'000;
  TimeNs fix_period = 100'000'000;
  TimeNs record_period = 100'000'000;  ///< trajectory samples for the report
  std::size_t max_record_samples = 20000;
  /// Where the simulated wheels take their speed from.
  enum class WheelSource { kCommand, kEmulatedDrives, kDriveFeedback };
  WheelSource wheels = WheelSource::kCommand;
  bool emit_laser = true;  ///< false when a real laser (SCIP) feeds the scan queue
  /// `oracle` perception: the true people with noise every people_period into
  /// Wiring::people (0: none, `pipeline` perception).
  TimeNs people_period = 0;
  hal::sim::PeopleOracleConfig people_oracle;
  std::size_t max_people = 64;    ///< observation capacity: the estimation's max_people (the queue's slots)
  std::uint64_t people_seed = 1;  ///< the run's seed; the oracle forks a stream of its own
};

/// What the simulator recorded for the report (ground truth, not used by the controller).
struct SimRecording {
  std::vector<Pose2> robot;                          ///< true robot pose every record_period
  std::vector<Twist2> twist;                         ///< true robot twist, aligned with `robot`
  /// Per person, one position per sample aligned with `times`; NaN while the person
  /// is not active (before a replayed track starts or after it ends).
  std::vector<std::vector<Eigen::Vector2d>> people;
  std::vector<double> people_radius;                 ///< m, body disc per person
  std::vector<TimeNs> times;
  double path_length = 0.0;                          ///< m, true pose, integrated every tick
  TimeNs stride = 0;                                 ///< current record period (doubles when full)
};

class SimDevicesStage final : public Stage {
 public:
  /// `drives` is required for WheelSource::kEmulatedDrives. Allocates.
  SimDevicesStage(hal::sim::SimWorld& world, Wiring& wiring, const SimDevicesConfig& cfg,
                  EmulatedDrives* drives = nullptr);
  const char* name() const override { return "sim-devices"; }
  void tick(TimeNs now) override;

  const SimRecording& recording() const { return rec_; }
  std::uint64_t scans_emitted() const { return scans_; }
  /// The people oracle (`oracle` perception), nullptr otherwise.
  const hal::sim::PeopleOracle* people_oracle() const { return oracle_.get(); }
  /// Collisions so far; safe to read from any thread.
  std::uint64_t collisions() const { return collisions_.load(std::memory_order_acquire); }
  /// A small progress sample for the main thread's status line.
  struct Progress {
    TimeNs t = 0;
    Pose2 X_map_base;
    Twist2 twist;
  };
  Mailbox<Progress>& progress() { return progress_; }

 private:
  void record(TimeNs now);

  hal::sim::SimWorld& world_;
  Wiring& wiring_;
  EmulatedDrives* drives_;
  SimDevicesConfig cfg_;
  LaserScan scan_;
  std::unique_ptr<hal::sim::PeopleOracle> oracle_;
  PeopleObservation people_;
  TimeNs next_laser_ = 0, next_wheel_ = 0, next_fix_ = 0, next_record_ = 0, next_people_ = 0;
  std::uint64_t scans_ = 0;
  std::atomic<std::uint64_t> collisions_{0};
  Mailbox<Progress> progress_;
  Pose2 last_pose_;
  SimRecording rec_;
};

}  // namespace carenav::rt
