#include "carenav/eval/motion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include <Eigen/Dense>

#include "carenav/estimation/people/constant_velocity.hpp"

namespace carenav::eval {
namespace {

namespace people = estimation::people;
using planning::PersonState4;

/// One (origin, truth) pair of one model, with the prediction split so that the
/// covariance is A + q s I: the likelihood for any q costs a 2×2 solve.
struct Pair {
  double dx, dy;          ///< truth − predicted mean, m
  double a00, a01, a11;   ///< q-free covariance, m²
  double s;               ///< noise factor (s³ or s)
  double t;               ///< s, time ahead
  double ade;             ///< m, mean displacement over steps 1..k
  double speed;           ///< m/s, the filtered speed at the origin
  std::uint32_t track, origin, j;  ///< indices: track, origin sample, truth sample
  int k;
};

double pair_nll(const Pair& p, double q) {
  const double s00 = p.a00 + q * p.s, s11 = p.a11 + q * p.s, s01 = p.a01;
  const double det = s00 * s11 - s01 * s01;
  if (!(det > 0.0) || !(s00 > 0.0)) return std::numeric_limits<double>::infinity();
  const double m2 = (s11 * p.dx * p.dx - 2.0 * s01 * p.dx * p.dy + s00 * p.dy * p.dy) / det;
  return 0.5 * m2 + 0.5 * std::log(det) + std::log(2.0 * std::numbers::pi);
}

double sum_nll(const std::vector<Pair>& pairs, double q) {
  double s = 0.0;
  for (const Pair& p : pairs) s += pair_nll(p, q);
  return s;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double log_sum_exp_mean(const std::vector<double>& logs) {
  const double mx = *std::max_element(logs.begin(), logs.end());
  if (!std::isfinite(mx)) return mx;
  double s = 0.0;
  for (double l : logs) s += std::exp(l - mx);
  return mx + std::log(s / static_cast<double>(logs.size()));
}

}  // namespace

std::vector<MotionModelSpec> default_motion_models() {
  return {{"cv", MotionKind::FixedBeta, 0.0},
          {"beta-0.61", MotionKind::FixedBeta, 0.61},
          {"beta-1.59", MotionKind::FixedBeta, 1.59},
          {"marginal", MotionKind::Marginal, 0.0},
          {"marginal-history", MotionKind::MarginalHistory, 0.0},
          {"stationary", MotionKind::Stationary, 0.0}};
}

void MotionEvalConfig::validate(Validator& v) const {
  v.check(std::isfinite(obs_sigma) && obs_sigma > 0.0, "obs_sigma", obs_sigma, "must be > 0 (m)");
  v.check(std::isfinite(filter_q) && filter_q > 0.0, "filter_q", filter_q, "must be > 0 (m²/s³)");
  v.check(std::isfinite(birth_velocity_sigma) && birth_velocity_sigma > 0.0, "birth_velocity_sigma",
          birth_velocity_sigma, "must be > 0 (m/s)");
  v.check(min_observed >= 2, "min_observed", min_observed, "must be >= 2 (a velocity needs two samples)");
  v.check(std::isfinite(max_horizon_s) && max_horizon_s > 0.0, "max_horizon_s", max_horizon_s, "must be > 0 (s)");
  v.check(std::isfinite(default_q) && default_q > 0.0, "default_q", default_q, "must be > 0");
  v.check(std::isfinite(q_min) && q_min > 0.0, "q_min", q_min, "must be > 0");
  v.check(std::isfinite(q_max) && q_max > q_min, "q_max", q_max, "must be > q_min");
  v.nested("prior", prior);
  v.check(std::isfinite(history_s) && history_s > 0.0, "history_s", history_s, "must be > 0 (s)");
  v.check(!models.empty(), "models", models.size(), "must name at least one model");
  for (std::size_t i = 0; i < speed_bins.size(); ++i) {
    v.check(std::isfinite(speed_bins[i]) && speed_bins[i] > (i == 0 ? 0.0 : speed_bins[i - 1]),
            "speed_bins[" + std::to_string(i) + "]", speed_bins[i], "must be > 0 and increasing (m/s)");
  }
  for (const auto& m : models) {
    v.check(std::isfinite(m.beta) && m.beta >= 0.0, "models." + m.name + ".beta", m.beta, "must be >= 0 (1/s)");
  }
}

double mahalanobis2(const Eigen::Vector2d& d, const Eigen::Matrix2d& S) {
  const double det = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
  if (!(det > 0.0) || !(S(0, 0) > 0.0)) return std::numeric_limits<double>::infinity();
  return (S(1, 1) * d.x() * d.x() - (S(0, 1) + S(1, 0)) * d.x() * d.y() + S(0, 0) * d.y() * d.y()) / det;
}

double gaussian_nll(const Eigen::Vector2d& d, const Eigen::Matrix2d& S) {
  const double m2 = mahalanobis2(d, S);
  if (!std::isfinite(m2)) return std::numeric_limits<double>::infinity();
  const double det = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
  return 0.5 * m2 + 0.5 * std::log(det) + std::log(2.0 * std::numbers::pi);
}

double ellipse_mass(double k) { return -std::expm1(-0.5 * k * k); }

namespace {

/// The filter over one track; adds −ln N(innovation) per update to *nll.
std::vector<PersonState4> run_filter(const hal::sim::Trajectory& track, const MotionEvalConfig& cfg, double q_f,
                                     double* nll, bool keep) {
  std::vector<PersonState4> out;
  if (keep) out.reserve(track.t.size());
  if (track.t.empty()) return out;
  people::Vector4 x;
  x << track.p[0].x(), track.p[0].y(), 0.0, 0.0;
  people::Matrix4 P = people::Matrix4::Zero();
  const double r = cfg.obs_sigma * cfg.obs_sigma, bv = cfg.birth_velocity_sigma * cfg.birth_velocity_sigma;
  P.diagonal() << r, r, bv, bv;
  const Eigen::Matrix2d R = r * Eigen::Matrix2d::Identity();
  auto push = [&] {
    if (!keep) return;
    PersonState4 s;
    s.p = x.head<2>();
    s.v = x.tail<2>();
    s.cov = 0.5 * (P + P.transpose());
    out.push_back(s);
  };
  push();
  for (std::size_t i = 1; i < track.t.size(); ++i) {
    const double dt = track.t[i] - track.t[i - 1];
    people::cv_predict(x, P, dt, people::cv_process_noise(dt, q_f));
    // Position measurement: H = [I 0]. Joseph form keeps P symmetric PD.
    const Eigen::Matrix2d S = P.topLeftCorner<2, 2>() + R;
    const Eigen::Vector2d innovation = track.p[i] - x.head<2>();
    if (nll != nullptr) *nll += gaussian_nll(innovation, S);
    const people::Matrix42 K = P.leftCols<2>() * S.inverse();
    x += K * innovation;
    people::Matrix4 IKH = people::Matrix4::Identity();
    IKH.leftCols<2>() -= K;
    P = IKH * P * IKH.transpose() + K * R * K.transpose();
    push();
  }
  return out;
}

}  // namespace

std::vector<PersonState4> filter_track(const hal::sim::Trajectory& track, const MotionEvalConfig& cfg) {
  return run_filter(track, cfg, cfg.filter_q, nullptr, true);
}

double filter_innovation_nll(const std::vector<hal::sim::Trajectory>& tracks, const MotionEvalConfig& cfg) {
  double nll = 0.0;
  for (const auto& tr : tracks) (void)run_filter(tr, cfg, cfg.filter_q, &nll, false);
  return nll;
}

namespace {

/// The β posterior's weights at origin i of a track: conditioned on the filtered
/// velocity nearest history_s before it (at least half as old), else the prior.
void origin_weights(const hal::sim::Trajectory& tr, const std::vector<PersonState4>& st, std::size_t i,
                    std::span<const double> betas, const MotionEvalConfig& cfg, std::span<double> w) {
  planning::PastVelocity past;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t h = i; h-- > 0;) {
    const double age = tr.t[i] - tr.t[h];
    if (age < 0.5 * cfg.history_s) continue;
    const double off = std::abs(age - cfg.history_s);
    if (off >= best) break;
    best = off;
    past.valid = true;
    past.age_s = age;
    past.v = st[h].v;
    past.cov = st[h].cov.bottomRightCorner<2, 2>();
  }
  (void)planning::intention_posterior_weights(betas, past, st[i].v, st[i].cov.bottomRightCorner<2, 2>(),
                                              cfg.default_q, w);
}

FileResult evaluate_impl(const std::vector<hal::sim::Trajectory>& tracks, const std::string& name,
                         const MotionEvalConfig& cfg, std::vector<std::vector<Pair>>* keep) {
  Validator v("motion");
  cfg.validate(v);
  throw_if_invalid(v, name);

  FileResult fr;
  fr.name = name;
  fr.tracks = tracks.size();
  std::vector<double> gaps;
  for (const auto& tr : tracks) {
    fr.samples += tr.t.size();
    for (std::size_t i = 1; i < tr.t.size(); ++i) gaps.push_back(tr.t[i] - tr.t[i - 1]);
  }
  fr.dt = median(gaps);
  if (!(fr.dt > 0.0)) {
    // No track has two samples: nothing to predict; an empty but valid result.
    for (const auto& spec : cfg.models) fr.models.push_back({spec, 0.0, 0.0, 0.0, {}, {}});
    return fr;
  }
  const int k_max = std::max(1, static_cast<int>(std::floor(cfg.max_horizon_s / fr.dt + 1e-6)));

  MotionEvalConfig fcfg = cfg;
  if (cfg.fit_filter_q) {
    fcfg.filter_q = fit_log_q(
        [&](double q) {
          MotionEvalConfig c = cfg;
          c.filter_q = q;
          return filter_innovation_nll(tracks, c);
        },
        cfg.q_min, cfg.q_max);
  }
  fr.filter_q = fcfg.filter_q;
  fr.filter_q_fitted = cfg.fit_filter_q;
  std::vector<std::vector<PersonState4>> states;
  states.reserve(tracks.size());
  for (const auto& tr : tracks) states.push_back(filter_track(tr, fcfg));
  const auto betas = planning::stratified_beta_samples(cfg.prior);
  const bool any_history = std::any_of(cfg.models.begin(), cfg.models.end(),
                                       [](const MotionModelSpec& m) { return m.kind == MotionKind::MarginalHistory; });
  std::vector<double> weights(betas.size());

  std::vector<std::vector<Pair>> pairs(cfg.models.size());
  const auto min_origin = static_cast<std::size_t>(cfg.min_observed - 1);
  for (std::size_t ti = 0; ti < tracks.size(); ++ti) {
    const auto& tr = tracks[ti];
    for (std::size_t i = min_origin; i < tr.t.size(); ++i) {
      const PersonState4& x = states[ti][i];
      if (any_history) origin_weights(tr, states[ti], i, betas, fcfg, weights);
      bool any = false;
      std::vector<double> disp_sum(cfg.models.size(), 0.0);
      int steps = 0;
      for (std::size_t j = i + 1; j < tr.t.size(); ++j) {
        const double t = tr.t[j] - tr.t[i];
        const double kf = t / fr.dt;
        const int k = static_cast<int>(std::lround(kf));
        if (k > k_max) break;
        if (std::abs(kf - k) > 0.1 || k < 1) {
          ++fr.off_grid;
          continue;
        }
        ++steps;
        any = true;
        for (std::size_t mi = 0; mi < cfg.models.size(); ++mi) {
          const auto& spec = cfg.models[mi];
          Gaussian2 g;
          double s = 0.0;
          if (spec.kind == MotionKind::Stationary) {
            g.mean = x.p;
            g.cov = x.cov.topLeftCorner<2, 2>();
            s = t;
          } else {
            const planning::IntentionMoments mo =
                spec.kind == MotionKind::Marginal          ? planning::intention_moments(t, betas)
                : spec.kind == MotionKind::MarginalHistory ? planning::intention_moments_weighted(t, betas, weights)
                                                           : planning::intention_moments_fixed(t, spec.beta);
            g = planning::predict_position(x, mo, 0.0);
            s = mo.s;
          }
          const Eigen::Vector2d d = tr.p[j] - g.mean;
          disp_sum[mi] += d.norm();
          pairs[mi].push_back({d.x(), d.y(), g.cov(0, 0), g.cov(0, 1), g.cov(1, 1), s, t,
                               disp_sum[mi] / steps, x.v.norm(), static_cast<std::uint32_t>(ti),
                               static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j), k});
        }
      }
      if (any) ++fr.origins;
    }
  }
  fr.pairs = pairs.empty() ? 0 : pairs[0].size();

