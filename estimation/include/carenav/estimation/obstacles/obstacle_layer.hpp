#pragma once
// The rolling local costmap filled from the 2-D laser (DESIGN §4.7, before the
// voxel grid): hits mark cells, beams clear the cells they pass, inflation cost
// and the distance field come from one exact Euclidean distance transform.
//
// Per cell the layer keeps an occupancy state (unknown / free / occupied), apart
// from the published cost. Within one scan, clearing runs before marking, so a
// cell hit by any beam of the scan ends occupied even when a neighbouring beam
// passed through it (as in Nav2's obstacle layer). An occupied cell is freed only
// after `scans_to_clear` scans have seen through it with no hit in between (each
// scan counts once however many beams pass): range noise at a wall otherwise
// toggles the cells in front of it every scan, which churns the distance field
// and makes the costmap flicker under the planner.
//
// Ray casting is a fixed-point DDA (one cell per step along the major axis) from
// the laser origin. Near the laser, neighbouring beams pass through the same
// cells many times, so clearing is multi-resolution: in the band of radii where
// rays of 2^L consecutive beams are less than 0.7 cell apart, one ray along the
// group's middle beam clears up to the group's shortest return. That visits each
// cell about once instead of up to 16 times, and never clears beyond any
// member beam's return by more than 0.7 cell sideways.
#include <cstdint>
#include <vector>

#include "carenav/core/pose.hpp"
#include "carenav/core/samples.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/estimation/local_costmap.hpp"
#include "carenav/estimation/obstacles/distance_transform.hpp"

namespace carenav::estimation {

struct LocalCostmapConfig {
  double size_x = 8.0;             ///< m, window along map x
  double size_y = 8.0;             ///< m, window along map y
  double resolution = 0.05;        ///< m per cell
  double obstacle_range = 6.0;     ///< m, hits closer than this mark
  double raytrace_range = 8.0;     ///< m, beams clear up to this
  bool clear_on_no_return = true;  ///< +inf / max-range beams clear up to raytrace_range
  double inflation_radius = 0.6;   ///< m, cost is 0 beyond this distance to an obstacle
  double inscribed_radius = 0.3;   ///< m, robot inscribed radius: kCostInscribed within it
  double cost_scaling = 5.0;       ///< 1/m, 252·exp(−cost_scaling·(d − inscribed)) between (Nav2)
  double max_distance = 2.0;       ///< m, distance field cap
  int max_beams = 2048;            ///< per-scan scratch capacity; extra beams are ignored and counted
  int scans_to_clear = 2;          ///< an occupied cell is freed after this many scans see through it without a hit (1: Nav2)
  bool incremental = true;         ///< finalise() recomputes only what changed (false: everything)
  void validate(Validator& v) const;
};

/// Per-cell occupancy, independent of the published cost.
enum class Occupancy : std::uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };

class ObstacleLayer {
 public:
  /// Validates (throws ConfigError) and allocates everything; the window starts
  /// centred on the map origin, all unknown. Not real-time safe.
  explicit ObstacleLayer(const LocalCostmapConfig& config);

  /// Moves the window so that (x_map, y_map) is in its centre cell. The origin snaps to
  /// whole cells and existing cells keep their world position; cells scrolled in are
  /// unknown. Real-time safe.
  void recentre(double x_map, double y_map);

  /// Marks hits and ray-casts free space from the laser origin. Skips and counts NaN
  /// beams; +inf and ≥ range_max beams only clear (if clear_on_no_return); ranges
  /// below range_min are ignored and counted. A scan with non-finite geometry or pose,
  /// or a zero angle increment, is skipped and counted. Real-time safe.
  void update(const LaserScan& scan, const Pose2& X_map_laser);

  /// Marks the cell containing a map point as occupied (other sensors, tests). Points
  /// outside the window are ignored. Real-time safe.
  void mark_point(double x_map, double y_map);
  /// Sets the cells whose centres lie within `radius` of a map point free (the robot's
  /// own footprint, which the laser cannot see). Real-time safe.
  void clear_disc(double x_map, double y_map, double radius);

  /// Recomputes the distance field and the inflation cost. Real-time safe.
  void finalise();

  const LocalCostmap& costmap() const { return costmap_; }  ///< as of the last finalise(); real-time safe
  /// Copies into a costmap shaped by make_prototype(): no allocation then. Real-time safe.
  void copy_to(LocalCostmap& out) const;
  /// A costmap with this window's geometry and sized buffers. Not real-time safe (allocates).
  LocalCostmap make_prototype() const;

  /// Occupancy of a cell of the current window (kUnknown outside). Real-time safe.
  Occupancy occupancy(int cx, int cy) const;
  Occupancy occupancy_at(double x_map, double y_map) const;  ///< real-time safe
  const GridGeometry& geometry() const { return costmap_.geometry; }
  const LocalCostmapConfig& config() const { return config_; }
  /// Cells whose distance was recomputed by the last finalise(). Real-time safe.
  std::uint64_t cells_recomputed() const { return dt_.cells_recomputed(); }
  const DistanceTransform& distance_transform() const { return dt_; }

  struct Stats {
    std::uint64_t scans = 0;               ///< update() calls
    std::uint64_t beams_nan = 0;           ///< skipped
    std::uint64_t beams_out_of_range = 0;  ///< below range_min (or negative): ignored
    std::uint64_t cells_marked = 0;        ///< cells that became occupied
    std::uint64_t cells_cleared = 0;       ///< occupied cells that became free
    std::uint64_t beams_no_return = 0;     ///< +inf or ≥ range_max: clear only
    std::uint64_t beams_over_capacity = 0; ///< beyond max_beams: ignored
    std::uint64_t scans_rejected = 0;      ///< non-finite geometry or pose, zero increment
    std::uint64_t ray_steps = 0;           ///< cells visited by clearing rays (a cost measure)
  };
  const Stats& stats() const { return stats_; }

 private:
  void reset_window();
  /// Returns the new count of entries in cleared_list_.
  int clear_segment(double ox, double oy, double ux, double uy, double t0, double t1, double inside, int n_cleared);
  int cell_index(double x_map, double y_map) const;  // -1 outside

  LocalCostmapConfig config_;
  int width_ = 0, height_ = 0;
  std::int64_t origin_cx_ = 0, origin_cy_ = 0;  ///< map cell index of the window's cell (0, 0)
  LocalCostmap costmap_;
  std::vector<std::uint8_t> state_;       ///< Occupancy per cell (3 = cleared this scan, transient)
  std::vector<std::uint8_t> state_prev_;  ///< state_ at the last finalise(), to find changed cells
  std::vector<std::uint8_t> hold_;        ///< occupied cells: scans still to see through before freeing
  std::uint8_t hold_reset_ = 0;           ///< scans_to_clear − 1
  DistanceTransform dt_;
  std::vector<float> dist_lut_;           ///< by d² (cells²): metres, capped
  std::vector<std::uint8_t> cost_lut_;    ///< by d²: cost of a known cell
  std::vector<std::uint8_t> unknown_lut_; ///< by d²: cost of an unknown cell
  // Per-scan scratch, sized by max_beams.
  std::vector<float> clear_cells_;        ///< per beam and per group level: clear up to (cells); +inf = no information
  std::vector<int> cleared_list_;         ///< cells that went occupied → cleared during a scan
  Stats stats_;
};

}  // namespace carenav::estimation
