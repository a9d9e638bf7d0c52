#include "carenav/planning/navigation_function.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace carenav::planning {
namespace {

constexpr std::uint8_t kTraversable = 1;  // statically (CostGrid)
constexpr std::uint8_t kOverlay = 2;      // blocked by the overlay of this compute
constexpr std::uint8_t kOpen = 4;
constexpr std::uint8_t kClosed = 8;
constexpr std::uint8_t kStatic = kTraversable | kOverlay;  // what survives between computes

bool overlay_blocks(std::uint8_t cost) {
  return cost == estimation::kCostInscribed || cost == estimation::kCostLethal;
}

}  // namespace

NavigationFunction::NavigationFunction(const OccupancyGrid& static_map, const NavigationFunctionConfig& cfg)
    : grid_(static_map, cfg) {
  const std::size_t n = grid_.padded_size();
  // Bucket count: a relaxed cell lands at most ceil(max_edge / min_edge) + 1 buckets
  // ahead of the one being expanded; one more guards against rounding.
  // Rounded up to a power of two so that the bucket of a value is a mask, not a division.
  const auto needed = static_cast<std::int32_t>(std::ceil(grid_.max_edge_cost() / grid_.min_edge_cost())) + 3;
  buckets_ = 1;
  while (buckets_ < needed) buckets_ *= 2;
  cells_.assign(n + static_cast<std::size_t>(buckets_), Cell{kInf, 1.0f, 0, 0, 0});
  for (std::size_t i = 0; i < n; ++i) {
    const auto pi = static_cast<std::int32_t>(i);
    cells_[i].mult = grid_.multiplier(pi);
    cells_[i].flags = grid_.traversable(pi) ? kTraversable : 0;
  }
  escape_cells_ = static_cast<std::int32_t>(std::ceil(cfg.robot_radius / grid_.geometry().resolution)) + 2;
}

void NavigationFunction::link(std::int32_t n, std::int32_t s) {
  Cell& cn = cells_[static_cast<std::size_t>(n)];
  Cell& cs = cells_[static_cast<std::size_t>(s)];
  const std::int32_t first = cs.next;
  cn.next = first;
  cn.prev = s;
  cells_[static_cast<std::size_t>(first)].prev = n;
  cs.next = n;
}

void NavigationFunction::unlink(std::int32_t n) {
  const Cell& cn = cells_[static_cast<std::size_t>(n)];
  cells_[static_cast<std::size_t>(cn.prev)].next = cn.next;
  cells_[static_cast<std::size_t>(cn.next)].prev = cn.prev;
}

bool NavigationFunction::compute(const Eigen::Vector2d& goal_map) {
  clear_overlay();
  return run(goal_map);
}

bool NavigationFunction::compute(const Eigen::Vector2d& goal_map, const estimation::LocalCostmap& overlay) {
  // The marks stay until the next compute: overlay_stale() reads them.
  clear_overlay();
  mark_overlay(overlay);
  return run(goal_map);
}

void NavigationFunction::clear_overlay() {
  if (overlay_cells_ == 0) return;
  for (Cell& c : cells_) c.flags = static_cast<std::uint8_t>(c.flags & ~kOverlay);
  overlay_cells_ = 0;
}

void NavigationFunction::mark_overlay(const estimation::LocalCostmap& overlay) {
  const GridGeometry& og = overlay.geometry;
  const GridGeometry& g = grid_.geometry();
  overlay_cells_ = 0;
  if (og.width <= 0 || og.height <= 0 || overlay.cost.size() != og.size() || !(og.resolution > 0.0)) return;
  const double inv = 1.0 / g.resolution;
  const double shrink = 1e-6 * og.resolution;  // a cell touching an NF cell edge does not cover it
  for (int oy = 0; oy < og.height; ++oy) {
    for (int ox = 0; ox < og.width; ++ox) {
      if (!overlay_blocks(overlay.cost[og.index(ox, oy)])) continue;
      // NF cells covered by this overlay cell's square (any resolution ratio).
      const double x0 = og.origin_x + ox * og.resolution + shrink, x1 = x0 + og.resolution - 2.0 * shrink;
      const double y0 = og.origin_y + oy * og.resolution + shrink, y1 = y0 + og.resolution - 2.0 * shrink;
      const int cx0 = std::max(0, static_cast<int>(std::floor((x0 - g.origin_x) * inv)));
      const int cx1 = std::min(g.width - 1, static_cast<int>(std::floor((x1 - g.origin_x) * inv)));
      const int cy0 = std::max(0, static_cast<int>(std::floor((y0 - g.origin_y) * inv)));
      const int cy1 = std::min(g.height - 1, static_cast<int>(std::floor((y1 - g.origin_y) * inv)));
      for (int cy = cy0; cy <= cy1; ++cy) {
        for (int cx = cx0; cx <= cx1; ++cx) {
          auto& s = cells_[static_cast<std::size_t>(grid_.index(cx, cy))].flags;
          if (!(s & kOverlay)) ++overlay_cells_;
          s = static_cast<std::uint8_t>(s | kOverlay);
        }
      }
    }
  }
}

