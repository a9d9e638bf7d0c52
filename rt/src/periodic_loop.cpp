#include "carenav/rt/periodic_loop.hpp"

namespace carenav::rt {

void PeriodicLoopConfig::validate(Validator& v) const {
  v.check(period > 0, "period", period, "must be > 0 ns");
  v.check(max_consecutive_overruns >= 1, "max_consecutive_overruns", max_consecutive_overruns,
          "must be >= 1");
}

namespace {
PeriodicLoopConfig checked(PeriodicLoopConfig cfg) {
  Validator v;
  cfg.validate(v);
  throw_if_invalid(v, "PeriodicLoopConfig");
  return cfg;
}
}  // namespace

PeriodicLoop::PeriodicLoop(Clock& clock, PeriodicLoopConfig cfg) : clock_(clock), cfg_(checked(cfg)) {}

void PeriodicLoop::start(TimeNs first_deadline) {
  deadline_ = first_deadline;
  next_deadline_ = first_deadline;
  wake_ = first_deadline;
  cycles_.store(0, kRelaxed);
  overruns_.store(0, kRelaxed);
  skipped_.store(0, kRelaxed);
  consecutive_.store(0, kRelaxed);
  safe_stop_.store(false, kRelaxed);
  wakeup_.reset();
  compute_.reset();
}

TimeNs PeriodicLoop::wait_next() {
  deadline_ = next_deadline_;
  clock_.sleep_until(deadline_);
  wake_ = clock_.now();
  wakeup_.record(wake_ - deadline_);
  return deadline_;
}

bool PeriodicLoop::end_cycle() {
  const TimeNs now = clock_.now();
  compute_.record(now - wake_);
  cycles_.store(cycles_.load(kRelaxed) + 1, kRelaxed);

  // k = ceil((now - deadline) / period), at least 1: the first deadline not yet passed.
  const TimeNs late = now - deadline_;
  const TimeNs k = late <= cfg_.period ? 1 : (late + cfg_.period - 1) / cfg_.period;
  next_deadline_ = deadline_ + k * cfg_.period;
  if (k > 1) {
    overruns_.store(overruns_.load(kRelaxed) + 1, kRelaxed);
    skipped_.store(skipped_.load(kRelaxed) + static_cast<std::uint64_t>(k - 1), kRelaxed);
    const int run = consecutive_.load(kRelaxed) + 1;
    consecutive_.store(run, kRelaxed);
    if (run >= cfg_.max_consecutive_overruns) safe_stop_.store(true, kRelaxed);
  } else {
    consecutive_.store(0, kRelaxed);
  }
  return safe_stop_.load(kRelaxed);
}

LoopStats PeriodicLoop::stats() const {
  LoopStats s;
  s.cycles = cycles_.load(kRelaxed);
  s.overruns = overruns_.load(kRelaxed);
  s.skipped_slots = skipped_.load(kRelaxed);
  s.consecutive_overruns = consecutive_.load(kRelaxed);
  s.safe_stop = safe_stop_.load(kRelaxed);
  return s;
}

}  // namespace carenav::rt
