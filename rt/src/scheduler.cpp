#include "carenav/rt/scheduler.hpp"

#include <limits>
#include <stdexcept>

namespace carenav::rt {

void DeterministicScheduler::add(Stage& stage, TimeNs period, TimeNs first) {
  if (period < 0) throw std::invalid_argument("scheduler: negative period for stage " + std::string(stage.name()));
  entries_.push_back({&stage, period, first});
}

TimeNs DeterministicScheduler::next_instant() const {
  TimeNs t = std::numeric_limits<TimeNs>::max();
  for (const auto& e : entries_) {
    if (e.period > 0 && e.next < t) t = e.next;
  }
  return t;
}

void DeterministicScheduler::run_instant(TimeNs t, StageObserver* observer) {
  clock_.advance_to(t);
  for (auto& e : entries_) {
    if (e.period > 0) {
      if (e.next != t) continue;
      e.next += e.period;
    }
    if (observer != nullptr) observer->before(*e.stage);
    e.stage->tick(t);
    if (observer != nullptr) observer->after(*e.stage);
  }
}

}  // namespace carenav::rt
