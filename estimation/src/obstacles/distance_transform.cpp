#include "carenav/estimation/obstacles/distance_transform.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "grid_ops.hpp"

namespace carenav::estimation {

namespace {

// The vertical sweeps run along rows, 16 columns at a time with GCC/Clang vector
// extensions (SSE2 on x86-64, NEON on ARM): the compilers' -O2 cost model does not
// vectorise these loops by itself. The tail is scalar.
using u8x16 = std::uint8_t __attribute__((vector_size(16)));
constexpr std::size_t kLanes = sizeof(u8x16);

u8x16 load16(const std::uint8_t* p) {
  u8x16 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
void store16(std::uint8_t* p, u8x16 v) { std::memcpy(p, &v, sizeof v); }
template <class Mask>
u8x16 as_u8(Mask m) {
  return std::bit_cast<u8x16>(m);
}
u8x16 min16(u8x16 a, u8x16 b) { return a < b ? a : b; }  // pminub on SSE2

/// cur = cells == obstacle ? 0 : min(up + 1, g_far)
void sweep_down(const std::uint8_t* up, std::uint8_t* cur, const std::uint8_t* cells, std::size_t w,
                std::uint8_t obstacle, std::uint8_t g_far) {
  const u8x16 v_obstacle = u8x16{} + obstacle, v_far = u8x16{} + g_far, one = u8x16{} + 1;
  std::size_t x = 0;
  for (; x + kLanes <= w; x += kLanes) {
    const u8x16 next = min16(load16(up + x) + one, v_far);
    store16(cur + x, ~as_u8(load16(cells + x) == v_obstacle) & next);
  }
  for (; x < w; ++x) {
    const auto next = static_cast<std::uint8_t>(up[x] + 1);
    cur[x] = cells[x] == obstacle ? std::uint8_t{0} : std::min(next, g_far);
  }
}

/// cur = min(cur, down + 1)
void sweep_up(const std::uint8_t* down, std::uint8_t* cur, std::size_t w) {
  const u8x16 one = u8x16{} + 1;
  std::size_t x = 0;
  for (; x + kLanes <= w; x += kLanes) store16(cur + x, min16(load16(cur + x), load16(down + x) + one));
  for (; x < w; ++x) cur[x] = std::min(cur[x], static_cast<std::uint8_t>(down[x] + 1));
}

/// ⌊√v⌋ for 0 ≤ v < 2³¹.
int isqrt(int v) {
  int r = static_cast<int>(std::sqrt(static_cast<double>(v)));
  while (r * r > v) --r;
  while ((r + 1) * (r + 1) <= v) ++r;
  return r;
}

}  // namespace

DistanceTransform::DistanceTransform(int width, int height, int cap_cells)
    : width_(width), height_(height), cap_(cap_cells) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384 || cap_cells < 1 || cap_cells > 253) {
    throw std::invalid_argument("DistanceTransform: width " + std::to_string(width) + ", height " +
                                std::to_string(height) + ", cap " + std::to_string(cap_cells) +
                                " outside [1, 16384] × [1, 16384] × [1, 253]");
  }
  g_far_ = static_cast<std::uint8_t>(cap_ + 1);
  far_ = static_cast<std::uint16_t>(cap_ * cap_ + 1);
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  const auto h = static_cast<std::size_t>(height), w = static_cast<std::size_t>(width);
  g_.assign(n, g_far_);
  g_prev_.assign(n, g_far_);
  d2_.assign(n, far_);
  row_reset_.assign(h, 1);
  force_left_.assign(h, 0);
  force_right_.assign(h, width);
  dirty_.assign(h * kMaxSpans, Span{});
  dirty_count_.assign(h, 0);
  lost_.assign(h, 0);
  sites_.assign(w, 0);
  envelope_.assign(w, Envelope{});
  // Squares of one row for search_pass, padded on both sides with "no site" (g_far²)
  // far enough for k ≤ cap + 3 beyond 8 lanes; k² broadcast per k.
  squares_.assign(static_cast<std::size_t>(width_) + 2 * kPad, static_cast<std::int16_t>(g_far_ * g_far_));
  k2_.resize(static_cast<std::size_t>(kPad));
  for (int k = 0; k < kPad; ++k) {
    k2_[static_cast<std::size_t>(k)] = Lanes{} + static_cast<std::int16_t>(std::min(k * k, 32767));
  }
  tail_mask_.resize(8);
  for (int used = 0; used < 8; ++used) {  // lanes ≥ used become 0 (done at once), the others stay
    Lanes m{};
    for (int i = 0; i < 8; ++i) m[i] = i < used ? std::int16_t{32767} : std::int16_t{0};
    tail_mask_[static_cast<std::size_t>(used)] = m;
  }
  root_.assign(static_cast<std::size_t>(far_) + 1, 0);
  for (int d2 = 0; d2 < far_; ++d2) root_[static_cast<std::size_t>(d2)] = isqrt(d2);
  root_[far_] = cap_ + 1;  // beyond the cap
  reach_.assign(static_cast<std::size_t>(cap_) + 1, 0);
  for (int m = 0; m <= cap_; ++m) reach_[static_cast<std::size_t>(m)] = isqrt(far_ - m * m);
  inv_.assign(2 * w + 1, 0.0);
  for (std::size_t d = 1; d < inv_.size(); ++d) inv_[d] = 1.0 / static_cast<double>(d);
}

