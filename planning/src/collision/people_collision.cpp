#include "carenav/planning/collision/people_collision.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "carenav/planning/collision/gaussian_disc.hpp"

namespace carenav::planning {
namespace {

/// Largest eigenvalue of a symmetric 2×2 matrix, closed form.
double max_eigenvalue(double a, double b, double c) { return 0.5 * (a + c) + std::hypot(0.5 * (a - c), b); }

/// Clamps a symmetric 4×4 covariance to positive semi-definite; true if it changed.
bool repair_covariance(Eigen::Matrix4d& P) {
  if (!P.allFinite()) {
    P = Eigen::Matrix4d::Identity();  // nothing is known: 1 m, 1 m/s
    return true;
  }
  P = 0.5 * (P + P.transpose()).eval();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(P);
  if (es.eigenvalues().minCoeff() >= 0.0) return false;
  P = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() * es.eigenvectors().transpose();
  return true;
}

}  // namespace

void PeopleCollisionConfig::validate(Validator& v) const {
  v.check(std::isfinite(beta) && beta >= 0.0, "beta", beta, "must be ≥ 0 (1/s)");
  v.nested("prior", prior);
  v.check(std::isfinite(q) && q >= 0.0, "q", q, "must be ≥ 0 (m²/s³)");
  v.nested("robot", robot);
  v.check(std::isfinite(cutoff_sigma) && cutoff_sigma >= 3.0, "cutoff_sigma", cutoff_sigma, "must be ≥ 3");
  v.check(std::isfinite(max_person_speed) && max_person_speed > 0.0, "max_person_speed", max_person_speed, "must be > 0 (m/s)");
  v.check(std::isfinite(unexplored_max_s) && unexplored_max_s >= 0.0, "unexplored_max_s", unexplored_max_s, "must be ≥ 0 (s)");
  v.check(std::isfinite(max_speed_for_nan) && max_speed_for_nan > 0.0, "max_speed_for_nan", max_speed_for_nan, "must be > 0 (m/s)");
}

PeopleCollisionModel::PeopleCollisionModel(const PeopleCollisionConfig& cfg, int steps, double dt, int max_people)
    : cfg_(cfg), steps_(std::max(steps, 1)), dt_(dt), max_people_(std::max(max_people, 0)) {
  Validator v;
  cfg_.validate(v);
  throw_if_invalid(v, "people collision model");
  if (cfg_.intention == PeopleCollisionConfig::Intention::kMarginal) betas_ = stratified_beta_samples(cfg_.prior);
  const std::size_t n = static_cast<std::size_t>(max_people_) * static_cast<std::size_t>(steps_);
  for (auto* a : {&mx_, &my_, &cxx_, &cxy_, &cyy_, &sig_}) a->assign(n, 0.0);
  state_.resize(static_cast<std::size_t>(max_people_));
  radius_.assign(static_cast<std::size_t>(max_people_), 0.0);
  beyond_.resize(static_cast<std::size_t>(std::ceil(cfg_.unexplored_max_s / kBeyondStep)) + 2);
}

IntentionMoments PeopleCollisionModel::beyond_moments(double tau) const {
  const double f = std::clamp(tau / kBeyondStep, 0.0, static_cast<double>(beyond_.size() - 1));
  const auto i = std::min(static_cast<std::size_t>(f), beyond_.size() - 2);
  const double w = f - static_cast<double>(i);
  const IntentionMoments& a = beyond_[i];
  const IntentionMoments& c = beyond_[i + 1];
  return {a.m + w * (c.m - a.m), a.m2 + w * (c.m2 - a.m2), a.s + w * (c.s - a.s)};
}

IntentionMoments PeopleCollisionModel::moments_at(double t) const {
  return cfg_.intention == PeopleCollisionConfig::Intention::kMarginal ? intention_moments(t, betas_)
                                                                        : intention_moments_fixed(t, cfg_.beta);
}

void PeopleCollisionModel::predict(std::span<const PersonEstimate> people, double time_offset_s) {
  time_offset_ = std::isfinite(time_offset_s) ? std::max(time_offset_s, 0.0) : 0.0;
  n_people_ = 0;
  const double horizon = steps_ * dt_;
  for (std::size_t n = 0; n < beyond_.size(); ++n) {
    beyond_[n] = moments_at(time_offset_ + horizon + static_cast<double>(n) * kBeyondStep);
  }
  for (const PersonEstimate& pe : people) {
    if (n_people_ >= max_people_) {
      ++skipped_;
      continue;
    }
    if (!pe.p_map.allFinite() || !std::isfinite(pe.radius)) {
      ++skipped_;
      continue;
    }
    PersonState4 x;
    x.p = pe.p_map;
    x.v = pe.v_map;
    x.cov = pe.cov;
    bool repaired = repair_covariance(x.cov);
    if (!x.v.allFinite()) {
      // Direction unknown: standing, but free to move at walking speed.
      x.v.setZero();
      x.cov.topRightCorner<2, 2>().setZero();
      x.cov.bottomLeftCorner<2, 2>().setZero();
      x.cov.bottomRightCorner<2, 2>() = cfg_.max_speed_for_nan * cfg_.max_speed_for_nan * Eigen::Matrix2d::Identity();
      repaired = true;
    }
    if (repaired) ++repaired_;
    const auto uj = static_cast<std::size_t>(n_people_);
    state_[uj] = x;
    radius_[uj] = std::max(pe.radius, 0.0);
    for (int k = 0; k < steps_; ++k) {
      const double t = time_offset_ + (k + 1) * dt_;
      const Gaussian2 g = predict_position(x, moments_at(t), cfg_.q);
      const std::size_t a = at(n_people_, k);
      mx_[a] = g.mean.x();
      my_[a] = g.mean.y();
      cxx_[a] = g.cov(0, 0);
      cxy_[a] = g.cov(0, 1);
      cyy_[a] = g.cov(1, 1);
      sig_[a] = std::sqrt(std::max(0.0, max_eigenvalue(g.cov(0, 0), g.cov(0, 1), g.cov(1, 1))));
    }
    ++n_people_;
  }
}

Gaussian2 PeopleCollisionModel::prediction(int j, int k) const {
  const std::size_t a = at(j, k);
  Gaussian2 g;
  g.mean = {mx_[a], my_[a]};
  g.cov << cxx_[a], cxy_[a], cxy_[a], cyy_[a];
  return g;
}

void PeopleCollisionModel::evaluate(const TrajectoryBatch& b, const Pose2& start, const PoseCovariance& P0_in,
                                    double robot_radius, bool unexplored, std::span<double> p_step,
                                    std::span<double> p_beyond) {
  last_integrals_ = 0;
  PoseCovariance P0 = P0_in;
  if (!P0.allFinite()) P0 = PoseCovariance::Identity();  // no fix quality known: 1 m, 1 rad
  const int steps = std::min(steps_, b.steps);
  for (int i = 0; i < b.count; ++i) {
    const double v = b.v[static_cast<std::size_t>(i)];
    for (int k = 0; k < b.steps; ++k) {
      const std::size_t ik = b.at(i, k);
      double survive = 1.0;
      if (k < steps) {
        const double px = b.x[ik], py = b.y[ik];
        const double t = (k + 1) * b.dt;
        const Eigen::Matrix2d Sr = robot_position_covariance(P0, px - start.x, py - start.y, std::abs(v) * t, cfg_.robot);
        const double sr = std::sqrt(std::max(0.0, max_eigenvalue(Sr(0, 0), Sr(0, 1), Sr(1, 1))));
        for (int j = 0; j < n_people_; ++j) {
          const std::size_t a = at(j, k);
          const double R = robot_radius + radius_[static_cast<std::size_t>(j)];
          const double dx = mx_[a] - px, dy = my_[a] - py;
          const double reach = R + cfg_.cutoff_sigma * (sig_[a] + sr);
          if (dx * dx + dy * dy > reach * reach) continue;
          Eigen::Matrix2d S;
          S << cxx_[a] + Sr(0, 0), cxy_[a] + Sr(0, 1), cxy_[a] + Sr(1, 0), cyy_[a] + Sr(1, 1);
          survive *= 1.0 - gaussian_disc_probability({dx, dy}, S, R);
          ++last_integrals_;
        }
      }
      p_step[ik] = 1.0 - survive;
    }
    double beyond = 0.0;
    if (unexplored && n_people_ > 0 && b.steps > 0) {
      // The earliest time after the horizon at which each person could touch the
      // robot if it kept its command: both the gap along the robot's heading and
      // the gap across it must close, the person at most at max_person_speed.
      const std::size_t e = b.last(i);
      const double T = b.steps * b.dt;
      const double hx = std::cos(b.yaw[e]), hy = std::sin(b.yaw[e]);
      const double u = cfg_.max_person_speed;
      double survive = 1.0;
      for (int j = 0; j < n_people_; ++j) {
        const std::size_t a = at(j, std::min(steps, b.steps) - 1);
        const double R = robot_radius + radius_[static_cast<std::size_t>(j)];
        const double dx = mx_[a] - b.x[e], dy = my_[a] - b.y[e];
        const double par = dx * hx + dy * hy, perp = std::abs(-dx * hy + dy * hx);
        const double t_perp = std::max(0.0, perp - R) / u;
        double t_par = 0.0;
        if (std::abs(par) > R) {
          const double closing = par > 0.0 ? std::max(v, 0.0) + u : u - std::max(v, 0.0);
          t_par = closing > 0.0 ? (std::abs(par) - R) / closing : std::numeric_limits<double>::infinity();
        }
        const double tau = std::max(t_perp, t_par);
        if (!(tau <= cfg_.unexplored_max_s)) continue;
        const double t = T + tau;
        const double rx = b.x[e] + std::max(v, 0.0) * tau * hx, ry = b.y[e] + std::max(v, 0.0) * tau * hy;
        const Gaussian2 g = predict_position(state_[static_cast<std::size_t>(j)], beyond_moments(tau), cfg_.q);
        const Eigen::Matrix2d Sr = robot_position_covariance(P0, rx - start.x, ry - start.y, std::abs(v) * t, cfg_.robot);
        survive *= 1.0 - gaussian_disc_probability(g.mean - Eigen::Vector2d(rx, ry), g.cov + Sr, R);
        ++last_integrals_;
      }
      beyond = 1.0 - survive;
    }
    p_beyond[static_cast<std::size_t>(i)] = beyond;
  }
}

}  // namespace carenav::planning
