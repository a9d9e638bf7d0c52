#pragma once
// Where the planner's people come from (YAML `perception:`).
//   oracle:   the simulator's true people, with Gaussian noise and a covariance, at
//             people_rate_hz (hal::sim::PeopleOracle → Wiring::people → estimation).
//   pipeline: the real estimation stack: the laser people tracker
//             (estimation.people_tracker) runs on every scan in the estimation
//             stage and its tracks are the planner's people.
#include <string>

#include "carenav/core/validation.hpp"
#include "carenav/hal/sim/people_oracle.hpp"

namespace carenav::rt {

struct PerceptionConfig {
  std::string mode = "pipeline";   ///< "oracle" | "pipeline"
  double people_rate_hz = 10.0;    ///< oracle observations per second
  /// sigma_xy, sigma_v, range, dropout_probability: flat YAML keys under perception.
  hal::sim::PeopleOracleConfig oracle;

  bool is_oracle() const { return mode == "oracle"; }
  /// Whether this perception gives people's positions and velocities: both do
  /// (the oracle's noisy truth, or the people tracker's tracks).
  bool provides_people() const { return is_oracle() || mode == "pipeline"; }
  /// Whether the estimation stage runs the laser people tracker.
  bool tracks_people() const { return mode == "pipeline"; }

  void validate(Validator& v) const;
};

}  // namespace carenav::rt
