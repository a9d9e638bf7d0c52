#pragma once
// Where the planner's people come from (YAML `perception:`).
//   oracle:   the simulator's true people, with Gaussian noise and a covariance, at
//             people_rate_hz (hal::sim::PeopleOracle → Wiring::people → estimation).
//   pipeline: the real estimation stack. Until the people tracker lands it reports
//             no people: they reach the planner only as laser marks in the costmap.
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
  /// Whether this perception gives people's positions and velocities. The one place
  /// that the people tracker issue changes to let `pipeline` serve gdwa-mo & co.
  bool provides_people() const { return is_oracle(); }
  /// Why provides_people() is false, for the configuration error.
  static constexpr const char* kNoPeopleReason =
      "needs people's velocities; the people tracker is not implemented yet — use perception.mode: oracle";

  void validate(Validator& v) const;
};

}  // namespace carenav::rt
