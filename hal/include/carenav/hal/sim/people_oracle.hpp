#pragma once
// `oracle` perception: the simulator's true people as a perfect people sensor with
// Gaussian noise — what a people tracker would report at best. Each active person
// within `range` of the robot is observed at p + N(0, σxy²I), v + N(0, σv²I), with
// covariance diag(σxy², σxy², σv², σv²), and missed with dropout_probability.
// Plain deterministic algorithm (DESIGN §1); its own random stream.
#include <cstdint>
#include <span>

#include "carenav/core/people_sample.hpp"
#include "carenav/core/pose.hpp"
#include "carenav/core/random.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/hal/sim/person.hpp"
#include "carenav/hal/sim/ziggurat.hpp"

namespace carenav::hal::sim {

struct PeopleOracleConfig {
  double sigma_xy = 0.05;            ///< m, position noise (per axis)
  double sigma_v = 0.10;             ///< m/s, velocity noise (per axis)
  double range = 10.0;               ///< m, only people whose centre is this close to the robot
  double dropout_probability = 0.0;  ///< chance that a person in range is missed in one observation
  void validate(Validator& v) const;
};

class PeopleOracle {
 public:
  /// Fork id of the oracle's stream: Rng(seed).fork(kStream). SimWorld forks its
  /// streams (laser, odometry, localisation, people) from its own generator, so
  /// adding the oracle leaves every one of them — and so every gdwa run — unchanged.
  static constexpr std::uint64_t kStream = 0x6f7261636c65ULL;  // "oracle"

  /// Throws ConfigError on a bad config. Not real-time safe.
  PeopleOracle(const PeopleOracleConfig& cfg, std::uint64_t seed);

  /// Fills `out` (stamp, the next seq, count, people) with the observed people of
  /// `people` as seen from `X_map_base` at `now`; at most out.capacity() people
  /// (the rest are counted in truncated()). Non-finite true states are skipped.
  /// Real-time safe.
  void observe(std::span<const PersonState> people, const Pose2& X_map_base, TimeNs now, PeopleObservation& out);

  std::uint64_t observations() const { return seq_; }
  std::uint64_t dropped() const { return dropped_; }      ///< people missed by dropout
  std::uint64_t truncated() const { return truncated_; }  ///< people beyond the observation's capacity
  const PeopleOracleConfig& config() const { return cfg_; }

 private:
  PeopleOracleConfig cfg_;
  Rng rng_;
  ZigguratNormal normal_;
  std::uint64_t seq_ = 0;
  std::uint64_t dropped_ = 0;
  std::uint64_t truncated_ = 0;
};

}  // namespace carenav::hal::sim
