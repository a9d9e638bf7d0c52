#pragma once
// `carenav-eval motion`: the motion model of DESIGN §4.3 against real pedestrian
// trajectories (issue 6). Each track is filtered as the tracker would (a
// constant-velocity Kalman filter over the annotated positions); from every
// sample with enough history the models predict the position at every later
// sample up to the horizon, and the truth scores the prediction: displacement
// of the mean, log-likelihood, and the share inside the 1σ / 2σ ellipses.
// The noise density q of each model is fitted by maximum likelihood.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/validation.hpp"
#include "carenav/hal/sim/trajectory_csv.hpp"
#include "carenav/planning/collision/people_collision.hpp"
#include "carenav/planning/prediction/intention_model.hpp"

namespace carenav::eval {

/// How a model turns the filtered state into a position distribution.
enum class MotionKind {
  FixedBeta,   ///< one β (β = 0 is constant velocity): exact Gaussian
  Marginal,    ///< β under the Gamma prior, K stratified samples, moment-matched
  MarginalHistory,  ///< the same samples reweighted by the person's velocity history_s before (the β posterior)
  Stationary,  ///< mean p0, covariance P_pp + q t I (a random walk; q in m²/s)
};

struct MotionModelSpec {
  std::string name;
  MotionKind kind = MotionKind::FixedBeta;
  double beta = 0.0;  ///< 1/s, FixedBeta only
};

/// cv, beta-0.61, beta-1.59, marginal, marginal-history, stationary (issue 6).
std::vector<MotionModelSpec> default_motion_models();

struct MotionEvalConfig {
  // The tracker's filter (estimation/people defaults where they exist).
  double obs_sigma = 0.08;             ///< m, position noise of the annotations (1 cm rounding, clicks, interpolation)
  double filter_q = 1.0;               ///< m²/s³, the trackers' default process noise (used when not fitted)
  bool fit_filter_q = true;            ///< fit the filter's q per file by its innovation likelihood (a tuned tracker)
  double birth_velocity_sigma = 1.0;   ///< m/s, velocity prior at a track's first sample (tracker default)
  int min_observed = 3;                ///< samples a track must have up to and including the origin
  double max_horizon_s = 4.8;          ///< s, predictions at every sample time up to this far ahead
  double default_q = planning::PeopleCollisionConfig{}.q;  ///< m²/s³, the planner's value
  double q_min = 1e-5;                 ///< fit range for q (either unit); a fit at the edge is flagged
  double q_max = 1e2;
  planning::IntentionPriorConfig prior;  ///< Gamma(1, 1), K = 20
  /// s, marginal-history: the velocity estimate the posterior conditions on is the
  /// sample nearest this long before the origin, at least half as old (else the
  /// prior); its likelihood uses default_q (so the weights do not move with the fit).
  double history_s = 1.0;
  std::vector<MotionModelSpec> models = default_motion_models();
  /// m/s, increasing: the pooled fit is repeated per bin of the filtered speed at
  /// the origin (does a standing person need the walker's q?).
  std::vector<double> speed_bins = {0.1, 0.3, 0.6, 1.0, 1.5};

