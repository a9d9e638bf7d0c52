#include "carenav/eval/motion_kstudy.hpp"

#include <algorithm>
#include <cmath>

#include "carenav/planning/prediction/intention_model.hpp"

namespace carenav::eval {

double marginal_mean_factor_exact(double t) { return std::log1p(t); }

double marginal_mean_sq_factor_exact(double t) {
  return (1.0 + 2.0 * t) * std::log1p(2.0 * t) - 2.0 * (1.0 + t) * std::log1p(t);
}

double marginal_noise_factor_exact(double t) {
  const double x = 1.0 + 2.0 * t, y = 1.0 + t;
  return x * x * std::log1p(2.0 * t) / 4.0 - (x * x - 1.0) / 8.0 - y * y * std::log1p(t) + (y * y - 1.0) / 2.0;
}

double kstudy_mean_error_bound(int k, double t) {
  const double h = 1.0 / static_cast<double>(k);
  // τ in [0, min(t, 1)): h (a + bτ) e^(−cτ) with c = ln K, integrated exactly.
  const double T = std::min(t, 1.0), a = 0.044, b = 1.0 / 8.0, c = std::log(static_cast<double>(k));
  const double i0 = c > 0.0 ? -std::expm1(-c * T) / c : T;
  const double i1 = c > 0.0 ? (1.0 - std::exp(-c * T) * (1.0 + c * T)) / (c * c) : 0.5 * T * T;
  const double low = h * (a * i0 + b * i1);
  // τ in [1, t]: τ h²/8.
  const double high = t > 1.0 ? h * h * (t * t - 1.0) / 16.0 : 0.0;
  return low + high;
}

std::vector<KStudyRow> kstudy(const std::vector<int>& ks, double t_max, double dt) {
  std::vector<KStudyRow> rows;
  const int steps = static_cast<int>(std::floor(t_max / dt + 1e-9));
  for (int k : ks) {
    planning::IntentionPriorConfig prior;
    prior.samples = k;
    const auto betas = planning::stratified_beta_samples(prior);
    KStudyRow r;
    r.k = k;
    for (int i = 0; i <= steps; ++i) {
      const double t = i * dt;
      const auto mo = planning::intention_moments(t, betas);
      const double em = marginal_mean_factor_exact(t), em2 = marginal_mean_sq_factor_exact(t);
      r.mean_err = std::max(r.mean_err, std::abs(mo.m - em));
      r.mean_sq_err = std::max(r.mean_sq_err, std::abs(mo.m2 - em2));
      r.var_err = std::max(r.var_err, std::abs((mo.m2 - mo.m * mo.m) - (em2 - em * em)));
      r.noise_err = std::max(r.noise_err, std::abs(mo.s - marginal_noise_factor_exact(t)));
    }
    r.mean_bound = kstudy_mean_error_bound(k, t_max);
    rows.push_back(r);
  }
  return rows;
}

}  // namespace carenav::eval
