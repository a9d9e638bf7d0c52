#include "carenav/planning/collision/gaussian_disc.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <Eigen/Eigenvalues>

namespace carenav::planning {
namespace {

constexpr double kTail = 7.0;  // σ beyond which the mass is < 3e-12

/// The reference rule: 10-point Gauss–Legendre (positive half of the nodes on
/// [−1, 1]) on panels of ≤ 4σ, the library erfc: ~1e-10.
struct PreciseRule {
  static constexpr std::array<double, 5> kNode{0.1488743389816312, 0.4333953941292472, 0.6794095682990244,
                                               0.8650633666889845, 0.9739065285171717};
  static constexpr std::array<double, 5> kWeight{0.2955242247147529, 0.2692667193099963, 0.2190863625159820,
                                                 0.1494513491505806, 0.0666713443086881};
  static constexpr double kPanelSigmas = 4.0;
  static constexpr double kMaxPanel = 4.0;  // rad: no cap
  static double cdf(double z) { return 0.5 * std::erfc(-z * (0.5 * std::numbers::sqrt2)); }
};

/// The real-time rule: 6-point Gauss–Legendre on the same panels and a
/// one-exponential normal CDF (Abramowitz–Stegun 7.1.26, |error| ≤ 1.5e-7 on
/// erf, so ≤ 1.5e-7 on the chord probability and on the integral, whose
/// weights sum to ≤ 1). The node count is set by the tests against the
/// reference rule over the whole narrow regime.
struct FastRule {
  static constexpr std::array<double, 3> kNode{0.2386191860831969, 0.6612093864662645, 0.9324695142031521};
  static constexpr std::array<double, 3> kWeight{0.4679139345726910, 0.3607615730481386, 0.1713244923791704};
  static constexpr double kPanelSigmas = 4.0;
  static constexpr double kMaxPanel = 1.0;  // rad: the cos θ and chord factors need panels too
  static double cdf(double z) {
    const double x = std::abs(z) * (0.5 * std::numbers::sqrt2);
    const double t = 1.0 / (1.0 + 0.3275911 * x);
    const double poly =
        t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
    const double half_erfc = 0.5 * poly * std::exp(-x * x);
    return z >= 0.0 ? 1.0 - half_erfc : half_erfc;
  }
};

template <class Rule>
struct Integrand {
  double R, ma, sa, mb, sb;
  // The chord probability along the wide axis at half-length h.
  double chord(double h) const { return Rule::cdf((h - mb) / sb) - Rule::cdf((-h - mb) / sb); }
  /// The integrand at θ, given sin θ and cos θ.
  double operator()(double s, double c) const {
    const double z = (R * s - ma) / sa;
    const double pdf = std::exp(-0.5 * z * z) / (sa * std::sqrt(2.0 * std::numbers::pi));
    return pdf * chord(R * c) * R * c;
  }
};

template <class Rule>
class Breakpoints {
 public:
  /// `max_panel` (rad): wider sub-intervals are split, so no panel spans many
  /// feature widths of the integrand.
  Breakpoints(double lo, double hi, double max_panel) : lo_(lo), hi_(hi), max_panel_(max_panel) {
    v_[n_++] = lo;
    v_[n_++] = hi;
  }
  double width() const { return hi_ - lo_; }
  void add(double t) {
    if (t > lo_ && t < hi_ && n_ < v_.size()) v_[n_++] = t;
  }
  /// Breakpoints ±acos(h / R) for a chord half-length h.
  void add_h(double h, double R) {
    if (h <= 0.0 || h >= R) return;
    const double t = std::acos(h / R);
    add(t);
    add(-t);
  }
  double integrate(const Integrand<Rule>& f) {
    std::sort(v_.begin(), v_.begin() + static_cast<std::ptrdiff_t>(n_));
    constexpr std::size_t kHalf = Rule::kNode.size();
    double sum = 0.0;
    for (std::size_t i = 0; i + 1 < n_; ++i) {
      const double a = v_[i], b = v_[i + 1];
      if (b <= a) continue;
      const int pieces = std::max(1, static_cast<int>(std::ceil((b - a) / max_panel_)));
      const double w = (b - a) / pieces, half = 0.5 * w;
      // sin/cos of the node offsets, shared by the equal panels of this
      // interval; each panel needs only its midpoint's (angle addition).
      std::array<double, kHalf> so{}, co{};
      for (std::size_t q = 0; q < kHalf; ++q) {
        so[q] = std::sin(half * Rule::kNode[q]);
        co[q] = std::cos(half * Rule::kNode[q]);
      }
      for (int k = 0; k < pieces; ++k) {
        const double mid = a + (k + 0.5) * w;
        const double sm = std::sin(mid), cm = std::cos(mid);
        double s = 0.0;
        for (std::size_t q = 0; q < kHalf; ++q) {
          const double ds = cm * so[q], dc = sm * so[q];
          s += Rule::kWeight[q] * (f(sm * co[q] - ds, cm * co[q] + dc) + f(sm * co[q] + ds, cm * co[q] - dc));
        }
        sum += s * half;
      }
    }
    return sum;
  }

