#pragma once
// Minimum-cost rectangular assignment (Hungarian / Kuhn–Munkres, the O(n²m)
// shortest-augmenting-path form with row and column potentials).
//
// Written here rather than taken from a library: Debian 12 has no small,
// maintained assignment-solver package that fits a real-time path (dlib's
// max_cost_assignment is one header of a very large library, integer costs only,
// and allocates per call); this one is ~100 lines, works in doubles and uses
// storage sized once.
#include <cstdint>
#include <span>
#include <vector>

namespace carenav::estimation::people {

class HungarianSolver {
 public:
  /// Storage for problems up to max_rows × max_cols. Not real-time safe.
  HungarianSolver(std::size_t max_rows, std::size_t max_cols);

  /// Solves rows × cols with `cost` row-major (finite values). Every row gets a
  /// column when rows <= cols, else every column gets a row. row_to_col[r] is the
  /// column of row r or -1. Returns the total cost, or NaN when the problem is
  /// larger than the capacity or a cost is not finite (row_to_col all -1).
  /// Real-time safe.
  double solve(std::span<const double> cost, std::size_t rows, std::size_t cols, std::span<int> row_to_col);

  std::size_t max_rows() const { return max_rows_; }
  std::size_t max_cols() const { return max_cols_; }

 private:
  std::size_t max_rows_, max_cols_;
  std::vector<double> transposed_, u_, v_, minv_;
  std::vector<int> p_, way_;
  std::vector<std::uint8_t> used_;
};

}  // namespace carenav::estimation::people