bool NavigationFunction::overlay_stale(const estimation::LocalCostmap& now) const {
  const GridGeometry& og = now.geometry;
  const GridGeometry& g = grid_.geometry();
  if (overlay_cells_ == 0) return false;
  if (og.width <= 0 || og.height <= 0 || now.cost.size() != og.size() || !(og.resolution > 0.0)) return false;
  // The NF cells inside the window; each overlay mark is looked up at its centre.
  const double inv = 1.0 / g.resolution, oinv = 1.0 / og.resolution;
  const int cx0 = std::max(0, static_cast<int>(std::floor((og.origin_x - g.origin_x) * inv)));
  const int cy0 = std::max(0, static_cast<int>(std::floor((og.origin_y - g.origin_y) * inv)));
  const int cx1 = std::min(g.width - 1, static_cast<int>(std::floor((og.origin_x + og.size_x() - g.origin_x) * inv)));
  const int cy1 = std::min(g.height - 1, static_cast<int>(std::floor((og.origin_y + og.size_y() - g.origin_y) * inv)));
  for (int cy = cy0; cy <= cy1; ++cy) {
    const int oy = static_cast<int>(std::floor((g.origin_y + (cy + 0.5) * g.resolution - og.origin_y) * oinv));
    if (oy < 0 || oy >= og.height) continue;
    for (int cx = cx0; cx <= cx1; ++cx) {
      if (!(cells_[static_cast<std::size_t>(grid_.index(cx, cy))].flags & kOverlay)) continue;
      const int ox = static_cast<int>(std::floor((g.origin_x + (cx + 0.5) * g.resolution - og.origin_x) * oinv));
      if (ox < 0 || ox >= og.width) continue;
      if (!overlay_blocks(now.cost[og.index(ox, oy)])) return true;
    }
  }
  return false;
}

bool NavigationFunction::run(const Eigen::Vector2d& goal_map) {
  const auto n = static_cast<std::int32_t>(grid_.padded_size());
  for (std::int32_t i = 0; i < n; ++i) {
    Cell& c = cells_[static_cast<std::size_t>(i)];
    c.value = kInf;
    c.flags = static_cast<std::uint8_t>(c.flags & kStatic);
  }
  has_goal_ = false;
  reached_cells_ = 0;
  goal_ = goal_map;

  const std::int32_t goal = grid_.index_at(goal_map);
  if (goal < 0 || (cells_[static_cast<std::size_t>(goal)].flags & kStatic) != kTraversable) return false;

  for (std::int32_t b = 0; b < buckets_; ++b) {
    Cell& s = cells_[static_cast<std::size_t>(n + b)];
    s.next = s.prev = n + b;
  }
  std::array<std::int32_t, 8> offset{};
  std::array<double, 8> half_length{};
  const auto& nbr = grid_.neighbours();
  for (std::size_t j = 0; j < 8; ++j) {
    offset[j] = nbr[j].offset;
    half_length[j] = nbr[j].half_length;
  }
  const double inv_delta = 1.0 / grid_.min_edge_cost();
  const std::int64_t mask = buckets_ - 1;
  Cell* const cells = cells_.data();

  cells[goal].value = 0.0;
  cells[goal].flags = static_cast<std::uint8_t>(cells[goal].flags | kOpen);
  link(goal, n);
  std::int64_t open = 1;

  for (std::int64_t k = 0; open > 0; ++k) {
    const std::int32_t s = n + static_cast<std::int32_t>(k & mask);
    while (cells[s].next != s) {
      const std::int32_t x = cells[s].next;
      unlink(x);
      Cell& cx = cells[x];
      cx.flags = static_cast<std::uint8_t>((cx.flags & kStatic) | kClosed);
      --open;
      ++reached_cells_;
      const double gx = cx.value;
      const double mx = static_cast<double>(cx.mult);
      // A neighbour is usable if statically traversable, not overlaid and not closed.
      bool straight_ok[4];
      for (std::size_t j = 0; j < 8; ++j) {
        const std::int32_t y = x + offset[j];
        Cell& cy = cells[y];
        const bool passable = (cy.flags & kStatic) == kTraversable;
        if (j < 4) {
          straight_ok[j] = passable;
          if (!passable) continue;
        } else if (!passable || !straight_ok[nbr[j].corner_a] || !straight_ok[nbr[j].corner_b]) {
          continue;  // no corner cutting
        }
        if (cy.flags & kClosed) continue;
        const double gy = gx + half_length[j] * (mx + static_cast<double>(cy.mult));
        if (!(gy < cy.value)) continue;
        if (cy.flags & kOpen) {
          unlink(y);
        } else {
          cy.flags = static_cast<std::uint8_t>(cy.flags | kOpen);
          ++open;
        }
        cy.value = gy;
        auto bucket = static_cast<std::int64_t>(gy * inv_delta);
        if (bucket <= k) bucket = k + 1;  // rounding can never put a cell into the bucket being expanded
        link(y, n + static_cast<std::int32_t>(bucket & mask));
      }
    }
  }
  has_goal_ = true;
  return true;
}

