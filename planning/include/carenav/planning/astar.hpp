#pragma once
// A* (thesis Algorithm 1) on the navigation function's grid: same traversability, same
// symmetric edge costs, octile heuristic (admissible: every clearance multiplier is ≥ 1),
// so with heuristic_weight = 1 its cost equals the NF value at the start. A point-to-point
// alternative to the wavefront. Binary heap with position index over preallocated arrays;
// epoch stamps avoid clearing them between plans.
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/validation.hpp"
#include "carenav/planning/navigation_function.hpp"

namespace carenav::planning {

struct AStarConfig {
  double heuristic_weight = 1.0;  ///< 1 = optimal; w > 1 = weighted A*, faster, cost ≤ w × optimal

  void validate(Validator& v) const;
};

class AStar {
 public:
  /// Uses nf's static grid (not its goal or any overlay); nf must outlive this object.
  /// Preallocates O(map) state. Not real-time safe.
  AStar(const NavigationFunction& nf, const AStarConfig& cfg = {});

  /// Plans start → goal and writes start_map, the cell centres between, goal_map into `out`
  /// (truncated to out.size(), first points kept). Returns the number of points, 0 if either
  /// end is not traversable or no path exists. Real-time safe (no allocation), bounded by
  /// the map size.
  std::size_t plan(const Eigen::Vector2d& start_map, const Eigen::Vector2d& goal_map, std::span<Eigen::Vector2d> out);

  /// Cost (m) of the last plan from the start cell centre to the goal cell centre, +inf if none.
  double last_cost() const { return last_cost_; }
  /// Cells expanded by the last plan.
  std::size_t last_expanded() const { return last_expanded_; }

 private:
  bool less(std::int32_t a, std::int32_t b) const;
  void heap_push(std::int32_t i);
  std::int32_t heap_pop();
  void sift_up(std::size_t pos);
  void sift_down(std::size_t pos);
  double heuristic(std::int32_t i) const;

  const CostGrid& grid_;
  AStarConfig cfg_;
  std::vector<double> g_;
  std::vector<double> f_;
  std::vector<std::int32_t> parent_;
  std::vector<std::uint32_t> seen_;    // == epoch_: g_/parent_ valid
  std::vector<std::uint32_t> closed_;  // == epoch_: expanded
  std::vector<std::int32_t> heap_;
  std::vector<std::int32_t> heap_pos_;
  std::size_t heap_size_ = 0;
  std::uint32_t epoch_ = 0;
  std::int32_t goal_ = -1;
  Eigen::Vector2i goal_cell_ = Eigen::Vector2i::Zero();
  double last_cost_ = std::numeric_limits<double>::infinity();
  std::size_t last_expanded_ = 0;
};

}  // namespace carenav::planning
