#include "carenav/hal/sim/grid_raycaster.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace carenav::hal::sim {
namespace {

constexpr int kCap = 255;
constexpr std::uint16_t kFar = std::numeric_limits<std::uint16_t>::max();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Minimum over windows [lo, hi] of a line whose ends never move backwards
/// (monotone deque): O(line length) for all queries of the line.
class WindowMin {
 public:
  void reset(const std::vector<std::uint16_t>& a) {
    a_ = a.data();
    queue_.resize(a.size());
    head_ = tail_ = next_ = 0;
  }
  /// lo and hi must not decrease from one call to the next; lo <= hi.
  std::uint16_t query(std::size_t lo, std::size_t hi) {
    for (; next_ <= hi; ++next_) {
      while (tail_ > head_ && a_[queue_[tail_ - 1]] >= a_[next_]) --tail_;
      queue_[tail_++] = next_;
    }
    while (queue_[head_] < lo) ++head_;
    return a_[queue_[head_]];
  }

 private:
  const std::uint16_t* a_ = nullptr;
  std::vector<std::size_t> queue_;
  std::size_t head_ = 0, tail_ = 0, next_ = 0;
};

/// floor() for the small values here (> −2^20) without a libm call.
inline int fast_floor(double v) { return static_cast<int>(v + 1048576.0) - 1048576; }

/// Marching state of one ray, in cells.
struct Ray {
  double dx = 0.0, dy = 0.0, inv_x = 0.0, inv_y = 0.0;
  double t_boundary = 0.0, t_exit = 0.0;  ///< entry distance of the current cell; end of the ray
  int cx = 0, cy = 0;                     ///< current cell
  int ax = 1, ay = 1;                     ///< 1 when moving toward +x (+y), else 0
  std::size_t beam = 0;
};

/// Direction part of the set-up, with the reciprocals given.
[[gnu::always_inline]] inline void set_direction(Ray& r, double dx, double dy, double inv_x, double inv_y) {
  r.dx = dx;
  r.dy = dy;
  r.inv_x = inv_x;
  r.inv_y = inv_y;
  r.ax = dx >= 0.0 ? 1 : 0;
  r.ay = dy >= 0.0 ? 1 : 0;
}

[[gnu::always_inline]] inline double reciprocal(double d) { return d != 0.0 ? 1.0 / d : kInf; }

[[gnu::always_inline]] inline void set_direction(Ray& r, double dx, double dy) {
  set_direction(r, dx, dy, reciprocal(dx), reciprocal(dy));
}

/// Sets up `r` from an origin (ox, oy) (cells) outside the grid along (dx, dy) up
/// to `limit` cells: clips to the grid box; false when the ray misses it.
bool init_ray_outside(Ray& r, double ox, double oy, double dx, double dy, double limit, int w, int h) {
  set_direction(r, dx, dy);
  double t_enter = 0.0, t_exit = limit;
  auto slab = [&](double o, double inv, double extent) {
    if (std::isinf(inv)) return o >= 0.0 && o <= extent;
    double t0 = -o * inv, t1 = (extent - o) * inv;
    if (t0 > t1) std::swap(t0, t1);
    t_enter = std::max(t_enter, t0);
    t_exit = std::min(t_exit, t1);
    return true;
  };
  if (!slab(ox, r.inv_x, w) || !slab(oy, r.inv_y, h) || !(t_enter < t_exit)) return false;
  r.t_exit = t_exit;
  r.t_boundary = t_enter;
  const double t0 = t_enter + 1e-9;  // just past the grid's boundary
  r.cx = std::clamp(fast_floor(ox + t0 * dx), 0, w - 1);
  r.cy = std::clamp(fast_floor(oy + t0 * dy), 0, h - 1);
  return true;
}

bool inside_grid(double ox, double oy, int w, int h) { return ox >= 0.0 && oy >= 0.0 && ox < w && oy < h; }

enum class StepResult { Continue, Hit, Miss };

/// One jump. On Hit, r.t_boundary is the entry distance (cells) of the occupied
/// cell. Faces need no clamping: k and the runs never reach past the grid edges,
/// so a ray that leaves the grid steps onto a cell outside it and misses.
[[gnu::always_inline]] inline StepResult step(Ray& r, const GridRaycaster::SkipCell* cells, double ox, double oy,
                                               int w, int h) {
  const GridRaycaster::SkipCell& c =
      cells[static_cast<std::size_t>(r.cy) * static_cast<std::size_t>(w) + static_cast<std::size_t>(r.cx)];
  const int k = c.k;
  if (k == 0) return StepResult::Hit;
  // Faces ahead of the ray: of the square (half size k − 1) and of the two elongated
  // boxes. Moving +: square face cell + k, far face cell + run + 1; moving −: cell − k + 1, cell − run.
  const int run_x = c.run[1 - r.ax], run_y = c.run[3 - r.ay];  // kRunXPlus/XMinus, kRunYPlus/YMinus
  const int fx_sq = r.ax ? r.cx + k : r.cx - k + 1, fy_sq = r.ay ? r.cy + k : r.cy - k + 1;
  const int fx_far = r.ax ? r.cx + run_x + 1 : r.cx - run_x, fy_far = r.ay ? r.cy + run_y + 1 : r.cy - run_y;
  const double tx_sq = (fx_sq - ox) * r.inv_x, ty_sq = (fy_sq - oy) * r.inv_y;
  const double tx_far = (fx_far - ox) * r.inv_x, ty_far = (fy_far - oy) * r.inv_y;
  // Leave by whichever box the ray stays in longer; note the face it crosses.
  const double t_xbox = std::min(tx_far, ty_sq), t_ybox = std::min(tx_sq, ty_far);
  const bool xbox = t_xbox >= t_ybox;
  const double tb = xbox ? t_xbox : t_ybox;
  if (tb >= r.t_exit) return StepResult::Miss;
  const bool cross_x = xbox ? tx_far <= ty_sq : tx_sq <= ty_far;
  const int fx = xbox ? fx_far : fx_sq, fy = xbox ? fy_sq : fy_far;
  // The crossed axis advances exactly (always by ≥ 1 cell); the other is read off the ray.
  r.cx = cross_x ? fx - 1 + r.ax : fast_floor(ox + tb * r.dx);
  r.cy = cross_x ? fast_floor(oy + tb * r.dy) : fy - 1 + r.ay;
  r.t_boundary = tb;
  if (static_cast<unsigned>(r.cx) >= static_cast<unsigned>(w) || static_cast<unsigned>(r.cy) >= static_cast<unsigned>(h)) {
    return StepResult::Miss;
  }
  return StepResult::Continue;
}

/// The rays of one cast_fan() call, handed out to lanes in order.
struct Fan {
  const double* dir_x;
  const double* dir_y;
  const double* inv_x;  ///< null: compute the reciprocals per ray
  const double* inv_y;
  const float* nearest;
  std::size_t n, next;
  double max_cells, inv_res, ox, oy;
  int w, h, cx0, cy0;
  bool inside;
};

/// Loads the next ray that reaches the grid into `r`; false when none is left.
[[gnu::always_inline]] inline bool next_ray(Fan& f, Ray& r) {
  while (f.next < f.n) {
    const std::size_t i = f.next++;
    if (!std::isfinite(f.dir_x[i]) || !std::isfinite(f.dir_y[i])) continue;
    const double limit = std::min(f.max_cells, static_cast<double>(f.nearest[i]) * f.inv_res);
    if (f.inside) {
      if (!(limit > 0.0)) continue;
      if (f.inv_x != nullptr) {
        set_direction(r, f.dir_x[i], f.dir_y[i], f.inv_x[i], f.inv_y[i]);
      } else {
        set_direction(r, f.dir_x[i], f.dir_y[i]);
      }
      r.t_exit = limit;
      r.t_boundary = 0.0;
      r.cx = f.cx0;
      r.cy = f.cy0;
    } else if (!init_ray_outside(r, f.ox, f.oy, f.dir_x[i], f.dir_y[i], limit, f.w, f.h)) {
      continue;
    }
    r.beam = i;
    return true;
  }
  return false;
}

}  // namespace

