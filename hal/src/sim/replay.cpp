#include "carenav/hal/sim/replay.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace carenav::hal::sim {

void ReplayConfig::validate(Validator& v) const {
  v.check(!file.empty(), "file", "\"\"", "must name a t_s,id,x_m,y_m CSV file");
  v.check(std::isfinite(rotation_rad), "rotation_rad", rotation_rad, "must be finite");
  v.check(std::isfinite(translation.x()) && std::isfinite(translation.y()), "translation",
          std::to_string(translation.x()) + ", " + std::to_string(translation.y()), "must be finite");
  v.check(std::isfinite(time_offset_s), "time_offset_s", time_offset_s, "must be finite");
  v.check(std::isfinite(time_start_s), "time_start_s", time_start_s, "must be finite");
  v.check(radius > 0.0 && radius < 2.0, "radius", radius, "must be in (0, 2) m");
  v.check(window_s >= 0.0 && std::isfinite(window_s), "window_s", window_s, "must be >= 0 (s; 0 = every track)");
  for (std::size_t i = 0; i < ids.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      v.check(ids[i] != ids[j], "ids[" + std::to_string(i) + "]", ids[i], "must not repeat an earlier id");
    }
  }
}

ReplayTrack::ReplayTrack(const Trajectory& source, const ReplayConfig& cfg) : id_(source.id) {
  const double c = std::cos(cfg.rotation_rad), s = std::sin(cfg.rotation_rad);
  const std::size_t n = source.t.size();
  t_.resize(n);
  p_.resize(n);
  d_.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    t_[i] = source.t[i] - cfg.time_start_s + cfg.time_offset_s;
    const Eigen::Vector2d& q = source.p[i];
    p_[i] = Eigen::Vector2d(c * q.x() - s * q.y(), s * q.x() + c * q.y()) + cfg.translation;
    if (i > 0) d_[i] = d_[i - 1] + (p_[i] - p_[i - 1]).norm();
  }
  // Headings per segment; a standing segment keeps the previous (or the next) direction.
  heading_.assign(n > 1 ? n - 1 : 1, Eigen::Vector2d::UnitX());
  Eigen::Vector2d last = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Eigen::Vector2d seg = p_[i + 1] - p_[i];
    if (seg.norm() > 1e-9) last = seg.normalized();
    heading_[i] = last;
  }
  Eigen::Vector2d next = Eigen::Vector2d::UnitX();
  for (std::size_t i = heading_.size(); i-- > 0;) {
    if (heading_[i].norm() > 0.0) {
      next = heading_[i];
    } else {
      heading_[i] = next;
    }
  }
}

MotionSample ReplayTrack::at(double t_s) {
  MotionSample m;
  const std::size_t n = t_.size();
  if (t_s < t_.front() || t_s > t_.back()) {
    m.active = false;
    m.p = t_s < t_.front() ? p_.front() : p_.back();
    m.heading = t_s < t_.front() ? heading_.front() : heading_.back();
    m.distance = t_s < t_.front() ? 0.0 : d_.back();
    return m;
  }
  m.active = true;
  if (n == 1) {
    m.p = p_[0];
    m.heading = heading_[0];
    return m;
  }
  if (cursor_ + 1 >= n || t_[cursor_] > t_s) cursor_ = 0;
  while (cursor_ + 2 < n && t_s >= t_[cursor_ + 1]) ++cursor_;
  const std::size_t i = cursor_;
  const double span = t_[i + 1] - t_[i];
  const double f = std::clamp((t_s - t_[i]) / span, 0.0, 1.0);
  const Eigen::Vector2d seg = p_[i + 1] - p_[i];
  m.p = p_[i] + f * seg;
  m.v = seg / span;
  m.heading = heading_[i];
  m.distance = d_[i] + f * seg.norm();
  return m;
}

std::vector<ReplayTrack> load_replay(const ReplayConfig& cfg) {
  const std::vector<Trajectory> all = load_trajectory_csv(cfg.file);
  // Tracks overlapping [time_start_s, time_start_s + window_s] (file time), or all.
  auto in_window = [&](const Trajectory& tr) {
    return cfg.window_s <= 0.0 || tr.t.empty() ||
           (tr.t.back() >= cfg.time_start_s && tr.t.front() <= cfg.time_start_s + cfg.window_s);
  };
  std::vector<ReplayTrack> out;
  if (cfg.ids.empty()) {
    out.reserve(all.size());
    for (const auto& tr : all) {
      if (in_window(tr)) out.emplace_back(tr, cfg);
    }
    return out;
  }
  out.reserve(cfg.ids.size());
  for (const int id : cfg.ids) {
    const auto it = std::find_if(all.begin(), all.end(), [&](const Trajectory& tr) { return tr.id == id; });
    if (it == all.end()) {
      throw ConfigError(cfg.file.string() + ": ids = " + std::to_string(id) + ": no track with this id in the file");
    }
    if (in_window(*it)) out.emplace_back(*it, cfg);
  }
  return out;
}

}  // namespace carenav::hal::sim
