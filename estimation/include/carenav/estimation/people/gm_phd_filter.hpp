#pragma once
// Gaussian-mixture PHD filter (Vo & Ma 2006; thesis §4.2.3–4.2.4) for people in
// the plane, state [x, y, vx, vy] in the tracker's output frame.
//
// One step: predict(dt) (constant velocity, survival probability), then
// update(measurements, birth candidates, per-component detection probabilities):
//  - births are measurement-driven: each birth candidate (a leg detection) that
//    no predicted component explains (Mahalanobis distance² ≤ birth_gate) becomes
//    a component with a new label, zero velocity and birth_weight. Births join
//    the mixture after the update, so a new person is confirmed only by the next
//    scan's measurements (a single spurious detection cannot confirm itself);
//  - the update is Vo & Ma's, with gating: a component and a measurement beyond
//    update_gate (or gate_distance apart) do not form a pair, their likelihood
//    being negligible;
//  - pruning (weight < prune_threshold), merging (Mahalanobis distance² ≤
//    merge_threshold around the heaviest remaining component, which keeps its
//    label) and the cap (the max_components heaviest survive; the statistics
//    count what was cut).
// Unsupported components: with velocity_decay_time τ > 0, the missed-detection
// copy's velocity (and its covariance rows) is scaled by exp(-dt/τ): a person
// no longer seen is expected to slow down or stop (DESIGN §4.3's intentions)
// rather than keep walking through walls at the last velocity.
// Standing people (stop_rate > 0): a jump-Markov GM-PHD (Pasha, Vo, Tuan & Ma
// 2009) with two motion modes, walking (constant velocity, process_noise) and
// standing (the velocity decays to zero over standing_decay_time under the much
// smaller standing_process_noise). Each prediction gives every component a copy
// in the other mode, weighted by the switching probability over dt (stop_rate,
// start_rate, per second); the update weighs the modes by how well they explain
// the measurements, and only components of the same mode merge. A walking-only
// filter gives a person standing still a velocity uncertainty set by the
// walking process noise (about 0.4 m/s here), which a planner reads as someone
// who may set off at any moment; the standing mode lets the evidence say
// otherwise. A track is the moment-matched pair of its label's heaviest
// component of each mode, and says how much of that pair is standing.
// Labels: a component's label is copied to its updated copies and survives
// merging when it is the heaviest, so a person keeps an identity. Extraction
// gives one track per label whose mass exceeds extract_threshold, and keeps it
// while the mass stays above keep_threshold (hysteresis: one missed detection,
// which divides the mass by ~10, does not end a track).
//
// All storage is sized in the constructor from the configuration; a step does
// not allocate.
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "carenav/core/validation.hpp"
#include "carenav/estimation/people/constant_velocity.hpp"
#include "carenav/estimation/people/people_types.hpp"

namespace carenav::estimation::people {

struct PhdConfig {
  double process_noise = 1.0;        ///< q, m²/s³: white acceleration spectral density
  double p_survival = 0.99;          ///< per step
  double p_detect = 0.90;            ///< default detection probability (the tracker lowers it where occluded)
  double clutter_intensity = 0.02;   ///< κ, false measurements per m² per scan
  double birth_weight = 0.10;        ///< weight of a newborn component
  double birth_velocity_sigma = 1.0; ///< m/s, velocity standard deviation of a newborn
  double birth_gate = 9.21;          ///< Mahalanobis² (2 dof, 99 %): a detection this close to a component is explained
  double update_gate = 13.8;         ///< Mahalanobis² (2 dof, 99.9 %): pairs beyond do not update
  double gate_distance = 2.0;        ///< m, pairs farther apart are never formed (cheap reject)
  double prune_threshold = 1e-4;     ///< components lighter than this are dropped
  double merge_threshold = 4.0;      ///< Mahalanobis² in the state space (Vo & Ma's U)
  double extract_threshold = 0.5;    ///< a label with more mass than this becomes a track
  double keep_threshold = 0.08;      ///< a track stays one while its label's mass exceeds this (one missed scan)
  double velocity_decay_time = 0.0; ///< s, τ: a missed-detection copy's velocity decays by exp(-dt/τ) (0: never)
  double stop_rate = 0.0;            ///< 1/s, walking → standing (0: one mode, walking only)
  double start_rate = 0.5;           ///< 1/s, standing → walking (used when stop_rate > 0)
  double standing_process_noise = 0.01;  ///< m²/s³, q of the standing mode
  double standing_decay_time = 0.3;  ///< s, the standing mode's velocity decays by exp(-dt/τ)
  double min_variance = 1e-6;        ///< m², (m/s)²: covariance eigenvalue floor
  int max_components = 256;          ///< after the cap
  int max_measurements = 256;        ///< per update; more are dropped and counted
  int max_births = 64;               ///< per update; more are dropped and counted
  int max_pairs_per_component = 6;   ///< gated measurements per component; more are dropped and counted

