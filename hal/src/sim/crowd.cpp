#include "carenav/hal/sim/crowd.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include <opencv2/imgproc.hpp>

namespace carenav::hal::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

bool finite(const Eigen::Vector2d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

std::string point_text(const Eigen::Vector2d& p) {
  return "[" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + "]";
}

}  // namespace

void CrowdAgentConfig::validate(Validator& v) const {
  v.check(finite(start), "start", point_text(start), "must be finite");
  v.check(finite(goal), "goal", point_text(goal), "must be finite");
  v.check(speed > 0.0 && speed < 10.0, "speed", speed, "must be in (0, 10) m/s");
  v.check(radius > 0.0 && radius < 2.0, "radius", radius, "must be in (0, 2) m");
  v.check(start_delay_s >= 0.0 && std::isfinite(start_delay_s), "start_delay_s", start_delay_s, "must be >= 0 (s)");
}

void CrowdConfig::validate(Validator& v) const {
  for (std::size_t i = 0; i < agents.size(); ++i) v.nested("agents[" + std::to_string(i) + "]", agents[i]);
  v.check(relaxation_time_s > 0.0 && relaxation_time_s < 100.0, "relaxation_time_s", relaxation_time_s,
          "must be in (0, 100) s");
  v.check(repulsion_strength >= 0.0 && repulsion_strength < 1e4, "repulsion.strength", repulsion_strength,
          "must be in [0, 1e4) m²/s²");
  v.check(repulsion_range > 0.0 && repulsion_range < 100.0, "repulsion.range", repulsion_range, "must be in (0, 100) m");
  v.check(repulsion_step_s >= 0.0 && repulsion_step_s < 100.0, "repulsion.step_s", repulsion_step_s,
          "must be in [0, 100) s");
  v.check(wall_strength >= 0.0 && wall_strength < 1e4, "wall_repulsion.strength", wall_strength,
          "must be in [0, 1e4) m²/s²");
  v.check(wall_range > 0.0 && wall_range < 100.0, "wall_repulsion.range", wall_range, "must be in (0, 100) m");
  v.check(max_speed_factor >= 1.0 && max_speed_factor < 10.0, "max_speed_factor", max_speed_factor,
          "must be in [1, 10)");
  v.check(field_of_view_deg > 0.0 && field_of_view_deg <= 360.0, "field_of_view_deg", field_of_view_deg,
          "must be in (0, 360] deg");
  v.check(out_of_view_factor >= 0.0 && out_of_view_factor <= 1.0, "out_of_view_factor", out_of_view_factor,
          "must be in [0, 1]");
  v.check(goal_tolerance > 0.0 && goal_tolerance < 100.0, "goal_tolerance", goal_tolerance, "must be in (0, 100) m");
  v.check(time_step_s >= 1e-4 && time_step_s <= 0.1, "time_step_s", time_step_s, "must be in [0.0001, 0.1] s");
}

SocialForceCrowd::SocialForceCrowd(const CrowdConfig& cfg, const OccupancyGrid& map)
    : cfg_(cfg),
      h_ns_(std::max<TimeNs>(1, from_seconds(cfg.time_step_s))),
      h_(to_seconds(h_ns_)),
      cos_half_fov_(std::cos(0.5 * cfg.field_of_view_deg * kDegToRad)),
      geometry_(map.geometry) {
  agents_.resize(cfg_.agents.size());
  accel_.assign(cfg_.agents.size(), Eigen::Vector2d::Zero());
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    const CrowdAgentConfig& c = cfg_.agents[i];
    Agent& a = agents_[i];
    a.p = c.start;
    a.target = c.goal;
    a.last_leg = c.then == CrowdGoalAction::Stop;
    if ((c.goal - c.start).norm() > 0.0) a.heading = (c.goal - c.start).normalized();
  }
  if (agents_.empty() || geometry_.size() == 0 || map.cells.size() != geometry_.size()) return;

  // Wall field, once: Euclidean distance from each cell centre to the nearest
  // occupied cell centre, minus half a cell (≈ to its boundary), and its gradient.
  cv::Mat src(geometry_.height, geometry_.width, CV_8UC1);
  for (int y = 0; y < geometry_.height; ++y) {
    for (int x = 0; x < geometry_.width; ++x) {
      const bool occ = map.cells[geometry_.index(x, y)] == kCellOccupied;
      has_walls_ = has_walls_ || occ;
      src.at<std::uint8_t>(y, x) = occ ? 0 : 255;
    }
  }
  if (!has_walls_) return;
  cv::Mat dist;
  cv::distanceTransform(src, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  const double res = geometry_.resolution;
  wall_d_.resize(geometry_.size());
  wall_gx_.resize(geometry_.size());
  wall_gy_.resize(geometry_.size());
  auto d_at = [&](int x, int y) {
    x = std::clamp(x, 0, geometry_.width - 1);
    y = std::clamp(y, 0, geometry_.height - 1);
    return static_cast<double>(dist.at<float>(y, x));
  };
  for (int y = 0; y < geometry_.height; ++y) {
    for (int x = 0; x < geometry_.width; ++x) {
      const std::size_t k = geometry_.index(x, y);
      wall_d_[k] = static_cast<float>(std::max(0.0, (d_at(x, y) - 0.5) * res));
      const int xl = std::max(x - 1, 0), xh = std::min(x + 1, geometry_.width - 1);
      const int yl = std::max(y - 1, 0), yh = std::min(y + 1, geometry_.height - 1);
      const double gx = xh > xl ? (d_at(xh, y) - d_at(xl, y)) / (xh - xl) : 0.0;
      const double gy = yh > yl ? (d_at(x, yh) - d_at(x, yl)) / (yh - yl) : 0.0;
      wall_gx_[k] = static_cast<float>(gx);
      wall_gy_[k] = static_cast<float>(gy);
    }
  }
}

