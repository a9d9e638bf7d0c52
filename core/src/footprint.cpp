#include "carenav/core/footprint.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace carenav {

double Footprint::inscribed_radius() const {
  if (is_disc()) return radius;
  double best = std::numeric_limits<double>::infinity();
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = polygon[i];
    const Eigen::Vector2d b = polygon[(i + 1) % n];
    const Eigen::Vector2d ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp(-a.dot(ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + t * ab).norm());
  }
  return best;
}

void Footprint::update_circumscribed() {
  if (is_disc()) return;
  double r = 0.0;
  for (const auto& p : polygon) r = std::max(r, p.norm());
  radius = r;
}

}  // namespace carenav
