#include "carenav/estimation/people/nn_kalman_tracker.hpp"

#include <cmath>

namespace carenav::estimation::people {
namespace {
NnKalmanConfig validated(const NnKalmanConfig& c) {
  Validator v;
  c.validate(v);
  throw_if_invalid(v, "people.nn");
  return c;
}
// Cost of a refused pair: above any gated cost, finite for the solver.
constexpr double kRefused = 1e9;
}  // namespace

void NnKalmanConfig::validate(Validator& v) const {
  v.check(std::isfinite(process_noise) && process_noise > 0.0, "process_noise", process_noise, "must be > 0");
  v.check(std::isfinite(gate) && gate > 0.0 && gate < 1e6, "gate", gate, "must be in (0, 1e6)");
  v.check(std::isfinite(birth_velocity_sigma) && birth_velocity_sigma > 0.0, "birth_velocity_sigma",
          birth_velocity_sigma, "must be > 0");
  v.check(min_hits >= 1, "min_hits", min_hits, "must be >= 1");
  v.check(max_misses >= 0, "max_misses", max_misses, "must be >= 0");
  v.check(max_tracks >= 1 && max_tracks <= 4096, "max_tracks", max_tracks, "must be in [1, 4096]");
  v.check(max_detections >= 1 && max_detections <= 4096, "max_detections", max_detections, "must be in [1, 4096]");
  v.check(std::isfinite(min_variance) && min_variance > 0.0, "min_variance", min_variance, "must be > 0");
}

NnKalmanTracker::NnKalmanTracker(const NnKalmanConfig& config)
    : config_(validated(config)),
      filters_(static_cast<std::size_t>(config.max_tracks)),
      solver_(static_cast<std::size_t>(config.max_tracks), static_cast<std::size_t>(config.max_detections)),
      cost_(static_cast<std::size_t>(config.max_tracks) * static_cast<std::size_t>(config.max_detections)),
      assignment_(static_cast<std::size_t>(config.max_tracks)),
      det_used_(static_cast<std::size_t>(config.max_detections)),
      out_(static_cast<std::size_t>(config.max_tracks)) {}

void NnKalmanTracker::reset() {
  count_ = 0;
  out_count_ = 0;
  next_label_ = 1;
  stats_ = {};
}

std::span<const PersonTrack> NnKalmanTracker::step(double dt, std::span<const Measurement> detections) {
  ++stats_.steps;
  std::size_t nd = detections.size();
  if (nd > det_used_.size()) {
    stats_.detections_dropped += nd - det_used_.size();
    nd = det_used_.size();
  }
  Matrix4 fallback = Matrix4::Identity();
  if (dt > 0.0 && std::isfinite(dt)) {
    const Matrix4 Q = cv_process_noise(dt, config_.process_noise);
    for (std::size_t i = 0; i < count_; ++i) cv_predict(filters_[i].x, filters_[i].P, dt, Q);
  }
  // Gated Mahalanobis costs, tracks × detections.
  for (std::size_t i = 0; i < count_; ++i) {
    const Filter& f = filters_[i];
    for (std::size_t j = 0; j < nd; ++j) {
      const Measurement& z = detections[j];
      double c = kRefused;
      const Eigen::Vector2d dz = z.z - f.x.head<2>();
      const Eigen::Matrix2d S = f.P.topLeftCorner<2, 2>() + z.R;
      const double det = S.determinant();
      if (dz.allFinite() && det > 0.0 && std::isfinite(det)) {
        const double d2 = dz.dot(S.inverse() * dz);
        if (d2 <= config_.gate) c = d2;
      }
      cost_[i * nd + j] = c;
    }
  }
  for (std::size_t j = 0; j < nd; ++j) det_used_[j] = 0;
  if (count_ > 0 && nd > 0) {
    solver_.solve({cost_.data(), count_ * nd}, count_, nd, {assignment_.data(), count_});
  } else {
    for (std::size_t i = 0; i < count_; ++i) assignment_[i] = -1;
  }
  for (std::size_t i = 0; i < count_; ++i) {
    Filter& f = filters_[i];
    const int j = assignment_[i];
    if (j < 0 || cost_[i * nd + static_cast<std::size_t>(j)] >= kRefused) {
      ++f.misses;
      continue;
    }
    const Measurement& z = detections[static_cast<std::size_t>(j)];
    det_used_[static_cast<std::size_t>(j)] = 1;
    const Eigen::Matrix2d S = f.P.topLeftCorner<2, 2>() + z.R;
    const Matrix42 K = f.P.leftCols<2>() * S.inverse();
    Matrix4 IKH = Matrix4::Identity();
    IKH.leftCols<2>() -= K;
    f.x += K * (z.z - f.x.head<2>());
    f.P = IKH * f.P * IKH.transpose() + K * z.R * K.transpose();
    if (!repair_covariance(f.P, config_.min_variance, fallback)) ++stats_.covariance_repairs;
    ++f.hits;
    f.misses = 0;
    ++stats_.updates;
  }
  // Delete lost tracks (tentative ones on their first miss), compacting in order.
  std::size_t kept = 0;
  for (std::size_t i = 0; i < count_; ++i) {
    const Filter& f = filters_[i];
    const bool tentative = f.hits < config_.min_hits;
    if (f.misses > config_.max_misses || (tentative && f.misses > 0) || !f.x.allFinite()) {
      ++stats_.deleted;
      continue;
    }
    if (kept != i) filters_[kept] = f;
    ++kept;
  }
  count_ = kept;
  // New tentative tracks from unassigned detections.
  const double sv = config_.birth_velocity_sigma * config_.birth_velocity_sigma;
  for (std::size_t j = 0; j < nd; ++j) {
    if (det_used_[j]) continue;
    const Measurement& z = detections[j];
    if (!z.z.allFinite() || !z.R.allFinite()) continue;
    if (count_ >= filters_.size()) {
      ++stats_.tracks_full;
      continue;
    }
    Filter& f = filters_[count_++];
    f.x << z.z.x(), z.z.y(), 0.0, 0.0;
    f.P = Matrix4::Identity() * sv;
    f.P.topLeftCorner<2, 2>() = z.R;
    f.label = next_label_++;
    f.hits = 1;
    f.misses = 0;
    ++stats_.created;
  }
  out_count_ = 0;
  for (std::size_t i = 0; i < count_; ++i) {
    const Filter& f = filters_[i];
    if (f.hits < config_.min_hits) continue;
    PersonTrack& t = out_[out_count_++];
    t.label = f.label;
    t.p = f.x.head<2>();
    t.v = f.x.tail<2>();
    t.cov = f.P;
    t.weight = 1.0;
  }
  return tracks();
}

}  // namespace carenav::estimation::people
