#pragma once
// Latest-value mailbox for snapshots and commands (DESIGN §1): one writer, one
// reader, neither ever waits. A triple buffer: the writer owns one slot, the
// reader owns one, and the third ("middle") is swapped through one atomic byte
// holding its index plus a "fresh" bit that says the writer published into it
// since the reader last took it. Each swap hands a whole slot over, so the reader
// never sees a half-written value and intermediate values are simply skipped.
#include <atomic>
#include <cstdint>

namespace carenav::rt {

template <class T>
class Mailbox {
 public:
  /// The three slots are copy-constructed from prototype (sized buffers stay
  /// sized, so later copy-assignments do not allocate). Not real-time safe.
  explicit Mailbox(const T& prototype = T{})
      : slots_{Slot{prototype, 0}, Slot{prototype, 0}, Slot{prototype, 0}} {}
  Mailbox(const Mailbox&) = delete;
  Mailbox& operator=(const Mailbox&) = delete;

  /// Calls f(T&) on each of the three slots, e.g. to reserve capacity that a copy
  /// of the prototype does not keep (std::vector copies only their size). Set-up
  /// only, before the first publish: not real-time safe, not thread safe.
  template <class F>
  void for_each_slot(F&& f) {
    for (auto& s : slots_) f(s.value);
  }

  // --- writer side --------------------------------------------------------
  /// The writer's private slot; it holds an OLD value (two publishes back), so
  /// fill every field that matters before publish(). real-time safe.
  T& write_buffer() { return slots_[write_].value; }
  /// Makes the write buffer the latest value. real-time safe, wait-free.
  void publish() {
    slots_[write_].version = ++published_;
    write_ = index(middle_.exchange(static_cast<std::uint8_t>(write_ | kFresh), std::memory_order_acq_rel));
  }
  /// Copy-assigns v into the write buffer and publishes it. real-time safe if T's copy is.
  void write(const T& v) {
    write_buffer() = v;
    publish();
  }

  // --- reader side --------------------------------------------------------
  /// Takes the latest published value if there is a newer one than read().
  /// real-time safe, wait-free.
  bool fetch() {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    read_ = index(middle_.exchange(read_, std::memory_order_acq_rel));  // only the reader clears kFresh
    return true;
  }
  /// The last fetched value (the prototype before the first fetch). real-time safe.
  const T& read() const { return slots_[read_].value; }
  /// Publish count of read(): 1 for the first publish, 0 if nothing fetched yet.
  std::uint64_t version() const { return slots_[read_].version; }

 private:
  static constexpr std::uint8_t kFresh = 0x4;
  static constexpr std::uint8_t index(std::uint8_t m) { return static_cast<std::uint8_t>(m & 0x3); }
  // Separate cache lines: writer and reader work on different slots at once.
  struct alignas(64) Slot {
    T value;
    std::uint64_t version;
  };

  Slot slots_[3];
  alignas(64) std::atomic<std::uint8_t> middle_{2};
  alignas(64) std::uint8_t write_ = 0;  // writer-owned
  std::uint64_t published_ = 0;         // writer-owned
  alignas(64) std::uint8_t read_ = 1;   // reader-owned
};

}  // namespace carenav::rt
