#include "carenav/estimation/localisation/pose_estimator.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace carenav::estimation {

void PoseEstimatorConfig::validate(Validator& v) const {
  v.check(std::isfinite(initial_sigma_xy) && initial_sigma_xy > 0.0, "initial_sigma_xy", initial_sigma_xy, "must be > 0");
  v.check(std::isfinite(initial_sigma_yaw) && initial_sigma_yaw > 0.0, "initial_sigma_yaw", initial_sigma_yaw,
          "must be > 0");
  v.check(std::isfinite(max_fix_age_s) && max_fix_age_s >= 0.0, "max_fix_age_s", max_fix_age_s, "must be >= 0");
  v.check(history_size >= 2 && history_size <= 1 << 16, "history_size", history_size, "must be in [2, 65536]");
}

namespace {

PoseCovariance initial_covariance(const PoseEstimatorConfig& c) {
  PoseCovariance p = PoseCovariance::Zero();
  p(0, 0) = p(1, 1) = c.initial_sigma_xy * c.initial_sigma_xy;
  p(2, 2) = c.initial_sigma_yaw * c.initial_sigma_yaw;
  return p;
}

PoseEstimatorConfig validated(const PoseEstimatorConfig& c) {
  Validator v;
  c.validate(v);
  throw_if_invalid(v, "PoseEstimatorConfig");
  return c;
}

/// Jacobians of X ∘ (a step of arc length ds and turn dyaw, chord `d_base` in X's frame):
/// F with respect to X and W with respect to (ds, dyaw), linearised at the mid-heading.
void step_jacobians(double yaw, const Pose2& d_base, double ds, double dyaw, Eigen::Matrix3d& F,
                    Eigen::Matrix<double, 3, 2>& W) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double dx_map = c * d_base.x - s * d_base.y;
  const double dy_map = s * d_base.x + c * d_base.y;
  F.setIdentity();
  F(0, 2) = -dy_map;
  F(1, 2) = dx_map;
  const double mid = yaw + 0.5 * dyaw;
  const double cm = std::cos(mid), sm = std::sin(mid);
  W << cm, -0.5 * ds * sm,  //
      sm, 0.5 * ds * cm,    //
      0.0, 1.0;
}

void symmetrise(PoseCovariance& p) { p = 0.5 * (p + p.transpose()).eval(); }

bool symmetric_positive_definite(const PoseCovariance& c) {
  const double scale = c.cwiseAbs().maxCoeff();
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      if (std::abs(c(i, j) - c(j, i)) > 1e-9 * scale + 1e-300) return false;
    }
  }
  // Positive definite and not numerically singular (condition number below 1e12).
  Eigen::SelfAdjointEigenSolver<PoseCovariance> eig;
  eig.computeDirect(c, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
  return ev(0) > 0.0 && ev(0) > 1e-12 * ev(2);
}

}  // namespace

PoseEstimator::PoseEstimator(const PoseEstimatorConfig& config, const WheelOdometryConfig& odometry)
    : config_(validated(config)),
      odometry_(odometry),
      cov_(initial_covariance(config_)),
      history_(static_cast<std::size_t>(config_.history_size)) {}

void PoseEstimator::set_initial_pose(const Pose2& X_map_base) {
  X_map_odom_ = X_map_base.compose(odometry_.X_odom_base().inverse());
  cov_ = initial_covariance(config_);
  valid_ = true;
  // Older covariances no longer apply: keep only the newest sample, with the new one.
  if (history_count_ > 0) {
    history(0).cov = cov_;
    history_count_ = 1;
  }
}

bool PoseEstimator::on_wheel_state(const WheelState& s) {
  const bool had_odometry = odometry_.initialised();
  const double yaw_before = X_map_base().yaw;
  if (!odometry_.update(s)) return false;
  if (had_odometry) propagate(cov_, yaw_before, odometry_.last_increment());
  record_history();
  if (!have_stamp_ || s.stamp > stamp_) stamp_ = s.stamp;
  have_stamp_ = true;
  return true;
}

void PoseEstimator::propagate(PoseCovariance& cov, double yaw_map_before, const OdometryIncrement& inc) const {
  Eigen::Matrix3d F;
  Eigen::Matrix<double, 3, 2> W;
  step_jacobians(yaw_map_before, inc.delta, inc.ds, inc.dyaw, F, W);
  cov = F * cov * F.transpose() + W * odometry_.increment_covariance(inc.ds, inc.dyaw) * W.transpose();
  symmetrise(cov);
}

