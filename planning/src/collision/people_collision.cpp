#include "carenav/planning/collision/people_collision.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <boost/math/distributions/normal.hpp>
#include <Eigen/Eigenvalues>

#include "carenav/planning/collision/gaussian_disc.hpp"

namespace carenav::planning {
namespace {

/// Largest and smallest eigenvalues of a symmetric 2×2 matrix, closed form.
/// (hypot's overflow guard is not needed for covariances in metres² and costs.)
double half_spread(double a, double b, double c) { return std::sqrt(0.25 * (a - c) * (a - c) + b * b); }
double max_eigenvalue(double a, double b, double c) { return 0.5 * (a + c) + half_spread(a, b, c); }
double min_eigenvalue(double a, double b, double c) { return 0.5 * (a + c) - half_spread(a, b, c); }

/// Squared distance from (x, y) to the box [x0, x1] × [y0, y1] (0 inside).
double box_distance2(double x, double y, const double* box) {
  const double dx = std::max({box[0] - x, 0.0, x - box[2]});
  const double dy = std::max({box[1] - y, 0.0, y - box[3]});
  return dx * dx + dy * dy;
}

/// Σ_c w_c mo_c over K per-β moments.
IntentionMoments weighted(const IntentionMoments* mo, const double* w, std::size_t K) {
  IntentionMoments r;
  for (std::size_t c = 0; c < K; ++c) {
    r.m += w[c] * mo[c].m;
    r.m2 += w[c] * mo[c].m2;
    r.s += w[c] * mo[c].s;
  }
  return r;
}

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
  v.check(std::isfinite(q_standing) && q_standing >= 0.0, "q_standing", q_standing, "must be ≥ 0 (m²/s³)");
  v.check(std::isfinite(standing_speed) && standing_speed >= 0.0, "standing_speed", standing_speed,
          "must be ≥ 0 (m/s)");
  v.check(std::isfinite(walking_speed) && walking_speed > standing_speed, "walking_speed", walking_speed,
          "must be > standing_speed (m/s)");
  v.check(std::isfinite(history_s) && history_s >= 0.0 && history_s <= 2.0, "history_s", history_s,
          "must be in [0, 2] (s; 0: no history)");
  v.nested("robot", robot);
  v.check(std::isfinite(negligible_probability) && negligible_probability > 0.0 && negligible_probability <= 1e-3,
          "negligible_probability", negligible_probability, "must be in (0, 1e-3]");
  v.check(std::isfinite(max_person_speed) && max_person_speed > 0.0, "max_person_speed", max_person_speed, "must be > 0 (m/s)");
  v.check(std::isfinite(unexplored_max_s) && unexplored_max_s >= 0.0, "unexplored_max_s", unexplored_max_s, "must be ≥ 0 (s)");
  v.check(std::isfinite(max_speed_for_nan) && max_speed_for_nan > 0.0, "max_speed_for_nan", max_speed_for_nan, "must be > 0 (m/s)");
}

double PeopleCollisionConfig::q_at_speed(double speed) const {
  if (!(speed > standing_speed)) return q_standing;
  if (speed >= walking_speed) return q;
  return q_standing + (q - q_standing) * (speed - standing_speed) / (walking_speed - standing_speed);
}

PeopleCollisionModel::PeopleCollisionModel(const PeopleCollisionConfig& cfg, int steps, double dt, int max_people,
                                           int max_trajectories)
    : cfg_(cfg), steps_(std::max(steps, 1)), dt_(dt), max_people_(std::max(max_people, 0)) {
  Validator v;
  cfg_.validate(v);
  throw_if_invalid(v, "people collision model");
  if (cfg_.intention == PeopleCollisionConfig::Intention::kMarginal) betas_ = stratified_beta_samples(cfg_.prior);
  comps_ = cfg_.mixture && !betas_.empty() ? static_cast<int>(betas_.size()) : 1;
  const std::size_t n =
      static_cast<std::size_t>(max_people_) * static_cast<std::size_t>(steps_) * static_cast<std::size_t>(comps_);
  for (auto* a : {&mx_, &my_, &cxx_, &cxy_, &cyy_, &sig_, &lmin_}) a->assign(n, 0.0);
  chunk_ = std::max(max_trajectories, 1);
  const std::size_t m = static_cast<std::size_t>(chunk_) * static_cast<std::size_t>(steps_);
  for (auto* a : {&px_, &py_, &rxx_, &rxy_, &ryy_, &surv_}) a->assign(m, 0.0);
  chunk_index_.assign(static_cast<std::size_t>(chunk_), 0);
  active_.assign(static_cast<std::size_t>(chunk_), 0);
  partial_.assign(static_cast<std::size_t>(chunk_), 0.0);
  limit_.assign(static_cast<std::size_t>(chunk_), 0.0);
  cut_.assign(static_cast<std::size_t>(chunk_), 0);
  cut_step_.assign(static_cast<std::size_t>(chunk_), 0);
  cut_person_.assign(static_cast<std::size_t>(chunk_), -1);
  from_person_.assign(static_cast<std::size_t>(chunk_), 0);
  late_.assign(static_cast<std::size_t>(chunk_), 0);
  crossed_.assign(static_cast<std::size_t>(chunk_), 0);
  first_.assign(static_cast<std::size_t>(chunk_), 0);
  pending_.assign(static_cast<std::size_t>(chunk_), 0);
  acc_.assign(static_cast<std::size_t>(chunk_), 0.0);
  box_.assign(static_cast<std::size_t>(steps_) * 5, 0.0);
  // Q(z) = negligible_probability: a Gaussian along any direction puts less mass
  // than that more than z σ beyond its mean.
  z_negligible_ = -boost::math::quantile(boost::math::normal_distribution<double>(), cfg_.negligible_probability);
  table_ = &DiscMassTable::instance();
  state_.resize(static_cast<std::size_t>(max_people_));
  radius_.assign(static_cast<std::size_t>(max_people_), 0.0);
  q_.assign(static_cast<std::size_t>(max_people_), cfg_.q);
  beyond_n_ = static_cast<std::size_t>(std::ceil(cfg_.unexplored_max_s / kBeyondStep)) + 2;
  beyond_.resize(beyond_n_ * static_cast<std::size_t>(comps_));
  step_moments_.resize(static_cast<std::size_t>(steps_) * static_cast<std::size_t>(comps_));
  const std::size_t K = betas_.size();
  conditioning_ = K > 0 && cfg_.history_s > 0.0;
  weights_.assign(static_cast<std::size_t>(max_people_) * weight_stride(),
                  K > 0 ? 1.0 / static_cast<double>(K) : 1.0);
  conditioned_.assign(static_cast<std::size_t>(max_people_), 0);
  if (conditioning_ && comps_ == 1) {
    beta_step_.resize(static_cast<std::size_t>(steps_) * K);
    beta_beyond_.resize(beyond_n_ * K);
    person_beyond_.resize(static_cast<std::size_t>(max_people_) * beyond_n_);
    own_steps_.resize(static_cast<std::size_t>(steps_));
  }
}

std::span<const double> PeopleCollisionModel::beta_weights(int j) const {
  const std::size_t K = betas_.size();
  if (K == 0 || j < 0 || j >= n_people_) return {};
  return {weights_.data() + static_cast<std::size_t>(j) * K, K};
}

IntentionMoments PeopleCollisionModel::beyond_moments(double tau, int comp, int person) const {
  const double f = std::clamp(tau / kBeyondStep, 0.0, static_cast<double>(beyond_n_ - 1));
  const auto i = std::min(static_cast<std::size_t>(f), beyond_n_ - 2);
  const double w = f - static_cast<double>(i);
  const auto nc = static_cast<std::size_t>(comps_), uc = static_cast<std::size_t>(comp);
  // A conditioned person has a table of their own (moment-matched; a mixture's
  // components are the β samples themselves, only their weights differ).
  const bool own = comps_ == 1 && conditioned_[static_cast<std::size_t>(person)] != 0;
  const IntentionMoments* table = own ? person_beyond_.data() + static_cast<std::size_t>(person) * beyond_n_ : beyond_.data();
  const IntentionMoments& a = table[i * nc + uc];
  const IntentionMoments& c = table[(i + 1) * nc + uc];
  return {a.m + w * (c.m - a.m), a.m2 + w * (c.m2 - a.m2), a.s + w * (c.s - a.s)};
}

IntentionMoments PeopleCollisionModel::moments_at(double t) const {
  return cfg_.intention == PeopleCollisionConfig::Intention::kMarginal ? intention_moments(t, betas_)
                                                                        : intention_moments_fixed(t, cfg_.beta);
}

void PeopleCollisionModel::predict(std::span<const PersonEstimate> people, double time_offset_s,
                                   std::span<const PastVelocity> past) {
  resumable_ = probed_ = nullptr;  // the chunk arrays hold the previous prediction's results
  time_offset_ = std::isfinite(time_offset_s) ? std::max(time_offset_s, 0.0) : 0.0;
  n_people_ = 0;
  n_conditioned_ = 0;
  const double horizon = steps_ * dt_;
  const std::size_t K = betas_.size();
  for (std::size_t n = 0; n < beyond_n_; ++n) {
    const double t = time_offset_ + horizon + static_cast<double>(n) * kBeyondStep;
    for (int c = 0; c < comps_; ++c) {
      beyond_[n * static_cast<std::size_t>(comps_) + static_cast<std::size_t>(c)] =
          comps_ == 1 ? moments_at(t) : intention_moments_fixed(t, betas_[static_cast<std::size_t>(c)]);
    }
  }
  // The moments depend on the step's time only: once per step, not per person.
  for (int k = 0; k < steps_; ++k) {
    const double t = time_offset_ + (k + 1) * dt_;
    for (int c = 0; c < comps_; ++c) {
      step_moments_[static_cast<std::size_t>(k * comps_ + c)] =
          comps_ == 1 ? moments_at(t) : intention_moments_fixed(t, betas_[static_cast<std::size_t>(c)]);
    }
  }
  // The posterior's per-β moments: a conditioned person's are their weighted sum.
  const bool conditioning = conditioning_ && !past.empty();
  if (conditioning && comps_ == 1) {
    for (std::size_t c = 0; c < K; ++c) {
      for (int k = 0; k < steps_; ++k) {
        beta_step_[static_cast<std::size_t>(k) * K + c] = intention_moments_fixed(time_offset_ + (k + 1) * dt_, betas_[c]);
      }
      for (std::size_t n = 0; n < beyond_n_; ++n) {
        beta_beyond_[n * K + c] =
            intention_moments_fixed(time_offset_ + horizon + static_cast<double>(n) * kBeyondStep, betas_[c]);
      }
    }
  }
  for (std::size_t e = 0; e < people.size(); ++e) {
    const PersonEstimate& pe = people[e];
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
    q_[uj] = cfg_.q_at_speed(x.v.norm());  // after the repair: v is finite
    double* w = weights_.data() + uj * weight_stride();
    conditioned_[uj] = conditioning && e < past.size() &&
                       intention_posterior_weights(betas_, past[e], x.v, x.cov.bottomRightCorner<2, 2>(), q_[uj],
                                                   {w, K});
    if (conditioned_[uj] == 0 && K > 0) std::fill(w, w + K, 1.0 / static_cast<double>(K));
    const IntentionMoments* moments = step_moments_.data();
    if (conditioned_[uj] != 0) {
      ++n_conditioned_;
      if (comps_ == 1) {
        IntentionMoments* row = person_beyond_.data() + uj * beyond_n_;
        for (std::size_t n = 0; n < beyond_n_; ++n) row[n] = weighted(beta_beyond_.data() + n * K, w, K);
        for (int k = 0; k < steps_; ++k) {
          own_steps_[static_cast<std::size_t>(k)] = weighted(beta_step_.data() + static_cast<std::size_t>(k) * K, w, K);
        }
        moments = own_steps_.data();
      }
    }
    for (int k = 0; k < steps_; ++k) {
      for (int c = 0; c < comps_; ++c) {
        const Gaussian2 g = predict_position(x, moments[static_cast<std::size_t>(k * comps_ + c)], q_[uj]);
        const std::size_t a = at(n_people_, k, c);
        mx_[a] = g.mean.x();
        my_[a] = g.mean.y();
        cxx_[a] = g.cov(0, 0);
        cxy_[a] = g.cov(0, 1);
        cyy_[a] = g.cov(1, 1);
        sig_[a] = std::sqrt(std::max(0.0, max_eigenvalue(g.cov(0, 0), g.cov(0, 1), g.cov(1, 1))));
        lmin_[a] = min_eigenvalue(g.cov(0, 0), g.cov(0, 1), g.cov(1, 1));
      }
    }
    ++n_people_;
  }
}

Gaussian2 PeopleCollisionModel::prediction(int j, int k, int c) const {
  const std::size_t a = at(j, k, std::clamp(c, 0, comps_ - 1));
  Gaussian2 g;
  g.mean = {mx_[a], my_[a]};
  g.cov << cxx_[a], cxy_[a], cxy_[a], cyy_[a];
  return g;
}

double PeopleCollisionModel::pair_probability(double dx, double dy, double sxx, double sxy, double syy, double R) {
  // Strip bound along the mean's direction u: the disc lies in |u·d| ≤ R, so its
  // mass is at most Q((ρ − R) / σ_u) with σ_u² = uᵀSu (tighter than σ_max).
  const double rho2 = dx * dx + dy * dy;
  if (rho2 > R * R) {
    const double gap = std::sqrt(rho2) - R;
    const double su2 = (dx * dx * sxx + 2.0 * dx * dy * sxy + dy * dy * syy) / rho2;
    if (!(gap * gap <= z_negligible_ * z_negligible_ * su2)) return 0.0;
  }
  ++last_integrals_;
  const DiscMassTable::Eigen2 e = DiscMassTable::eigenvalues(sxx, sxy, syy);
  const double w = kDiscSeriesSigma * R;
  if (e.min >= w * w) {
    const double det = sxx * syy - sxy * sxy, inv = 1.0 / det;
    return gaussian_disc_series(dx, dy, syy * inv, -sxy * inv, sxx * inv, std::sqrt(inv), R);
  }
  // Intermediate σ/R, moderate anisotropy: the isotropic table plus Gauss–Hermite.
  const double p = table_->probability(dx, dy, sxx, sxy, syy, e, R);
  if (p >= 0.0) {
    ++last_table_;
    return p;
  }
  ++last_quadratures_;
  Eigen::Matrix2d S;
  S << sxx, sxy, sxy, syy;
  return gaussian_disc_probability({dx, dy}, S, R);
}

void PeopleCollisionModel::evaluate_chunk(const TrajectoryBatch& b, const int* idx, int n, const Pose2& start,
                                          const PoseCovariance& P0, double robot_radius, bool unexplored,
                                          const RiskCutoff& cutoff, std::span<const std::uint8_t> redo, bool resume,
                                          bool posed, std::span<double> p_step, std::span<double> p_beyond) {
  const auto wanted = [&](int i) {
    const auto t = static_cast<std::size_t>(idx[i]);
    return redo.empty() || (t < redo.size() && redo[t] != 0);
  };
  int* act = active_.data();
  int na = 0;
  for (int i = 0; i < n; ++i) {
    if (wanted(i)) act[na++] = i;
  }
  if (na == 0) return;
  const int steps = std::min(steps_, b.steps);
  const auto un = static_cast<std::size_t>(n);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const bool record = static_cast<std::size_t>(b.count) <= cut_.size();  // else was_cut() cannot tell
  const bool each = static_cast<std::size_t>(b.count) <= cutoff.each.size();
  const bool cutting = (cutoff.above < kInf || each) && record;
  // Margin over the bound: the critic's sum in its own order must stay above it too.
  double* limit = limit_.data();
  for (int a = 0; a < na && cutting; ++a) {
    const int i = act[a];
    const double own = each ? cutoff.each[static_cast<std::size_t>(idx[i])] : kInf;
    limit[i] = std::min(cutoff.above, own) + 1e-9;
  }
  // resume: the chunk's arrays are still those of the last call; each wanted
  // trajectory goes on from where it was cut (from 0 if it was not), entering
  // the active list at that step: the step after, or, cut within a step, that
  // step at the next person, its survival so far kept. Either way each step's
  // product runs over the people in the same order as without the cut.
  int* first = first_.data();
  int* from = from_person_.data();
  int* waiting = pending_.data();
  int n_waiting = 0;
  if (resume) {
    for (int a = 0; a < na; ++a) {
      const int i = act[a];
      const auto t = static_cast<std::size_t>(idx[i]);
      const bool within = cut_[t] && cut_person_[t] >= 0;
      first[i] = cut_[t] ? cut_step_[t] + (within ? 0 : 1) : 0;
      from[i] = within ? cut_person_[t] + 1 : 0;
      if (within) ++last_resumed_within_;
      for (int k = first[i] + (within ? 1 : 0); k < steps; ++k) {
        surv_[static_cast<std::size_t>(k) * un + static_cast<std::size_t>(i)] = 1.0;
      }
      if (first[i] == 0) partial_[static_cast<std::size_t>(i)] = cutoff.step_policy ? 0.0 : 1.0;
      cut_[t] = 0;
      waiting[n_waiting++] = i;
    }
    na = 0;
  } else {
    for (int a = 0; a < na; ++a) from[act[a]] = 0;
    if (cutting && each) {
      // Out of the running before any step: not evaluated (resumed from the first).
      int kept = 0;
      for (int a = 0; a < na; ++a) {
        const int i = act[a];
        if (limit[i] >= 0.0) {
          act[kept++] = i;
          continue;
        }
        ++last_cut_;
        const auto t = static_cast<std::size_t>(idx[i]);
        cut_[t] = 1;
        cut_step_[t] = -1;
        cut_person_[t] = -1;
      }
      na = kept;
    }
  }
  // Step-major copies of the poses and the robot's covariance along each trajectory.
  for (int k = 0; k < steps && !resume && !posed; ++k) {
    double* box = box_.data() + 5 * static_cast<std::size_t>(k);
    box[0] = box[1] = kInf;
    box[2] = box[3] = -kInf;
    box[4] = 0.0;
  }
  built_ = built_ || (!resume && !posed);
  for (int i = 0; i < n && !resume; ++i) {
    if (posed) {  // the probe's poses and boxes; only the survivals start again
      for (int k = 0; k < steps; ++k) surv_[static_cast<std::size_t>(k) * un + static_cast<std::size_t>(i)] = 1.0;
      continue;
    }
    const double v = std::abs(b.v[static_cast<std::size_t>(idx[i])]);
    for (int k = 0; k < steps; ++k) {
      const std::size_t src = b.at(idx[i], k), dst = static_cast<std::size_t>(k) * un + static_cast<std::size_t>(i);
      const double x = b.x[src], y = b.y[src];
      const Eigen::Matrix2d Sr = robot_position_covariance(P0, x - start.x, y - start.y, v * (k + 1) * b.dt, cfg_.robot);
      px_[dst] = x;
      py_[dst] = y;
      rxx_[dst] = Sr(0, 0);
      rxy_[dst] = 0.5 * (Sr(0, 1) + Sr(1, 0));
      ryy_[dst] = Sr(1, 1);
      surv_[dst] = 1.0;
      double* box = box_.data() + 5 * static_cast<std::size_t>(k);
      box[0] = std::min(box[0], x);
      box[1] = std::min(box[1], y);
      box[2] = std::max(box[2], x);
      box[3] = std::max(box[3], y);
      box[4] = std::max(box[4], max_eigenvalue(rxx_[dst], rxy_[dst], ryy_[dst]));
    }
  }
  // act[0 .. na): the chunk positions still evaluated. The bounding boxes above
  // stay those of the whole chunk, so the values of the trajectories evaluated
  // depend neither on cuts nor on `redo` and `resume`.
  for (int a = 0; a < na; ++a) {
    partial_[static_cast<std::size_t>(act[a])] = cutoff.step_policy ? 0.0 : 1.0;
    if (record) cut_[static_cast<std::size_t>(idx[act[a]])] = 0;
  }
  double discount = 1.0;  // γ^k
  const double z = z_negligible_;
  int* late = late_.data();  // entering this step at a later person
  std::uint8_t* crossed = crossed_.data();
  for (int k = 0; k < steps && na + n_waiting > 0; ++k, discount *= cutoff.discount) {
    int n_late = 0;
    for (int q = 0; q < n_waiting;) {
      if (first[waiting[q]] == k) {
        const int i = waiting[q];
        if (from[i] > 0) {
          late[n_late++] = i;
        } else {
          act[na++] = i;
        }
        waiting[q] = waiting[--n_waiting];
      } else {
        ++q;
      }
    }
    if (na + n_late == 0) continue;
    const double* box = box_.data() + 5 * static_cast<std::size_t>(k);
    const std::size_t o = static_cast<std::size_t>(k) * un;
    const double* px = px_.data() + o;
    const double* py = py_.data() + o;
    const double* rxx = rxx_.data() + o;
    const double* rxy = rxy_.data() + o;
    const double* ryy = ryy_.data() + o;
    double* surv = surv_.data() + o;
    const double sr_max = std::sqrt(std::max(0.0, box[4]));
    // One Gaussian of person j against every trajectory of the chunk: `use(i, P)`
    // takes each disc mass that is not provably negligible.
    const auto component = [&](std::size_t g, double R, auto&& use) {
      const double mx = mx_[g], my = my_[g];
      // σ_max(Σp + Σr) ≤ σ_max(Σp) + σ_max(Σr): one bound for the whole step.
      const double reach = R + z * (sig_[g] + sr_max);
      if (!(box_distance2(mx, my, box) <= reach * reach)) return false;
      const double r2 = reach * reach;
      const double cxx = cxx_[g], cxy = cxy_[g], cyy = cyy_[g];
      const double w = kDiscSeriesSigma * R;
      if (lmin_[g] >= w * w) {
        // λ_min only grows with the robot's covariance: the series holds for every pair.
        for (int a = 0; a < na; ++a) {
          const int i = act[a];
          const double dx = mx - px[i], dy = my - py[i];
          if (!(dx * dx + dy * dy <= r2)) continue;
          const double sxx = cxx + rxx[i], sxy = cxy + rxy[i], syy = cyy + ryy[i];
          const double inv = 1.0 / (sxx * syy - sxy * sxy);
          use(i, gaussian_disc_series(dx, dy, syy * inv, -sxy * inv, sxx * inv, std::sqrt(inv), R));
          ++last_integrals_;
        }
      } else {
        for (int a = 0; a < na; ++a) {
          const int i = act[a];
          const double dx = mx - px[i], dy = my - py[i];
          if (!(dx * dx + dy * dy <= r2)) continue;
          use(i, pair_probability(dx, dy, cxx + rxx[i], cxy + rxy[i], cyy + ryy[i], R));
        }
      }
      return true;
    };
    // Past the bound within the step: the risk with the people so far already
    // bounds the final one, so the rest of the step is not worth evaluating.
    const double* part = partial_.data();
    const auto past_bound = [&](int i) {
      return cutoff.step_policy ? part[i] + discount * (1.0 - surv[i]) > limit[i]
                                : 1.0 - part[i] * surv[i] > limit[i];
    };
    bool any_crossed = false;
    for (int j = 0; j < n_people_; ++j) {
      for (int q = 0; q < n_late;) {
        if (from[late[q]] == j) {
          act[na++] = late[q];
          late[q] = late[--n_late];
        } else {
          ++q;
        }
      }
      if (na == 0) continue;
      const double R = robot_radius + radius_[static_cast<std::size_t>(j)];
      if (comps_ == 1) {
        component(at(j, k), R, [&](int i, double p) {
          surv[i] *= 1.0 - p;
          if (cutting && past_bound(i)) crossed[i] = any_crossed = true;
        });
      } else {
        // Mixture: the person's disc mass is the components' weighted mean, then one factor.
        const double* wj = person_weights(j);
        double* acc = acc_.data();
        for (int a = 0; a < na; ++a) acc[act[a]] = 0.0;
        bool touched = false;
        for (int c = 0; c < comps_; ++c) {
          const double wc = wj[c];
          touched = component(at(j, k, c), R, [acc, wc](int i, double p) { acc[i] += wc * p; }) || touched;
        }
        if (touched) {
          for (int a = 0; a < na; ++a) {
            const int i = act[a];
            surv[i] *= 1.0 - std::min(acc[i], 1.0);
            if (cutting && past_bound(i)) crossed[i] = any_crossed = true;
          }
        }
      }
      if (!any_crossed) continue;
      any_crossed = false;
      int kept = 0;
      for (int a = 0; a < na; ++a) {
        const int i = act[a];
        if (!crossed[i]) {
          act[kept++] = i;
          continue;
        }
        crossed[i] = 0;
        ++last_cut_;
        ++last_cut_within_;
        const auto t = static_cast<std::size_t>(idx[i]);
        cut_[t] = 1;
        cut_step_[t] = k;
        cut_person_[t] = j;
      }
      na = kept;
    }
    // Entered after the last person (cut by it): their step is complete.
    for (int q = 0; q < n_late; ++q) act[na++] = late[q];
    if (cutting) {
      // The policy's risk so far is a lower bound of the final one: past the
      // bound, the trajectory is rejected whatever follows. (Crossings within
      // the step were cut above; here the step's risk is added to each partial,
      // and those resumed after the step's last person, already past, are cut.)
      int kept = 0;
      for (int a = 0; a < na; ++a) {
        const int i = act[a];
        double& r = partial_[static_cast<std::size_t>(i)];
        bool above;
        if (cutoff.step_policy) {
          r += discount * (1.0 - surv[i]);
          above = r > limit[i];
        } else {
          r *= surv[i];
          above = 1.0 - r > limit[i];
        }
        if (above) {
          ++last_cut_;
          cut_[static_cast<std::size_t>(idx[i])] = 1;
          cut_step_[static_cast<std::size_t>(idx[i])] = k;
          cut_person_[static_cast<std::size_t>(idx[i])] = -1;
        } else {
          act[kept++] = i;
        }
      }
      na = kept;
    }
  }
  // Resumed trajectories cut at the last step: complete but for p_beyond, which
  // the new bound may now want.
  for (int q = 0; q < n_waiting; ++q) {
    const int i = waiting[q];
    const double r = partial_[static_cast<std::size_t>(i)];
    if (cutting && (cutoff.step_policy ? r : 1.0 - r) > limit[i]) {
      ++last_cut_;
      cut_[static_cast<std::size_t>(idx[i])] = 1;
      cut_step_[static_cast<std::size_t>(idx[i])] = steps - 1;
      cut_person_[static_cast<std::size_t>(idx[i])] = -1;
    } else {
      act[na++] = i;
    }
  }
  // Steps after a cut kept their survival of 1: 0 there.
  for (int i = 0; i < n; ++i) {
    if (!wanted(i)) continue;
    for (int k = 0; k < b.steps; ++k) {
      p_step[b.at(idx[i], k)] =
          k < steps ? 1.0 - surv_[static_cast<std::size_t>(k) * un + static_cast<std::size_t>(i)] : 0.0;
    }
    p_beyond[static_cast<std::size_t>(idx[i])] = 0.0;
  }
  if (unexplored && n_people_ > 0 && b.steps > 0) {
    for (int a = 0; a < na; ++a) {
      const int i = idx[act[a]];
      p_beyond[static_cast<std::size_t>(i)] = beyond_probability(b, i, start, P0, robot_radius);
    }
  }
}

double PeopleCollisionModel::beyond_probability(const TrajectoryBatch& b, int i, const Pose2& start,
                                                const PoseCovariance& P0, double robot_radius) {
  // The earliest time after the horizon at which each person could touch the
  // robot if it kept its command: both the gap along the robot's heading and
  // the gap across it must close, the person at most at max_person_speed.
  const double v = b.v[static_cast<std::size_t>(i)];
  const int steps = std::min(steps_, b.steps);
  const std::size_t e = b.last(i);
  const double T = b.steps * b.dt;
  const double hx = std::cos(b.yaw[e]), hy = std::sin(b.yaw[e]);
  const double u = cfg_.max_person_speed;
  double survive = 1.0;
  for (int j = 0; j < n_people_; ++j) {
    // The geometry from the mean at the last step (the components' weighted mean in a mixture).
    const double* wj = person_weights(j);
    double lx = 0.0, ly = 0.0;
    for (int c = 0; c < comps_; ++c) {
      const std::size_t a = at(j, steps - 1, c);
      const double wc = comps_ == 1 ? 1.0 : wj[c];
      lx += wc * mx_[a];
      ly += wc * my_[a];
    }
    const double R = robot_radius + radius_[static_cast<std::size_t>(j)];
    const double dx = lx - b.x[e], dy = ly - b.y[e];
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
    const Eigen::Matrix2d Sr = robot_position_covariance(P0, rx - start.x, ry - start.y, std::abs(v) * t, cfg_.robot);
    // As within the horizon: a mixture's disc mass is its components' weighted mean.
    double p = 0.0;
    for (int c = 0; c < comps_; ++c) {
      const Gaussian2 g = predict_position(state_[static_cast<std::size_t>(j)], beyond_moments(tau, c, j),
                                           q_[static_cast<std::size_t>(j)]);
      const Eigen::Matrix2d S = g.cov + Sr;
      const double wc = comps_ == 1 ? 1.0 : wj[c];
      p += wc * pair_probability(g.mean.x() - rx, g.mean.y() - ry, S(0, 0), 0.5 * (S(0, 1) + S(1, 0)), S(1, 1), R);
    }
    survive *= 1.0 - std::min(p, 1.0);
  }
  return 1.0 - survive;
}

void PeopleCollisionModel::evaluate(const TrajectoryBatch& b, const Pose2& start, const PoseCovariance& P0_in,
                                    double robot_radius, bool unexplored, std::span<double> p_step,
                                    std::span<double> p_beyond, std::span<const std::uint8_t> only,
                                    const RiskCutoff& cutoff, std::span<const std::uint8_t> redo) {
  if (redo.empty()) {
    last_integrals_ = 0;
    last_quadratures_ = 0;
    last_table_ = 0;
    last_cut_ = 0;
    last_cut_within_ = 0;
    last_resumed_within_ = 0;
  }
  PoseCovariance P0 = P0_in;
  if (!P0.allFinite()) P0 = PoseCovariance::Identity();  // no fix quality known: 1 m, 1 rad
  P0 = 0.5 * (P0 + P0.transpose()).eval();
  {
    // The step loop relies on the robot's covariance being positive semi-definite.
    const Eigen::SelfAdjointEigenSolver<PoseCovariance> es(P0);
    if (es.eigenvalues().minCoeff() < 0.0) {
      P0 = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() * es.eigenvectors().transpose();
    }
  }
  const bool masked = !only.empty();
  const auto wanted = [&](int i) { return !masked || (static_cast<std::size_t>(i) < only.size() && only[static_cast<std::size_t>(i)]); };
  // One chunk, left as the last call on this batch left it: `redo` goes on from
  // the cuts. Otherwise it evaluates the trajectories it names from the start.
  const bool resume = !redo.empty() && resumable_ == &b && b.count <= chunk_;
  // After a probe of this batch its chunk holds every trajectory's poses already.
  const bool posed = redo.empty() && probed_ == &b && b.count <= chunk_;
  const bool probe = !redo.empty() && !resume && b.count <= chunk_;
  probed_ = nullptr;
  built_ = false;
  if (redo.empty()) resumable_ = b.count <= chunk_ ? &b : nullptr;
  // Chunks of the wanted trajectories' indices (the others cost nothing: 0).
  int n = 0;
  for (int i = 0; i < b.count; ++i) {
    if (!wanted(i)) {
      if (!redo.empty()) continue;
      for (int k = 0; k < b.steps; ++k) p_step[b.at(i, k)] = 0.0;
      p_beyond[static_cast<std::size_t>(i)] = 0.0;
      continue;
    }
    chunk_index_[static_cast<std::size_t>(n++)] = i;
    if (n == chunk_) {
      evaluate_chunk(b, chunk_index_.data(), n, start, P0, robot_radius, unexplored, cutoff, redo, resume, posed,
                     p_step, p_beyond);
      n = 0;
    }
  }
  if (n > 0) {
    evaluate_chunk(b, chunk_index_.data(), n, start, P0, robot_radius, unexplored, cutoff, redo, resume, posed, p_step,
                   p_beyond);
  }
  if (probe && built_) probed_ = &b;
}

}  // namespace carenav::planning
