#include "carenav/eval/hindsight.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <unordered_map>

#include "carenav/core/angle.hpp"
#include "carenav/core/diff_drive.hpp"
#include "carenav/core/time.hpp"
#include "carenav/hal/sim/contact.hpp"
#include "carenav/hal/sim/sim_world.hpp"
#include "carenav/planning/navigation_function.hpp"

namespace carenav::eval {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Velocity levels are integers times the step; 0 is always one (v_min ≤ 0).
struct Levels {
  int lo = 0, hi = 0;   // level indices
  int max_change = 0;   // levels reachable in one primitive
};

Levels levels(double min, double max, double step, double acc, double primitive_s) {
  Levels l;
  l.lo = static_cast<int>(std::ceil(min / step - 1e-9));
  l.hi = static_cast<int>(std::floor(max / step + 1e-9));
  l.max_change = static_cast<int>(std::floor(acc * primitive_s / step + 1e-9));
  return l;
}

// The changes tried per primitive: hold, the largest, and half of it, both ways.
std::vector<int> changes(int max_change) {
  std::vector<int> c{0};
  const int half = (max_change + 1) / 2;
  for (int d : {half, max_change}) {
    if (d > 0 && std::find(c.begin(), c.end(), d) == c.end()) {
      c.push_back(d);
      c.push_back(-d);
    }
  }
  return c;
}

// Unicycle pose after `duration` with v, ω ramping linearly from (v0, w0) to (v1,
// w1) over `ramp` s starting at `elapsed` s into the ramp; fine fixed sub-steps
// (midpoint rule), the same in the search and in the path it reports.
constexpr int kSubsteps = 10;
void advance(Pose2& x, double v0, double w0, double v1, double w1, double ramp, double elapsed, double duration) {
  const double h = duration / kSubsteps;
  for (int i = 0; i < kSubsteps; ++i) {
    const double a = std::min(1.0, (elapsed + (i + 0.5) * h) / ramp);
    const double v = v0 + (v1 - v0) * a, w = w0 + (w1 - w0) * a;
    const double yaw_mid = x.yaw + 0.5 * w * h;
    x.x += v * h * std::cos(yaw_mid);
    x.y += v * h * std::sin(yaw_mid);
    x.yaw = wrap_angle(x.yaw + w * h);
  }
}

struct Node {
  Pose2 pose;
  int iv = 0, iw = 0;  // velocity levels reached at the node
  int step = 0;        // primitives from the start
  int parent = -1;
};

struct Open {
  double f, h;
  int node;
  bool operator<(const Open& o) const { return f != o.f ? f > o.f : h > o.h; }  // min-heap on (f, h)
};

class Search {
 public:
  Search(const rt::ControllerConfig& cfg, const OccupancyGrid& map, const PeopleFuture& future,
         const HindsightConfig& hc)
      : cfg_(cfg), future_(future), hc_(hc), walls_(map), nf_(map, geodesic(cfg)) {
    const auto& d = cfg.planner.dwa;
    vl_ = levels(d.v_min, d.v_max, hc.v_step, d.acc_v, hc.primitive_s);
    wl_ = levels(-d.w_max, d.w_max, hc.w_step, d.acc_w, hc.primitive_s);
    dv_ = changes(vl_.max_change);
    dw_ = changes(wl_.max_change);
    v_max_ = d.v_max;
    // Arrive a margin inside the goal region: the replay's wheels lag the ramp by a
    // physics step, and a path that only grazes the region's edge would miss it.
    tol_ = std::max(0.5 * d.goal_tolerance, d.goal_tolerance - hc.margin);
    goal_ = {cfg.goals.back().x, cfg.goals.back().y};
    radius_ = cfg.world.robot.footprint.radius;
    padded_.radius = radius_ + hc.margin;
    checks_ = static_cast<int>(std::lround(hc.primitive_s / hc.check_period_s));
    has_nf_ = nf_.compute(goal_);
    max_step_ = std::min(static_cast<int>(std::floor(cfg.duration_s / hc.primitive_s + 1e-9)),
                         (future.samples - 1) / checks_);
  }

  HindsightResult run() {
    HindsightResult r;
    Node start;
    start.pose = cfg_.start;
    nodes_.push_back(start);
    seen_.emplace(key(start), 0);
    open_.push({weight() * heuristic(start.pose), heuristic(start.pose), 0});
    while (!open_.empty()) {
      if (r.expansions >= hc_.max_expansions) {
        r.status = HindsightStatus::Budget;
        return r;
      }
      const int at = open_.top().node;
      open_.pop();
      ++r.expansions;
      if (expand(at, r)) return r;
    }
    r.status = HindsightStatus::NotFound;
    return r;
  }

