#include "explain_frames.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "plot_canvas.hpp"

namespace carenav::eval {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// BGR
const cv::Scalar kPath(200, 60, 20), kRobot(170, 40, 10), kPerson(40, 140, 240), kNearest(30, 30, 220),
    kBest(40, 170, 40), kGoal(30, 160, 30), kText(0, 0, 0), kTrail(190, 215, 235);
}  // namespace

Eigen::Vector2d EpisodeView::person_velocity(std::size_t i, std::size_t k) const {
  const std::size_t n = samples();
  const bool here = person(i, k).allFinite();
  const bool before = k > 0 && person(i, k - 1).allFinite();
  const bool after = k + 1 < n && person(i, k + 1).allFinite();
  if (!here) return {kNaN, kNaN};
  const std::size_t a = before ? k - 1 : k, b = after ? k + 1 : k;
  if (a == b) return Eigen::Vector2d::Zero();
  return (person(i, b) - person(i, a)) / (time(b) - time(a));
}

std::pair<int, double> EpisodeView::nearest(std::size_t k) const {
  int who = -1;
  double best = kNaN;
  for (std::size_t i = 0; i < people(); ++i) {
    const Eigen::Vector2d p = person(i, k);
    if (!p.allFinite()) continue;
    const double d = (p - robot(k).translation()).norm() - person_radius(i) - robot_radius;
    if (who < 0 || d < best) {
      who = static_cast<int>(i);
      best = d;
    }
  }
  return {who, best};
}

std::size_t EpisodeView::sample_at(double t) const {
  const auto& times = result->recording.times;
  const auto it = std::upper_bound(times.begin(), times.end(), from_seconds(t) + 1000);  // 1 µs slack
  return it == times.begin() ? 0 : static_cast<std::size_t>(it - times.begin()) - 1;
}

const PlannerCycle* latest_cycle(const std::vector<PlannerCycle>& cycles, double t) {
  const auto it = std::upper_bound(cycles.begin(), cycles.end(), t + 1e-6,
                                   [](double v, const PlannerCycle& c) { return v < c.t_s; });
  return it == cycles.begin() ? nullptr : &*(it - 1);
}

