#pragma once
// Bounded single-producer single-consumer queue for sample streams (DESIGN §1):
// when full, the OLDEST sample is dropped and counted, because a controller wants
// the freshest scan, not a backlog.
//
// Why not boost::lockfree::spsc_queue: it rejects the newest element when full
// and only its consumer may pop, so the producer cannot discard the oldest.
//
// Design: a Vyukov-style bounded ring with one atomic sequence number per slot.
// Slot i holds item `pos` when seq == pos + 1 and is free for item `pos` when
// seq == pos. Two parties may claim the oldest item, by CAS on dequeue_pos_: the
// consumer (pop) and, when the ring is full, the producer, which discards it and
// reuses the slot in place. If the consumer has already claimed that oldest slot
// and is still reading it, the slot the producer needs is busy, so the producer
// drops the NEW sample instead (also counted). Slot data is touched only by the
// party that claimed the slot, so the queue is data-race free (TSan-clean).
// Wait-free for the producer, lock-free for the consumer; no allocation after
// construction.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <new>
#include <utility>

namespace carenav::rt {

template <class T, std::size_t N>
class SpscQueue {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "SpscQueue capacity must be a power of two >= 2");

 public:
  /// Every slot is copy-constructed from prototype, so a sample with sized
  /// buffers (a LaserScan's ranges) is later copy-assigned without allocating.
  /// Not real-time safe (allocates the ring).
  explicit SpscQueue(const T& prototype = T{});
  ~SpscQueue();
  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  /// Producer only. Returns false if a sample (the oldest, or this one) was dropped.
  /// real-time safe, wait-free.
  bool push(const T& v);
  /// Consumer only. Copy-assigns the oldest sample into out; false if empty.
  /// real-time safe, lock-free.
  bool pop(T& out) {
    return pop_with([&out](const T& v) { out = v; });
  }
  /// Consumer only. Calls f(const T&) on the oldest sample in place (no copy);
  /// the slot is held until f returns. false if empty. real-time safe if f is.
  template <class F>
  bool pop_with(F&& f);

  /// Samples waiting; exact when neither side is active. real-time safe.
  std::size_t size_approx() const {
    const std::size_t head = dequeue_pos_.load(std::memory_order_relaxed);  // read first: the tail only grows
    const std::size_t tail = enqueue_pos_.load(std::memory_order_relaxed);
    const std::size_t n = tail - head;
    return n > N ? N : n;
  }
  std::uint64_t drops() const { return drops_.load(std::memory_order_relaxed); }    ///< oldest + new drops
  std::uint64_t pushed() const { return pushed_.load(std::memory_order_relaxed); }  ///< push() calls
  static constexpr std::size_t capacity() { return N; }

 private:
  static constexpr std::size_t kMask = N - 1;
  // One cache line at least per slot: the consumer's slot and the producer's
  // next one do not share a line.
  struct alignas(64) Slot {
    Slot(const T& proto, std::size_t s) : seq(s), data(proto) {}
    std::atomic<std::size_t> seq;
    T data;
  };
  // Producer-only counters: a load and a store, no locked RMW.
  static void bump(std::atomic<std::uint64_t>& a) {
    a.store(a.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }
  Slot& slot(std::size_t pos) { return slots_[pos & kMask]; }

  Slot* slots_ = nullptr;
  alignas(64) std::atomic<std::size_t> enqueue_pos_{0};  // written by the producer only
  std::atomic<std::uint64_t> pushed_{0};
  std::atomic<std::uint64_t> drops_{0};
  alignas(64) std::atomic<std::size_t> dequeue_pos_{0};  // CAS by consumer and producer
};

template <class T, std::size_t N>
SpscQueue<T, N>::SpscQueue(const T& prototype) {
  // Raw storage + placement new: slots hold an atomic (not movable) and T need
  // not be default-constructible.
  void* raw = ::operator new(sizeof(Slot) * N, std::align_val_t{alignof(Slot)});
  auto* s = static_cast<Slot*>(raw);
  std::size_t built = 0;
  try {
    for (; built < N; ++built) new (s + built) Slot(prototype, built);
  } catch (...) {
    while (built > 0) s[--built].~Slot();
    ::operator delete(raw, std::align_val_t{alignof(Slot)});
    throw;
  }
  slots_ = s;
}

template <class T, std::size_t N>
SpscQueue<T, N>::~SpscQueue() {
  for (std::size_t i = 0; i < N; ++i) slots_[i].~Slot();
  ::operator delete(static_cast<void*>(slots_), std::align_val_t{alignof(Slot)});
}

template <class T, std::size_t N>
bool SpscQueue<T, N>::push(const T& v) {
  const std::size_t pos = enqueue_pos_.load(std::memory_order_relaxed);
  Slot& s = slot(pos);
  bool dropped = false;
  // The slot is free for `pos` (seq == pos) or still holds item pos - N
  // (seq == pos - N + 1), unclaimed or being read by the consumer.
  if (s.seq.load(std::memory_order_acquire) != pos) {
    std::size_t oldest = pos - N;
    if (dequeue_pos_.compare_exchange_strong(oldest, oldest + 1, std::memory_order_acq_rel,
                                             std::memory_order_relaxed)) {
      dropped = true;  // we own the oldest sample's slot: overwrite it in place
      bump(drops_);
    } else if (s.seq.load(std::memory_order_acquire) != pos) {
      bump(drops_);  // the consumer is reading the only slot we could use
      bump(pushed_);
      return false;
    }  // else the consumer released it between our two looks: a normal push
  }
  s.data = v;
  s.seq.store(pos + 1, std::memory_order_release);
  enqueue_pos_.store(pos + 1, std::memory_order_relaxed);
  bump(pushed_);
  return !dropped;
}

template <class T, std::size_t N>
template <class F>
bool SpscQueue<T, N>::pop_with(F&& f) {
  std::size_t pos = dequeue_pos_.load(std::memory_order_relaxed);
  for (;;) {
    Slot& s = slot(pos);
    const std::size_t seq = s.seq.load(std::memory_order_acquire);
    const auto dif = static_cast<std::ptrdiff_t>(seq - (pos + 1));
    if (dif < 0) return false;  // item `pos` not published yet: empty
    if (dif > 0) {              // the producer discarded `pos` and moved on
      pos = dequeue_pos_.load(std::memory_order_relaxed);
      continue;
    }
    if (dequeue_pos_.compare_exchange_weak(pos, pos + 1, std::memory_order_acq_rel,
                                           std::memory_order_relaxed)) {
      // Hand the slot back for item pos + N even if f throws.
      struct Release {
        Slot& s;
        std::size_t next;
        ~Release() { s.seq.store(next, std::memory_order_release); }
      } release{s, pos + N};
      std::forward<F>(f)(std::as_const(s.data));
      return true;
    }  // lost the race (pos now holds the current head): retry
  }
}

}  // namespace carenav::rt