GridRaycaster::GridRaycaster(const OccupancyGrid& grid) : geometry_(grid.geometry) {
  const int w = geometry_.width, h = geometry_.height;
  const auto uw = static_cast<std::size_t>(w), uh = static_cast<std::size_t>(h);
  cells_.assign(geometry_.size(), SkipCell{});
  if (w <= 0 || h <= 0) return;
  auto occupied = [&](int x, int y) { return grid.cells[geometry_.index(x, y)] == kCellOccupied; };

  // Chebyshev distance: two-pass chamfer with unit weights on the 8-neighbourhood (exact).
  std::vector<std::uint16_t> k(geometry_.size(), kFar);
  for (std::size_t i = 0; i < k.size(); ++i) {
    if (grid.cells[i] == kCellOccupied) k[i] = 0;
  }
  auto relax = [&](std::uint16_t& c, int x, int y) {
    if (x < 0 || y < 0 || x >= w || y >= h) return;
    const std::uint16_t n = k[geometry_.index(x, y)];
    if (n != kFar && n + 1 < c) c = static_cast<std::uint16_t>(n + 1);
  };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::uint16_t& c = k[geometry_.index(x, y)];
      relax(c, x - 1, y);
      relax(c, x - 1, y - 1);
      relax(c, x, y - 1);
      relax(c, x + 1, y - 1);
    }
  }
  for (int y = h - 1; y >= 0; --y) {
    for (int x = w - 1; x >= 0; --x) {
      std::uint16_t& c = k[geometry_.index(x, y)];
      relax(c, x + 1, y);
      relax(c, x + 1, y + 1);
      relax(c, x, y + 1);
      relax(c, x - 1, y + 1);
    }
  }
  // Cap k so the square stays inside the grid (m = k − 1 ≤ distance to each edge):
  // step() then needs no clamping, and a ray leaving the grid steps onto an edge face.
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = geometry_.index(x, y);
      if (k[i] == 0) continue;
      const int edge = std::min({x, y, w - 1 - x, h - 1 - y}) + 1;
      cells_[i].k = static_cast<std::uint8_t>(std::min({static_cast<int>(k[i]), kCap, edge}));
    }
  }

  // Free runs along rows and columns (cells, counting the cell itself, capped).
  auto capped = [](int run) { return static_cast<std::uint16_t>(std::min(run, kCap + 1)); };
  std::vector<std::uint16_t> run_right(geometry_.size()), run_left(geometry_.size());
  std::vector<std::uint16_t> run_up(geometry_.size()), run_down(geometry_.size());
  for (int y = 0; y < h; ++y) {
    int run = 0;
    for (int x = w - 1; x >= 0; --x) run_right[geometry_.index(x, y)] = capped(run = occupied(x, y) ? 0 : run + 1);
    run = 0;
    for (int x = 0; x < w; ++x) run_left[geometry_.index(x, y)] = capped(run = occupied(x, y) ? 0 : run + 1);
  }
  for (int x = 0; x < w; ++x) {
    int run = 0;
    for (int y = h - 1; y >= 0; --y) run_up[geometry_.index(x, y)] = capped(run = occupied(x, y) ? 0 : run + 1);
    run = 0;
    for (int y = 0; y < h; ++y) run_down[geometry_.index(x, y)] = capped(run = occupied(x, y) ? 0 : run + 1);
  }

  // xp(x, y) = min over the band rows y−m..y+m of run_right(x+1, ·); likewise the
  // others. k (hence m) is 1-Lipschitz, so along a line both band ends only move
  // forward and a sliding-window minimum answers every query in O(1) amortised.
  WindowMin rmq;
  std::vector<std::uint16_t> line;
  auto band = [](int centre, int m, int size, std::size_t& lo, std::size_t& hi) {
    lo = static_cast<std::size_t>(std::max(centre - m, 0));
    hi = static_cast<std::size_t>(std::min(centre + m, size - 1));
  };
  auto fill_columns = [&](const std::vector<std::uint16_t>& run, int dx, std::size_t field) {
    line.resize(uh);
    for (int x = 0; x < w; ++x) {
      const int src = x + dx;
      if (src < 0 || src >= w) continue;  // the box ends at the grid edge: run 0
      for (int y = 0; y < h; ++y) line[static_cast<std::size_t>(y)] = run[geometry_.index(src, y)];
      rmq.reset(line);
      for (int y = 0; y < h; ++y) {
        SkipCell& c = cells_[geometry_.index(x, y)];
        if (c.k == 0) continue;
        std::size_t lo = 0, hi = 0;
        band(y, c.k - 1, h, lo, hi);
        c.run[field] = static_cast<std::uint8_t>(std::min<int>(rmq.query(lo, hi), kCap));
      }
    }
  };
  auto fill_rows = [&](const std::vector<std::uint16_t>& run, int dy, std::size_t field) {
    line.resize(uw);
    for (int y = 0; y < h; ++y) {
      const int src = y + dy;
      if (src < 0 || src >= h) continue;
      for (int x = 0; x < w; ++x) line[static_cast<std::size_t>(x)] = run[geometry_.index(x, src)];
      rmq.reset(line);
      for (int x = 0; x < w; ++x) {
        SkipCell& c = cells_[geometry_.index(x, y)];
        if (c.k == 0) continue;
        std::size_t lo = 0, hi = 0;
        band(x, c.k - 1, w, lo, hi);
        c.run[field] = static_cast<std::uint8_t>(std::min<int>(rmq.query(lo, hi), kCap));
      }
    }
  };
  fill_columns(run_right, +1, kRunXPlus);
  fill_columns(run_left, -1, kRunXMinus);
  fill_rows(run_up, +1, kRunYPlus);
  fill_rows(run_down, -1, kRunYMinus);
}

