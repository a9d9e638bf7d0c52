#pragma once
// Wakes a consumer thread when a producer has pushed into its queue. A raw Linux
// futex rather than std::atomic::wait: libstdc++'s notify path may take a mutex in
// its waiter pool, and the real-time path must stay lock-free on the user side.
#include <atomic>
#include <cstdint>

#include "carenav/core/time.hpp"

namespace carenav::rt {

class Doorbell {
 public:
  /// Producer side: bumps the sequence and wakes one waiter. Real-time safe.
  void ring();
  /// The current sequence; pass it to wait() to sleep until the next ring.
  std::uint32_t sequence() const { return seq_.load(std::memory_order_acquire); }
  /// Sleeps until the sequence differs from `seen` or `timeout` passes (spurious
  /// wake-ups possible; callers re-check their queues).
  void wait(std::uint32_t seen, TimeNs timeout) const;

 private:
  mutable std::atomic<std::uint32_t> seq_{0};
};

}  // namespace carenav::rt
