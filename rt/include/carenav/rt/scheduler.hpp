#pragma once
// Deterministic scheduler for simulation and replay (DESIGN §3): a virtual clock
// jumps from one trigger instant to the next and runs the due stages in their
// fixed order, so a run depends only on its configuration and seed.
#include <cstddef>
#include <vector>

#include "carenav/rt/clock.hpp"
#include "carenav/rt/stage.hpp"

namespace carenav::rt {

/// Optional hooks around every stage tick (the allocation test uses them).
class StageObserver {
 public:
  virtual ~StageObserver() = default;
  virtual void before(const Stage&) {}
  virtual void after(const Stage&) {}
};

class DeterministicScheduler {
 public:
  explicit DeterministicScheduler(VirtualClock& clock) : clock_(clock) {}

  /// Adds a stage; stages run in the order they were added. period 0 → at every
  /// instant (event-driven stages such as estimation). Not real-time safe.
  void add(Stage& stage, TimeNs period, TimeNs first = 0);

  /// Runs instants until `end` (inclusive) or until done() returns true after an instant.
  template <class Done>
  void run_until(TimeNs end, Done&& done, StageObserver* observer = nullptr) {
    while (true) {
      const TimeNs t = next_instant();
      if (t > end) break;
      run_instant(t, observer);
      if (done()) break;
    }
  }
  TimeNs now() const { return clock_.now(); }
  std::size_t size() const { return entries_.size(); }

 private:
  struct Entry {
    Stage* stage;
    TimeNs period;
    TimeNs next;
  };
  TimeNs next_instant() const;
  void run_instant(TimeNs t, StageObserver* observer);

  VirtualClock& clock_;
  std::vector<Entry> entries_;
};

}  // namespace carenav::rt
