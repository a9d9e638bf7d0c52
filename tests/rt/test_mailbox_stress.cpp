#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <thread>

#include "carenav/rt/mailbox.hpp"

namespace carenav::rt {
namespace {

// Two fields written at either end of a large struct: a torn read (writer and
// reader in the same slot) would show them unequal.
struct Snapshot {
  std::uint64_t first = 0;
  std::array<std::uint64_t, 512> filler{};
  std::uint64_t last = 0;
};

TEST(MailboxStress, NoTornReadsAndVersionsOnlyGrow) {
  constexpr std::uint64_t kWrites = 200'000;
  Mailbox<Snapshot> box;
  std::atomic<bool> done{false};
  std::uint64_t fetched = 0;
  bool torn = false;
  bool backwards = false;

  std::thread reader([&] {
    std::uint64_t last_version = 0;
    for (;;) {
      const bool finished = done.load(std::memory_order_acquire);
      if (box.fetch()) {
        const Snapshot& s = box.read();
        torn = torn || s.first != s.last || s.filler[256] != s.first;
        backwards = backwards || box.version() <= last_version || s.first != box.version();
        last_version = box.version();
        ++fetched;
      } else if (finished) {
        break;
      }
    }
    EXPECT_EQ(last_version, kWrites);  // the final value always arrives
  });
  for (std::uint64_t i = 1; i <= kWrites; ++i) {
    Snapshot& w = box.write_buffer();
    w.first = i;
    w.filler[256] = i;
    w.last = i;
    box.publish();
  }
  done.store(true, std::memory_order_release);
  reader.join();
  EXPECT_FALSE(torn);
  EXPECT_FALSE(backwards);
  EXPECT_GT(fetched, 0u);
  EXPECT_LE(fetched, kWrites);
}

}  // namespace
}  // namespace carenav::rt
