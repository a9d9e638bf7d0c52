#include "carenav/planning/collision/static_collision.hpp"

#include <algorithm>
#include <cmath>

#include <ccd/ccd.h>
#include <Eigen/Cholesky>

namespace carenav::planning {
namespace {

/// Half-height of the prisms libccd sees (it works in 3-D; both shapes span the
/// same z, so the test is the 2-D one).
constexpr double kHalfHeight = 0.5;

struct PolygonShape {
  const Eigen::Vector2d* v;
  std::size_t n;
  double x, y, c, s;  // pose of base_link in the map
};
struct CellShape {
  double cx, cy, half;
};

void polygon_support(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const auto* p = static_cast<const PolygonShape*>(obj);
  double best = -1e300, bx = 0.0, by = 0.0;
  for (std::size_t i = 0; i < p->n; ++i) {
    const double wx = p->x + p->c * p->v[i].x() - p->s * p->v[i].y();
    const double wy = p->y + p->s * p->v[i].x() + p->c * p->v[i].y();
    const double d = wx * ccdVec3X(dir) + wy * ccdVec3Y(dir);
    if (d > best) {
      best = d;
      bx = wx;
      by = wy;
    }
  }
  ccdVec3Set(out, bx, by, ccdVec3Z(dir) >= 0.0 ? kHalfHeight : -kHalfHeight);
}

void cell_support(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const auto* c = static_cast<const CellShape*>(obj);
  ccdVec3Set(out, c->cx + (ccdVec3X(dir) >= 0.0 ? c->half : -c->half), c->cy + (ccdVec3Y(dir) >= 0.0 ? c->half : -c->half),
             ccdVec3Z(dir) >= 0.0 ? kHalfHeight : -kHalfHeight);
}

}  // namespace

StaticCollisionModel::StaticCollisionModel(const Footprint& fp, const RobotUncertaintyConfig& robot)
    : disc_(fp.is_disc()), inscribed_(fp.inscribed_radius()), circumscribed_(fp.radius), polygon_(fp.polygon),
      robot_(robot) {
  for (const auto& p : polygon_) circumscribed_ = std::max(circumscribed_, p.norm());
}

bool StaticCollisionModel::polygon_hits(double x, double y, double yaw, const estimation::LocalCostmap& cm) {
  const GridGeometry& g = cm.geometry;
  if (g.width <= 0 || cm.cost.size() != g.size()) return false;
  const PolygonShape poly{polygon_.data(), polygon_.size(), x, y, std::cos(yaw), std::sin(yaw)};
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = polygon_support;
  ccd.support2 = cell_support;
  ccd.max_iterations = 100;
  const Eigen::Vector2i lo = g.cell(x - circumscribed_, y - circumscribed_);
  const Eigen::Vector2i hi = g.cell(x + circumscribed_, y + circumscribed_);
  for (int cy = std::max(lo.y(), 0); cy <= std::min(hi.y(), g.height - 1); ++cy) {
    for (int cx = std::max(lo.x(), 0); cx <= std::min(hi.x(), g.width - 1); ++cx) {
      if (cm.cost[g.index(cx, cy)] != estimation::kCostLethal) continue;
      const Eigen::Vector2d c = g.centre(cx, cy);
      if ((c - Eigen::Vector2d(x, y)).norm() > circumscribed_ + g.resolution) continue;
      const CellShape cell{c.x(), c.y(), 0.5 * g.resolution};
      ++gjk_calls_;
      if (ccdGJKIntersect(&poly, &cell, &ccd)) return true;
    }
  }
  return false;
}

bool StaticCollisionModel::hits(double x, double y, double yaw, const ObstacleView& obs,
                                const estimation::LocalCostmap& costmap) {
  const double dc = obs.costmap_distance(x, y), ds = obs.static_distance(x, y);
  if (!(dc >= inscribed_) || !(ds >= inscribed_)) return true;  // NaN too
  if (disc_) return false;
  // The static map is seen through its distance field only: its blocked cells lie
  // in the costmap too wherever the laser sees them.
  if (std::min(dc, ds) >= circumscribed_ + obs.cell_margin()) return false;
  return polygon_hits(x, y, yaw, costmap);
}

void StaticCollisionModel::accumulate(const TrajectoryBatch& b, const Pose2& start, const PoseCovariance& P0,
                                      const ObstacleView& obs, const estimation::LocalCostmap& costmap,
                                      std::span<double> p_step, std::span<const std::uint8_t> only) {
  // The planner shrinks the radius it checks when the robot already starts too
  // close (its escape rule): then the batch's clearances say nothing about ours.
  const bool clearances_usable =
      std::min(obs.costmap_distance(start.x, start.y), obs.static_distance(start.x, start.y)) >= inscribed_;
  for (int i = 0; i < b.count; ++i) {
    if (!b.valid[static_cast<std::size_t>(i)] || b.steps <= 0) continue;
    if (!only.empty() && !(static_cast<std::size_t>(i) < only.size() && only[static_cast<std::size_t>(i)])) continue;
    const double v = std::abs(b.v[static_cast<std::size_t>(i)]);
    {
      // Exact skip: distances are 1-Lipschitz, so no sigma point (at most √(n + κ)
      // σ_max from the centre, the covariance largest at the last step) can reach
      // an obstacle when the trajectory's clearance exceeds that reach.
      const std::size_t e = b.last(i);
      const Eigen::Matrix2d S =
          robot_position_covariance(P0, b.x[e] - start.x, b.y[e] - start.y, v * b.steps * b.dt, robot_);
      const double sp = std::sqrt(std::max(0.0, 0.5 * (S(0, 0) + S(1, 1)) + std::hypot(0.5 * (S(0, 0) - S(1, 1)), S(0, 1))));
      const double reach = disc_ ? 1.7320508075688772 * sp
                                 : 2.0 * sp + circumscribed_ * 2.0 * std::sqrt(std::max(P0(2, 2), 0.0)) +
                                       (circumscribed_ - inscribed_);
      if (clearances_usable && b.min_clearance[static_cast<std::size_t>(i)] > reach + obs.cell_margin()) continue;
    }
    for (int k = 0; k < b.steps; ++k) {
      const std::size_t ik = b.at(i, k);
      const double x = b.x[ik], y = b.y[ik], yaw = b.yaw[ik];
      const double dx = x - start.x, dy = y - start.y;
      const Eigen::Matrix2d S = robot_position_covariance(P0, dx, dy, v * (k + 1) * b.dt, robot_);
      double p = 0.0;
      if (disc_) {
        // Unscented points of the 2-D position, κ = 1: weights 1/3 and 1/6.
        const double a = std::max(S(0, 0), 0.0), c = S(0, 1);
        const double l00 = std::sqrt(a), l10 = l00 > 0.0 ? c / l00 : 0.0;
        const double l11 = std::sqrt(std::max(S(1, 1) - l10 * l10, 0.0));
        constexpr double kScale = 1.7320508075688772;  // √(n + κ)
        const double cols[2][2] = {{kScale * l00, kScale * l10}, {0.0, kScale * l11}};
        if (hits(x, y, yaw, obs, costmap)) p += 1.0 / 3.0;
        for (const auto& col : cols) {
          if (hits(x + col[0], y + col[1], yaw, obs, costmap)) p += 1.0 / 6.0;
          if (hits(x - col[0], y - col[1], yaw, obs, costmap)) p += 1.0 / 6.0;
        }
      } else {
        // (x, y, yaw) with the heading error's correlation: n = 3, κ = 1, weights 1/4 and 1/8.
        Eigen::Matrix3d C;
        const Eigen::Vector2d J(-dy, dx);
        const Eigen::Vector2d cross = P0.topRightCorner<2, 1>() + P0(2, 2) * J;
        C.topLeftCorner<2, 2>() = S;
        C.topRightCorner<2, 1>() = cross;
        C.bottomLeftCorner<1, 2>() = cross.transpose();
        C(2, 2) = P0(2, 2);
        C.diagonal().array() += 1e-12;
        const Eigen::LLT<Eigen::Matrix3d> llt(C);
        const Eigen::Matrix3d L = llt.info() == Eigen::Success ? Eigen::Matrix3d(llt.matrixL()) : Eigen::Matrix3d::Zero();
        if (hits(x, y, yaw, obs, costmap)) p += 0.25;
        for (int c = 0; c < 3; ++c) {
          const Eigen::Vector3d d = 2.0 * L.col(c);  // √(n + κ)
          if (hits(x + d.x(), y + d.y(), yaw + d.z(), obs, costmap)) p += 0.125;
          if (hits(x - d.x(), y - d.y(), yaw - d.z(), obs, costmap)) p += 0.125;
        }
      }
      p_step[ik] = 1.0 - (1.0 - p_step[ik]) * (1.0 - std::min(p, 1.0));
    }
  }
}

}  // namespace carenav::planning
