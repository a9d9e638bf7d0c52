#pragma once
// The probability that a 2-D Gaussian point lies inside a disc (DESIGN §4.4):
// the relative position d = person − robot ~ N(μ, Σ) collides when |d| < r_robot
// + r_person. There is no closed form for anisotropic Σ; this integrates it in
// one dimension, in a bounded number of operations; a Gaussian wider than the
// disc has a four-term series that needs no eigen-decomposition (the planner's
// hot path calls it directly, see people_collision.cpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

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

/// The same integral with a 10-point rule and the library erfc (~1e-10): the
/// reference the real-time rule above is tested against; not for the hot path
/// (about twice the cost).
double gaussian_disc_probability_reference(const Eigen::Vector2d& mean, const Eigen::Matrix2d& cov, double radius);

/// σ_min / radius from which gaussian_disc_series is used (error ≤ 1e-4 there,
/// measured against the quadrature over random means and anisotropies).
inline constexpr double kDiscSeriesSigma = 1.1;

/// The disc mass of N(mean, S) for a Gaussian wider than the disc: πR² times the
/// mean of the density over the disc, by the series Σₙ (R²/4)ⁿ Δⁿf(0) / (n!(n+1)!)
/// to n = 3, with the Laplacians of the Gaussian in closed form. Input: the mean
/// (mx, my), S⁻¹ = [a b; b c] and 1/√det S. Only for σ_min(S) ≥ kDiscSeriesSigma·R.
/// Branch-free, no eigen-decomposition: the planner's per-pair hot path.
/// Real-time safe.
inline double gaussian_disc_series(double mx, double my, double a, double b, double c, double inv_sqrt_det,
                                   double R) {
  const double wx = a * mx + b * my, wy = b * mx + c * my;  // S⁻¹μ
  const double s = wx * wx + wy * wy;                        // |S⁻¹μ|²
  const double maha = mx * wx + my * wy;                     // μᵀS⁻¹μ
  const double ux = a * wx + b * wy, uy = b * wx + c * wy;   // S⁻²μ
  const double p = wx * ux + wy * uy;                        // μᵀS⁻³μ
  const double q2 = ux * ux + uy * uy;                       // μᵀS⁻⁴μ
  const double T = a + c, T2 = a * a + 2.0 * b * b + c * c;  // tr S⁻¹, tr S⁻²
  const double T3 = T * T * T - 3.0 * T * (a * c - b * b);   // tr S⁻³ (Cayley–Hamilton)
  const double d = s - T;                                    // Δf / f
  const double h = d * d - 4.0 * p + 2.0 * T2;               // Δ²f / f
  const double g = h * d - 8.0 * d * p + 24.0 * q2 + 4.0 * d * T2 - 8.0 * T3;  // Δ³f / f
  const double R2 = R * R;
  const double mean_factor = 1.0 + R2 * (d / 8.0 + R2 * (h / 192.0 + R2 * g / 9216.0));
  return std::clamp(0.5 * R2 * inv_sqrt_det * std::exp(-0.5 * maha) * mean_factor, 0.0, 1.0);
}

/// The intermediate regime without quadrature. A table of the isotropic disc
/// mass P(|d| < R), d ~ N((ρ, 0), σ² I) (1 − Marcum Q₁(ρ/σ, R/σ)), over y =
/// (ρ² − R²)/(2Rσ) and s = σ/R ∈ [0, 1.1], bilinear on a grid fine enough for
/// its error to stay ≤ 2.3e-5 (four loads a lookup: the planner's hottest line;
/// the bicubic stencil it replaces, on a 4× coarser grid, took 3× as long per
/// lookup). y ≈ (ρ − R)/σ at the rim, where the mass changes fastest, and is
/// stretched beyond it; a node's y needs no square root, which was a quarter
/// of a pair's cost when the table was over (ρ − R)/σ. An anisotropic
/// S = λ_min I + (λ_max − λ_min) u uᵀ is the isotropic mass averaged over the
/// excess along u by Gauss–Hermite (2 to 20 points, by
/// points_for). Valid for kSMin·R ≤ σ_min < kDiscSeriesSigma·R and λ_max ≤
/// (1 + kMaxExcess) λ_min; elsewhere probability() returns −1 and the caller
/// integrates. Error ≤ 1.5e-4 over that regime (tests, against
/// gaussian_disc_probability_reference; the worst, at the most anisotropic and
/// narrowest corners, is the Gauss–Hermite rule's).
class DiscMassTable {
 public:
  /// Eigenvalues of a symmetric 2×2 covariance: computed once per pair by the
  /// caller that also needs them (people_collision.cpp), then passed in.
  struct Eigen2 {
    double min = 0.0, max = 0.0;
  };
  static Eigen2 eigenvalues(double sxx, double sxy, double syy) {
    // hypot's overflow guard is not needed here (covariances of metres²) and costs.
    const double hd = 0.5 * (sxx - syy), mid = 0.5 * (sxx + syy), rad = std::sqrt(hd * hd + sxy * sxy);
    return {mid - rad, mid + rad};
  }
  static constexpr double kDs = 0.004;
  static constexpr int kNs = static_cast<int>(kDiscSeriesSigma / kDs) + 3;
  /// The rows' y: from kYMin (8σ inside the rim: mass 1 to 1e-15; ρ = 0 lies
  /// above it once s > 1/16) to 8σ outside, y = 8 + 32s, so each row is as long
  /// as its own s needs (packed: 522k entries).
  static constexpr double kDy = 0.018, kYMin = -8.0, kY0 = kYMin - 2 * kDy;
  static double y_max(double s) { return 8.0 + 32.0 * s; }
  static constexpr double kSMin = 0.05;  ///< narrower: the quadrature (cheap there, few panels)
  static constexpr double kMaxExcess = 5.0;
  /// The Gauss–Hermite rules (points), built at construction.
  static constexpr std::array<int, 10> kRulePoints{2, 4, 6, 8, 10, 12, 14, 16, 18, 20};
  static constexpr std::size_t kMaxHalf = 10;

