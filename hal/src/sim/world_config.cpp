#include "carenav/hal/sim/world_config.hpp"

#include <cmath>
#include <string>

namespace carenav::hal::sim {

void LocalisationNoiseConfig::validate(Validator& v) const {
  v.check(rate_hz > 0.0 && std::isfinite(rate_hz), "rate_hz", rate_hz, "must be > 0 (Hz)");
  v.check(sigma_xy >= 0.0 && std::isfinite(sigma_xy), "sigma_xy", sigma_xy, "must be >= 0 (m)");
  v.check(sigma_yaw >= 0.0 && std::isfinite(sigma_yaw), "sigma_yaw", sigma_yaw, "must be >= 0 (rad)");
}

void WorldConfig::validate(Validator& v) const {
  v.nested("laser", laser);
  v.nested("robot", robot);
  v.nested("localisation", localisation);
  v.nested("body", body);
  for (std::size_t i = 0; i < walkers.size(); ++i) v.nested("walkers[" + std::to_string(i) + "]", walkers[i]);
  for (std::size_t i = 0; i < replays.size(); ++i) v.nested("replays[" + std::to_string(i) + "]", replays[i]);
  v.nested("crowd", crowd);
  v.check(max_people >= 0 && max_people <= 100000, "max_people", max_people, "must be in [0, 100000]");
  v.check(max_collision_events >= 0 && max_collision_events <= 1000000, "max_collision_events",
          max_collision_events, "must be in [0, 1000000]");
  v.check(walkers.size() + crowd.agents.size() <= static_cast<std::size_t>(std::max(max_people, 0)),
          "walkers.size() + crowd.agents.size()", walkers.size() + crowd.agents.size(),
          "must be <= max_people (" + std::to_string(max_people) + ")");
}

}  // namespace carenav::hal::sim
