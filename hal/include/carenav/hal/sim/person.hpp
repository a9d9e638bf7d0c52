#pragma once
// A simulated person: a body disc for contact, two leg discs for the laser.
#include <cstdint>

#include <Eigen/Core>

#include "carenav/core/validation.hpp"

namespace carenav::hal::sim {

/// Leg geometry shared by all simulated people.
struct PersonBodyConfig {
  double leg_radius = 0.06;       ///< m
  double hip_half_width = 0.10;   ///< m, lateral offset of each leg centre from the body centre
  double stride_length = 1.3;     ///< m walked per full gait cycle (two steps)
  double swing_amplitude = 0.20;  ///< m, fore-aft leg offset at the peak of the swing at full speed
  double full_swing_speed = 1.0;  ///< m/s, speed from which the swing has its full amplitude

  void validate(Validator& v) const;
};

struct PersonState {
  std::uint32_t id = 0;  ///< 1-based, in construction order: walkers, then replayed tracks, then crowd agents
  Eigen::Vector2d p_map = Eigen::Vector2d::Zero();  ///< m, body centre
  Eigen::Vector2d v_map = Eigen::Vector2d::Zero();  ///< m/s
  double radius = 0.25;   ///< m, body disc used for contact with the robot
  bool active = false;    ///< inside its time span (walkers are always active)
  Eigen::Vector2d left_leg = Eigen::Vector2d::Zero();   ///< m, leg centre in map
  Eigen::Vector2d right_leg = Eigen::Vector2d::Zero();  ///< m, leg centre in map
  // Added for the lead's reports and the leg detector's tests:
  Eigen::Vector2d heading_map = Eigen::Vector2d::UnitX();  ///< unit facing direction
  double distance_walked = 0.0;  ///< m since the start of its script / track
  bool replayed = false;         ///< from a replay file (else a scripted walker or a crowd agent)
  bool crowd = false;            ///< a social-force crowd agent
  int source_id = -1;            ///< the track id in the replay file; -1 for walkers
};

/// Where a person is at one instant, as computed by a walker or a replayed track.
struct MotionSample {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();        ///< m
  Eigen::Vector2d v = Eigen::Vector2d::Zero();        ///< m/s
  Eigen::Vector2d heading = Eigen::Vector2d::UnitX();  ///< unit vector
  double distance = 0.0;                              ///< m walked so far
  bool active = true;
};

/// Places both legs: side by side across the heading, each swinging fore-aft in
/// antiphase with the gait phase (distance / stride + phase_offset); the swing
/// shrinks to zero as the speed drops, so standing people have their legs
/// together side by side. Real-time safe.
void place_legs(const PersonBodyConfig& body, const MotionSample& m, double phase_offset, double stride_scale,
                PersonState& out);

}  // namespace carenav::hal::sim
