#pragma once
// Features of one laser segment for the learnt leg classifier (after Arras et al.
// 2007 and Leigh et al. ICRA 2015, whose random forest uses this kind of set):
// computed from the segment's valid points in the laser frame, plus whether a
// nearer return sits right beside it on either side (an occluding neighbour).
// The trainer (carenav-eval train-legs) and the detector call the same function,
// so the model sees at run time exactly the features it was trained on.
#include <array>
#include <cstddef>
#include <span>

#include <Eigen/Core>

namespace carenav::estimation::people {

enum LegFeature : std::size_t {
  kFeatPoints = 0,         ///< number of valid points
  kFeatWidth,              ///< m, first to last point
  kFeatLinearity,          ///< m, rms distance of the points from their least-squares line
  kFeatCircularity,        ///< m, rms residual of the fitted circle
  kFeatRadius,             ///< m, fitted circle radius (capped at kMaxFitRadius)
  kFeatBoundaryLength,     ///< m, sum of consecutive point distances
  kFeatBoundaryRegularity, ///< m, standard deviation of consecutive point distances
  kFeatMeanCurvature,      ///< 1/m, mean curvature of consecutive point triples
  kFeatMeanAngleDiff,      ///< rad, mean turn between consecutive boundary vectors
  kFeatDistance,           ///< m, range of the mean point
  kFeatSpread,             ///< m, rms distance of the points from their mean
  kFeatBulge,              ///< m, mean distance of the interior points in front of the chord (towards the laser)
  kFeatCentreBehind,       ///< m, range of the circle centre minus range of the mean point (capped)
  kFeatOccludedLeft,       ///< 1 when a nearer return is right beside the first point, else 0
  kFeatOccludedRight,      ///< 1 when a nearer return is right beside the last point, else 0
  kLegFeatureCount
};
using LegFeatures = std::array<float, kLegFeatureCount>;
inline constexpr double kMaxFitRadius = 10.0;  ///< m, a flat segment's circle

/// Name of feature i (for the trainer's report); "?" out of range.
const char* leg_feature_name(std::size_t i);

/// The segment's least-squares circle (algebraic fit refined by Gauss–Newton
/// steps on the geometric distance) and the covariance of its centre from the
/// fit (residual variance times (JᵀJ)⁻¹, with the residual floored at
/// sigma_floor). ok is false for fewer than 3 points or a degenerate fit.
struct CircleFit {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< m, laser frame
  double radius = kMaxFitRadius;                     ///< m
  double rms = 0.0;                                  ///< m
  Eigen::Matrix2d centre_cov = Eigen::Matrix2d::Identity();  ///< m²
  bool ok = false;
};
CircleFit fit_circle(std::span<const Eigen::Vector2d> pts, double sigma_floor = 0.01);

/// Features of the points `pts` (laser frame, in scan order, at least one point).
/// Every feature is finite. Real-time safe (no allocation). `fit` receives the circle.
void leg_features(std::span<const Eigen::Vector2d> pts, bool occluded_left, bool occluded_right, LegFeatures& out,
                  CircleFit& fit);

}  // namespace carenav::estimation::people