  void validate(Validator& v) const;
};

struct PhdComponent {
  double w = 0.0;
  Vector4 m = Vector4::Zero();
  Matrix4 P = Matrix4::Identity();
  std::uint32_t label = 0;
  std::uint8_t mode = 0;  ///< 0 walking, 1 standing (stop_rate > 0 only)
};

struct PhdStats {
  std::uint64_t steps = 0;
  std::uint64_t births = 0;
  std::uint64_t births_dropped = 0;        ///< over max_births
  std::uint64_t measurements_dropped = 0;  ///< over max_measurements
  std::uint64_t pairs_dropped = 0;         ///< over max_pairs_per_component
  std::uint64_t pruned = 0;
  std::uint64_t merged = 0;
  std::uint64_t capped = 0;                ///< components cut by max_components (the filter degrades)
  std::uint64_t covariance_repairs = 0;    ///< non-PD or non-finite covariances repaired
  std::uint64_t non_finite_dropped = 0;    ///< components with a non-finite weight or mean
  bool cap_active = false;                 ///< the last step hit max_components
  double total_weight = 0.0;               ///< expected number of people after the last step
};

class GmPhdFilter {
 public:
  /// Validates (throws ConfigError) and allocates everything. Not real-time safe.
  explicit GmPhdFilter(const PhdConfig& config);

  /// Prediction over dt seconds (dt <= 0: survival only): constant velocity, or
  /// with stop_rate > 0 both modes for every component. Real-time safe.
  void predict(double dt);
  /// Update with `measurements`, births from `birth_candidates`; p_detect holds one
  /// probability per current (predicted) component, or is empty for the default;
  /// birth_weights one weight per birth candidate (weaker evidence, a lower
  /// weight), or is empty for birth_weight. Real-time safe.
  void update(std::span<const Measurement> measurements, std::span<const Measurement> birth_candidates,
              std::span<const double> p_detect = {}, std::span<const double> birth_weights = {});
  /// Tracks (one per label with mass > extract_threshold), ordered by label. Real-time safe.
  std::span<const PersonTrack> extract();

  /// Adds a component (initialisation, tests). Non-finite weights or means are
  /// refused; a non-PD covariance is repaired (both counted). Returns whether added.
  /// Real-time safe.
  bool add_component(double w, const Vector4& m, const Matrix4& P, std::uint32_t label = 0, std::uint8_t mode = 0);
  void reset();

  /// Most components a prediction can leave (max_components × the number of modes):
  /// the size of a per-component buffer such as update()'s p_detect.
  static std::size_t predicted_capacity(const PhdConfig& c) {
    return static_cast<std::size_t>(c.max_components) * modes(c);
  }
  /// Motion modes: 2 with the standing mode (stop_rate > 0), else 1.
  static std::size_t modes(const PhdConfig& c) { return c.stop_rate > 0.0 ? 2 : 1; }
  std::span<const PhdComponent> components() const { return {comps_.data(), count_}; }
  std::span<const PersonTrack> tracks() const { return {tracks_.data(), track_count_}; }
  const PhdStats& stats() const { return stats_; }
  const PhdConfig& config() const { return config_; }

 private:
  bool sanitise(PhdComponent& c);
  void prune_merge_cap(std::size_t n);

  PhdConfig config_;
  Matrix4 birth_P_template_ = Matrix4::Identity();
  std::size_t modes_ = 1;              ///< 2 with the standing mode
  std::vector<PhdComponent> comps_;    ///< current mixture (max_components; × modes_ after a prediction)
  std::size_t count_ = 0;
  std::vector<PhdComponent> work_;     ///< updated mixture before pruning
  std::vector<int> work_meas_;         ///< measurement index of each updated component (-1: missed)
  std::vector<double> meas_sum_;       ///< Σ weights per measurement (normaliser)
  std::vector<PhdComponent> births_;
  std::vector<std::uint32_t> order_;
  std::vector<std::uint8_t> used_;
  std::vector<std::pair<double, std::uint32_t>> by_x_;  ///< (x, weight rank) of the merge candidates, by x
  std::vector<std::uint32_t> members_;                  ///< weight ranks of one merge's members
  std::vector<PersonTrack> tracks_;
  std::size_t track_count_ = 0;
  std::vector<std::uint32_t> prev_labels_;  ///< labels of the last extraction, ascending
  std::size_t prev_count_ = 0;
  std::uint32_t next_label_ = 1;
  double last_dt_ = 0.0;  ///< of the last predict(), for the velocity decay
  PhdStats stats_;
};

}  // namespace carenav::estimation::people
