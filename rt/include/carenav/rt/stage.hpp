#pragma once
// A stage is one step of the controller (a HAL source, estimation, the planner,
// actuation). The same stage objects run on their own threads in real mode and
// under the deterministic scheduler in simulation (DESIGN §3).
#include "carenav/core/time.hpp"

namespace carenav::rt {

class Stage {
 public:
  virtual ~Stage() = default;
  virtual const char* name() const = 0;
  /// Does the stage's work for time `now`. Real-time safe in every stage.
  virtual void tick(TimeNs now) = 0;
};

}  // namespace carenav::rt