bool write_frames(const OccupancyGrid& map, const EpisodeView& ev, const std::vector<PlannerCycle>& cycles,
                  const std::vector<double>& times, const std::filesystem::path& dir, std::size_t& written,
                  std::string& error) {
  written = 0;
  if (ev.samples() == 0) return true;
  // The window: the robot's whole path, start and goal, 3 m around.
  Eigen::Vector2d lo = ev.start.cwiseMin(ev.goal), hi = ev.start.cwiseMax(ev.goal);
  for (std::size_t k = 0; k <= ev.last; ++k) {
    lo = lo.cwiseMin(ev.robot(k).translation());
    hi = hi.cwiseMax(ev.robot(k).translation());
  }
  lo -= Eigen::Vector2d(3.0, 3.0);
  hi += Eigen::Vector2d(3.0, 3.0);
  const Canvas base = draw_map(map, 900, lo, hi);
  const double ppm = base.ppm();
  const int title_h = 48;
  const int thick = std::max(1, static_cast<int>(std::lround(ppm * 0.03)));
  const bool collided = ev.result->outcome == rt::Outcome::Collision && !ev.result->collisions.empty();

  for (const double t : times) {
    const std::size_t k = std::min(ev.sample_at(t), ev.last);
    Canvas c = base;
    c.img = base.img.clone();
    // People's last 2 s, faint, then the robot's path so far.
    for (std::size_t i = 0; i < ev.people(); ++i) {
      for (std::size_t j = k; j > 0 && ev.time(k) - ev.time(j - 1) <= 2.0 + 1e-9; --j) {
        const Eigen::Vector2d a = ev.person(i, j - 1), b = ev.person(i, j);
        if (a.allFinite() && b.allFinite()) cv::line(c.img, c.px(a.x(), a.y()), c.px(b.x(), b.y()), kTrail, thick, cv::LINE_AA);
      }
    }
    for (std::size_t j = 1; j <= k; ++j) {
      const Pose2 &a = ev.robot(j - 1), &b = ev.robot(j);
      cv::line(c.img, c.px(a.x, a.y), c.px(b.x, b.y), kPath, thick, cv::LINE_AA);
    }
    cv::circle(c.img, c.px(ev.start.x(), ev.start.y()), 6, kText, 1, cv::LINE_AA);
    cv::drawMarker(c.img, c.px(ev.goal.x(), ev.goal.y()), kGoal, cv::MARKER_STAR, 18, 2, cv::LINE_AA);
    // The planner's chosen trajectory of the latest cycle.
    const PlannerCycle* cyc = latest_cycle(cycles, ev.time(k));
    if (cyc != nullptr) {
      for (std::size_t j = 1; j < cyc->best.size(); ++j) {
        const Eigen::Vector2d a = cyc->best[j - 1], b = cyc->best[j];
        if (a.allFinite() && b.allFinite()) {
          cv::line(c.img, c.px(a.x(), a.y()), c.px(b.x(), b.y()), kBest, thick + 1, cv::LINE_AA);
        }
      }
    }
    // The robot's footprint and heading.
    const Pose2& X = ev.robot(k);
    if (ev.footprint.is_disc()) {
      cv::circle(c.img, c.px(X.x, X.y), static_cast<int>(std::lround(ev.footprint.radius * ppm)), kRobot, thick + 1,
                 cv::LINE_AA);
    } else {
      std::vector<cv::Point> poly;
      for (const auto& v : ev.footprint.polygon) {
        const Pose2 q = X.compose(Pose2{v.x(), v.y(), 0.0});
        poly.push_back(c.px(q.x, q.y));
      }
      cv::polylines(c.img, poly, true, kRobot, thick + 1, cv::LINE_AA);
    }
    const double r = ev.footprint.radius;
    cv::line(c.img, c.px(X.x, X.y), c.px(X.x + r * std::cos(X.yaw), X.y + r * std::sin(X.yaw)), kRobot, thick + 1,
             cv::LINE_AA);
    // People: body disc, 1 s velocity arrow, id; the nearest in red.
    const auto [who, dist] = ev.nearest(k);
    for (std::size_t i = 0; i < ev.people(); ++i) {
      const Eigen::Vector2d p = ev.person(i, k);
      if (!p.allFinite()) continue;
      const cv::Scalar col = static_cast<int>(i) == who ? kNearest : kPerson;
      cv::circle(c.img, c.px(p.x(), p.y()), std::max(2, static_cast<int>(std::lround(ev.person_radius(i) * ppm))), col,
                 cv::FILLED, cv::LINE_AA);
      const Eigen::Vector2d v = ev.person_velocity(i, k);
      if (v.allFinite() && v.norm() > 0.05) {
        cv::arrowedLine(c.img, c.px(p.x(), p.y()), c.px(p.x() + v.x(), p.y() + v.y()), col, thick + 1, cv::LINE_AA, 0,
                        0.2);
      }
      cv::putText(c.img, std::to_string(i + 1), c.px(p.x() + 0.3, p.y() + 0.3), cv::FONT_HERSHEY_SIMPLEX, 0.4, kText,
                  1, cv::LINE_AA);
    }
    if (collided && k == ev.last) {
      const auto& e = ev.result->collisions.front();
      cv::drawMarker(c.img, c.px(e.X_map_base.x, e.X_map_base.y), outcome_colour(ev.metrics.outcome),
                     cv::MARKER_TILTED_CROSS, 28, 3, cv::LINE_AA);
    }
    // Title: time, outcome, nearest person; second line: the planner and a key.
    cv::Mat img(c.img.rows + title_h, std::max(c.img.cols, 860), CV_8UC3, cv::Scalar(255, 255, 255));
    c.img.copyTo(img(cv::Rect(0, title_h, c.img.cols, c.img.rows)));
    char line[256];
    std::snprintf(line, sizeof line, "t = %.2f s   outcome: %s at %.2f s   nearest person: %s", ev.time(k),
                  to_string(ev.metrics.outcome), ev.metrics.sim_time_s,
                  who < 0 ? "none"
                          : (std::to_string(who + 1) + " at " + [&] {
                              char b[32];
                              std::snprintf(b, sizeof b, "%.2f m", dist);
                              return std::string(b);
                            }()).c_str());
    cv::putText(img, line, {6, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kText, 1, cv::LINE_AA);
    std::snprintf(line, sizeof line, "robot v %.2f m/s   planner: %s, cmd v %.2f w %.2f   (green: chosen trajectory)",
                  ev.robot_speed(k), cyc ? cyc->status.c_str() : "-", cyc ? cyc->v : 0.0, cyc ? cyc->w : 0.0);
    cv::putText(img, line, {6, 40}, cv::FONT_HERSHEY_SIMPLEX, 0.45, kText, 1, cv::LINE_AA);
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04zu.png", written);
    if (!write_png(img, dir / name, error)) return false;
    ++written;
  }
  return true;
}

}  // namespace carenav::eval
