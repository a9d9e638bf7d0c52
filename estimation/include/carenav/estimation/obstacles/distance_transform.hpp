#pragma once
// Exact Euclidean distance transform of a row-major grid, capped, in cell units,
// with incremental recomputation (used by ObstacleLayer::finalise).
//
// Separable, as Felzenszwalb & Huttenlocher (2012): a vertical pass gives per cell
// the distance g along its column to the nearest obstacle (capped at cap + 1), then
// per row d²(x) = min over q of (x − q)² + g(q)². The row pass is a bounded search,
// eight cells per SSE2/NEON vector, taking |x − q| outwards until it exceeds every
// lane's best: ~D steps per cell, cheaper than the lower envelope on the short spans
// of an incremental update and still on whole rows for caps of tens of cells. Caps
// above kMaxSearchCap (16-bit sums) use FH's lower envelope, built with exact
// integer cross-multiplication. Both equal brute force.
//
// Incremental, still exact: a row's output depends only on that row's g. When g(c)
// changes from a to b, a cell x of that row can change only if the site (c, min(a, b))
// is no farther than its previous distance, (x − c)² + min(a, b)² ≤ d²_old(x): with
// d²_old a minimum over sites the x² terms cancel, the condition is concave in x and
// its cells form an interval, found by binary search. Only those cells are
// recomputed (plus cells scrolled in by shift() and cells whose nearest site
// scrolled out). A static scene costs the two vectorised vertical sweeps and a
// comparison of g with the previous g.
#include <cstdint>
#include <vector>

namespace carenav::estimation {

class DistanceTransform {
 public:
  /// Allocates everything; width and height in [1, 16384], cap_cells in [1, 253].
  /// Throws std::invalid_argument otherwise. Not real-time safe.
  DistanceTransform(int width, int height, int cap_cells);

  /// Recomputes squared distances (cells²) from `cells` (row-major, width × height;
  /// a cell is an obstacle when cells[i] == obstacle_value), changed cells only.
  /// Squared distances above cap² read far(). Real-time safe.
  void compute(const std::uint8_t* cells, std::uint8_t obstacle_value);

  /// Scrolls the grid like ObstacleLayer::recentre: new(x, y) = old(x + dx, y + dy).
  /// Cells scrolled in must hold no obstacle until the next compute() sees them
  /// (they are unknown). Real-time safe.
  void shift(int dx, int dy);
  /// Forgets everything: the next compute() recomputes every cell. Real-time safe.
  void invalidate();

  /// Squared distance in cells² to the nearest obstacle, or far() beyond cap. Real-time safe.
  std::uint16_t d2(int x, int y) const { return d2_[index(x, y)]; }
  const std::uint16_t* d2_data() const { return d2_.data(); }
  std::uint16_t far() const { return far_; }
  int cap() const { return cap_; }

  /// Spans of row y that the last compute() rewrote, disjoint and ascending; other
  /// cells kept their value. Real-time safe.
  struct Span {
    int begin = 0, end = 0;
  };
  static constexpr int kMaxSpans = 6;  ///< per row; more are merged
  int dirty_count(int y) const { return dirty_count_[static_cast<std::size_t>(y)]; }
  Span dirty_span(int y, int i) const {
    return dirty_[static_cast<std::size_t>(y) * kMaxSpans + static_cast<std::size_t>(i)];
  }
  /// Cells rewritten by the last compute(): what the incremental update saved.
  std::uint64_t cells_recomputed() const { return cells_recomputed_; }
  /// Work of the last compute(), for benchmarks: columns whose g changed, and sites
  /// scanned by the lower envelope (used for caps above kMaxSearchCap).
  std::uint64_t columns_changed() const { return columns_changed_; }
  std::uint64_t sites_scanned() const { return sites_scanned_; }

  int width() const { return width_; }
  int height() const { return height_; }

 private:
  std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x);
  }
  void vertical_pass(const std::uint8_t* cells, std::uint8_t obstacle_value);
  /// Spans of row y whose cells can have changed since the last compute().
  void changed_spans(int y);
  void add_span(int y, int begin, int end);
  void horizontal_pass(int y, int begin, int end);
  void load_row(int y);
  void search_pass(int begin, int end, std::uint16_t* out);
  void envelope_pass(int y, int begin, int end);
  /// Largest cap for the 16-bit search ((cap + 1)² + (cap + 3)² stays below 2¹⁵);
  /// larger caps use the lower envelope.
  static constexpr int kMaxSearchCap = 125;
  static constexpr int kPad = 136;  ///< ≥ kMaxSearchCap + 3 + 8

  int width_, height_, cap_;
  std::uint8_t g_far_;   ///< g meaning "no obstacle within cap along the column"
  std::uint16_t far_;    ///< d2 meaning "beyond cap"
  std::vector<std::uint8_t> g_, g_prev_;   ///< vertical distances now and at the last compute()
  std::vector<std::uint16_t> d2_;
  std::vector<std::uint8_t> row_reset_;    ///< per row: recompute all of it
  /// Per row, cells to recompute after shifts: [0, left) and [right, width). Shifts
  /// only ever add cells at the edges, so two edge-anchored spans are exact.
  std::vector<int> force_left_, force_right_;
  std::vector<Span> dirty_;                ///< kMaxSpans per row
  std::vector<int> dirty_count_;
  std::vector<int> lost_;                  ///< shift() scratch: per row, min g of the columns scrolled out
  // Lower-envelope scratch for one row.
  struct Envelope {
    int v = 0;  ///< site column
    int f = 0;  ///< g(v)²
    int F = 0;  ///< f + v²
  };
  std::vector<int> sites_;
  std::vector<Envelope> envelope_;
  std::vector<double> inv_;  ///< 1 / d for d in [1, 2·width]
  using Lanes = std::int16_t __attribute__((vector_size(16)));
  std::vector<std::int16_t> squares_;  ///< one row of g², padded, for search_pass
  int squares_row_ = -1;
  std::vector<Lanes> k2_;              ///< k² in every lane
  std::vector<Lanes> tail_mask_;       ///< by n < 8: lanes ≥ n zero, others the maximum
  std::vector<int> root_;    ///< by d² ≤ far: ⌊√d²⌋ (cap + 1 for far)
  std::vector<int> reach_;   ///< by m ≤ cap: ⌊√(far − m²)⌋, how far along a row a site at height m can matter
  std::uint64_t cells_recomputed_ = 0;
  mutable std::uint64_t columns_changed_ = 0;
  std::uint64_t sites_scanned_ = 0;
};

}  // namespace carenav::estimation
