#pragma once
// Telemetry from the real-time stages to the log writer (issue 4, DESIGN §3):
// small fixed-size records, copied into preallocated slots of bounded SPSC
// queues (one producer thread per queue; drop-oldest with a counter when the
// writer falls behind, never blocking). The writer (run_log.hpp) drains them,
// formats JSON and writes the MCAP file on its own non-real-time thread, or at
// fixed points of the virtual timeline in deterministic mode.
//
// The taps below are Stages that run right after the stage they observe, on the
// same thread (`then` in real time; the next stage of the instant under the
// deterministic scheduler), so they read that stage's state without locks.
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "carenav/core/people_sample.hpp"
#include "carenav/core/samples.hpp"
#include "carenav/estimation/local_costmap.hpp"
#include "carenav/hal/sim/sim_world.hpp"
#include "carenav/planning/dwa.hpp"
#include "carenav/rt/spsc_queue.hpp"
#include "carenav/rt/stage.hpp"
#include "carenav/rt/stages/estimation_stage.hpp"
#include "carenav/rt/stages/planner_stage.hpp"

namespace carenav::rt::telemetry {

inline constexpr std::size_t kMaxPeople = 32;             ///< people per record; more are cut (counted)
inline constexpr std::size_t kMaxTrajectoryPoints = 64;   ///< poses per logged trajectory (longer ones subsampled)
inline constexpr std::size_t kCandidates = 8;             ///< candidate trajectories logged per cycle
inline constexpr std::size_t kMaxPathPoints = 4096;       ///< global path points per record (truncated beyond)
inline constexpr std::size_t kMaxDetections = 64;         ///< leg detections per tracker record; more are cut (counted)
inline constexpr std::size_t kMaxClusters = 64;           ///< cluster centres per tracker record; more are cut (counted)

struct Point2 {
  double x = 0.0, y = 0.0;
};

/// Small estimation inputs as the estimation stage consumed them. A new input
/// type (e.g. people observations) is one more kind here, one more tap call in
/// the estimation stage, and one more entry in the log's input table (run_log.cpp)
/// and in replay's (replay.cpp).
enum class InputKind : std::uint8_t { kWheelState, kFix };

struct InputRecord {
  std::uint64_t tick = 0;  ///< estimation tick that consumed it
  TimeNs tick_time = 0;    ///< controller time of that tick
  InputKind kind = InputKind::kWheelState;
  WheelState wheel;
  LocalisationFix fix;
};

struct ScanRecord {
  std::uint64_t tick = 0;
  TimeNs tick_time = 0;
  LaserScan scan;  ///< slot sized from the scan prototype
};

/// A people observation (`oracle` perception) as the estimation stage consumed
/// it; the slot's people are sized from the capacity, so copies do not allocate.
struct PeopleInputRecord {
  explicit PeopleInputRecord(std::size_t capacity = 0) : obs(capacity) {}
  std::uint64_t tick = 0;
  TimeNs tick_time = 0;
  PeopleObservation obs;
};

struct PersonRecord {
  std::uint32_t id = 0;
  double x = 0, y = 0, vx = 0, vy = 0;
  double cxx = 0, cxy = 0, cyy = 0;  ///< position covariance, m²
  double radius = 0;
};

/// A mean and its position covariance, map frame.
struct GaussianRecord {
  double x = 0, y = 0;
  double cxx = 0, cxy = 0, cyy = 0;  ///< m²
};

/// One scan of the people tracker (`pipeline` perception) as the estimation stage
/// ran it: the leg detections and the cluster centres (the filter's measurements),
/// in the map frame. The tracks reach the log through the snapshot (PlannerRecord).
struct PeopleTrackerRecord {
  std::uint64_t tick = 0;
  TimeNs tick_time = 0;
  TimeNs stamp = 0;  ///< the scan's
  std::uint32_t detections_total = 0, n_detections = 0;
  std::array<GaussianRecord, kMaxDetections> detections{};
  std::uint32_t clusters_total = 0, n_clusters = 0;
  std::array<GaussianRecord, kMaxClusters> clusters{};
};

struct TrajectoryRecord {
  std::uint16_t n = 0;
  bool valid = false;
  double v = 0, w = 0, cost = 0;
  std::array<Point2, kMaxTrajectoryPoints> points{};
};

/// One planner cycle: the command it published and what it decided from.
struct PlannerRecord {
  TimeNs stamp = 0;
  std::uint64_t cycle = 0;
  Twist2 cmd;
  planning::PlanStatus status = planning::PlanStatus::Idle;
  bool planned = false;  ///< the planner ran (not stale, stopped or without snapshot)
  std::uint64_t goals_reached = 0;
  bool pose_valid = false;
  Pose2 X_map_base;
  PoseCovariance pose_cov = PoseCovariance::Zero();
  Twist2 velocity;  ///< measured (odometry), base frame
  Point2 local_goal;
  std::uint32_t people_total = 0;  ///< in the snapshot (n people below ≤ kMaxPeople)
  std::uint32_t n_people = 0;
  std::array<PersonRecord, kMaxPeople> people{};
  TrajectoryRecord best;
  std::uint16_t n_candidates = 0;
  std::array<TrajectoryRecord, kCandidates> candidates{};
};

/// Low-rate planner state: local costmap, global path, and (when it changed)
/// the navigation function quantised to bytes. Slots sized at construction.
struct GridRecord {
  TimeNs stamp = 0;
  GridGeometry costmap_geometry;
  std::vector<std::uint8_t> costmap;  ///< costmap_geometry.size()
  std::size_t n_path = 0;
  std::vector<Point2> path;           ///< kMaxPathPoints
  bool has_nf = false;
  GridGeometry nf_geometry;
  double nf_max = 0.0;                ///< m, the value 254 stands for
  std::vector<std::uint8_t> nf;       ///< nf_geometry.size(): value/nf_max·254, 255 unreachable
};

/// Simulator truth (not seen by the controller).
struct TruthRecord {
  TimeNs stamp = 0;
  Pose2 X_map_base;
  Twist2 twist;
  std::uint32_t people_total = 0;
  std::uint32_t n_people = 0;
  std::array<PersonRecord, kMaxPeople> people{};
};

/// The queues, one set per run. Capacities cover several seconds of the
/// default rates so a writer that is briefly descheduled loses nothing.
struct TelemetryQueues {
  /// Allocates every slot. Not real-time safe.
  TelemetryQueues(const LaserScan& scan_prototype, const estimation::LocalCostmap& costmap_prototype,
                  const GridGeometry& nf_geometry, std::size_t max_people);
  std::size_t max_people;  ///< capacity of each people slot
  SpscQueue<InputRecord, 1024> inputs;  ///< estimation thread
  SpscQueue<PeopleInputRecord, 64> people_inputs;  ///< estimation thread (6 s at 10 Hz)
  SpscQueue<ScanRecord, 128> scans;     ///< estimation thread
  SpscQueue<PeopleTrackerRecord, 128> people_tracker;  ///< estimation thread (3 s at 40 Hz)
  SpscQueue<PlannerRecord, 64> planner; ///< planner thread
  SpscQueue<GridRecord, 4> grids;       ///< planner thread
  SpscQueue<TruthRecord, 64> truth;     ///< simulator thread