void DistanceTransform::invalidate() {
  std::fill(row_reset_.begin(), row_reset_.end(), std::uint8_t{1});
  std::fill(force_left_.begin(), force_left_.end(), 0);
  std::fill(force_right_.begin(), force_right_.end(), width_);
}

void DistanceTransform::shift(int dx, int dy) {
  if (dx == 0 && dy == 0) return;
  if (dx >= width_ || -dx >= width_ || dy >= height_ || -dy >= height_) {
    invalidate();
    return;
  }
  const auto w = static_cast<std::size_t>(width_);
  // Sites in the columns about to scroll out, per (old) row: their smallest g.
  if (dx != 0) {
    const int c0 = dx > 0 ? 0 : width_ + dx, c1 = dx > 0 ? dx : width_;
    for (int y = 0; y < height_; ++y) {
      const std::uint8_t* g = g_prev_.data() + static_cast<std::size_t>(y) * w;
      lost_[static_cast<std::size_t>(y)] = *std::min_element(g + c0, g + c1);
    }
    detail::shift_grid(lost_.data(), 1, height_, 0, dy, int{g_far_});
  }
  // Columns scrolled in hold no obstacle, so their g is far; rows scrolled in are
  // recomputed whole.
  detail::shift_grid(g_prev_.data(), width_, height_, dx, dy, g_far_);
  detail::shift_grid(d2_.data(), width_, height_, dx, dy, far_);
  detail::shift_grid(row_reset_.data(), 1, height_, 0, dy, std::uint8_t{1});
  detail::shift_grid(force_left_.data(), 1, height_, 0, dy, 0);
  detail::shift_grid(force_right_.data(), 1, height_, 0, dy, width_);
  if (dx == 0) return;
  for (int y = 0; y < height_; ++y) {
    const auto r = static_cast<std::size_t>(y);
    if (row_reset_[r]) continue;
    int& left = force_left_[r];
    int& right = force_right_[r];
    // Pending cells move with the grid; cells scrolled in join them at their edge.
    if (dx > 0) {
      left = std::max(0, left - dx);
      right = std::max(0, right - dx);
    } else {
      left = std::min(width_, left - dx);
      right = std::min(width_, right - dx);
    }
    // Cells whose nearest site may have scrolled out: the lost sites lie at least one
    // column beyond the edge, with g ≥ lost_. (d2_ there is the last exact value, or
    // far for pending cells, which only widens the span.)
    const int m = lost_[r];
    if (m > cap_) continue;
    const std::uint16_t* d2 = d2_.data() + r * w;
    const int m2 = m * m;
    if (dx > 0) {
      for (int x = std::min(width_, cap_) - 1; x >= left; --x) {
        if ((x + 1) * (x + 1) + m2 <= d2[x]) {
          left = x + 1;
          break;
        }
      }
    } else {
      for (int x = std::max(0, width_ - cap_); x < right; ++x) {
        if ((width_ - x) * (width_ - x) + m2 <= d2[x]) {
          right = x;
          break;
        }
      }
    }
  }
}

