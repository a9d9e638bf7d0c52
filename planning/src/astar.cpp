#include "carenav/planning/astar.hpp"

#include <algorithm>
#include <cmath>

namespace carenav::planning {

void AStarConfig::validate(Validator& v) const {
  v.check(std::isfinite(heuristic_weight) && heuristic_weight >= 1.0, "heuristic_weight", heuristic_weight,
          "must be finite and >= 1");
}

AStar::AStar(const NavigationFunction& nf, const AStarConfig& cfg) : grid_(nf.grid()), cfg_(cfg) {
  Validator v("astar");
  cfg.validate(v);
  throw_if_invalid(v, "AStarConfig");
  const std::size_t n = grid_.padded_size();
  g_.assign(n, 0.0);
  f_.assign(n, 0.0);
  parent_.assign(n, -1);
  seen_.assign(n, 0);
  closed_.assign(n, 0);
  heap_.assign(n, 0);
  heap_pos_.assign(n, 0);
}

double AStar::heuristic(std::int32_t i) const {
  const Eigen::Vector2i c = grid_.cell_of(i);
  return cfg_.heuristic_weight * grid_.octile(c.x() - goal_cell_.x(), c.y() - goal_cell_.y());
}

bool AStar::less(std::int32_t a, std::int32_t b) const {
  const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
  if (f_[ua] != f_[ub]) return f_[ua] < f_[ub];
  if (g_[ua] != g_[ub]) return g_[ua] > g_[ub];  // deeper first: fewer expansions on ties
  return a < b;                                  // total order → deterministic
}

void AStar::sift_up(std::size_t pos) {
  const std::int32_t item = heap_[pos];
  while (pos > 0) {
    const std::size_t parent = (pos - 1) / 2;
    if (!less(item, heap_[parent])) break;
    heap_[pos] = heap_[parent];
    heap_pos_[static_cast<std::size_t>(heap_[pos])] = static_cast<std::int32_t>(pos);
    pos = parent;
  }
  heap_[pos] = item;
  heap_pos_[static_cast<std::size_t>(item)] = static_cast<std::int32_t>(pos);
}

void AStar::sift_down(std::size_t pos) {
  const std::int32_t item = heap_[pos];
  for (;;) {
    std::size_t child = 2 * pos + 1;
    if (child >= heap_size_) break;
    if (child + 1 < heap_size_ && less(heap_[child + 1], heap_[child])) ++child;
    if (!less(heap_[child], item)) break;
    heap_[pos] = heap_[child];
    heap_pos_[static_cast<std::size_t>(heap_[pos])] = static_cast<std::int32_t>(pos);
    pos = child;
  }
  heap_[pos] = item;
  heap_pos_[static_cast<std::size_t>(item)] = static_cast<std::int32_t>(pos);
}

void AStar::heap_push(std::int32_t i) {
  heap_[heap_size_] = i;
  sift_up(heap_size_++);
}

std::int32_t AStar::heap_pop() {
  const std::int32_t top = heap_[0];
  heap_pos_[static_cast<std::size_t>(top)] = -1;
  if (--heap_size_ > 0) {
    heap_[0] = heap_[heap_size_];
    sift_down(0);
  }
  return top;
}

std::size_t AStar::plan(const Eigen::Vector2d& start_map, const Eigen::Vector2d& goal_map,
                        std::span<Eigen::Vector2d> out) {
  last_cost_ = std::numeric_limits<double>::infinity();
  last_expanded_ = 0;
  const std::int32_t start = grid_.index_at(start_map);
  goal_ = grid_.index_at(goal_map);
  if (out.empty() || start < 0 || goal_ < 0 || !grid_.traversable(start) || !grid_.traversable(goal_)) return 0;
  goal_cell_ = grid_.cell_of(goal_);

  if (++epoch_ == 0) {  // wrapped after 2^32 plans: clear the stamps once
    std::fill(seen_.begin(), seen_.end(), 0u);
    std::fill(closed_.begin(), closed_.end(), 0u);
    epoch_ = 1;
  }
  heap_size_ = 0;
  const auto us = static_cast<std::size_t>(start);
  g_[us] = 0.0;
  f_[us] = heuristic(start);
  parent_[us] = -1;
  seen_[us] = epoch_;
  heap_push(start);

  const auto& nbr = grid_.neighbours();
  bool found = false;
  while (heap_size_ > 0) {
    const std::int32_t x = heap_pop();
    const auto ux = static_cast<std::size_t>(x);
    closed_[ux] = epoch_;
    ++last_expanded_;
    if (x == goal_) {
      found = true;
      break;
    }
    const double gx = g_[ux];
    const double mx = static_cast<double>(grid_.multiplier(x));
    bool straight_ok[4];
    for (int j = 0; j < 8; ++j) {
      const CostGrid::Neighbour& nb = nbr[static_cast<std::size_t>(j)];
      const std::int32_t y = x + nb.offset;
      if (j < 4) {
        straight_ok[j] = grid_.traversable(y);
        if (!straight_ok[j]) continue;
      } else if (!straight_ok[nb.corner_a] || !straight_ok[nb.corner_b] || !grid_.traversable(y)) {
        continue;
      }
      const auto uy = static_cast<std::size_t>(y);
      if (closed_[uy] == epoch_) continue;
      const double gy = gx + nb.half_length * (mx + static_cast<double>(grid_.multiplier(y)));
      if (seen_[uy] == epoch_ && !(gy < g_[uy])) continue;
      const bool in_heap = seen_[uy] == epoch_;
      seen_[uy] = epoch_;
      g_[uy] = gy;
      f_[uy] = gy + heuristic(y);
      parent_[uy] = x;
      if (in_heap) {
        sift_up(static_cast<std::size_t>(heap_pos_[uy]));
      } else {
        heap_push(y);
      }
    }
  }
  if (!found) return 0;
  last_cost_ = g_[static_cast<std::size_t>(goal_)];

  // Chain length (cells), then fill start → goal, keeping the first out.size() points.
  std::size_t cells = 0;
  for (std::int32_t i = goal_; i >= 0; i = parent_[static_cast<std::size_t>(i)]) ++cells;
  // Points: start_map, the centres of the cells after the start cell, goal_map in place
  // of the goal cell's centre.
  if (cells == 1) {
    out[0] = start_map;
    if (out.size() > 1) out[1] = goal_map;
    return std::min<std::size_t>(2, out.size());
  }
  std::size_t k = cells - 1;
  for (std::int32_t i = goal_; k > 0; i = parent_[static_cast<std::size_t>(i)], --k) {
    if (k < out.size()) out[k] = (k == cells - 1) ? goal_map : grid_.centre_of(i);
  }
  out[0] = start_map;
  return std::min(cells, out.size());
}

}  // namespace carenav::planning