double GridRaycaster::cast(const Eigen::Vector2d& origin_map, double dir_x, double dir_y, double max_range) const {
  const double res = geometry_.resolution;
  const int w = geometry_.width, h = geometry_.height;
  const double ox = (origin_map.x() - geometry_.origin_x) / res, oy = (origin_map.y() - geometry_.origin_y) / res;
  if (!std::isfinite(ox) || !std::isfinite(oy) || !std::isfinite(dir_x) || !std::isfinite(dir_y)) return kInf;
  Ray r;
  const bool inside = inside_grid(ox, oy, w, h);
  if (inside) {
    set_direction(r, dir_x, dir_y);
    r.t_exit = max_range / res;
    r.t_boundary = 0.0;
    r.cx = static_cast<int>(ox);
    r.cy = static_cast<int>(oy);
    if (!(r.t_exit > 0.0)) return kInf;
  } else if (!init_ray_outside(r, ox, oy, dir_x, dir_y, max_range / res, w, h)) {
    return kInf;
  }
  for (;;) {
    switch (step(r, cells_.data(), ox, oy, w, h)) {
      case StepResult::Continue:
        break;
      case StepResult::Hit:
        return r.t_boundary * res;
      case StepResult::Miss:
        return kInf;
    }
  }
}

void GridRaycaster::cast_fan(const Eigen::Vector2d& origin_map, const double* dir_x, const double* dir_y,
                             std::size_t n, double max_range, float* nearest) const {
  cast_fan(origin_map, dir_x, dir_y, nullptr, nullptr, n, max_range, nearest);
}