  for (std::size_t mi = 0; mi < cfg.models.size(); ++mi) {
    const auto& spec = cfg.models[mi];
    const auto& pm = pairs[mi];
    ModelResult mr;
    mr.spec = spec;
    const auto total = [&](double q) { return sum_nll(pm, q); };
    mr.q_fit = pm.empty() ? cfg.default_q : fit_log_q(total, cfg.q_min, cfg.q_max);
    const double n = static_cast<double>(std::max<std::size_t>(1, pm.size()));
    mr.nll_fit = total(mr.q_fit) / n;
    mr.nll_default = total(cfg.default_q) / n;
    const auto metrics = [&](double q) {
      std::vector<HorizonMetrics> hm(static_cast<std::size_t>(k_max));
      for (int k = 1; k <= k_max; ++k) {
        hm[static_cast<std::size_t>(k - 1)].k = k;
        hm[static_cast<std::size_t>(k - 1)].horizon_s = k * fr.dt;
      }
      std::vector<double> comp(betas.size()), w(betas.size());
      for (const Pair& p : pm) {
        HorizonMetrics& h = hm[static_cast<std::size_t>(p.k - 1)];
        const Eigen::Vector2d d(p.dx, p.dy);
        Eigen::Matrix2d S;
        S << p.a00 + q * p.s, p.a01, p.a01, p.a11 + q * p.s;
        const double m2 = mahalanobis2(d, S);
        const double nll = pair_nll(p, q);
        double nll_mix = nll;
        if (spec.kind == MotionKind::Marginal || spec.kind == MotionKind::MarginalHistory) {
          // The mixture itself: one Gaussian per β sample, weighted by the prior or the posterior.
          const PersonState4& x = states[p.track][p.origin];
          const Eigen::Vector2d obs = tracks[p.track].p[p.j];
          const double u = 1.0 / static_cast<double>(betas.size());
          if (spec.kind == MotionKind::MarginalHistory) {
            origin_weights(tracks[p.track], states[p.track], p.origin, betas, fcfg, w);
          } else {
            std::fill(w.begin(), w.end(), u);
          }
          for (std::size_t b = 0; b < betas.size(); ++b) {
            const Gaussian2 g = planning::predict_position_for_beta(x, p.t, betas[b], q);
            // ln(w_b / (1/K)) shifts each component so that the mean below is the weighted sum.
            comp[b] = w[b] > 0.0 ? -gaussian_nll(obs - g.mean, g.cov) + std::log(w[b] / u)
                                 : -std::numeric_limits<double>::infinity();
          }
          nll_mix = -log_sum_exp_mean(comp);
        }
        ++h.n;
        h.ade += p.ade;
        h.fde += std::hypot(p.dx, p.dy);
        h.nll += nll;
        h.nll_mixture += nll_mix;
        h.cover1 += m2 <= 1.0 ? 1.0 : 0.0;
        h.cover2 += m2 <= 4.0 ? 1.0 : 0.0;
      }
      for (auto& h : hm) {
        if (h.n == 0) continue;
        const double c = static_cast<double>(h.n);
        h.ade /= c;
        h.fde /= c;
        h.nll /= c;
        h.nll_mixture /= c;
        h.cover1 /= c;
        h.cover2 /= c;
      }
      return hm;
    };
    mr.at_fit = metrics(mr.q_fit);
    mr.at_default = metrics(cfg.default_q);
    fr.models.push_back(std::move(mr));
  }
  if (keep != nullptr) *keep = std::move(pairs);
  return fr;
}

}  // namespace

