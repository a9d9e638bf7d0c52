#pragma once
// Navigation function (thesis Algorithm 3, DESIGN §4.1): a wavefront from the goal over
// the traversable cells of the static map, cost 1·res per straight and √2·res per
// diagonal step times the clearance multiplier, read at continuous positions by bilinear
// interpolation (thesis Fig. 5.5).
//
// The wavefront is an exact Dijkstra run as a circular bucket queue of width res (the
// smallest edge cost): no cell of a bucket can improve another of the same bucket, so each
// bucket is final when reached. Buckets are intrusive doubly-linked lists threaded through
// the preallocated cell array, so compute() does not allocate.
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/grid.hpp"
#include "carenav/estimation/local_costmap.hpp"
#include "carenav/planning/cost_grid.hpp"
#include "carenav/planning/navigation_function_config.hpp"

namespace carenav::planning {

class NavigationFunction {
 public:
  /// Validates map and config (ConfigError), builds the static distance field and
  /// preallocates every buffer for the map size. Not real-time safe.
  NavigationFunction(const OccupancyGrid& static_map, const NavigationFunctionConfig& cfg);

  /// Wavefront from the goal. Returns false (and leaves every value +inf) if the goal is
  /// outside the map or in a non-traversable cell. Real-time safe (no allocation), time
  /// bounded by the map size: about 35 ms for a 1000 × 1000 map on the 2 GHz development machine (bench_planning).
  bool compute(const Eigen::Vector2d& goal_map);
  /// As compute(), with the cells of `overlay` whose cost is kCostInscribed or kCostLethal
  /// also blocked (replanning around what the local costmap sees). kCostUnknown cells are
  /// not blocked: unobserved parts of the local window are the static map's business.
  /// Real-time safe, bounded as compute().
  bool compute(const Eigen::Vector2d& goal_map, const estimation::LocalCostmap& overlay);

  /// True if a cell the last compute's overlay blocked lies inside `now`'s window and
  /// does not block there any more (part of what the overlay saw has cleared). False
  /// after a compute without overlay. One lookup per NF cell of the window, stopping
  /// at the first. Real-time safe.
  bool overlay_stale(const estimation::LocalCostmap& now) const;
  /// NF value of a cell (m, with clearance cost); +inf if unreachable or outside. Real-time safe.
  double value(int cx, int cy) const {
    if (!grid_.geometry().contains(cx, cy)) return kInf;
    return val(grid_.index(cx, cy));
  }
  /// Bilinear interpolation of the four surrounding cell-centre values; where some are
  /// +inf the finite ones are used with their renormalised weights; +inf if none has
  /// weight. Real-time safe.
  double value_at(const Eigen::Vector2d& p_map) const;
  /// Steepest descent from start_map to the goal over 8-neighbours (no corner cutting),
  /// written to `out`: out[0] = start_map, then cell centres, the last point = the goal.
  /// If the start cell is unreachable (e.g. inside the inflation band) the nearest
  /// reachable cell within robot_radius + 2 cells is entered first. Returns the number of
  /// points, 0 if unreachable; a path longer than out.size() is truncated (its last point is
  /// then not the goal). Real-time safe.
  std::size_t extract_path(const Eigen::Vector2d& start_map, std::span<Eigen::Vector2d> out) const;
  /// Distance (m) from p's cell centre to the nearest blocked cell of the static map
  /// (nearest-cell lookup of an exact EDT); 0 outside the map unless unknown_is_free.
  /// Real-time safe.
  double static_distance(const Eigen::Vector2d& p_map) const { return grid_.static_distance(p_map); }
  const GridGeometry& geometry() const { return grid_.geometry(); }

  // --- additions beyond the agreed interface ---
  bool has_goal() const { return has_goal_; }
  const Eigen::Vector2d& goal() const { return goal_; }
  /// Statically traversable (free and farther than robot_radius from any blocked cell).
  bool traversable(int cx, int cy) const {
    return grid_.geometry().contains(cx, cy) && grid_.traversable(grid_.index(cx, cy));
  }
  const CostGrid& grid() const { return grid_; }
  const NavigationFunctionConfig& config() const { return grid_.config(); }
  /// Cells reached by the last compute() and cells the last overlay blocked.
  std::size_t reached_cells() const { return reached_cells_; }
  std::size_t overlay_cells() const { return overlay_cells_; }

  static constexpr double kInf = std::numeric_limits<double>::infinity();

 private:
  /// Everything the wavefront touches per cell in one place (one cache line per visit):
  /// the value, the clearance multiplier, the bucket links and the flags.
  struct Cell {
    double value;
    float mult;
    std::int32_t next;
    std::int32_t prev;
    std::uint8_t flags;  // kTraversable | kOverlay | kOpen | kClosed
  };

  bool run(const Eigen::Vector2d& goal_map);
  void mark_overlay(const estimation::LocalCostmap& overlay);
  void clear_overlay();  // every overlay mark of the last compute
  void link(std::int32_t n, std::int32_t bucket_sentinel);
  void unlink(std::int32_t n);
  double val(std::int32_t i) const { return cells_[static_cast<std::size_t>(i)].value; }

  CostGrid grid_;
  std::vector<Cell> cells_;  // padded cells, then one sentinel per bucket
  std::int32_t buckets_ = 0;
  std::int32_t escape_cells_ = 0;
  Eigen::Vector2d goal_ = Eigen::Vector2d::Zero();
  bool has_goal_ = false;
  std::size_t reached_cells_ = 0;
  std::size_t overlay_cells_ = 0;
};

}  // namespace carenav::planning