void GridRaycaster::cast_fan(const Eigen::Vector2d& origin_map, const double* dir_x, const double* dir_y,
                             const double* inv_x, const double* inv_y, std::size_t n, double max_range,
                             float* nearest) const {
  constexpr std::size_t kLanes = 4;
  const double res = geometry_.resolution;
  const int w = geometry_.width, h = geometry_.height;
  Fan f{dir_x, dir_y, inv_x, inv_y, nearest, n, 0, max_range / res, 1.0 / res,
        (origin_map.x() - geometry_.origin_x) / res, (origin_map.y() - geometry_.origin_y) / res,
        w, h, 0, 0, false};
  if (!std::isfinite(f.ox) || !std::isfinite(f.oy)) return;  // nothing sensible to cast
  f.inside = inside_grid(f.ox, f.oy, w, h);
  if (f.inside) {
    f.cx0 = static_cast<int>(f.ox);
    f.cy0 = static_cast<int>(f.oy);
  }
  const SkipCell* cells = cells_.data();
  const double ox = f.ox, oy = f.oy;

  std::array<Ray, kLanes> lanes{};
  std::size_t live = 0;
  while (live < kLanes && next_ray(f, lanes[live])) ++live;
  // Round-robin over the live lanes; a finished lane takes the next ray, or the
  // last live lane moves into its slot.
  while (live > 0) {
    for (std::size_t l = 0; l < live;) {
      Ray& r = lanes[l];
      const StepResult s = step(r, cells, ox, oy, w, h);
      if (s == StepResult::Continue) {
        ++l;
        continue;
      }
      if (s == StepResult::Hit) nearest[r.beam] = static_cast<float>(r.t_boundary * res);
      if (!next_ray(f, r)) {
        r = lanes[--live];
      } else {
        ++l;
      }
    }
  }
}

}  // namespace carenav::hal::sim
