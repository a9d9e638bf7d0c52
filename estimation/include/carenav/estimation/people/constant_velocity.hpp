#pragma once
// Constant-velocity model of a walking person, state [x, y, vx, vy], driven by
// white acceleration noise of spectral density q (m²/s³), shared by the GM-PHD
// filter and the nearest-neighbour Kalman baseline.
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace carenav::estimation::people {

using Vector4 = Eigen::Vector4d;
using Matrix4 = Eigen::Matrix4d;
using Matrix24 = Eigen::Matrix<double, 2, 4>;
using Matrix42 = Eigen::Matrix<double, 4, 2>;

inline Matrix4 cv_transition(double dt) {
  Matrix4 F = Matrix4::Identity();
  F(0, 2) = dt;
  F(1, 3) = dt;
  return F;
}

inline Matrix4 cv_process_noise(double dt, double q) {
  const double a = q * dt * dt * dt / 3.0, b = q * dt * dt / 2.0, c = q * dt;
  Matrix4 Q = Matrix4::Zero();
  Q(0, 0) = Q(1, 1) = a;
  Q(0, 2) = Q(2, 0) = Q(1, 3) = Q(3, 1) = b;
  Q(2, 2) = Q(3, 3) = c;
  return Q;
}

/// P ← F P Fᵀ + Q without forming F (its structure is fixed). Real-time safe.
inline void cv_predict(Vector4& m, Matrix4& P, double dt, const Matrix4& Q) {
  m(0) += dt * m(2);
  m(1) += dt * m(3);
  const Matrix4 F = cv_transition(dt);
  P = F * P * F.transpose() + Q;
}

/// Makes P symmetric and positive definite: eigenvalues below min_var are raised
/// to it. Returns false if P had to change beyond symmetrisation or was not finite
/// (then it is replaced by `fallback`). Real-time safe (fixed-size solver).
inline bool repair_covariance(Matrix4& P, double min_var, const Matrix4& fallback) {
  if (!P.allFinite()) {
    P = fallback;
    return false;
  }
  P = 0.5 * (P + P.transpose());
  Eigen::LLT<Matrix4> llt(P);
  if (llt.info() == Eigen::Success && P.diagonal().minCoeff() >= min_var) return true;
  Eigen::SelfAdjointEigenSolver<Matrix4> es(P);
  if (es.info() != Eigen::Success) {
    P = fallback;
    return false;
  }
  const Vector4 ev = es.eigenvalues().cwiseMax(min_var);
  P = es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
  P = 0.5 * (P + P.transpose());
  return false;
}

}  // namespace carenav::estimation::people
