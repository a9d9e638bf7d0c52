#include "carenav/rt/perception_config.hpp"

#include <cmath>

namespace carenav::rt {

void PerceptionConfig::validate(Validator& v) const {
  v.check(mode == "oracle" || mode == "pipeline", "mode", mode, "must be \"oracle\" or \"pipeline\"");
  v.check(std::isfinite(people_rate_hz) && people_rate_hz > 0.0 && people_rate_hz <= 100.0, "people_rate_hz",
          people_rate_hz, "must be in (0, 100] Hz");
  oracle.validate(v);  // its keys are the YAML keys under perception
}

}  // namespace carenav::rt