bool SocialForceCrowd::wall_lookup(const Eigen::Vector2d& p, double& d, Eigen::Vector2d& grad) const {
  if (!has_walls_) return false;
  // Cell-centre coordinates; bilinear between the four surrounding centres.
  const double gx = (p.x() - geometry_.origin_x) / geometry_.resolution - 0.5;
  const double gy = (p.y() - geometry_.origin_y) / geometry_.resolution - 0.5;
  if (!(gx >= -0.5 && gy >= -0.5 && gx <= geometry_.width - 0.5 && gy <= geometry_.height - 0.5)) return false;
  const int x0 = static_cast<int>(std::floor(gx)), y0 = static_cast<int>(std::floor(gy));
  const double fx = gx - x0, fy = gy - y0;
  const int xa = std::clamp(x0, 0, geometry_.width - 1), xb = std::clamp(x0 + 1, 0, geometry_.width - 1);
  const int ya = std::clamp(y0, 0, geometry_.height - 1), yb = std::clamp(y0 + 1, 0, geometry_.height - 1);
  const std::size_t k00 = geometry_.index(xa, ya), k10 = geometry_.index(xb, ya);
  const std::size_t k01 = geometry_.index(xa, yb), k11 = geometry_.index(xb, yb);
  auto lerp2 = [&](const std::vector<float>& f) {
    const double a = (1.0 - fx) * static_cast<double>(f[k00]) + fx * static_cast<double>(f[k10]);
    const double b = (1.0 - fx) * static_cast<double>(f[k01]) + fx * static_cast<double>(f[k11]);
    return (1.0 - fy) * a + fy * b;
  };
  d = lerp2(wall_d_);
  grad = {lerp2(wall_gx_), lerp2(wall_gy_)};
  const double n = grad.norm();
  if (n < 1e-9) return false;
  grad /= n;
  return true;
}

double SocialForceCrowd::wall_distance(const Eigen::Vector2d& p) const {
  double d = 0.0;
  Eigen::Vector2d g;
  return wall_lookup(p, d, g) ? d : std::numeric_limits<double>::infinity();
}

Eigen::Vector2d SocialForceCrowd::wall_force(const Eigen::Vector2d& p, double radius) const {
  double d = 0.0;
  Eigen::Vector2d g;
  if (!wall_lookup(p, d, g)) return Eigen::Vector2d::Zero();
  d -= radius;  // to the body's surface
  if (d > 30.0 * cfg_.wall_range) return Eigen::Vector2d::Zero();
  // −∇U with U = U0 exp(−d/R): magnitude U0/R exp(−d/R), pointing away from the wall.
  return (cfg_.wall_strength / cfg_.wall_range) * std::exp(-d / cfg_.wall_range) * g;
}