void PoseEstimator::record_history() {
  HistoryEntry& e = history_[history_head_];
  e.stamp = odometry_.stamp();
  e.X_odom_base = odometry_.X_odom_base();
  e.step = odometry_.last_increment();
  e.cov = cov_;
  history_head_ = (history_head_ + 1) % history_.size();
  history_count_ = std::min(history_count_ + 1, history_.size());
}

bool PoseEstimator::on_fix(const LocalisationFix& fix) {
  const Pose2& z_raw = fix.X_map_base;
  if (!std::isfinite(z_raw.x) || !std::isfinite(z_raw.y) || !std::isfinite(z_raw.yaw) || !fix.cov.allFinite()) {
    ++rejected_fix_nonfinite_;
    return false;
  }
  if (!symmetric_positive_definite(fix.cov)) {
    ++rejected_fix_covariance_;
    return false;
  }
  const TimeNs max_age = from_seconds(config_.max_fix_age_s);
  if ((have_fix_ && fix.stamp <= last_fix_stamp_) || (have_stamp_ && fix.stamp < stamp_ - max_age)) {
    ++rejected_fix_stamp_;
    return false;
  }

  // The odometry sample the fix applies to: the last one not after its stamp. The fix
  // is moved back to that sample along the odometry (interpolated within the step).
  std::size_t back = 0;
  while (back + 1 < history_count_ && history(back).stamp > fix.stamp) ++back;
  const bool have_history = history_count_ > 0;
  Pose2 z{z_raw.x, z_raw.y, wrap_angle(z_raw.yaw)};
  if (have_history && history(back).stamp > fix.stamp) {
    ++fixes_beyond_history_;
  } else if (have_history && back > 0 && fix.stamp > history(back).stamp) {
    const HistoryEntry& older = history(back);
    const HistoryEntry& newer = history(back - 1);
    const double u = static_cast<double>(fix.stamp - older.stamp) / static_cast<double>(newer.stamp - older.stamp);
    // X_older_fix: a fraction u of the step, on its arc.
    const Pose2 part = integrate_twist(Pose2{}, Twist2{u * newer.step.ds, u * newer.step.dyaw}, 1.0);
    z = z.compose(part.inverse());
  }
  const Pose2 X_odom_base_at = have_history ? history(back).X_odom_base : odometry_.X_odom_base();
  PoseCovariance P = have_history ? history(back).cov : cov_;

  Pose2 X_map_base_at;
  if (!valid_) {
    X_map_base_at = z;
    P = fix.cov;
    symmetrise(P);
    valid_ = true;
  } else {
    const Pose2 x = X_map_odom_.compose(X_odom_base_at);
    const Eigen::Vector3d innovation{z.x - x.x, z.y - x.y, wrap_angle(z.yaw - x.yaw)};
    const PoseCovariance S = P + fix.cov;
    // K = P S⁻¹; both are symmetric, so Kᵀ = S⁻¹ P.
    const Eigen::Matrix3d K = S.llt().solve(P).transpose();
    const Eigen::Vector3d dx = K * innovation;
    X_map_base_at = {x.x + dx.x(), x.y + dx.y(), wrap_angle(x.yaw + dx.z())};
    const Eigen::Matrix3d I_K = Eigen::Matrix3d::Identity() - K;
    P = I_K * P * I_K.transpose() + K * fix.cov * K.transpose();  // Joseph form: stays PSD
    symmetrise(P);
  }
  X_map_odom_ = X_map_base_at.compose(X_odom_base_at.inverse());

  // Propagate the covariance again through the steps since that sample.
  if (have_history) {
    history(back).cov = P;
    for (std::size_t b = back; b-- > 0;) {
      HistoryEntry& e = history(b);
      const double yaw_before = X_map_odom_.compose(history(b + 1).X_odom_base).yaw;
      propagate(P, yaw_before, e.step);
      e.cov = P;
    }
  }
  cov_ = P;

  last_fix_stamp_ = fix.stamp;
  have_fix_ = true;
  if (!have_stamp_ || fix.stamp > stamp_) stamp_ = fix.stamp;
  have_stamp_ = true;
  ++accepted_fixes_;
  return true;
}

}  // namespace carenav::estimation