  void validate(Validator& v) const;
};

/// −ln N(d; 0, S) for a 2-D residual d (nats). Non-positive-definite S gives +inf.
double gaussian_nll(const Eigen::Vector2d& d, const Eigen::Matrix2d& S);
/// dᵀ S⁻¹ d; +inf when S is not positive definite.
double mahalanobis2(const Eigen::Vector2d& d, const Eigen::Matrix2d& S);
/// Probability mass of a 2-D Gaussian inside its kσ ellipse: 1 − e^(−k²/2).
double ellipse_mass(double k);

/// The filtered state after each sample of the track (the tracker's estimate at
/// that time). The first sample sets p = z, v = 0 with the birth covariance.
std::vector<planning::PersonState4> filter_track(const hal::sim::Trajectory& track, const MotionEvalConfig& cfg);

/// −Σ ln N(innovation; 0, S) of the filter over every sample after each track's
/// first: the filter's own likelihood, which fit_filter_q maximises over q.
double filter_innovation_nll(const std::vector<hal::sim::Trajectory>& tracks, const MotionEvalConfig& cfg);

/// Metrics of one model at one horizon (k samples ahead).
struct HorizonMetrics {
  int k = 0;
  double horizon_s = 0.0;  ///< k × the file's sample interval
  std::size_t n = 0;       ///< (origin, truth) pairs
  double ade = 0.0;        ///< m, mean over pairs of the mean displacement over steps 1..k
  double fde = 0.0;        ///< m, mean displacement at step k
  double nll = 0.0;        ///< nats, mean −ln p(truth) under the (moment-matched) Gaussian
  double nll_mixture = 0.0;  ///< nats, under the K-component mixture (marginal only, else = nll)
  double cover1 = 0.0;     ///< share with Mahalanobis distance ≤ 1
  double cover2 = 0.0;     ///< ≤ 2
};

struct ModelResult {
  MotionModelSpec spec;
  double q_fit = 0.0;              ///< maximum-likelihood q on this file
  double nll_fit = 0.0;            ///< mean NLL over all pairs at q_fit
  double nll_default = 0.0;        ///< at cfg.default_q
  std::vector<HorizonMetrics> at_fit, at_default;  ///< per k = 1..
};

struct FileResult {
  std::string name;               ///< file stem
  std::string path;
  double dt = 0.0;                ///< s, median sample interval of the file
  double filter_q = 0.0;          ///< m²/s³, the filter's q used (fitted or given)
  bool filter_q_fitted = false;
  std::size_t tracks = 0, samples = 0, origins = 0, pairs = 0;
  std::size_t off_grid = 0;       ///< pairs skipped: time gap not a multiple of dt (±10 %)
  std::vector<ModelResult> models;
};

/// The pooled fit over the pairs whose origin speed |v̂| is in [lo, hi).
struct SpeedBinFit {
  double lo = 0.0, hi = 0.0;  ///< m/s; hi = +inf for the last bin
  std::size_t pairs = 0;
  double q_fit = 0.0;
  double nll_fit = 0.0, nll_default = 0.0;  ///< mean over the bin's pairs
};

/// Per model over every file: q maximising the summed log-likelihood.
struct PooledFit {
  std::string model;
  double q_fit = 0.0;
  double nll_fit = 0.0, nll_default = 0.0;  ///< mean over all pairs of all files
  std::size_t pairs = 0;
  std::vector<SpeedBinFit> by_speed;  ///< one per bin of MotionEvalConfig::speed_bins (+ the last, open one)
};

/// One file's tracks (any source: the CSV reader or a synthetic generator).
FileResult evaluate_tracks(const std::vector<hal::sim::Trajectory>& tracks, const std::string& name,
                           const MotionEvalConfig& cfg);

/// Golden-section maximum of the likelihood over log q in [q_min, q_max] after a
/// coarse grid; `nll_of(q)` returns the summed NLL. Deterministic.
template <class F>
double fit_log_q(F&& nll_of, double q_min, double q_max);

struct MotionResult {
  MotionEvalConfig config;
  std::vector<FileResult> files;
  std::vector<PooledFit> pooled;
};

/// Reads and evaluates every file (throws ConfigError "<file>:<line>: ..." for a
/// bad row, naming the file), then fits the pooled q per model.
MotionResult evaluate_motion(const std::vector<std::filesystem::path>& files, const MotionEvalConfig& cfg);

// --- template -----------------------------------------------------------------

template <class F>
double fit_log_q(F&& nll_of, double q_min, double q_max) {
  // The likelihood in log q is smooth and in practice unimodal; the grid guards
  // against a poor bracket, the golden section refines to ~1e-4 in log q.
  constexpr int kGrid = 49;
  const double lo = std::log(q_min), hi = std::log(q_max);
  const double step = (hi - lo) / (kGrid - 1);
  int best = 0;
  double best_v = 0.0;
  for (int i = 0; i < kGrid; ++i) {
    const double v = nll_of(std::exp(lo + step * i));
    if (i == 0 || v < best_v) {
      best = i;
      best_v = v;
    }
  }
  double a = lo + step * std::max(0, best - 1), b = lo + step * std::min(kGrid - 1, best + 1);
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - r * (b - a), d = a + r * (b - a);
  double fc = nll_of(std::exp(c)), fd = nll_of(std::exp(d));
  while (b - a > 1e-4) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - r * (b - a);
      fc = nll_of(std::exp(c));
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + r * (b - a);
      fd = nll_of(std::exp(d));
    }
  }
  const double x = 0.5 * (a + b);
  return nll_of(std::exp(x)) <= best_v ? std::exp(x) : std::exp(lo + step * best);
}

}  // namespace carenav::eval