  /// Built once per process on first use (~0.4 s): call it at construction,
  /// never first on the real-time path.
  static const DiscMassTable& instance();

  /// P(|d| < R), d ~ N((mx, my), [sxx sxy; sxy syy]), or −1 outside the regime.
  /// The Gauss–Hermite order follows the anisotropy (points_for). Real-time safe.
  double probability(double mx, double my, double sxx, double sxy, double syy, double R) const;
  /// The same with a fixed number of Gauss–Hermite points (one of kRulePoints, else
  /// −1; 0: points_for): how the orders' regimes were chosen, and their test.
  double probability(double mx, double my, double sxx, double sxy, double syy, double R, int points) const;
  /// The same with the covariance's eigenvalues already known (`e` must be
  /// eigenvalues(sxx, sxy, syy)).
  double probability(double mx, double my, double sxx, double sxy, double syy, const Eigen2& e, double R,
                     int points = 0) const;
  /// Gauss–Hermite points for excess = λ_max/λ_min − 1: the smallest rule whose
  /// error stays within 1.0e-4 over the test grid (test_gaussian_disc). The
  /// regime reaches excess 5 because a person's β-marginalised prediction with the
  /// fitted q is that elongated along the walking direction (beyond excess 2, the
  /// former limit, the quadrature took most of the planner's cycle).
  static int points_for(double excess_ratio);
  /// The index in kRulePoints of points_for's rule.
  static std::size_t rule_index(double excess_ratio);
  /// Largest excess ratio for each rule of kRulePoints but the last (above: 20).
  static constexpr std::array<double, 9> kPointsBelow{0.04, 0.35, 0.8, 1.3, 2.0, 2.5, 3.2, 3.7, 4.4};
  /// A Gauss–Hermite rule for E[f(Z)], Z ~ N(0, 1): E ≈ Σ_k weight[k]·(f(node[k]) + f(−node[k])).
  struct GaussHermite {
    std::array<double, kMaxHalf> node{}, weight{};  ///< positive nodes, each ±z's weight
    int half = 0;
    /// The nodes probability() evaluates: the outermost, whose weights sum to
    /// ≤ kDroppedWeight, are left out (12 and 14 points: one node each).
    int used = 0;
  };
  static constexpr double kDroppedWeight = 5e-7;
  /// The rule of `points` points (one of kRulePoints), else nullptr.
  const GaussHermite* rule(int points) const;
  /// The isotropic mass at distance rho, standard deviation sigma (kSMin·R ≤
  /// sigma < kDiscSeriesSigma·R).
  double isotropic(double rho, double sigma, double R) const;

 private:
  /// The cells of the two rows along s = σ/R, the weight of the second, and
  /// the largest y both hold.
  struct Column {
    const double* cells = nullptr;
    double w = 0.0, fy_hi = 0.0;  ///< fy_hi: as a grid position (y − kY0)/kDy
  };
  static constexpr double kFyMin = (kYMin - kY0) / kDy;
  DiscMassTable();
  Column column(double sigma, double R) const;
  std::array<GaussHermite, kRulePoints.size()> rules_{};
  /// Adds weight × the rows' masses at grid position fy to s0 and s1.
  void lookup(double fy, const Column& c, double weight, double& s0, double& s1) const;
  /// With F_j(i) the mass of row j (s = j·kDs) at y = kY0 + i·kDy, cell (j, i)
  /// is cells_[4 (start_[j] + i) ...] = F_j(i), F_j(i+1) − F_j(i), F_{j+1}(i),
  /// F_{j+1}(i+1) − F_{j+1}(i): one lookup's four loads from one place, two
  /// subtractions fewer (7 % of a pair's cost against two separate rows,
  /// 4× the memory: 17 MB). Doubles: floats halve it, but their conversions
  /// cost 6 % of the open-hall cycle (bench_planning, side by side).
  std::vector<double> cells_;
  std::array<std::size_t, kNs + 1> start_{};
};

