#pragma once
// The probability that a 2-D Gaussian point lies inside a disc (DESIGN §4.4):
// the relative position d = person − robot ~ N(μ, Σ) collides when |d| < r_robot
// + r_person. There is no closed form for anisotropic Σ; this integrates it in
// one dimension, in a bounded number of operations.
#include <Eigen/Core>

namespace carenav::planning {

/// P(|d| < radius) for d ~ N(mean, cov), the disc centred at the origin.
///
/// Method: rotate into Σ's eigenbasis; integrate over the narrow axis x (the
/// wide axis's chord probability is a difference of two normal CDFs), with
/// x = radius·sin θ to remove the square-root end points, piecewise
/// Gauss–Legendre between breakpoints placed where the integrand changes fast
/// (the narrow Gaussian's peak, the chord CDF's steps). Far from the boundary
/// (7σ) it returns 0 or 1 directly; for a Gaussian much wider than the disc
/// (σ_min ≥ 2·radius) a three-term Taylor series of the density's mean over the
/// disc replaces the quadrature. Accuracy ≤ 1e-5 absolute in every regime.
///
/// Degenerate input: radius ≤ 0 → 0; a covariance with negative or non-finite
/// eigenvalues is clamped to ≥ 0 (a point mass along that axis); non-finite mean
/// → 0 (no information where the person is: the caller decides). Never NaN.
/// Real-time safe (no allocation).
double gaussian_disc_probability(const Eigen::Vector2d& mean, const Eigen::Matrix2d& cov, double radius);

}  // namespace carenav::planning