FileResult evaluate_tracks(const std::vector<hal::sim::Trajectory>& tracks, const std::string& name,
                           const MotionEvalConfig& cfg) {
  return evaluate_impl(tracks, name, cfg, nullptr);
}


MotionResult evaluate_motion(const std::vector<std::filesystem::path>& files, const MotionEvalConfig& cfg) {
  MotionResult r;
  r.config = cfg;
  // Every file's pairs are kept (tens of MB for the three ETH/UCY files) so the
  // pooled fit maximises the summed likelihood exactly.
  std::vector<std::vector<std::vector<Pair>>> kept(files.size());
  for (std::size_t f = 0; f < files.size(); ++f) {
    const auto tracks = hal::sim::load_trajectory_csv(files[f]);
    FileResult fr = evaluate_impl(tracks, files[f].stem().string(), cfg, &kept[f]);
    fr.path = files[f].string();
    r.files.push_back(std::move(fr));
  }
  for (std::size_t mi = 0; mi < cfg.models.size(); ++mi) {
    PooledFit pf;
    pf.model = cfg.models[mi].name;
    const auto total = [&](double q) {
      double s = 0.0;
      for (const auto& per_model : kept) {
        if (mi < per_model.size()) s += sum_nll(per_model[mi], q);
      }
      return s;
    };
    for (const auto& per_model : kept) pf.pairs += mi < per_model.size() ? per_model[mi].size() : 0;
    if (pf.pairs > 0) {
      pf.q_fit = fit_log_q(total, cfg.q_min, cfg.q_max);
      pf.nll_fit = total(pf.q_fit) / static_cast<double>(pf.pairs);
      pf.nll_default = total(cfg.default_q) / static_cast<double>(pf.pairs);
    }
    for (std::size_t b = 0; b <= cfg.speed_bins.size(); ++b) {
      SpeedBinFit bf;
      bf.lo = b == 0 ? 0.0 : cfg.speed_bins[b - 1];
      bf.hi = b < cfg.speed_bins.size() ? cfg.speed_bins[b] : std::numeric_limits<double>::infinity();
      std::vector<Pair> in_bin;  // this model's pairs of every file whose origin speed is in the bin
      for (const auto& per_model : kept) {
        if (mi >= per_model.size()) continue;
        for (const Pair& p : per_model[mi]) {
          if (p.speed >= bf.lo && p.speed < bf.hi) in_bin.push_back(p);
        }
      }
      bf.pairs = in_bin.size();
      if (bf.pairs > 0) {
        const auto nll = [&](double q) { return sum_nll(in_bin, q); };
        bf.q_fit = fit_log_q(nll, cfg.q_min, cfg.q_max);
        const double n = static_cast<double>(bf.pairs);
        bf.nll_fit = nll(bf.q_fit) / n;
        bf.nll_default = nll(cfg.default_q) / n;
      }
      pf.by_speed.push_back(bf);
    }
    r.pooled.push_back(pf);
  }
  return r;
}

}  // namespace carenav::eval
