#include "carenav/estimation/people/leg_features.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace carenav::estimation::people {
namespace {

constexpr const char* kNames[kLegFeatureCount] = {
    "points",      "width",    "linearity", "circularity", "radius",        "boundary_length", "boundary_regularity",
    "mean_curvature", "mean_angle_diff", "distance", "spread", "bulge", "centre_behind", "occluded_left",
    "occluded_right"};

float finite_or(double x, double fallback) { return static_cast<float>(std::isfinite(x) ? x : fallback); }

}  // namespace

const char* leg_feature_name(std::size_t i) { return i < kLegFeatureCount ? kNames[i] : "?"; }

CircleFit fit_circle(std::span<const Eigen::Vector2d> pts, double sigma_floor) {
  CircleFit f;
  const std::size_t n = pts.size();
  if (n < 3) return f;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(n);
  // Algebraic (Kåsa) fit on centred points: u² + v² + D u + E v + F = 0.
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const auto& p : pts) {
    const Eigen::Vector3d row(p.x() - mean.x(), p.y() - mean.y(), 1.0);
    const double s = row.x() * row.x() + row.y() * row.y();
    A += row * row.transpose();
    b -= s * row;
  }
  Eigen::FullPivLU<Eigen::Matrix3d> lu(A);
  lu.setThreshold(1e-12);
  if (!lu.isInvertible()) return f;
  const Eigen::Vector3d s = lu.solve(b);
  Eigen::Vector2d c(-0.5 * s.x(), -0.5 * s.y());
  double r2 = c.squaredNorm() - s.z();
  if (!(r2 > 0.0) || !std::isfinite(r2)) return f;
  c += mean;
  double r = std::sqrt(r2);
  // Gauss–Newton on the geometric distances (the algebraic fit is biased to small circles).
  Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
  double ss = 0.0;
  for (int it = 0; it < 4; ++it) {
    JtJ.setZero();
    Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
    ss = 0.0;
    for (const auto& p : pts) {
      const Eigen::Vector2d d = p - c;
      const double dn = d.norm();
      if (dn < 1e-9) continue;
      const Eigen::Vector3d J(-d.x() / dn, -d.y() / dn, -1.0);
      const double res = dn - r;
      JtJ += J * J.transpose();
      Jtr += J * res;
      ss += res * res;
    }
    if (r > kMaxFitRadius) break;
    Eigen::LDLT<Eigen::Matrix3d> ldlt(JtJ);
    if (ldlt.info() != Eigen::Success) break;
    const Eigen::Vector3d step = ldlt.solve(-Jtr);
    if (!step.allFinite()) break;
    c += step.head<2>();
    r += step.z();
    if (step.norm() < 1e-7) break;
  }
  if (!(r > 0.0) || !std::isfinite(r) || !c.allFinite() || r > kMaxFitRadius) return f;
  f.centre = c;
  f.radius = r;
  f.rms = std::sqrt(ss / static_cast<double>(n));
  const double dof = n > 3 ? static_cast<double>(n) / static_cast<double>(n - 3) : 1.0;
  const double var = std::max(f.rms * f.rms * dof, sigma_floor * sigma_floor);
  Eigen::FullPivLU<Eigen::Matrix3d> jlu(JtJ);
  if (!jlu.isInvertible()) return f;
  const Eigen::Matrix3d cov = var * jlu.inverse();
  f.centre_cov = cov.topLeftCorner<2, 2>();
  f.centre_cov = 0.5 * (f.centre_cov + f.centre_cov.transpose()).eval();
  f.ok = f.centre_cov.allFinite() && f.centre_cov(0, 0) > 0.0 && f.centre_cov(1, 1) > 0.0;
  return f;
}