void DistanceTransform::vertical_pass(const std::uint8_t* cells, std::uint8_t obstacle_value) {
  const auto w = static_cast<std::size_t>(width_);
  std::uint8_t* g = g_.data();
  for (std::size_t x = 0; x < w; ++x) g[x] = cells[x] == obstacle_value ? std::uint8_t{0} : g_far_;
  for (std::size_t y = 1; y < static_cast<std::size_t>(height_); ++y) {
    sweep_down(g + (y - 1) * w, g + y * w, cells + y * w, w, obstacle_value, g_far_);
  }
  for (std::size_t y = static_cast<std::size_t>(height_) - 1; y-- > 0;) sweep_up(g + (y + 1) * w, g + y * w, w);
}

void DistanceTransform::add_span(int y, int begin, int end) {
  // Spans this close are merged (a gap cell costs less than a second envelope).
  const int gap = 4;
  Span* spans = dirty_.data() + static_cast<std::size_t>(y) * kMaxSpans;
  int& n = dirty_count_[static_cast<std::size_t>(y)];
  // Keep ascending order; merge with every span within `gap`.
  int i = 0;
  while (i < n && spans[i].end + gap < begin) ++i;
  int j = i;
  while (j < n && spans[j].begin <= end + gap) {
    begin = std::min(begin, spans[j].begin);
    end = std::max(end, spans[j].end);
    ++j;
  }
  if (j == i) {  // no overlap: insert at i
    if (n == kMaxSpans) {  // full: widen the nearest neighbour instead
      const int k = i == n ? n - 1 : i;
      spans[k].begin = std::min(spans[k].begin, begin);
      spans[k].end = std::max(spans[k].end, end);
      // Widening may reach the next spans; fold them in.
      int m = k + 1;
      while (m < n && spans[m].begin <= spans[k].end + gap) {
        spans[k].end = std::max(spans[k].end, spans[m].end);
        ++m;
      }
      std::copy(spans + m, spans + n, spans + k + 1);
      n -= m - (k + 1);
      return;
    }
    std::copy_backward(spans + i, spans + n, spans + n + 1);
    spans[i] = {begin, end};
    ++n;
    return;
  }
  spans[i] = {begin, end};
  std::copy(spans + j, spans + n, spans + i + 1);
  n -= j - i - 1;
}

