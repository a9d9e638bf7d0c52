#include "carenav/eval/metrics.hpp"

#include <algorithm>
#include <cmath>

#include "carenav/planning/astar.hpp"

namespace carenav::eval {
namespace {

/// Edge-to-edge distance to the nearest present person at sample k; kNoPerson if none.
double nearest_at(std::size_t k, const Pose2& X, std::span<const PersonTrack> people, double robot_radius) {
  double best = kNoPerson;
  for (const auto& p : people) {
    if (k >= p.p_map.size()) continue;
    const Eigen::Vector2d& q = p.p_map[k];
    if (!q.allFinite()) continue;
    best = std::min(best, std::hypot(q.x() - X.x, q.y() - X.y) - p.radius - robot_radius);
  }
  return best;
}

}  // namespace

double min_person_distance(std::span<const Pose2> robot, std::span<const PersonTrack> people, double robot_radius) {
  double best = kNoPerson;
  for (std::size_t k = 0; k < robot.size(); ++k) best = std::min(best, nearest_at(k, robot[k], people, robot_radius));
  return best;
}

double intrusion_share(std::span<const double> t_s, std::span<const Pose2> robot, std::span<const PersonTrack> people,
                       double robot_radius, double threshold) {
  const std::size_t n = std::min(t_s.size(), robot.size());
  if (n < 2) return 0.0;
  const double total = t_s[n - 1] - t_s[0];
  if (!(total > 0.0)) return 0.0;
  double inside = 0.0;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    if (nearest_at(k, robot[k], people, robot_radius) < threshold) inside += t_s[k + 1] - t_s[k];
  }
  return inside / total;
}

JerkStats linear_jerk(std::span<const double> t_s, std::span<const double> v) {
  JerkStats out;
  const std::size_t n = std::min(t_s.size(), v.size());
  if (n < 3) return out;
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const double h0 = t_s[k] - t_s[k - 1];
    const double h1 = t_s[k + 1] - t_s[k];
    if (!(h0 > 0.0) || !(h1 > 0.0)) continue;
    // Second derivative through three points with unequal spacing.
    const double j = 2.0 * (h0 * v[k + 1] - (h0 + h1) * v[k] + h1 * v[k - 1]) / (h0 * h1 * (h0 + h1));
    sum += std::abs(j);
    out.max = std::max(out.max, std::abs(j));
    ++count;
  }
  out.mean = count > 0 ? sum / static_cast<double>(count) : 0.0;
  return out;
}

double stalled_time(std::span<const double> t_s, std::span<const Pose2> robot, std::span<const Twist2> twist,
                    const Eigen::Vector2d& goal, const StallThresholds& th) {
  const std::size_t n = std::min({t_s.size(), robot.size(), twist.size()});
  double stalled = 0.0;
  bool started = false;  // the wait for the drives to enable at the start is not a stall
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const bool still = std::abs(twist[k].v) < th.v && std::abs(twist[k].w) < th.w;
    started = started || !still;
    if (!started) continue;
    const bool at_goal = std::hypot(robot[k].x - goal.x(), robot[k].y - goal.y()) <= th.goal_tolerance;
    if (still && !at_goal) stalled += t_s[k + 1] - t_s[k];
  }
  return stalled;
}

namespace {

/// True if every cell along a→b (sampled at a quarter cell) is traversable.
bool visible(const planning::NavigationFunction& nf, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const GridGeometry& g = nf.geometry();
  const double len = (b - a).norm();
  const int steps = std::max(1, static_cast<int>(std::ceil(len / (0.25 * g.resolution))));
  for (int i = 0; i <= steps; ++i) {
    const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / steps);
    const Eigen::Vector2i c = g.cell(p.x(), p.y());
    if (!nf.traversable(c.x(), c.y())) return false;
  }
  return true;
}

/// The traversable cell centre nearest to p within `reach` metres (p itself if its
/// cell is traversable); NaN if none.
Eigen::Vector2d snap(const planning::NavigationFunction& nf, const Eigen::Vector2d& p, double reach) {
  const GridGeometry& g = nf.geometry();
  const Eigen::Vector2i c = g.cell(p.x(), p.y());
  if (nf.traversable(c.x(), c.y())) return p;
  const int r = static_cast<int>(std::ceil(reach / g.resolution));
  Eigen::Vector2d best(std::nan(""), std::nan(""));
  double best_d = reach;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      if (!nf.traversable(c.x() + dx, c.y() + dy)) continue;
      const Eigen::Vector2d q = g.centre(c.x() + dx, c.y() + dy);
      const double d = (q - p).norm();
      if (d <= best_d) {
        best_d = d;
        best = q;
      }
    }
  }
  return best;
}

}  // namespace

namespace {
planning::NavigationFunctionConfig geometric(double radius) {
  planning::NavigationFunctionConfig cfg;
  cfg.robot_radius = radius;
  cfg.clearance_weight = 0.0;  // geometric length only
  return cfg;
}
}  // namespace

ShortestPath::ShortestPath(const OccupancyGrid& map, double radius) : nf_(map, geometric(radius)), radius_(radius) {}

double ShortestPath::length(const Eigen::Vector2d& start, const Eigen::Vector2d& goal) const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Ends a little inside the inflation band (a start next to a wall) are moved to the
  // nearest traversable cell; the straight step there is counted.
  const double reach = radius_ + 2.0 * nf_.geometry().resolution;
  const Eigen::Vector2d s = snap(nf_, start, reach);
  const Eigen::Vector2d e = snap(nf_, goal, reach);
  if (!s.allFinite() || !e.allFinite()) return kInf;
  planning::AStar astar(nf_);  // per call: the search state is the only mutable part
  std::vector<Eigen::Vector2d> path(nf_.geometry().size() + 2);
  const std::size_t n = astar.plan(s, e, path);
  if (n == 0) return kInf;
  // String pulling: from each anchor go as far along the path as stays visible.
  double len = (s - start).norm() + (e - goal).norm();
  std::size_t anchor = 0;
  std::size_t k = 1;
  while (k < n) {
    std::size_t j = k;
    while (j + 1 < n && visible(nf_, path[anchor], path[j + 1])) ++j;
    len += (path[j] - path[anchor]).norm();
    anchor = j;
    k = j + 1;
  }
  return len;
}

double shortest_path_length(const OccupancyGrid& map, double radius, const Eigen::Vector2d& start,
                            const Eigen::Vector2d& goal) {
  return ShortestPath(map, radius).length(start, goal);
}

Interval wilson_interval(std::size_t k, std::size_t n, double z) {
  if (n == 0) return {0.0, 1.0};
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  const double centre = (p + z2 / (2.0 * nn)) / denom;
  const double half = z * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const double h = (static_cast<double>(values.size()) - 1.0) * std::clamp(q, 0.0, 1.0);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (h - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

}  // namespace carenav::eval
