#include "carenav/hal/sim/person.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace carenav::hal::sim {

void PersonBodyConfig::validate(Validator& v) const {
  v.check(leg_radius > 0.0 && leg_radius < 0.5, "leg_radius", leg_radius, "must be in (0, 0.5) m");
  v.check(hip_half_width >= 0.0 && hip_half_width < 1.0, "hip_half_width", hip_half_width, "must be in [0, 1) m");
  v.check(stride_length > 0.0 && std::isfinite(stride_length), "stride_length", stride_length, "must be > 0 (m)");
  v.check(swing_amplitude >= 0.0 && swing_amplitude < 1.0, "swing_amplitude", swing_amplitude,
          "must be in [0, 1) m");
  v.check(full_swing_speed > 0.0 && std::isfinite(full_swing_speed), "full_swing_speed", full_swing_speed,
          "must be > 0 (m/s)");
}

void place_legs(const PersonBodyConfig& body, const MotionSample& m, double phase_offset, double stride_scale,
                PersonState& out) {
  const Eigen::Vector2d fore = m.heading;
  const Eigen::Vector2d left(-fore.y(), fore.x());
  const double speed = m.v.norm();
  const double phase = m.distance / (body.stride_length * stride_scale) + phase_offset;
  const double swing =
      body.swing_amplitude * std::min(1.0, speed / body.full_swing_speed) * std::sin(2.0 * std::numbers::pi * phase);
  out.left_leg = m.p + body.hip_half_width * left + swing * fore;
  out.right_leg = m.p - body.hip_half_width * left - swing * fore;
}

}  // namespace carenav::hal::sim