void leg_features(std::span<const Eigen::Vector2d> pts, bool occluded_left, bool occluded_right, LegFeatures& out,
                  CircleFit& fit) {
  out.fill(0.0f);
  const std::size_t n = pts.size();
  out[kFeatPoints] = static_cast<float>(n);
  out[kFeatOccludedLeft] = occluded_left ? 1.0f : 0.0f;
  out[kFeatOccludedRight] = occluded_right ? 1.0f : 0.0f;
  fit = CircleFit{};
  if (n == 0) return;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(n);
  out[kFeatDistance] = finite_or(mean.norm(), 0.0);
  out[kFeatRadius] = static_cast<float>(kMaxFitRadius);
  out[kFeatCentreBehind] = 1.0f;
  if (n == 1) return;
  const Eigen::Vector2d& a = pts.front();
  const Eigen::Vector2d& z = pts.back();
  out[kFeatWidth] = finite_or((z - a).norm(), 0.0);

  // Spread and linearity from the scatter matrix.
  Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
  for (const auto& p : pts) S += (p - mean) * (p - mean).transpose();
  S /= static_cast<double>(n);
  out[kFeatSpread] = finite_or(std::sqrt(std::max(0.0, S.trace())), 0.0);
  const double tr = S.trace(), det = S.determinant();
  const double lmin = 0.5 * tr - std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
  out[kFeatLinearity] = finite_or(std::sqrt(std::max(0.0, lmin)), 0.0);

  // Boundary: length, regularity, turn angles and curvature.
  double len = 0.0, len2 = 0.0, turn = 0.0, curv = 0.0;
  for (std::size_t i = 1; i < n; ++i) {
    const double d = (pts[i] - pts[i - 1]).norm();
    len += d;
    len2 += d * d;
  }
  const double m = static_cast<double>(n - 1);
  out[kFeatBoundaryLength] = finite_or(len, 0.0);
  out[kFeatBoundaryRegularity] = finite_or(std::sqrt(std::max(0.0, len2 / m - (len / m) * (len / m))), 0.0);
  std::size_t triples = 0;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Eigen::Vector2d u = pts[i] - pts[i - 1], v = pts[i + 1] - pts[i], w = pts[i + 1] - pts[i - 1];
    const double nu = u.norm(), nv = v.norm(), nw = w.norm();
    if (nu < 1e-9 || nv < 1e-9 || nw < 1e-9) continue;
    const double cross = u.x() * v.y() - u.y() * v.x();
    turn += std::atan2(std::abs(cross), u.dot(v));
    curv += 2.0 * std::abs(cross) / (nu * nv * nw);  // 4·area / (abc), area = |cross| / 2
    ++triples;
  }
  if (triples > 0) {
    out[kFeatMeanAngleDiff] = finite_or(turn / static_cast<double>(triples), 0.0);
    out[kFeatMeanCurvature] = finite_or(std::min(curv / static_cast<double>(triples), 1000.0), 0.0);
  }

  // Bulge: interior points in front of the chord, towards the laser (origin).
  const Eigen::Vector2d chord = z - a;
  const double cl = chord.norm();
  if (cl > 1e-6 && n > 2) {
    Eigen::Vector2d nrm(-chord.y() / cl, chord.x() / cl);
    if (nrm.dot(-a) < 0.0) nrm = -nrm;
    double sum = 0.0;
    for (std::size_t i = 1; i + 1 < n; ++i) sum += nrm.dot(pts[i] - a);
    out[kFeatBulge] = finite_or(sum / static_cast<double>(n - 2), 0.0);
  }

  fit = fit_circle(pts);
  if (fit.ok) {
    out[kFeatCircularity] = finite_or(fit.rms, 0.0);
    out[kFeatRadius] = finite_or(fit.radius, kMaxFitRadius);
    out[kFeatCentreBehind] = finite_or(std::clamp(fit.centre.norm() - mean.norm(), -1.0, 1.0), 1.0);
  } else {
    out[kFeatCircularity] = out[kFeatLinearity];
  }
}

}  // namespace carenav::estimation::people