 private:
  double weight() const { return hc_.heuristic_weight; }
  // Time to the goal region at full speed along the map's geodesic (walls and
  // corners counted), the straight line where the wavefront does not reach.
  double heuristic(const Pose2& x) const {
    const double straight = std::hypot(x.x - goal_.x(), x.y - goal_.y());
    const double geodesic = has_nf_ ? nf_.value_at(x.translation()) : kInf;
    return std::max(0.0, (std::isfinite(geodesic) ? std::max(geodesic, straight) : straight) - tol_) / v_max_;
  }
  static planning::NavigationFunctionConfig geodesic(const rt::ControllerConfig& cfg) {
    planning::NavigationFunctionConfig c;
    c.robot_radius = 0.5 * cfg.world.robot.footprint.inscribed_radius();  // loose: a lower bound away from walls
    c.clearance_weight = 0.0;
    return c;
  }
  bool free_at(const Pose2& x, int sample) const {
    const Eigen::Vector2d c = x.translation();
    for (int j = 0; j < future_.people; ++j) {
      if (!future_.is_active(sample, j)) continue;
      const double reach = radius_ + future_.radius[static_cast<std::size_t>(j)] + hc_.margin;
      if ((future_.at(sample, j) - c).squaredNorm() < reach * reach) return false;
    }
    return !walls_.in_contact(padded_, x);
  }
  std::uint64_t key(const Node& n) const {
    const auto q = [](double v, double res) { return static_cast<std::int64_t>(std::floor(v / res)); };
    const double two_pi = 2.0 * M_PI;
    const std::int64_t yb = q(wrap_angle(n.pose.yaw) + M_PI, two_pi / hc_.yaw_bins) % hc_.yaw_bins;
    std::uint64_t k = static_cast<std::uint64_t>(q(n.pose.x, hc_.xy_resolution) + 8192) & 0x3fff;
    k = (k << 14) | (static_cast<std::uint64_t>(q(n.pose.y, hc_.xy_resolution) + 8192) & 0x3fff);
    k = (k << 7) | static_cast<std::uint64_t>(yb & 0x7f);
    k = (k << 6) | static_cast<std::uint64_t>((n.iv - vl_.lo) & 0x3f);
    k = (k << 7) | static_cast<std::uint64_t>((n.iw - wl_.lo) & 0x7f);
    return (k << 16) | static_cast<std::uint64_t>(n.step & 0xffff);
  }

  // Expands node `at`; true when a successor reached the goal (r filled).
  bool expand(int at, HindsightResult& r) {
    const Node from = nodes_[static_cast<std::size_t>(at)];
    if (from.step >= max_step_) return false;
    const double v0 = from.iv * hc_.v_step, w0 = from.iw * hc_.w_step;
    for (int dv : dv_) {
      const int iv = from.iv + dv;
      if (iv < vl_.lo || iv > vl_.hi) continue;
      for (int dw : dw_) {
        const int iw = from.iw + dw;
        if (iw < wl_.lo || iw > wl_.hi) continue;
        const double v1 = iv * hc_.v_step, w1 = iw * hc_.w_step;
        Pose2 x = from.pose;
        bool ok = true, arrived = false;
        int n = 1;
        for (; n <= checks_; ++n) {
          advance(x, v0, w0, v1, w1, hc_.primitive_s, (n - 1) * hc_.check_period_s, hc_.check_period_s);
          if (!free_at(x, from.step * checks_ + n)) {
            ok = false;
            break;
          }
          if (std::hypot(x.x - goal_.x(), x.y - goal_.y()) <= tol_) {
            arrived = true;
            break;
          }
        }
        if (!ok) continue;
        Node next{x, iv, iw, from.step + 1, at};
        if (arrived) {
          nodes_.push_back(next);
          finish(static_cast<int>(nodes_.size()) - 1, r);
          return true;
        }
        const auto [it, inserted] = seen_.emplace(key(next), static_cast<int>(nodes_.size()));
        if (!inserted) continue;
        nodes_.push_back(next);
        const double h = heuristic(x);
        open_.push({next.step * hc_.primitive_s + weight() * h, h, static_cast<int>(nodes_.size()) - 1});
      }
    }
    return false;
  }

