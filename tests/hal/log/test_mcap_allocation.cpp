// The writer's steady state does not allocate per message (buffers are reused).
#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "carenav/hal/log/mcap_writer.hpp"

namespace carenav::hal {
namespace {

TEST(McapWriterAllocation, NoAllocationPerMessageWithinAChunk) {
  const auto path = std::filesystem::path(::testing::TempDir()) / "carenav_mcap_alloc.mcap";
  McapWriter w;
  McapWriterOptions o;
  o.chunk_size = 1 << 20;
  w.open(path, o);
  const auto a = w.add_channel(0, "/a", "x-raw");
  const auto b = w.add_channel(0, "/b", "x-raw");
  const std::string payload(300, 'x');
  // Warm-up: one full chunk cycle grows every buffer.
  for (std::uint32_t i = 0; i < 4000; ++i) w.write(i % 2 ? a : b, i, i, i, payload);
  w.flush();
  for (std::uint32_t i = 0; i < 100; ++i) w.write(i % 2 ? a : b, i, i, i, payload);
  std::uint64_t allocations = 0;
  {
    testing::AllocationScope scope;
    for (std::uint32_t i = 0; i < 2000; ++i) w.write(i % 2 ? a : b, i, 5000 + i, 5000 + i, payload);
    allocations = scope.count();
  }
  EXPECT_EQ(allocations, 0u);
  w.close();
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace carenav::hal
