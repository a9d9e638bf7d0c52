#pragma once
// Configuration of the simulated world (DESIGN §6: plain structs, defaults, validate()).
#include <vector>

#include "carenav/core/validation.hpp"
#include "carenav/hal/sim/crowd.hpp"
#include "carenav/hal/sim/laser_model.hpp"
#include "carenav/hal/sim/person.hpp"
#include "carenav/hal/sim/replay.hpp"
#include "carenav/hal/sim/robot_model.hpp"
#include "carenav/hal/sim/walker.hpp"

namespace carenav::hal::sim {

/// The stand-in for Monte Carlo localisation: the true pose plus Gaussian noise.
struct LocalisationNoiseConfig {
  double rate_hz = 10.0;    ///< Hz, fix rate (used by the scheduler)
  double sigma_xy = 0.03;   ///< m, per axis
  double sigma_yaw = 0.02;  ///< rad; reported covariance = diag(sigma_xy², sigma_xy², sigma_yaw²)

  void validate(Validator& v) const;
};

struct WorldConfig {
  LaserModelConfig laser;
  RobotConfig robot;
  LocalisationNoiseConfig localisation;
  std::vector<WalkerConfig> walkers;
  std::vector<ReplayConfig> replays;
  CrowdConfig crowd;               ///< social-force agents (people after walkers and replays)
  int max_people = 64;             ///< cap on walkers + replayed tracks + crowd agents
  int max_collision_events = 256;  ///< events kept by collisions(); collision_count() counts all
  PersonBodyConfig body;           ///< leg geometry of every person (added)

  /// Checks every field (nested keys: "laser.beams", "walkers[2].speed", ...). The
  /// people count against max_people is checked at SimWorld construction, once the
  /// replay files are read.
  void validate(Validator& v) const;
};

}  // namespace carenav::hal::sim
