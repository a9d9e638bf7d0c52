#pragma once
// OSPA distance (Schuhmacher, Vo & Vo 2008) between two finite point sets, with
// its localisation and cardinality parts reported apart (DESIGN §4.5). With
// m = min(|X|, |Y|), n = max(|X|, |Y|), d_c = min(c, ‖x − y‖):
//   OSPA^p = (1/n) (min over assignments Σ d_c^p + c^p (n − m))
//   localisation^p = (1/n) min Σ d_c^p,  cardinality^p = (1/n) c^p (n − m)
// so OSPA^p = localisation^p + cardinality^p. Both sets empty: all zero.
#include <span>

#include <Eigen/Core>

namespace carenav::tracking_metrics {

struct OspaResult {
  double ospa = 0.0;          ///< m
  double localisation = 0.0;  ///< m
  double cardinality = 0.0;   ///< m
};

/// c > 0 (m), p >= 1. Not real-time safe (allocates the assignment).
OspaResult ospa(std::span<const Eigen::Vector2d> x, std::span<const Eigen::Vector2d> y, double c, double p);

}  // namespace carenav::tracking_metrics