 private:
  std::array<double, 24> v_{};
  std::size_t n_ = 0;
  double lo_, hi_, max_panel_;
};

template <class Rule, bool kSeries = true>
double disc_probability(const Eigen::Vector2d& mean, const Eigen::Matrix2d& cov, double radius) {
  if (!(radius > 0.0) || !std::isfinite(radius) || !mean.allFinite()) return 0.0;
  // Eigen-decomposition of the symmetric part, in closed form.
  const double a = cov(0, 0), c = cov(1, 1), b = 0.5 * (cov(0, 1) + cov(1, 0));
  double half_diff = 0.5 * (a - c), mid = 0.5 * (a + c);
  double rad = std::hypot(half_diff, b);
  double l_major = mid + rad, l_minor = mid - rad;
  double phi = 0.5 * std::atan2(2.0 * b, a - c);  // direction of the major axis
  if (!std::isfinite(l_major) || !std::isfinite(l_minor) || !std::isfinite(phi)) {
    // A non-finite covariance says nothing about where the person is.
    return 0.0;
  }
  l_major = std::max(l_major, 0.0);
  l_minor = std::max(l_minor, 0.0);
  const double cs = std::cos(phi), sn = std::sin(phi);
  const double mb = cs * mean.x() + sn * mean.y();   // along the major (wide) axis
  const double ma = -sn * mean.x() + cs * mean.y();  // along the minor (narrow) axis
  const double sb = std::sqrt(l_major), sa = std::sqrt(l_minor);
  const double R = radius;

  const double rho = mean.norm();
  if (rho - R > kTail * sb) return 0.0;
  if (R - rho > kTail * sb) return 1.0;

  // Point masses: a degenerate axis makes the integral a lookup.
  const double tiny = 1e-9 * R;
  if (sb <= tiny) return rho < R ? 1.0 : (rho == R ? 0.5 : 0.0);
  if (sa <= tiny) {
    if (std::abs(ma) >= R) return 0.0;
    // One chord, no quadrature: the library erfc costs nothing here.
    const Integrand<PreciseRule> f{R, ma, 1.0, mb, sb};
    return f.chord(std::sqrt(R * R - ma * ma));
  }

  if (kSeries && sa >= kDiscSeriesSigma * R) {
    // Wide Gaussian: the series, with S⁻¹ from the eigen-decomposition.
    const double ia = 1.0 / l_minor, ib = 1.0 / l_major;
    const double a_inv = cs * cs * ib + sn * sn * ia, b_inv = cs * sn * (ib - ia), c_inv = sn * sn * ib + cs * cs * ia;
    return gaussian_disc_series(mean.x(), mean.y(), a_inv, b_inv, c_inv, 1.0 / (sa * sb), R);
  }

  const double xlo = std::max(-R, ma - kTail * sa), xhi = std::min(R, ma + kTail * sa);
  if (xhi <= xlo) return 0.0;
  const Integrand<Rule> f{R, ma, sa, mb, sb};
  // The narrow Gaussian is at least sa / R wide in θ; panels of a few widths.
  const double max_panel = std::min(Rule::kPanelSigmas * sa / R, Rule::kMaxPanel);
  Breakpoints<Rule> bp(std::asin(std::clamp(xlo / R, -1.0, 1.0)), std::asin(std::clamp(xhi / R, -1.0, 1.0)),
                       max_panel);
  // Panels of at most a few σa/R resolve the narrow Gaussian everywhere in the
  // window; the chord CDF's steps get breakpoints of their own only where they
  // are much narrower than a panel (near the poles, θ* → 0).
  const double window = bp.width();
  const double amb = std::abs(mb);
  if (amb < R + 5.0 * sb) {
    // Width in θ of the chord CDF's step where the chord half-length equals |mb|.
    const double s_star = std::sqrt(std::max(0.0, 1.0 - std::min(1.0, amb / R) * std::min(1.0, amb / R)));
    const double step = sb / (R * std::max(s_star, 0.05));
    if (4.0 * step < max_panel && 6.0 * step < window) {
      for (double k : {-5.0, -2.0, 0.0, 2.0, 5.0}) bp.add_h(amb + k * sb, R);
    }
  }
  return std::clamp(bp.integrate(f), 0.0, 1.0);
}

}  // namespace

double gaussian_disc_probability(const Eigen::Vector2d& mean, const Eigen::Matrix2d& cov, double radius) {
  return disc_probability<FastRule>(mean, cov, radius);
}

double gaussian_disc_probability_reference(const Eigen::Vector2d& mean, const Eigen::Matrix2d& cov, double radius) {
  return disc_probability<PreciseRule>(mean, cov, radius);
}

DiscMassTable::DiscMassTable() {
  // Row j reaches y_max(s_j) plus the interpolation stencil; rows grow with s,
  // so row j + 1 holds every index row j does.
  for (int j = 0; j < kNs; ++j) {
    const auto n = static_cast<std::size_t>((y_max(j * kDs) - kY0) / kDy) + 3;
    start_[static_cast<std::size_t>(j) + 1] = start_[static_cast<std::size_t>(j)] + n;
  }
  std::vector<double> v(start_[kNs], 0.0);
  // Gauss–Hermite rules for E[f(Z)], Z ~ N(0, 1) (Golub–Welsch: the eigenvalues of
  // the probabilists' Hermite Jacobi matrix are the nodes, the squared first
  // components of its eigenvectors the weights). Positive nodes only: f(±z) share
  // a weight.
  for (std::size_t r = 0; r < kRulePoints.size(); ++r) {
    const int n = kRulePoints[r];
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n);
    for (int k = 1; k < n; ++k) J(k - 1, k) = J(k, k - 1) = std::sqrt(static_cast<double>(k));
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(J);
    GaussHermite& g = rules_[r];
    g.half = n / 2;
    for (int k = 0; k < g.half; ++k) {
      const int e = n / 2 + k;  // eigenvalues ascend: the positive half
      g.node[static_cast<std::size_t>(k)] = es.eigenvalues()(e);
      const double v0 = es.eigenvectors()(0, e);
      g.weight[static_cast<std::size_t>(k)] = v0 * v0;
    }
    // The outermost nodes of the larger rules weigh ~1e-7 and less: left out,
    // they cost at most 2·Σw of the mass (one-sided, never more), and a node.
    g.used = g.half;
    double dropped = 0.0;
    while (g.used > 1 && dropped + g.weight[static_cast<std::size_t>(g.used - 1)] <= kDroppedWeight) {
      dropped += g.weight[static_cast<std::size_t>(--g.used)];
    }
  }
  for (int j = 0; j < kNs; ++j) {
    const double s = j * kDs;  // σ / R
    double* row = v.data() + start_[static_cast<std::size_t>(j)];
    const auto n = static_cast<int>(start_[static_cast<std::size_t>(j) + 1] - start_[static_cast<std::size_t>(j)]);
    int first = 0;  // the first node with ρ² ≥ 0
    for (int i = 0; i < n; ++i) {
      const double y = kY0 + i * kDy;  // (ρ² − R²) / (2Rσ), R = 1
      if (j == 0) {
        row[i] = PreciseRule::cdf(-y);  // σ ≪ R: the disc's rim is a straight line, y = t
        continue;
      }
      const double rho2 = 1.0 + 2.0 * s * y;
      if (rho2 < 0.0) {
        first = i + 1;
        continue;
      }
      row[i] = disc_probability<PreciseRule, false>({std::sqrt(rho2), 0.0}, s * s * Eigen::Matrix2d::Identity(), 1.0);
    }
    // No ρ has y below −1/(2s), but the cell across it interpolates, and so
    // does this row for the narrower row below it, whose y reaches down to
    // −1/(2s_{j−1}): the mass is analytic in ρ², so a cubic through the first
    // four nodes continues it there; deeper cells, out of every query's reach,
    // repeat the last.
    if (first > 0 && j > 0) {
      const double reach = (j > 1 ? 0.5 / ((j - 1) * kDs) : -kYMin) - 0.5 / s;
      const int depth = std::min(first, static_cast<int>(reach / kDy) + 3);
      const double* f = row + first;
      for (int i = first - 1; i >= 0; --i) {
        if (first - i > depth) {
          row[i] = row[i + 1];
          continue;
        }
        const double u = i - first;  // Lagrange weights on the nodes u = 0, 1, 2, 3
        row[i] = -(u - 1) * (u - 2) * (u - 3) / 6.0 * f[0] + u * (u - 2) * (u - 3) / 2.0 * f[1] -
                 u * (u - 1) * (u - 3) / 2.0 * f[2] + u * (u - 1) * (u - 2) / 6.0 * f[3];
      }
    }
  }
  // Each cell holds what its bilinear interpolation reads, in one cache line.
  cells_.assign(4 * start_[kNs], 0.0);
  for (std::size_t j = 0; j + 1 < static_cast<std::size_t>(kNs); ++j) {
    const double* r0 = v.data() + start_[j];
    const double* r1 = v.data() + start_[j + 1];
    for (std::size_t i = 0; i + 1 < start_[j + 1] - start_[j]; ++i) {
      double* c = cells_.data() + 4 * (start_[j] + i);
      c[0] = r0[i];
      c[1] = r0[i + 1] - r0[i];
      c[2] = r1[i];
      c[3] = r1[i + 1] - r1[i];
    }
  }
}

const DiscMassTable& DiscMassTable::instance() {
  static const DiscMassTable table;
  return table;
}

}  // namespace carenav::planning