void DistanceTransform::changed_spans(int y) {
  const auto r = static_cast<std::size_t>(y);
  const std::size_t row = r * static_cast<std::size_t>(width_);
  const std::uint8_t* g = g_.data() + row;
  const std::uint8_t* gp = g_prev_.data() + row;
  const std::uint16_t* d2 = d2_.data() + row;
  // Cells scrolled in (and pending after shifts) lie in [0, left) and [right, width);
  // they are recomputed anyway and their d2_ is not a previous distance, so the
  // searches below stay within [left, right).
  const int left = force_left_[r], right = force_right_[r];
  if (left > 0) add_span(y, 0, left);
  if (right < width_) add_span(y, right, width_);

  // The run [rb, re] collects the spans found so far, merged when they touch.
  int rb = 0, re = -1;
  const int gap = 1;
  auto visit = [&](int c) {
    ++columns_changed_;
    // A cell x can change only if (x − c)² + m² ≤ d²_old(x), i.e. φ(x) ≥ 0 with
    // φ(x) = d²_old(x) − (x − c)² − m² (− 1 below). d²_old(x) is a minimum over sites q of
    // (x − q)² + g_q² (capped), so the x² terms cancel and φ is a minimum of linear
    // functions: concave. Its non-negative set is an interval found by binary search.
    const int m = std::min(g[c], gp[c]);  // ≤ cap: the two differ and both are ≤ cap + 1
    const int m2 = m * m;
    // A site that came closer changes x only if strictly nearer than before (φ > 0); a
    // site that went away or farther only where it was a nearest (φ = 0, as φ ≤ 0).
    const int t = g[c] < gp[c] ? 1 : 0;
    auto phi = [&](int x) { return int{d2[x]} - (x - c) * (x - c) - m2 - t; };
    const int reach = reach_[static_cast<std::size_t>(m)];  // beyond it φ < 0
    const int lo = std::max(left, c - reach), hi = std::min(right - 1, c + reach);
    if (lo > hi) return;
    int peak = std::clamp(c, lo, hi);
    if (phi(peak) < 0) {
      // Climb to the maximum of φ on [lo, hi]; the slope φ(x + 1) − φ(x) is non-increasing.
      if (peak < hi && phi(peak + 1) > phi(peak)) {
        int a = peak + 1, b = hi;
        while (a < b) {
          const int mid = a + (b - a) / 2;
          if (phi(mid + 1) > phi(mid)) a = mid + 1; else b = mid;
        }
        peak = a;
      } else if (peak > lo && phi(peak - 1) > phi(peak)) {
        int a = lo, b = peak - 1;
        while (a < b) {
          const int mid = a + (b - a + 1) / 2;
          if (phi(mid - 1) > phi(mid)) b = mid - 1; else a = mid;
        }
        peak = a;
      } else {
        return;  // φ peaks here, below zero: nothing can change
      }
      if (phi(peak) < 0) return;
    }
    int first = peak, last = peak;
    {  // smallest x in [lo, peak] with φ ≥ 0
      int a = lo, b = peak;
      while (a < b) {
        const int mid = a + (b - a) / 2;
        if (phi(mid) >= 0) b = mid; else a = mid + 1;
      }
      first = a;
    }
    {  // largest x in [peak, hi] with φ ≥ 0
      int a = peak, b = hi;
      while (a < b) {
        const int mid = a + (b - a + 1) / 2;
        if (phi(mid) >= 0) a = mid; else b = mid - 1;
      }
      last = a;
    }
    if (re < rb) {
      rb = first;
      re = last;
    } else if (first > re + gap) {  // far right of the run: the run is complete
      add_span(y, rb, re + 1);
      rb = first;
      re = last;
    } else if (last < rb - gap) {
      add_span(y, first, last + 1);
    } else {
      rb = std::min(rb, first);
      re = std::max(re, last);
    }
  };
  // Changed columns, eight at a time.
  int c = 0;
  if constexpr (std::endian::native == std::endian::little) {
    for (; c + 8 <= width_; c += 8) {
      std::uint64_t x = detail::load8(g + c) ^ detail::load8(gp + c);
      while (x != 0) {
        visit(c + std::countr_zero(x) / 8);
        x &= ~(std::uint64_t{0xff} << (std::countr_zero(x) / 8 * 8));
      }
    }
  }
  for (; c < width_; ++c) {
    if (g[c] != gp[c]) visit(c);
  }
  if (re >= rb) add_span(y, rb, re + 1);
}

