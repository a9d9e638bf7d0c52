#pragma once
// People as one perception source saw them at one instant (DESIGN §1): the simulator's
// oracle now, a people detector later. Fixed capacity: `people` is sized once to the
// capacity and only the first `count` entries are meaningful, so copies (queue slots)
// keep their storage and copying into one never allocates.
#include <cstdint>
#include <span>
#include <vector>

#include "carenav/core/samples.hpp"
#include "carenav/core/time.hpp"

namespace carenav {

struct PeopleObservation {
  PeopleObservation() = default;
  /// Sized to `capacity` people. Not real-time safe.
  explicit PeopleObservation(std::size_t capacity) : people(capacity) {}

  TimeNs stamp = 0;                    ///< time the positions and velocities refer to
  std::uint64_t seq = 0;
  std::uint32_t count = 0;             ///< people observed, ≤ people.size()
  std::vector<PersonEstimate> people;  ///< size() is the capacity

  std::size_t capacity() const { return people.size(); }
  /// The observed people. Real-time safe.
  std::span<const PersonEstimate> observed() const {
    return {people.data(), count <= people.size() ? count : people.size()};
  }
};

}  // namespace carenav
