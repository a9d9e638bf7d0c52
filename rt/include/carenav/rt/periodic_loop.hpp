#pragma once
// Fixed-rate loop on absolute deadlines (DESIGN §3). Deadlines advance by exactly
// one period from the first one, so the loop never drifts; a late cycle counts an
// overrun and skips the slots it missed instead of bursting to catch up, and N
// overruns in a row latch the safe stop. The same class runs on a VirtualClock,
// where sleep_until is a no-op and the caller moves time.
//
// Usage, on the loop's own thread:
//   loop.start(first_deadline);
//   while (running) { const TimeNs t = loop.wait_next(); work(t); if (loop.end_cycle()) safe_stop(); }
#include <atomic>
#include <cstdint>

#include "carenav/core/time.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/rt/clock.hpp"
#include "carenav/rt/histogram.hpp"

namespace carenav::rt {

struct PeriodicLoopConfig {
  TimeNs period = 100'000'000;       ///< ns between deadlines (default 10 Hz)
  int max_consecutive_overruns = 3;  ///< overruns in a row that latch the safe stop
  void validate(Validator& v) const;
};

/// A snapshot of the loop's counters.
struct LoopStats {
  std::uint64_t cycles = 0;         ///< completed cycles (end_cycle calls)
  std::uint64_t overruns = 0;       ///< cycles that ended after the next deadline
  std::uint64_t skipped_slots = 0;  ///< deadlines passed over because of overruns
  int consecutive_overruns = 0;     ///< current run of overruns; 0 after an on-time cycle
  bool safe_stop = false;           ///< latched until start()
};

class PeriodicLoop {
 public:
  /// Throws ConfigError if cfg is invalid. Not real-time safe.
  PeriodicLoop(Clock& clock, PeriodicLoopConfig cfg);
  PeriodicLoop(const PeriodicLoop&) = delete;
  PeriodicLoop& operator=(const PeriodicLoop&) = delete;

  /// Sets the first deadline and clears stats and histograms. real-time safe,
  /// but call it before running, from the loop's thread.
  void start(TimeNs first_deadline);
  /// Sleeps until the next absolute deadline, records the wake-up latency
  /// (actual wake − deadline). Returns the deadline (the nominal cycle time).
  /// real-time safe.
  TimeNs wait_next();
  /// Call when the cycle's work is done: records the compute time (now − wake),
  /// and if now is past the next deadline counts an overrun and moves the next
  /// deadline to the first one not yet passed (deadline + k·period >= now),
  /// counting the k − 1 skipped slots. Returns true once max_consecutive_overruns
  /// overruns in a row have happened; that stays latched until start(). real-time safe.
  [[nodiscard]] bool end_cycle();

  /// Consistent enough for statistics from any thread (relaxed atomics). real-time safe.
  LoopStats stats() const;
  /// Readable from any thread (see LatencyHistogram).
  const LatencyHistogram& wakeup_latency() const { return wakeup_; }
  const LatencyHistogram& compute_time() const { return compute_; }
  /// Loop thread only.
  TimeNs next_deadline() const { return next_deadline_; }
  /// Loop thread only: when the last wait_next() woke up.
  TimeNs wake_time() const { return wake_; }
  const PeriodicLoopConfig& config() const { return cfg_; }

 private:
  static constexpr auto kRelaxed = std::memory_order_relaxed;

  Clock& clock_;
  PeriodicLoopConfig cfg_;
  TimeNs deadline_ = 0;       // current cycle's nominal time
  TimeNs next_deadline_ = 0;  // the one wait_next() sleeps until
  TimeNs wake_ = 0;
  // Written by the loop thread only; atomics so stats() may be read elsewhere.
  std::atomic<std::uint64_t> cycles_{0};
  std::atomic<std::uint64_t> overruns_{0};
  std::atomic<std::uint64_t> skipped_{0};
  std::atomic<int> consecutive_{0};
  std::atomic<bool> safe_stop_{false};
  LatencyHistogram wakeup_;
  LatencyHistogram compute_;
};

}  // namespace carenav::rt
