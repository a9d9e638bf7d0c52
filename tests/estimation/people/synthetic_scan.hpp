#pragma once
// A small ray caster for the people tracker's tests and benchmarks: discs (legs)
// and line segments (walls) seen by a planar laser.
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/grid.hpp"
#include "carenav/core/pose.hpp"
#include "carenav/core/samples.hpp"

namespace carenav::testing {

struct Disc {
  Eigen::Vector2d c;
  double r;
};
struct Wall {
  Eigen::Vector2d a, b;
};

struct Scene {
  std::vector<Disc> discs;
  std::vector<Wall> walls;

  /// A person's two legs: centre p, facing `heading` (rad); `apart` is the
  /// centre-to-centre distance across the heading, `stride` the fore-aft offset.
  void add_person(const Eigen::Vector2d& p, double heading, double apart = 0.2, double stride = 0.0,
                  double leg_radius = 0.06) {
    const Eigen::Vector2d f(std::cos(heading), std::sin(heading));
    const Eigen::Vector2d l(-f.y(), f.x());
    discs.push_back({p + 0.5 * apart * l + 0.5 * stride * f, leg_radius});
    discs.push_back({p - 0.5 * apart * l - 0.5 * stride * f, leg_radius});
  }
  void add_box(double x0, double y0, double x1, double y1) {
    walls.push_back({{x0, y0}, {x1, y0}});
    walls.push_back({{x1, y0}, {x1, y1}});
    walls.push_back({{x1, y1}, {x0, y1}});
    walls.push_back({{x0, y1}, {x0, y0}});
  }
};

inline LaserScan make_scan(std::size_t beams, double fov, float range_max = 30.0f) {
  LaserScan s;
  s.angle_min = static_cast<float>(-0.5 * fov);
  s.angle_increment = static_cast<float>(fov / static_cast<double>(beams - 1));
  s.range_min = 0.05f;
  s.range_max = range_max;
  s.ranges.assign(beams, 0.0f);
  return s;
}

/// Fills scan.ranges for a laser at X_world_laser; no return gives range_max.
/// noise_sigma > 0 adds Gaussian range noise from `rng`.
inline void cast(const Scene& scene, const Pose2& X, LaserScan& scan, double noise_sigma = 0.0,
                 std::mt19937* rng = nullptr) {
  std::normal_distribution<double> noise(0.0, noise_sigma > 0.0 ? noise_sigma : 1.0);
  const Eigen::Vector2d o(X.x, X.y);
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double a = X.yaw + scan.angle(i);
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    double best = std::numeric_limits<double>::infinity();
    for (const Disc& c : scene.discs) {
      const Eigen::Vector2d oc = o - c.c;
      const double b = oc.dot(d);
      const double disc = b * b - (oc.squaredNorm() - c.r * c.r);
      if (disc < 0.0) continue;
      const double t = -b - std::sqrt(disc);
      if (t > 0.0 && t < best) best = t;
    }
    for (const Wall& w : scene.walls) {
      const Eigen::Vector2d e = w.b - w.a;
      const double den = d.x() * e.y() - d.y() * e.x();
      if (std::abs(den) < 1e-12) continue;
      const Eigen::Vector2d ao = w.a - o;
      const double t = (ao.x() * e.y() - ao.y() * e.x()) / den;
      const double u = (ao.x() * d.y() - ao.y() * d.x()) / den;
      if (t > 0.0 && u >= 0.0 && u <= 1.0 && t < best) best = t;
    }
    if (best >= static_cast<double>(scan.range_max)) {
      scan.ranges[i] = scan.range_max;
      continue;
    }
    if (noise_sigma > 0.0 && rng != nullptr) best += noise(*rng);
    scan.ranges[i] = static_cast<float>(best);
  }
}

/// An occupancy grid with the scene's walls drawn in (free elsewhere).
inline OccupancyGrid wall_map(const Scene& scene, double x0, double y0, double x1, double y1, double res = 0.05) {
  OccupancyGrid g;
  g.geometry.resolution = res;
  g.geometry.origin_x = x0;
  g.geometry.origin_y = y0;
  g.geometry.width = static_cast<int>(std::ceil((x1 - x0) / res));
  g.geometry.height = static_cast<int>(std::ceil((y1 - y0) / res));
  g.cells.assign(g.geometry.size(), kCellFree);
  for (const Wall& w : scene.walls) {
    const double len = (w.b - w.a).norm();
    const int n = static_cast<int>(len / (0.25 * res)) + 1;
    for (int k = 0; k <= n; ++k) {
      const Eigen::Vector2d p = w.a + (w.b - w.a) * (static_cast<double>(k) / n);
      const Eigen::Vector2i c = g.geometry.cell(p.x(), p.y());
      if (g.geometry.contains(c.x(), c.y())) g.cells[g.geometry.index(c.x(), c.y())] = kCellOccupied;
    }
  }
  return g;
}

}  // namespace carenav::testing
