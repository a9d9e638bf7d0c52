#include "carenav/rt/stages/drive_stage.hpp"

#include <algorithm>
#include <cmath>

namespace carenav::rt {
namespace {

double ramp_towards_zero(double x, double step) { return x > 0.0 ? std::max(0.0, x - step) : std::min(0.0, x + step); }

}  // namespace

void DriveStage::tick(TimeNs now) {
  wiring_.command.fetch();
  const bool have = wiring_.command.version() > 0;
  const VelocityCommand& cmd = wiring_.command.read();
  const bool fresh = have && now - cmd.stamp <= cfg_.command_timeout;
  if (fresh && !safe_stopped()) {
    applied_ = cmd.twist;
    timed_out_ = false;
  } else {
    if (have && !fresh && !timed_out_) {
      timed_out_ = true;
      watchdog_trips_.fetch_add(1, std::memory_order_relaxed);
    }
    const double dt = to_seconds(cfg_.period);
    applied_.v = ramp_towards_zero(applied_.v, cfg_.decel_v * dt);
    applied_.w = ramp_towards_zero(applied_.w, cfg_.decel_w * dt);
  }
  WheelCommand& out = wiring_.wheel_command.write_buffer();
  out.stamp = now;
  out.speeds = twist_to_wheels(applied_, cfg_.wheels);
  wiring_.wheel_command.publish();
}

}  // namespace carenav::rt
