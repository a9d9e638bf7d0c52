#include "carenav/planning/distance_transform.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace carenav::planning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// 1-D squared distance transform of sampled function f (entries may be +inf):
/// d[q] = min_p (q - p)² + f[p]. v, z are scratch of size n and n + 1.
void squared_dt_1d(const double* f, int n, double* d, int* v, double* z) {
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (!std::isfinite(f[q])) continue;
    const double fq = f[q] + static_cast<double>(q) * static_cast<double>(q);
    double s = -kInf;
    while (k >= 0) {
      const int p = v[k];
      s = (fq - (f[p] + static_cast<double>(p) * static_cast<double>(p))) / (2.0 * static_cast<double>(q - p));
      if (s <= z[k]) {
        --k;
      } else {
        break;
      }
    }
    if (k < 0) {
      k = 0;
      v[0] = q;
      z[0] = -kInf;
    } else {
      ++k;
      v[k] = q;
      z[k] = s;
    }
    z[k + 1] = kInf;
  }
  if (k < 0) {
    for (int q = 0; q < n; ++q) d[q] = kInf;
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[j + 1] < static_cast<double>(q)) ++j;
    const double dq = static_cast<double>(q - v[j]);
    d[q] = dq * dq + f[v[j]];
  }
}

}  // namespace

void euclidean_distance_transform(std::span<const std::uint8_t> blocked, int width, int height,
                                  std::span<float> out) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("euclidean_distance_transform: empty grid");
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (blocked.size() != n || out.size() != n) {
    throw std::invalid_argument("euclidean_distance_transform: span sizes do not match width*height");
  }
  const auto w = static_cast<std::size_t>(width);
  const int longest = width > height ? width : height;
  const auto m = static_cast<std::size_t>(longest);
  std::vector<double> f(m), d(m), z(m + 1);
  std::vector<int> v(m);
  std::vector<double> column_sq(n);  // squared distance along each column

  for (int x = 0; x < width; ++x) {
    for (int y = 0; y < height; ++y) {
      f[static_cast<std::size_t>(y)] = blocked[static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x)] ? 0.0 : kInf;
    }
    squared_dt_1d(f.data(), height, d.data(), v.data(), z.data());
    for (int y = 0; y < height; ++y) {
      column_sq[static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x)] = d[static_cast<std::size_t>(y)];
    }
  }
  for (int y = 0; y < height; ++y) {
    const double* row = column_sq.data() + static_cast<std::size_t>(y) * w;
    squared_dt_1d(row, width, d.data(), v.data(), z.data());
    float* out_row = out.data() + static_cast<std::size_t>(y) * w;
    for (int x = 0; x < width; ++x) {
      const double dx = d[static_cast<std::size_t>(x)];
      out_row[x] = std::isfinite(dx) ? static_cast<float>(std::sqrt(dx)) : std::numeric_limits<float>::infinity();
    }
  }
}

}  // namespace carenav::planning
