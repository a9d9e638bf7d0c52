#include "carenav/planning/global_planner.hpp"

#include <algorithm>
#include <cmath>

namespace carenav::planning {

void GlobalPlannerConfig::validate(Validator& v) const {
  v.nested("nf", nf);
  v.check(std::isfinite(lookahead) && lookahead > 0.0, "lookahead", lookahead, "must be finite and > 0 (m)");
  v.check(blocked_cycles_to_replan >= 1, "blocked_cycles_to_replan", blocked_cycles_to_replan, "must be >= 1");
  v.check(blocked_check_distance > 0.0, "blocked_check_distance", blocked_check_distance, "must be > 0 m");
  v.check(max_path_points >= 2, "max_path_points", max_path_points, "must be >= 2");
  v.check(overlay_refresh_cycles >= 0, "overlay_refresh_cycles", overlay_refresh_cycles, "must be >= 0 (0: never)");
}

namespace {

const GlobalPlannerConfig& checked(const GlobalPlannerConfig& cfg) {
  Validator v("global");
  cfg.validate(v);
  throw_if_invalid(v, "GlobalPlannerConfig");
  return cfg;
}

bool inside(const GridGeometry& g, const Eigen::Vector2d& p) {
  const Eigen::Vector2i c = g.cell(p.x(), p.y());
  return g.contains(c.x(), c.y());
}

bool blocks(std::uint8_t cost) { return cost == estimation::kCostInscribed || cost == estimation::kCostLethal; }

}  // namespace

GlobalPlanner::GlobalPlanner(const OccupancyGrid& static_map, const GlobalPlannerConfig& cfg)
    : cfg_(checked(cfg)),
      nf_(static_map, cfg.nf),
      path_(static_cast<std::size_t>(cfg.max_path_points)),
      replan_after_(cfg.blocked_cycles_to_replan) {}

bool GlobalPlanner::set_goal(const Eigen::Vector2d& goal_map) {
  blocked_cycles_ = 0;
  replan_after_ = cfg_.blocked_cycles_to_replan;
  path_len_ = 0;
  goal_ = goal_map;
  ++nf_version_;
  has_goal_ = nf_.compute(goal_map);
  return has_goal_;
}

void GlobalPlanner::clear_goal() {
  has_goal_ = false;
  blocked_cycles_ = 0;
  path_len_ = 0;
}

std::size_t GlobalPlanner::extract(const Eigen::Vector2d& p_robot) {
  path_len_ = nf_.extract_path(p_robot, path_);
  return path_len_;
}

bool GlobalPlanner::path_blocked(const Eigen::Vector2d& p_robot, const estimation::LocalCostmap& costmap) const {
  const GridGeometry& g = costmap.geometry;
  if (g.width <= 0 || g.height <= 0 || costmap.cost.size() != g.size()) return false;
  // Obstacles touching the robot itself are the local planner's to handle: replanning
  // cannot route around an obstacle the robot already overlaps.
  const double skip2 = cfg_.nf.robot_radius * cfg_.nf.robot_radius;
  // Only the stretch the local planner is about to drive matters: a person several
  // metres ahead will have moved by the time the robot gets there, and every
  // replan is a whole-map wavefront.
  double along = 0.0;
  for (std::size_t i = 0; i < path_len_; ++i) {
    const Eigen::Vector2d& p = path_[i];
    if (i > 0) along += (p - path_[i - 1]).norm();
    if (along > cfg_.blocked_check_distance) break;
    const Eigen::Vector2i c = g.cell(p.x(), p.y());
    if (!g.contains(c.x(), c.y())) break;  // only the part inside the window is known
    if ((p - p_robot).squaredNorm() < skip2) continue;
    if (blocks(costmap.cost[g.index(c.x(), c.y())])) return true;
  }
  return false;
}

Eigen::Vector2d GlobalPlanner::select_local_goal(const estimation::LocalCostmap& costmap) const {
  const GridGeometry& g = costmap.geometry;
  const bool clip = g.width > 0 && g.height > 0 && inside(g, path_[0]);
  double travelled = 0.0;
  for (std::size_t i = 1; i < path_len_; ++i) {
    const Eigen::Vector2d& a = path_[i - 1];
    const Eigen::Vector2d& b = path_[i];
    if (clip && !inside(g, b)) return a;
    const double seg = (b - a).norm();
    if (travelled + seg >= cfg_.lookahead) {
      const double t = seg > 0.0 ? (cfg_.lookahead - travelled) / seg : 1.0;
      const Eigen::Vector2d p = a + t * (b - a);
      return (clip && !inside(g, p)) ? a : p;
    }
    travelled += seg;
  }
  return path_[path_len_ - 1];
}

bool GlobalPlanner::replan_with(const Eigen::Vector2d& p, const estimation::LocalCostmap& costmap) {
  ++nf_version_;
  overlay_age_ = 0;
  if (nf_.compute(goal_, costmap) && extract(p) > 0) return true;
  ++failed_replans_;
  nf_.compute(goal_);
  extract(p);
  return false;
}

void GlobalPlanner::refresh_overlay(const Eigen::Vector2d& p, const estimation::LocalCostmap& costmap) {
  // The static NF first: if its path is free now, what the overlay fenced off has gone.
  ++overlay_refreshes_;
  ++nf_version_;
  nf_.compute(goal_);
  if (extract(p) > 0 && !path_blocked(p, costmap)) {
    ++overlays_cleared_;
    return;
  }
  replan_with(p, costmap);
}

GlobalPlanner::Status GlobalPlanner::update(const Pose2& X_map_base, const estimation::LocalCostmap& costmap) {
  Status st;
  const Eigen::Vector2d p = X_map_base.translation();
  st.local_goal = p;
  if (!has_goal_) {
    path_len_ = 0;
    return st;
  }
  extract(p);
  st.path_blocked = path_len_ > 0 && path_blocked(p, costmap);
  if (st.path_blocked) {
    ++blocked_cycles_;
  } else {
    blocked_cycles_ = 0;
    replan_after_ = cfg_.blocked_cycles_to_replan;
  }
  if (blocked_cycles_ >= replan_after_) {
    blocked_cycles_ = 0;
    ++replans_;
    st.replanned = true;
    if (replan_with(p, costmap)) {
      replan_after_ = cfg_.blocked_cycles_to_replan;
    } else {
      // The overlay closes every way (or covers the goal): the static plan is kept and
      // the local planner waits in front of the obstacle. Each failure doubles the wait
      // before the next attempt (up to 16×): a closed corridor would otherwise cost two
      // wavefronts every few cycles.
      replan_after_ = std::min(2 * replan_after_, 16 * cfg_.blocked_cycles_to_replan);
    }
    st.path_blocked = path_len_ > 0 && path_blocked(p, costmap);
  } else if (overlay_active() && cfg_.overlay_refresh_cycles > 0 && ++overlay_age_ >= cfg_.overlay_refresh_cycles) {
    // Only when part of what the overlay blocked has cleared: a lasting blockage costs
    // one pass over the costmap per check, not two wavefronts.
    overlay_age_ = 0;
    ++overlay_checks_;
    if (nf_.overlay_stale(costmap)) {
      st.refreshed = true;
      refresh_overlay(p, costmap);
      st.path_blocked = path_len_ > 0 && path_blocked(p, costmap);
    }
  }
  st.blocked_cycles = blocked_cycles_;
  st.path_points = path_len_;
  if (path_len_ == 0) return st;
  st.has_path = true;
  st.local_goal = select_local_goal(costmap);
  double d = nf_.value_at(p);
  if (!std::isfinite(d) && path_len_ >= 2) {
    // Robot outside the reachable set (extract_path stepped in): the entry cell's value
    // plus the step to it.
    const Eigen::Vector2i c = nf_.geometry().cell(path_[1].x(), path_[1].y());
    d = nf_.value(c.x(), c.y()) + (path_[1] - p).norm();
  }
  st.distance_to_goal = d;
  return st;
}

}  // namespace carenav::planning