Eigen::Vector2d SocialForceCrowd::repulsion(const Eigen::Vector2d& p_a, const Eigen::Vector2d& p_b,
                                            const Eigen::Vector2d& v_b, double radii) const {
  // Helbing & Molnár (1995), eq. (4): V(b) = V0 exp(−b/σ), where b is the semi-minor
  // axis of the ellipse with foci at b's position and where b will be after Δt:
  // 2b = sqrt((|r| + |r − s e_b|)² − s²), r = p_a − p_b, s e_b = v_b Δt.
  // Force on a: −∇_r V = V0/σ exp(−b/σ) ∇_r b, ∇_r b = (|r| + |u|)(r̂ + û) / (4b), u = r − s e_b.
  // Bodies: b less the radii in the exponential (the gradient is unchanged).
  const Eigen::Vector2d r = p_a - p_b;
  const double nr = r.norm();
  const Eigen::Vector2d step = cfg_.repulsion_step_s * v_b;
  const double s = step.norm();
  // b >= |r| − s (when |r| >= s): beyond 20 σ the force is below 2e-9 V0/σ.
  if (nr < 1e-9 || nr - s - radii > 20.0 * cfg_.repulsion_range) return Eigen::Vector2d::Zero();
  const Eigen::Vector2d u = r - step;
  const double nu = u.norm();
  const double sum = nr + nu;
  const double b = 0.5 * std::sqrt(std::max(0.0, sum * sum - s * s));
  if (b < 1e-9 || nu < 1e-9) return Eigen::Vector2d::Zero();  // a on the segment: no defined direction
  const Eigen::Vector2d grad_b = (sum / (4.0 * b)) * (r / nr + u / nu);
  return (cfg_.repulsion_strength / cfg_.repulsion_range) * std::exp(-(b - radii) / cfg_.repulsion_range) * grad_b;
}

void SocialForceCrowd::step_once(const Eigen::Vector2d& robot_p, const Eigen::Vector2d& robot_v,
                                 double robot_radius) {
  const double t = to_seconds(t_);
  const std::size_t n = agents_.size();
  // Forces from the state at t for everyone first, then the update: the order of the agents does not matter.
  for (std::size_t i = 0; i < n; ++i) {
    const CrowdAgentConfig& c = cfg_.agents[i];
    Agent& a = agents_[i];
    if (t < c.start_delay_s) {
      accel_[i].setZero();
      continue;
    }
    const Eigen::Vector2d to_target = a.target - a.p;
    const double dist = to_target.norm();
    const Eigen::Vector2d e = dist > 1e-9 ? Eigen::Vector2d(to_target / dist) : a.heading;
    const double v_pref = a.last_leg ? std::min(c.speed, dist / cfg_.relaxation_time_s) : c.speed;
    Eigen::Vector2d acc = (v_pref * e - a.v) / cfg_.relaxation_time_s;
    auto add_weighted = [&](const Eigen::Vector2d& f) {
      // Forces from behind (outside the field of view) count less.
      const double w = e.dot(-f) >= f.norm() * cos_half_fov_ ? 1.0 : cfg_.out_of_view_factor;
      acc += w * f;
    };
    for (std::size_t j = 0; j < n; ++j) {
      if (j != i) add_weighted(repulsion(a.p, agents_[j].p, agents_[j].v, c.radius + cfg_.agents[j].radius));
    }
    if (cfg_.sees_robot) add_weighted(repulsion(a.p, robot_p, robot_v, c.radius + robot_radius));
    acc += wall_force(a.p, c.radius);
    accel_[i] = acc;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const CrowdAgentConfig& c = cfg_.agents[i];
    Agent& a = agents_[i];
    if (t < c.start_delay_s) continue;
    // Semi-implicit Euler: the new velocity (capped) moves the position.
    a.v += h_ * accel_[i];
    const double v_max = cfg_.max_speed_factor * c.speed;
    const double speed = a.v.norm();
    if (speed > v_max) a.v *= v_max / speed;
    a.p += h_ * a.v;
    a.distance += h_ * a.v.norm();
    if (a.v.norm() > 0.05) a.heading = a.v.normalized();
    if ((a.target - a.p).norm() < cfg_.goal_tolerance && !a.last_leg) {
      a.to_goal = !a.to_goal;
      a.target = a.to_goal ? c.goal : c.start;
      a.last_leg = c.then == CrowdGoalAction::Return;
    }
  }
  t_ += h_ns_;
}

void SocialForceCrowd::advance_to(TimeNs t, const Eigen::Vector2d& robot_p, const Eigen::Vector2d& robot_v,
                                  double robot_radius) {
  if (agents_.empty()) return;
  while (t_ + h_ns_ <= t) step_once(robot_p, robot_v, robot_radius);
}

MotionSample SocialForceCrowd::at(std::size_t i, TimeNs t) const {
  const Agent& a = agents_[i];
  const double dt = std::clamp(to_seconds(t - t_), 0.0, h_);
  MotionSample m;
  m.p = a.p + dt * a.v;
  m.v = a.v;
  m.heading = a.heading;
  m.distance = a.distance + dt * a.v.norm();
  m.active = true;
  return m;
}

}  // namespace carenav::hal::sim
