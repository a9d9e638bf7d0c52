#pragma once
// Goal handling, path extraction and local goal selection (DESIGN §4.1, thesis 3.5.1),
// with replanning around what the local costmap sees when it blocks the path for a while.
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/pose.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/estimation/local_costmap.hpp"
#include "carenav/planning/navigation_function.hpp"

namespace carenav::planning {

struct GlobalPlannerConfig {
  NavigationFunctionConfig nf;
  double lookahead = 1.5;            ///< m along the path from the robot; the local goal stays inside the local window
  int blocked_cycles_to_replan = 5;  ///< consecutive blocked cycles before replanning with the costmap overlay
  double blocked_check_distance = 3.0;  ///< m along the path from the robot that is checked for blockage
  int max_path_points = 20000;       ///< capacity of the path buffer (points ≈ cells)
  /// Cycles an overlay NF is kept before it is checked against the current costmap
  /// (0: never); recomputed only if part of what it blocked has cleared. What blocked
  /// the path is often a person, gone a second later; a kept overlay would fence off
  /// the place where they stood for good.
  int overlay_refresh_cycles = 10;

  void validate(Validator& v) const;
};

class GlobalPlanner {
 public:
  /// Builds the navigation function (ConfigError on a bad map or config). Not real-time safe.
  GlobalPlanner(const OccupancyGrid& static_map, const GlobalPlannerConfig& cfg);

  /// Computes the NF for the goal on the static map; false if the goal cell is outside the
  /// map or not traversable (the previous goal is then dropped). No allocation; time bounded
  /// by the map size (a full wavefront: ~35 ms for 1000 × 1000 cells, ~6 ms for 800 × 400): call it when a goal
  /// arrives, not every cycle.
  bool set_goal(const Eigen::Vector2d& goal_map);
  /// Drops the goal. Real-time safe.
  void clear_goal();

  struct Status {
    bool has_path = false;
    bool replanned = false;                 ///< this cycle recomputed the NF with the overlay
    bool refreshed = false;                 ///< this cycle recomputed a partly cleared overlay NF
    double distance_to_goal = NavigationFunction::kInf;  ///< m, NF value at the robot (with clearance cost)
    Eigen::Vector2d local_goal = Eigen::Vector2d::Zero();  ///< m, map frame
    std::size_t path_points = 0;
    // --- additions ---
    bool path_blocked = false;    ///< the path inside the local window crosses inscribed/lethal cells this cycle
    int blocked_cycles = 0;       ///< consecutive blocked cycles counted toward the next replan
  };

  /// Per planner cycle: extracts the path from the robot; if the path inside the local
  /// window (beyond robot_radius from the robot) crosses kCostInscribed/kCostLethal cells
  /// for blocked_cycles_to_replan consecutive cycles, recomputes the NF with the costmap
  /// overlay (if the overlay leaves the robot without a path, the static NF is restored and
  /// the count starts again, needing twice as many cycles each time, up to 16×, until the
  /// path is free again or a replan succeeds). An overlay NF is checked again every
  /// overlay_refresh_cycles: the static NF comes back if its path is no longer blocked,
  /// otherwise the overlay is recomputed from the current costmap (both only once part of
  /// what the overlay blocked is seen free). Returns the local goal: the path point `lookahead` metres
  /// along the path, or the last point before the path first leaves the local window.
  /// Real-time safe (no allocation); the replan is a bounded wavefront.
  Status update(const Pose2& X_map_base, const estimation::LocalCostmap& costmap);

  std::span<const Eigen::Vector2d> path() const { return {path_.data(), path_len_}; }
  const NavigationFunction& nf() const { return nf_; }
  std::uint64_t replans() const { return replans_; }

  // --- additions ---
  bool has_goal() const { return has_goal_; }
  const Eigen::Vector2d& goal() const { return goal_; }
  /// Overlay replans that left the robot without a path (static NF restored).
  std::uint64_t failed_replans() const { return failed_replans_; }
  const GlobalPlannerConfig& config() const { return cfg_; }
  /// The NF includes a costmap overlay (a replan that succeeded and blocked something,
  /// not yet cleared).
  bool overlay_active() const { return nf_.overlay_cells() > 0; }
  /// Overlay checks (every overlay_refresh_cycles), the recomputes they led to (part of
  /// the overlay had cleared), and those that restored the static NF.
  std::uint64_t overlay_checks() const { return overlay_checks_; }
  std::uint64_t overlay_refreshes() const { return overlay_refreshes_; }
  std::uint64_t overlays_cleared() const { return overlays_cleared_; }
  /// Changes whenever the NF is recomputed (goal, replan, refresh): for loggers.
  std::uint64_t nf_version() const { return nf_version_; }

 private:
  bool path_blocked(const Eigen::Vector2d& p_robot, const estimation::LocalCostmap& costmap) const;
  Eigen::Vector2d select_local_goal(const estimation::LocalCostmap& costmap) const;
  std::size_t extract(const Eigen::Vector2d& p_robot);
  /// Recomputes the NF with the overlay; on failure restores the static NF. True if the overlay holds.
  bool replan_with(const Eigen::Vector2d& p_robot, const estimation::LocalCostmap& costmap);
  void refresh_overlay(const Eigen::Vector2d& p_robot, const estimation::LocalCostmap& costmap);

  GlobalPlannerConfig cfg_;
  NavigationFunction nf_;
  std::vector<Eigen::Vector2d> path_;
  std::size_t path_len_ = 0;
  Eigen::Vector2d goal_ = Eigen::Vector2d::Zero();
  bool has_goal_ = false;
  int blocked_cycles_ = 0;
  int replan_after_ = 1;  // blocked cycles needed for the next replan (backs off after failures)
  std::uint64_t replans_ = 0;
  std::uint64_t failed_replans_ = 0;
  int overlay_age_ = 0;  // cycles since the overlay was last computed
  std::uint64_t overlay_checks_ = 0;
  std::uint64_t overlay_refreshes_ = 0;
  std::uint64_t overlays_cleared_ = 0;
  std::uint64_t nf_version_ = 0;
};

}  // namespace carenav::planning