namespace {
using i16x8 = std::int16_t __attribute__((vector_size(16)));
using u8x8 = std::uint8_t __attribute__((vector_size(8)));

i16x8 load8x16(const std::int16_t* p) {
  i16x8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
i16x8 min8(i16x8 a, i16x8 b) { return a < b ? a : b; }  // pminsw on SSE2
bool any(i16x8 mask) {
  std::uint64_t h[2];
  std::memcpy(h, &mask, sizeof h);
  return (h[0] | h[1]) != 0;
}
}  // namespace

// Squares of one row of g into the padded buffer (whose padding holds (cap + 1)²).
void DistanceTransform::load_row(int y) {
  const std::uint8_t* g = g_.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(width_);
  std::int16_t* sq = squares_.data() + kPad;
  int x = 0;
  for (; x + 8 <= width_; x += 8) {
    u8x8 raw;
    std::memcpy(&raw, g + x, sizeof raw);
    const i16x8 v = __builtin_convertvector(raw, i16x8);
    const i16x8 v2 = v * v;
    std::memcpy(sq + x, &v2, sizeof v2);
  }
  for (; x < width_; ++x) sq[x] = static_cast<std::int16_t>(int{g[x]} * g[x]);
}

// Eight cells at a time, one per lane: d²(x) = min over k of k² + g(x ± k)², taking
// k outwards until k² reaches every lane's best. With g ≤ cap + 1 and k ≤ cap + 3,
// cap ≤ kMaxSearchCap keeps every sum below 2¹⁵ (signed 16-bit min is one SSE2
// instruction). The padding makes every load valid. The cost is about D(x) steps of
// ~6 instructions per 8 cells, against ~50 instructions per site for the envelope.
void DistanceTransform::search_pass(int begin, int end, std::uint16_t* out) {
  const std::int16_t* sq = squares_.data() + kPad;
  const i16x8* k2 = k2_.data();
  const i16x8 far = k2[0] + static_cast<std::int16_t>(far_);
  for (int x0 = begin; x0 < end; x0 += 8) {
    const int n = std::min(8, end - x0);
    i16x8 best = load8x16(sq + x0);
    if (n < 8) best = min8(best, tail_mask_[static_cast<std::size_t>(n)]);  // lanes past end: done
    int k = 1;
    for (;;) {
      for (int u = 0; u < 4; ++u, ++k) {
        best = min8(best, min8(load8x16(sq + x0 - k), load8x16(sq + x0 + k)) + k2[k]);
      }
      if (k > cap_ || !any(best > k2[k])) break;
    }
    best = min8(best, far);
    std::memcpy(out + x0, &best, static_cast<std::size_t>(n) * sizeof(std::uint16_t));
  }
}

void DistanceTransform::horizontal_pass(int y, int begin, int end) {
  cells_recomputed_ += static_cast<std::uint64_t>(end - begin);
  const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(width_);
  if (cap_ > kMaxSearchCap) {
    envelope_pass(y, begin, end);
    return;
  }
  if (squares_row_ != y) {  // once per row
    load_row(y);
    squares_row_ = y;
  }
  search_pass(begin, end, d2_.data() + row);
}

void DistanceTransform::envelope_pass(int y, int begin, int end) {
  const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(width_);
  const std::uint8_t* g = g_.data() + row;
  std::uint16_t* out = d2_.data() + row;
  // Which sites can be nearest to a cell of [begin, end)? A site q serves x only if
  // |x − q| ≤ D(x), the distance at x. D is 1-Lipschitz, so x − D(x) and x + D(x) are
  // monotone and the sites lie in [begin − D(begin), end − 1 + D(end − 1)]. The cells
  // just outside the span did not change, so D(begin) ≤ D(begin − 1) + 1 and
  // D(end − 1) ≤ D(end) + 1 bound the search at no cost.
  auto reach_next_to = [&](int x) {  // x outside the span
    return x < 0 || x >= width_ ? 0 : std::min(cap_, root_[out[x]] + 1);
  };
  const int reach_left = reach_next_to(begin - 1), reach_right = reach_next_to(end);
  const int s0 = std::max(0, begin - reach_left), s1 = std::min(width_, end + reach_right);
  sites_scanned_ += static_cast<std::uint64_t>(s1 - s0);

  int* sites = sites_.data();
  int ns = 0;
  for (int q = s0; q < s1; ++q) {  // compaction without a branch
    sites[ns] = q;
    ns += g[q] < g_far_ ? 1 : 0;
  }
  if (ns == 0) {
    std::fill(out + begin, out + end, far_);
    return;
  }

  // Lower envelope of the parabolas (x − q)² + g(q)² (F = g² + q²). Parabola k takes
  // over from k − 1 at z_k = (F_k − F_{k−1}) / (2(v_k − v_{k−1})); the pop test
  // compares such ratios exactly by cross-multiplication.
  Envelope* env = envelope_.data();
  int n = 0;
  // The top of the stack and its take-over point z_top = num / den (den > 0; the
  // factor 2 cancels in the test) are kept in registers.
  int top_v = 0, top_F = 0;
  std::int64_t top_num = 0, top_den = 1;
  for (int i = 0; i < ns; ++i) {
    const int q = sites[i];
    const int f = int{g[q]} * g[q];
    const int F = f + q * q;
    // Pop while q's parabola takes over from the top no later than the top took over
    // from the one below: s(q, top) ≤ z_top.
    while (n >= 2 && std::int64_t{F - top_F} * top_den <= top_num * (q - top_v)) {
      --n;
      top_v = env[n - 1].v;
      top_F = env[n - 1].F;
      if (n >= 2) {
        top_num = top_F - env[n - 2].F;
        top_den = top_v - env[n - 2].v;
      }
    }
    if (n >= 1) {
      top_num = F - top_F;
      top_den = q - top_v;
    }
    env[n++] = {q, f, F};
    top_v = q;
    top_F = F;
  }

  // Evaluate segment by segment: parabola k owns x ∈ [start_k, start_{k+1}), with
  // start = ⌊z⌋ + 1 from a double. z is a ratio of integers with a denominator
  // ≤ 2·width, so a non-integer z lies ≥ 1/(2·width) from any integer, far above
  // the rounding error; at an integer z both parabolas are equal there.
  auto start_of = [&](int k) {
    const double z = static_cast<double>(env[k].F - env[k - 1].F) *
                     inv_[static_cast<std::size_t>(2 * (env[k].v - env[k - 1].v))];
    const int t = static_cast<int>(z);  // truncation, then floor (std::floor is a libm call at -O2)
    return (static_cast<double>(t) > z ? t - 1 : t) + 1;
  };
  int k = 0;
  int next = n > 1 ? start_of(1) : end;
  while (k + 1 < n && next <= begin) {
    ++k;
    next = k + 1 < n ? start_of(k + 1) : end;
  }
  const int far = far_;
  for (int x = begin; x < end;) {
    const int seg_end = std::min(end, next);
    const int v = env[k].v, f = env[k].f;
    for (; x < seg_end; ++x) {
      const int dx = x - v;
      out[x] = static_cast<std::uint16_t>(std::min(dx * dx + f, far));
    }
    ++k;
    next = k + 1 < n ? start_of(k + 1) : end;
  }
}

void DistanceTransform::compute(const std::uint8_t* cells, std::uint8_t obstacle_value) {
  vertical_pass(cells, obstacle_value);
  cells_recomputed_ = columns_changed_ = sites_scanned_ = 0;
  squares_row_ = -1;
  for (int y = 0; y < height_; ++y) {
    const auto r = static_cast<std::size_t>(y);
    dirty_count_[r] = 0;
    if (row_reset_[r]) {
      add_span(y, 0, width_);
    } else {
      changed_spans(y);
    }
    const Span* spans = dirty_.data() + r * kMaxSpans;
    for (int i = 0; i < dirty_count_[r]; ++i) horizontal_pass(y, spans[i].begin, spans[i].end);
    row_reset_[r] = 0;
    force_left_[r] = 0;
    force_right_[r] = width_;
  }
  g_.swap(g_prev_);  // g_prev_ now holds this compute's input; g_ is rewritten next time
}

}  // namespace carenav::estimation