  std::uint64_t drops() const {
    return inputs.drops() + people_inputs.drops() + scans.drops() + people_tracker.drops() + planner.drops() +
           grids.drops() + truth.drops();
  }
};

/// Records every input the estimation stage consumes. Real-time safe.
class EstimationRecorder final : public EstimationTap {
 public:
  EstimationRecorder(TelemetryQueues& q, const LaserScan& scan_prototype);  // allocates
  void begin_tick(TimeNs now) override {
    ++tick_;
    now_ = now;
  }
  void on_wheel_state(const WheelState& s) override;
  void on_fix(const LocalisationFix& f) override;
  void on_scan(const LaserScan& s) override;
  void on_people(const PeopleObservation& o) override;
  void on_people_tracked(const estimation::people::PeopleTracker& t, TimeNs stamp) override;

 private:
  TelemetryQueues& q_;
  std::uint64_t tick_ = 0;
  TimeNs now_ = 0;
  InputRecord input_;
  ScanRecord scan_;
  PeopleInputRecord people_;
  PeopleTrackerRecord tracker_;
};

/// Runs after the planner stage on its thread: one PlannerRecord per cycle and,
/// every grid_period, a GridRecord. Real-time safe (copies into preallocated
/// records; the NF is quantised only when it changed).
class PlannerTap final : public Stage {
 public:
  PlannerTap(TelemetryQueues& q, const PlannerStage& stage, const planning::Planner& planner, Wiring& wiring,
             TimeNs grid_period);  // allocates
  const char* name() const override { return "planner-telemetry"; }
  void tick(TimeNs now) override;

 private:
  void fill_trajectory(TrajectoryRecord& out, int i) const;

  TelemetryQueues& q_;
  const PlannerStage& stage_;
  const planning::Planner& planner_;
  Wiring& wiring_;
  TimeNs grid_period_;
  TimeNs next_grid_ = 0;
  std::uint64_t last_cycle_ = 0;
  std::uint64_t nf_version_ = ~std::uint64_t{0};
  Eigen::Vector2d nf_goal_{std::numeric_limits<double>::quiet_NaN(), 0.0};
  PlannerRecord rec_;
  GridRecord grid_;
};

/// Runs after the simulated devices on their thread: truth every period. Real-time safe.
class TruthTap final : public Stage {
 public:
  TruthTap(TelemetryQueues& q, const hal::sim::SimWorld& world, TimeNs period) : q_(q), world_(world), period_(period) {}
  const char* name() const override { return "truth-telemetry"; }
  void tick(TimeNs now) override;

 private:
  TelemetryQueues& q_;
  const hal::sim::SimWorld& world_;
  TimeNs period_;
  TimeNs next_ = 0;
  TruthRecord rec_;
};

}  // namespace carenav::rt::telemetry