// The per-pair hot path, inline: the planner's pair loop (people_collision.cpp)
// calls it for every table pair.
inline void DiscMassTable::lookup(double fy, const Column& c, double weight, double& s0, double& s1) const {
  // Clamped, not branched: beyond either end the rows hold 1 or 0 to 1e-15.
  // The comparisons send NaN to the first.
  fy = fy > kFyMin ? fy : kFyMin;
  fy = fy < c.fy_hi ? fy : c.fy_hi;
  const int i = static_cast<int>(fy);
  const double a = fy - i;
  const double* q = c.cells + 4 * i;
  s0 += weight * (q[0] + a * q[1]);
  s1 += weight * (q[2] + a * q[3]);
}

inline DiscMassTable::Column DiscMassTable::column(double sigma, double R) const {
  Column c;
  const double fs = sigma / R * (1.0 / kDs);
  const int j = static_cast<int>(fs);
  c.w = fs - j;
  c.cells = cells_.data() + 4 * start_[static_cast<std::size_t>(j)];
  c.fy_hi = (y_max(j * kDs) - kY0) * (1.0 / kDy);
  return c;
}

inline double DiscMassTable::isotropic(double rho, double sigma, double R) const {
  const Column c = column(sigma, R);
  double s0 = 0.0, s1 = 0.0;
  lookup(((rho * rho - R * R) / (2.0 * R * sigma) - kY0) * (1.0 / kDy), c, 1.0, s0, s1);
  return s0 + c.w * (s1 - s0);
}

inline std::size_t DiscMassTable::rule_index(double excess_ratio) {
  std::size_t n = 0;
  while (n < kPointsBelow.size() && excess_ratio > kPointsBelow[n]) ++n;
  return n;
}

inline int DiscMassTable::points_for(double excess_ratio) { return kRulePoints[rule_index(excess_ratio)]; }

inline const DiscMassTable::GaussHermite* DiscMassTable::rule(int points) const {
  for (std::size_t r = 0; r < kRulePoints.size(); ++r) {
    if (kRulePoints[r] == points) return &rules_[r];
  }
  return nullptr;
}

inline double DiscMassTable::probability(double mx, double my, double sxx, double sxy, double syy, double R) const {
  return probability(mx, my, sxx, sxy, syy, R, 0);
}

inline double DiscMassTable::probability(double mx, double my, double sxx, double sxy, double syy, double R,
                                         int points) const {
  return probability(mx, my, sxx, sxy, syy, eigenvalues(sxx, sxy, syy), R, points);
}

inline double DiscMassTable::probability(double mx, double my, double sxx, double sxy, double syy, const Eigen2& e,
                                         double R, int points) const {
  const double l_min = e.min, l_max = e.max;
  if (!(l_min > 0.0) || !(R > 0.0)) return -1.0;
  const double sigma = std::sqrt(l_min);
  if (!(sigma >= kSMin * R && sigma < kDiscSeriesSigma * R)) return -1.0;
  const double excess = l_max - l_min;  // along the major axis u
  if (!(excess <= kMaxExcess * l_min)) return -1.0;
  const double rho2 = mx * mx + my * my;
  if (excess <= 1e-12 * l_min) return std::clamp(isotropic(std::sqrt(rho2), sigma, R), 0.0, 1.0);
  const GaussHermite* gh = points > 0 ? rule(points) : &rules_[rule_index(excess / l_min)];
  if (gh == nullptr) return -1.0;
  const auto half = static_cast<std::size_t>(gh->used);
  // Major eigenvector from the better-conditioned row of S − λ_max I.
  double ux = sxy, uy = l_max - sxx;
  if (std::abs(l_max - syy) > std::abs(uy)) {
    ux = l_max - syy;
    uy = sxy;
  }
  // d = x + e·u, x ~ N(μ, λ_min I), e ~ N(0, excess): the isotropic mass averaged
  // over e; σ, hence the table column, is the same for every node. With |u|² =
  // excess, |μ ± z·u|² = ρ² + z²·excess ± 2z·μᵀu: no per-node vector.
  const double mu = (mx * ux + my * uy) * std::sqrt(excess / (ux * ux + uy * uy));
  const Column c = column(sigma, R);
  // The nodes' grid positions (y − kY0)/kDy first, in pairs (±z) the compiler
  // can put in one vector, then the table. (A node through the disc's centre
  // may round below −1/(2s): the row's continuation covers it.)
  const double inv = 1.0 / (2.0 * R * sigma * kDy), base0 = rho2 - R * R, off = -kY0 * (1.0 / kDy);
  std::array<double, 2 * kMaxHalf> fy;
  for (std::size_t k = 0; k < half; ++k) {
    const double z = gh->node[k];
    const double base = base0 + z * z * excess, cross = 2.0 * z * mu;
    fy[2 * k] = (base + cross) * inv + off;
    fy[2 * k + 1] = (base - cross) * inv + off;
  }
  // Each row's sum apart; the interpolation along s once, at the end.
  double s0 = 0.0, s1 = 0.0;
  for (std::size_t k = 0; k < half; ++k) {
    lookup(fy[2 * k], c, gh->weight[k], s0, s1);
    lookup(fy[2 * k + 1], c, gh->weight[k], s0, s1);
  }
  return std::clamp(s0 + c.w * (s1 - s0), 0.0, 1.0);
}

}  // namespace carenav::planning
