#pragma once
// The K study of the marginal motion model (thesis Fig. 6.2–6.3, DESIGN §4.3):
// how far the K-sample stratified approximation of the β-marginal moments is
// from the exact values under the Gamma(1, 1) prior.
//
// With β ~ Exp(1) and u = 1 − e^(−β) uniform, m(t; β) = ∫₀ᵗ (1 − u)^τ dτ, and the
// stratified samples are the midpoint rule in u. Exact references:
//   E[m]   = ln(1 + t)
//   E[m²]  = (1 + 2t) ln(1 + 2t) − 2 (1 + t) ln(1 + t)
//   E[s]   = ∫₀ᵗ E[m(τ)²] dτ   (s(t; β) = ∫₀ᵗ m(τ; β)² dτ)
//          = (1+2t)² ln(1+2t)/4 − ((1+2t)² − 1)/8 − (1+t)² ln(1+t) + ((1+t)² − 1)/2
#include <vector>

namespace carenav::eval {

double marginal_mean_factor_exact(double t);     ///< E[m(t; β)], s
double marginal_mean_sq_factor_exact(double t);  ///< E[m(t; β)²], s²
double marginal_noise_factor_exact(double t);    ///< E[s(t; β)], s³

/// A proven upper bound on |E_K[m] − ln(1 + t)| for the stratified samples of
/// Gamma(1, 1) (h = 1/K). Writing the error as ∫₀ᵗ e(τ) dτ with e(τ) the
/// midpoint-rule error of ∫₀¹ x^τ dx = 1/(1 + τ):
///  - τ ≥ 1: x^τ is convex with ∫₀¹ f'' = τ; the Peano kernel of the midpoint
///    rule is ≤ h²/8, so |e| ≤ τ h²/8;
///  - τ < 1: the first cell gives h^(1+τ) |1/(1+τ) − 2^(−τ)| ≤ 0.044 h^(1+τ), the
///    others (h²/8) ∫ₕ¹ |f''| ≤ τ h^(1+τ)/8.
/// Integrated over τ in closed form. Increasing in t.
double kstudy_mean_error_bound(int k, double t);

struct KStudyRow {
  int k = 0;
  double mean_err = 0.0;     ///< max over t of |E_K[m] − E[m]|, s
  double mean_sq_err = 0.0;  ///< of E[m²], s²
  double var_err = 0.0;      ///< of Var(m) = E[m²] − E[m]², s² (the mean-spread term)
  double noise_err = 0.0;    ///< of E[s], s³
  double mean_bound = 0.0;   ///< kstudy_mean_error_bound(k, t_max)
};

/// Max errors over t = 0, dt, …, t_max for each K. Deterministic.
std::vector<KStudyRow> kstudy(const std::vector<int>& ks, double t_max = 5.0, double dt = 0.01);

}  // namespace carenav::eval