  void finish(int last, HindsightResult& r) const {
    std::vector<int> chain;
    for (int i = last; i > 0; i = nodes_[static_cast<std::size_t>(i)].parent) chain.push_back(i);
    std::reverse(chain.begin(), chain.end());
    Pose2 x = cfg_.start;
    double v0 = 0.0, w0 = 0.0;
    r.path.push_back(x);
    for (int i : chain) {
      const Node& n = nodes_[static_cast<std::size_t>(i)];
      const HindsightCommand c{n.iv * hc_.v_step, n.iw * hc_.w_step};
      r.commands.push_back(c);
      for (int k = 0; k < checks_; ++k) {
        advance(x, v0, w0, c.v, c.w, hc_.primitive_s, k * hc_.check_period_s, hc_.check_period_s);
        r.path.push_back(x);
        if (i == last && std::hypot(x.x - goal_.x(), x.y - goal_.y()) <= tol_) break;  // where the search stopped
      }
      v0 = c.v;
      w0 = c.w;
    }
    r.status = HindsightStatus::Avoidable;  // until the replay says otherwise
    r.arrival_s = static_cast<double>(r.path.size() - 1) * hc_.check_period_s;
  }

  const rt::ControllerConfig& cfg_;
  const PeopleFuture& future_;
  const HindsightConfig& hc_;
  hal::sim::WallContact walls_;
  planning::NavigationFunction nf_;
  bool has_nf_ = false;
  Footprint padded_;
  Levels vl_, wl_;
  std::vector<int> dv_, dw_;
  double v_max_ = 0.0, tol_ = 0.0, radius_ = 0.0;
  Eigen::Vector2d goal_ = Eigen::Vector2d::Zero();
  int checks_ = 1, max_step_ = 0;
  std::vector<Node> nodes_;
  std::unordered_map<std::uint64_t, int> seen_;
  std::priority_queue<Open> open_;
};

std::string robot_dependence(const hal::sim::WorldConfig& w) {
  for (std::size_t i = 0; i < w.walkers.size(); ++i) {
    if (w.walkers[i].trigger_distance > 0.0) {
      return "walker " + std::to_string(i) + " waits for the robot (trigger_distance " +
             std::to_string(w.walkers[i].trigger_distance) + " m)";
    }
  }
  if (w.crowd.sees_robot && !w.crowd.agents.empty()) return "the crowd sees the robot (crowd.sees_robot)";
  return {};
}

}  // namespace

const char* to_string(HindsightStatus s) {
  switch (s) {
    case HindsightStatus::Avoidable: return "avoidable";
    case HindsightStatus::ReplayFailed: return "replay_failed";
    case HindsightStatus::NotFound: return "not_found";
    case HindsightStatus::Budget: return "budget";
    case HindsightStatus::NotApplicable: return "not_applicable";
  }
  return "?";
}

void HindsightConfig::validate(Validator& v) const {
  v.check(primitive_s > 0.0 && primitive_s <= 2.0, "primitive_s", primitive_s, "must be in (0, 2] s");
  v.check(check_period_s > 0.0, "check_period_s", check_period_s, "must be > 0");
  if (primitive_s > 0.0 && check_period_s > 0.0) {
    const double n = primitive_s / check_period_s;
    v.check(std::abs(n - std::round(n)) < 1e-9 && n >= 1.0, "primitive_s", primitive_s,
            "must be a whole multiple of check_period_s");
  }
  v.check(v_step > 0.0, "v_step", v_step, "must be > 0");
  v.check(w_step > 0.0, "w_step", w_step, "must be > 0");
  v.check(margin >= 0.0 && margin < 1.0, "margin", margin, "must be in [0, 1) m");
  v.check(xy_resolution > 0.0, "xy_resolution", xy_resolution, "must be > 0");
  v.check(yaw_bins >= 4 && yaw_bins <= 128, "yaw_bins", yaw_bins, "must be in [4, 128]");
  v.check(heuristic_weight >= 1.0, "heuristic_weight", heuristic_weight, "must be >= 1");
  v.check(max_expansions > 0, "max_expansions", max_expansions, "must be > 0");
  v.check(retry_heuristic_weight == 0.0 || retry_heuristic_weight >= 1.0, "retry_heuristic_weight",
          retry_heuristic_weight, "must be 0 (no retry) or >= 1");
}

