#include "carenav/rt/doorbell.hpp"

#include <ctime>

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace carenav::rt {

static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t), "futex word must be a plain 32-bit int");

void Doorbell::ring() {
  seq_.fetch_add(1, std::memory_order_release);
  syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&seq_), FUTEX_WAKE_PRIVATE, 1, nullptr, nullptr, 0);
}

void Doorbell::wait(std::uint32_t seen, TimeNs timeout) const {
  if (seq_.load(std::memory_order_acquire) != seen) return;
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(timeout / kNsPerSecond);
  ts.tv_nsec = static_cast<long>(timeout % kNsPerSecond);
  // Returns at once with EAGAIN if the word already changed: no lost wake-up.
  syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&seq_), FUTEX_WAIT_PRIVATE, seen, &ts, nullptr, 0);
}

}  // namespace carenav::rt
