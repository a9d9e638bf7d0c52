#include "carenav/estimation/people/hungarian.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace carenav::estimation::people {

HungarianSolver::HungarianSolver(std::size_t max_rows, std::size_t max_cols)
    : max_rows_(max_rows), max_cols_(max_cols) {
  const std::size_t n = std::max(max_rows, max_cols) + 1;
  transposed_.resize(max_rows * max_cols);
  u_.resize(n);
  v_.resize(n);
  minv_.resize(n);
  p_.resize(n);
  way_.resize(n);
  used_.resize(n);
}

double HungarianSolver::solve(std::span<const double> cost, std::size_t rows, std::size_t cols,
                              std::span<int> row_to_col) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t r = 0; r < std::min(rows, row_to_col.size()); ++r) row_to_col[r] = -1;
  if (rows == 0 || cols == 0) return 0.0;
  if (rows > max_rows_ || cols > max_cols_ || cost.size() < rows * cols || row_to_col.size() < rows) return nan;
  for (std::size_t i = 0; i < rows * cols; ++i)
    if (!std::isfinite(cost[i])) return nan;

  // The algorithm needs n <= m (rows <= cols): solve the transpose otherwise.
  const bool transpose = rows > cols;
  const std::size_t n = transpose ? cols : rows;
  const std::size_t m = transpose ? rows : cols;
  const double* a = cost.data();
  if (transpose) {
    for (std::size_t r = 0; r < rows; ++r)
      for (std::size_t c = 0; c < cols; ++c) transposed_[c * rows + r] = cost[r * cols + c];
    a = transposed_.data();
  }
  auto A = [&](std::size_t i, std::size_t j) { return a[(i - 1) * m + (j - 1)]; };  // 1-based
  const double inf = std::numeric_limits<double>::infinity();
  std::fill(u_.begin(), u_.begin() + static_cast<std::ptrdiff_t>(n + 1), 0.0);
  std::fill(v_.begin(), v_.begin() + static_cast<std::ptrdiff_t>(m + 1), 0.0);
  std::fill(p_.begin(), p_.begin() + static_cast<std::ptrdiff_t>(m + 1), 0);
  std::fill(way_.begin(), way_.begin() + static_cast<std::ptrdiff_t>(m + 1), 0);
  for (std::size_t i = 1; i <= n; ++i) {
    // p_[0] holds the row being inserted; augment along the shortest path in reduced costs.
    p_[0] = static_cast<int>(i);
    std::size_t j0 = 0;
    std::fill(minv_.begin(), minv_.begin() + static_cast<std::ptrdiff_t>(m + 1), inf);
    std::fill(used_.begin(), used_.begin() + static_cast<std::ptrdiff_t>(m + 1), std::uint8_t{0});
    do {
      used_[j0] = 1;
      const auto i0 = static_cast<std::size_t>(p_[j0]);
      double delta = inf;
      std::size_t j1 = 0;
      for (std::size_t j = 1; j <= m; ++j) {
        if (used_[j]) continue;
        const double cur = A(i0, j) - u_[i0] - v_[j];
        if (cur < minv_[j]) {
          minv_[j] = cur;
          way_[j] = static_cast<int>(j0);
        }
        if (minv_[j] < delta) {
          delta = minv_[j];
          j1 = j;
        }
      }
      for (std::size_t j = 0; j <= m; ++j) {
        if (used_[j]) {
          u_[static_cast<std::size_t>(p_[j])] += delta;
          v_[j] -= delta;
        } else {
          minv_[j] -= delta;
        }
      }
      j0 = j1;
    } while (p_[j0] != 0);
    do {
      const auto j1 = static_cast<std::size_t>(way_[j0]);
      p_[j0] = p_[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  double total = 0.0;
  for (std::size_t j = 1; j <= m; ++j) {
    if (p_[j] == 0) continue;
    const auto i = static_cast<std::size_t>(p_[j]);
    total += A(i, j);
    if (transpose) {
      row_to_col[j - 1] = static_cast<int>(i - 1);
    } else {
      row_to_col[i - 1] = static_cast<int>(j - 1);
    }
  }
  return total;
}

}  // namespace carenav::estimation::people