PeopleFuture record_people_future(const rt::ControllerConfig& cfg, const OccupancyGrid& map, double period_s) {
  PeopleFuture f;
  f.period_s = period_s;
  f.robot_dependent = robot_dependence(cfg.world);
  if (!f.robot_dependent.empty()) return f;
  hal::sim::SimWorld world(map, cfg.world, cfg.start, cfg.seed);
  f.samples = static_cast<int>(std::floor(cfg.duration_s / period_s + 1e-9)) + 1;
  const auto first = world.people();
  f.people = static_cast<int>(first.size());
  for (const auto& p : first) f.radius.push_back(p.radius);
  f.position.reserve(static_cast<std::size_t>(f.samples * f.people));
  f.active.reserve(f.position.capacity());
  for (int s = 0; s < f.samples; ++s) {
    if (s > 0) world.step(from_seconds(s * period_s) - world.now());  // no drift: step to the exact time
    for (const auto& p : world.people()) {
      f.position.push_back(p.p_map);
      f.active.push_back(p.active ? 1 : 0);
    }
  }
  return f;
}

HindsightResult search_hindsight(const rt::ControllerConfig& cfg, const OccupancyGrid& map, const PeopleFuture& future,
                                 const HindsightConfig& hc) {
  Validator v("hindsight");
  hc.validate(v);
  throw_if_invalid(v, "carenav-eval hindsight");
  HindsightResult r;
  if (!future.robot_dependent.empty()) {
    r.detail = future.robot_dependent;
    return r;
  }
  if (cfg.goals.size() != 1 || cfg.patrol) {
    r.detail = "the episode has " + std::to_string(cfg.goals.size()) + " goals" + (cfg.patrol ? " (patrol)" : "") +
               "; the bound needs exactly one";
    return r;
  }
  if (std::abs(future.period_s - hc.check_period_s) > 1e-12) {
    throw ConfigError("carenav-eval hindsight: people recorded every " + std::to_string(future.period_s) +
                      " s, checks every " + std::to_string(hc.check_period_s) + " s: they must be equal");
  }
  r = Search(cfg, map, future, hc).run();
  if (r.status == HindsightStatus::Budget && hc.retry_heuristic_weight > hc.heuristic_weight) {
    HindsightConfig greedy = hc;  // a greedier search finds paths the first one had no budget for
    greedy.heuristic_weight = hc.retry_heuristic_weight;
    const std::size_t first = r.expansions;
    r = Search(cfg, map, future, greedy).run();
    r.expansions += first;
  }
  if (r.status == HindsightStatus::Avoidable && !replay_hindsight(cfg, map, hc, r.commands, r)) {
    r.status = HindsightStatus::ReplayFailed;
  }
  return r;
}

bool replay_hindsight(const rt::ControllerConfig& cfg, const OccupancyGrid& map, const HindsightConfig& hc,
                      const std::vector<HindsightCommand>& commands, HindsightResult& out) {
  hal::sim::SimWorld world(map, cfg.world, cfg.start, cfg.seed);
  const double dt = 1.0 / cfg.runtime.physics_rate_hz;
  const Eigen::Vector2d goal(cfg.goals.back().x, cfg.goals.back().y);
  const double tol = cfg.planner.dwa.goal_tolerance;
  // One more primitive holding the last command: the wheels lag the ramp by a step.
  const double end_s = (static_cast<double>(commands.size()) + 1.0) * hc.primitive_s;
  const auto steps = static_cast<std::int64_t>(std::ceil(end_s / dt));
  for (std::int64_t k = 1; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    const auto p = static_cast<std::size_t>(std::floor(t / hc.primitive_s));
    Twist2 cmd;
    if (p < commands.size()) {
      const HindsightCommand prev = p == 0 ? HindsightCommand{} : commands[p - 1];
      const double a = std::min(1.0, (t - static_cast<double>(p) * hc.primitive_s) / hc.primitive_s);
      cmd = {prev.v + (commands[p].v - prev.v) * a, prev.w + (commands[p].w - prev.w) * a};
    } else if (!commands.empty()) {
      cmd = {commands.back().v, commands.back().w};
    }
    world.set_wheel_command(twist_to_wheels(cmd, cfg.world.robot.wheels));
    world.step(from_seconds(t) - world.now());
    out.min_gap_m = world.min_person_distance();
    if (world.collision_count() > 0) {
      const auto& e = world.collisions().front();
      out.detail = std::string(e.kind == hal::sim::CollisionKind::Person ? "person " + std::to_string(e.person_id)
                                                                         : std::string("a wall")) +
                   " touched at " + std::to_string(to_seconds(e.t)) + " s";
      out.arrival_s = to_seconds(world.now());
      return false;
    }
    if ((world.robot_pose().translation() - goal).norm() <= tol) {
      out.arrival_s = to_seconds(world.now());
      return true;
    }
  }
  out.arrival_s = to_seconds(world.now());
  out.detail = "the replay did not reach the goal";
  return false;
}

}  // namespace carenav::eval
