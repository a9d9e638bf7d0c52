#pragma once
// Baseline (DESIGN §4.5): a bank of constant-velocity Kalman filters on leg
// detections, one per person, with global nearest-neighbour association
// (Hungarian assignment of Mahalanobis distances², pairs beyond the gate
// refused). Unassigned detections start tentative tracks; a track is confirmed
// after min_hits updates and deleted after max_misses consecutive misses.
#include <cstdint>
#include <span>
#include <vector>

#include "carenav/core/validation.hpp"
#include "carenav/estimation/people/constant_velocity.hpp"
#include "carenav/estimation/people/hungarian.hpp"
#include "carenav/estimation/people/people_types.hpp"

namespace carenav::estimation::people {

struct NnKalmanConfig {
  double process_noise = 1.0;         ///< q, m²/s³
  double gate = 9.21;                 ///< Mahalanobis² (2 dof, 99 %)
  double birth_velocity_sigma = 1.0;  ///< m/s
  int min_hits = 3;                   ///< updates before a track is reported
  int max_misses = 5;                 ///< consecutive scans without a detection before deletion
  int max_tracks = 128;
  int max_detections = 128;           ///< per scan; more are dropped and counted
  double min_variance = 1e-6;

  void validate(Validator& v) const;
};

struct NnKalmanStats {
  std::uint64_t steps = 0, created = 0, deleted = 0, updates = 0;
  std::uint64_t detections_dropped = 0;  ///< over max_detections
  std::uint64_t tracks_full = 0;         ///< detections not started for lack of room
  std::uint64_t covariance_repairs = 0;
};

class NnKalmanTracker {
 public:
  /// Validates (throws ConfigError) and allocates. Not real-time safe.
  explicit NnKalmanTracker(const NnKalmanConfig& config);

  /// One scan's detections after dt seconds. Real-time safe.
  std::span<const PersonTrack> step(double dt, std::span<const Measurement> detections);
  void reset();

  std::span<const PersonTrack> tracks() const { return {out_.data(), out_count_}; }
  const NnKalmanStats& stats() const { return stats_; }

 private:
  struct Filter {
    Vector4 x = Vector4::Zero();
    Matrix4 P = Matrix4::Identity();
    std::uint32_t label = 0;
    int hits = 0, misses = 0;
  };
  NnKalmanConfig config_;
  std::vector<Filter> filters_;
  std::size_t count_ = 0;
  HungarianSolver solver_;
  std::vector<double> cost_;
  std::vector<int> assignment_;
  std::vector<std::uint8_t> det_used_;
  std::vector<PersonTrack> out_;
  std::size_t out_count_ = 0;
  std::uint32_t next_label_ = 1;
  NnKalmanStats stats_;
};

}  // namespace carenav::estimation::people
