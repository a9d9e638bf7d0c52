#pragma once
#include <cstdint>

#include "carenav/core/pose.hpp"
#include "carenav/core/time.hpp"

namespace carenav::hal::sim {

enum class CollisionKind { Wall, Person };

/// The start of one episode of contact (reported once, not every step in contact).
struct CollisionEvent {
  TimeNs t = 0;
  CollisionKind kind = CollisionKind::Wall;
  std::uint32_t person_id = 0;  ///< PersonState::id for Person contacts, 0 for Wall
  Pose2 X_map_base;             ///< robot pose when the contact started
};

}  // namespace carenav::hal::sim
