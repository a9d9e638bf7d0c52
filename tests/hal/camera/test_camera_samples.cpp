// DepthFrame / IrFrame storage: exact copies, size checks, no allocation once sized.
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "carenav/core/camera_samples.hpp"

namespace carenav {
namespace {

TEST(DepthFrame, CopiesRowsWithStrideExactly) {
  DepthFrame f;
  f.allocate(4, 3);
  // Source rows padded to 6 pixels.
  std::vector<std::uint16_t> src(6 * 3, 0xFFFF);
  for (int v = 0; v < 3; ++v)
    for (int u = 0; u < 4; ++u) src[static_cast<std::size_t>(v * 6 + u)] = static_cast<std::uint16_t>(1000 * v + u);
  ASSERT_TRUE(f.copy_pixels(src.data(), 4, 3, 6 * sizeof(std::uint16_t)));
  EXPECT_EQ(f.width, 4);
  EXPECT_EQ(f.height, 3);
  for (int v = 0; v < 3; ++v)
    for (int u = 0; u < 4; ++u) EXPECT_EQ(f.at(u, v), 1000 * v + u);
}

TEST(DepthFrame, RejectsTooLargeOrShortStrideWithoutChange) {
  DepthFrame f;
  f.allocate(4, 3);
  std::vector<std::uint16_t> big(5 * 4, 7);
  EXPECT_FALSE(f.copy_pixels(big.data(), 5, 4, 5 * 2));
  EXPECT_FALSE(f.copy_pixels(big.data(), 4, 3, 4));  // stride shorter than a row
  EXPECT_FALSE(f.copy_pixels(big.data(), 0, 3, 8));
  EXPECT_EQ(f.width, 4);
  EXPECT_EQ(f.height, 3);
  EXPECT_EQ(f.at(0, 0), 0);
}

TEST(DepthFrame, CopyIntoSizedFrameDoesNotAllocate) {
  DepthFrame a, b;
  a.allocate(64, 48);
  b.allocate(64, 48);
  std::vector<std::uint16_t> src(64 * 48, 1234);
  carenav::testing::AllocationScope scope;
  ASSERT_TRUE(a.copy_pixels(src.data(), 64, 48, 128));
  b = a;  // sample hand-over (queue slot) of the same size
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(b.at(63, 47), 1234);
}

TEST(IrFrame, EightAndSixteenBitPixelsAndMean) {
  IrFrame f;
  f.allocate(3, 2, 16);
  const std::uint16_t px[6] = {0, 1, 65535, 300, 400, 500};
  ASSERT_TRUE(f.copy_pixels(px, 3, 2, 16, 6));
  EXPECT_EQ(f.pixel(2, 0), 65535);
  EXPECT_EQ(f.pixel(2, 1), 500);
  EXPECT_FLOAT_EQ(f.mean_intensity, (0.0f + 1 + 65535 + 300 + 400 + 500) / 6.0f);

  const std::uint8_t px8[6] = {10, 20, 30, 40, 50, 255};
  ASSERT_TRUE(f.copy_pixels(px8, 3, 2, 8, 3));  // 8-bit fits the 16-bit capacity
  EXPECT_EQ(f.bits, 8);
  EXPECT_EQ(f.pixel(2, 1), 255);
  EXPECT_FLOAT_EQ(f.mean_intensity, 405.0f / 6.0f);
  EXPECT_FALSE(f.copy_pixels(px8, 3, 2, 12, 3));  // only 8 or 16 bits
}

TEST(IrFramePair, CopyIntoSizedPairDoesNotAllocate) {
  IrFramePair a, b;
  a.allocate(32, 24, 16);
  b.allocate(32, 24, 16);
  std::vector<std::uint16_t> src(32 * 24, 99);
  carenav::testing::AllocationScope scope;
  ASSERT_TRUE(a.on_axis.copy_pixels(src.data(), 32, 24, 16, 64));
  ASSERT_TRUE(a.off_axis.copy_pixels(src.data(), 32, 24, 16, 64));
  b = a;
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(b.off_axis.pixel(31, 23), 99);
}

}  // namespace
}  // namespace carenav
