#pragma once
#include "carenav/core/validation.hpp"

namespace carenav::planning {

/// How the static map becomes a traversability and cost grid (DESIGN §4.1).
struct NavigationFunctionConfig {
  double robot_radius = 0.30;       ///< m, cells within this distance of a blocked cell are not traversable
  double clearance_distance = 0.8;  ///< m, the clearance cost acts on cells closer than this to a blocked cell
  double clearance_weight = 2.0;    ///< extra cost per metre travelled at zero distance (dimensionless, falls linearly to 0)
  bool unknown_is_free = false;     ///< treat unknown cells (-1) and the outside of the map as free

  void validate(Validator& v) const;
};

}  // namespace carenav::planning