double NavigationFunction::value_at(const Eigen::Vector2d& p_map) const {
  const GridGeometry& g = grid_.geometry();
  const double inv = 1.0 / g.resolution;
  const double u = (p_map.x() - g.origin_x) * inv - 0.5;
  const double v = (p_map.y() - g.origin_y) * inv - 0.5;
  // The padding ring holds +inf, so cells -1 and width/height can be read safely.
  if (!(u >= -1.0 && v >= -1.0 && u < static_cast<double>(g.width) && v < static_cast<double>(g.height))) return kInf;
  const int i0 = static_cast<int>(std::floor(u)), j0 = static_cast<int>(std::floor(v));
  const double fx = u - i0, fy = v - j0;
  const std::int32_t base = grid_.index(i0, j0);
  const std::int32_t pw = grid_.padded_width();
  const double v00 = val(base), v10 = val(base + 1), v01 = val(base + pw), v11 = val(base + pw + 1);
  const double w00 = (1.0 - fx) * (1.0 - fy), w10 = fx * (1.0 - fy), w01 = (1.0 - fx) * fy, w11 = fx * fy;
  if (std::isfinite(v00) && std::isfinite(v10) && std::isfinite(v01) && std::isfinite(v11)) {
    return w00 * v00 + w10 * v10 + w01 * v01 + w11 * v11;
  }
  double num = 0.0, den = 0.0;
  if (std::isfinite(v00)) { num += w00 * v00; den += w00; }
  if (std::isfinite(v10)) { num += w10 * v10; den += w10; }
  if (std::isfinite(v01)) { num += w01 * v01; den += w01; }
  if (std::isfinite(v11)) { num += w11 * v11; den += w11; }
  return den > 0.0 ? num / den : kInf;
}

std::size_t NavigationFunction::extract_path(const Eigen::Vector2d& start_map, std::span<Eigen::Vector2d> out) const {
  if (!has_goal_ || out.empty()) return 0;
  std::int32_t cur = grid_.index_at(start_map);
  if (cur < 0) return 0;
  std::size_t count = 0;
  out[count++] = start_map;
  const auto emit = [&](std::int32_t i) {
    out[count++] = val(i) == 0.0 ? goal_ : grid_.centre_of(i);
  };

  if (!std::isfinite(val(cur))) {
    // Start outside the reachable set (inflation band, or an overlay cell): enter the
    // nearest reachable cell nearby, lower value first on ties.
    const Eigen::Vector2i c0 = grid_.cell_of(cur);
    const GridGeometry& g = grid_.geometry();
    std::int32_t best = -1;
    int best_d2 = 0;
    for (int dy = -escape_cells_; dy <= escape_cells_; ++dy) {
      for (int dx = -escape_cells_; dx <= escape_cells_; ++dx) {
        const int cx = c0.x() + dx, cy = c0.y() + dy;
        if (!g.contains(cx, cy)) continue;
        const std::int32_t i = grid_.index(cx, cy);
        if (!std::isfinite(val(i))) continue;
        const int d2 = dx * dx + dy * dy;
        if (best < 0 || d2 < best_d2 || (d2 == best_d2 && val(i) < val(best))) {
          best = i;
          best_d2 = d2;
        }
      }
    }
    if (best < 0) return 0;
    cur = best;
    if (count == out.size()) return count;
    emit(cur);
  } else if (val(cur) == 0.0) {
    if (count < out.size()) out[count++] = goal_;
    return count;
  }

  const auto& nbr = grid_.neighbours();
  while (val(cur) > 0.0) {
    double best_v = val(cur);
    std::int32_t best = -1;
    bool straight_ok[4];
    for (int j = 0; j < 8; ++j) {
      const CostGrid::Neighbour& nb = nbr[static_cast<std::size_t>(j)];
      const std::int32_t y = cur + nb.offset;
      const double vy = val(y);
      if (j < 4) {
        straight_ok[j] = std::isfinite(vy);
      } else if (!straight_ok[nb.corner_a] || !straight_ok[nb.corner_b]) {
        continue;  // no corner cutting: finite values are exactly the reachable traversable cells
      }
      if (vy < best_v) {
        best_v = vy;
        best = y;
      }
    }
    if (best < 0) break;  // local minimum: impossible with an exact wavefront, kept as a guard
    cur = best;
    if (count == out.size()) return count;
    emit(cur);
  }
  return count;
}

}  // namespace carenav::planning
