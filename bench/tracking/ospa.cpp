#include "carenav/tracking_metrics/ospa.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "carenav/estimation/people/hungarian.hpp"

namespace carenav::tracking_metrics {

OspaResult ospa(std::span<const Eigen::Vector2d> x, std::span<const Eigen::Vector2d> y, double c, double p) {
  if (x.size() > y.size()) std::swap(x, y);
  const std::size_t m = x.size(), n = y.size();
  OspaResult r;
  if (n == 0) return r;
  double loc = 0.0;
  if (m > 0) {
    std::vector<double> cost(m * n);
    for (std::size_t i = 0; i < m; ++i)
      for (std::size_t j = 0; j < n; ++j) cost[i * n + j] = std::pow(std::min(c, (x[i] - y[j]).norm()), p);
    estimation::people::HungarianSolver solver(m, n);
    std::vector<int> a(m);
    loc = solver.solve(cost, m, n, a);
  }
  const double card = std::pow(c, p) * static_cast<double>(n - m);
  const double nn = static_cast<double>(n);
  r.localisation = std::pow(loc / nn, 1.0 / p);
  r.cardinality = std::pow(card / nn, 1.0 / p);
  r.ospa = std::pow((loc + card) / nn, 1.0 / p);
  return r;
}

}  // namespace carenav::tracking_metrics
