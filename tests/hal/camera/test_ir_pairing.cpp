// On/off-axis pairing: alternation, a lost frame, the time gap, brightness-driven
// phase correction, bad frames.
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "carenav/hal/camera/ir_pairing.hpp"

namespace carenav::hal::camera {
namespace {

constexpr int kW = 8, kH = 4;
constexpr TimeNs kPeriod = 16'666'667;  // 60 Hz

struct Feed {
  IrPairingConfig cfg;
  IrFramePairer pairer;
  IrFramePair out;
  IrFrame f;
  explicit Feed(IrPairingConfig c) : cfg(c), pairer(c, kW, kH, 8) {
    out.allocate(kW, kH, 8);
    f.allocate(kW, kH, 8);
  }
  /// Frame `id` at slot `slot`, filled with `level` (its mean intensity).
  IrFramePairer::Result push(std::uint64_t id, std::int64_t slot, std::uint8_t level) {
    std::vector<std::uint8_t> px(kW * kH, level);
    EXPECT_TRUE(f.copy_pixels(px.data(), kW, kH, 8, kW));
    f.frame_id = id;
    f.host_stamp = 1'000'000'000 + slot * kPeriod;
    return pairer.push(f, out);
  }
};

IrPairingConfig config() {
  IrPairingConfig c;
  c.frame_rate_hz = 60.0;
  c.max_pair_gap = from_millis(25);
  return c;
}

TEST(IrPairing, AlternatingFramesPairOnWithNextOff) {
  Feed s(config());
  using R = IrFramePairer::Result;
  EXPECT_EQ(s.push(0, 0, 200), R::pending);
  EXPECT_EQ(s.push(1, 1, 100), R::paired);
  EXPECT_EQ(s.out.on_axis.frame_id, 0u);
  EXPECT_EQ(s.out.off_axis.frame_id, 1u);
  EXPECT_EQ(s.out.on_axis.illumination, IrIllumination::on_axis);
  EXPECT_EQ(s.out.off_axis.illumination, IrIllumination::off_axis);
  EXPECT_EQ(s.out.gap(), kPeriod);
  EXPECT_EQ(s.push(2, 2, 200), R::pending);
  EXPECT_EQ(s.push(3, 3, 100), R::paired);
  EXPECT_EQ(s.out.seq, 1u);
  EXPECT_EQ(s.pairer.stats().pairs, 2u);
  EXPECT_EQ(s.pairer.stats().unpaired, 0u);
}

TEST(IrPairing, FirstFrameOffAxisPairsOffThenOn) {
  IrPairingConfig c = config();
  c.first_frame = IrIllumination::off_axis;
  Feed s(c);
  EXPECT_EQ(s.push(0, 0, 100), IrFramePairer::Result::pending);
  EXPECT_EQ(s.push(1, 1, 200), IrFramePairer::Result::paired);
  EXPECT_EQ(s.out.on_axis.frame_id, 1u);
  EXPECT_EQ(s.out.off_axis.frame_id, 0u);
}

TEST(IrPairing, LostFrameKeepsThePhaseAndCountsUnpaired) {
  Feed s(config());
  using R = IrFramePairer::Result;
  // on(0) off(1) on(2) [off(3) lost] on(4) off(5)
  EXPECT_EQ(s.push(0, 0, 200), R::pending);
  EXPECT_EQ(s.push(1, 1, 100), R::paired);
  EXPECT_EQ(s.push(2, 2, 200), R::pending);
  EXPECT_EQ(s.push(4, 4, 200), R::pending);  // slot 4 is on-axis again: frame 2 is left without partner
  EXPECT_EQ(s.pairer.stats().lost_frames, 1u);
  EXPECT_EQ(s.pairer.stats().unpaired, 1u);
  EXPECT_EQ(s.push(5, 5, 100), R::paired);
  EXPECT_EQ(s.out.on_axis.frame_id, 4u);
  EXPECT_EQ(s.out.off_axis.frame_id, 5u);
  EXPECT_EQ(s.pairer.stats().phase_flips, 0u);
}

TEST(IrPairing, LostOnAxisFramePairsTheNextTwo) {
  Feed s(config());
  using R = IrFramePairer::Result;
  // on(0) [off(1) lost] on(2) off(3): frame 0 unpaired, 2+3 paired.
  EXPECT_EQ(s.push(0, 0, 200), R::pending);
  EXPECT_EQ(s.push(2, 2, 200), R::pending);
  EXPECT_EQ(s.push(3, 3, 100), R::paired);
  EXPECT_EQ(s.out.on_axis.frame_id, 2u);
  EXPECT_EQ(s.pairer.stats().unpaired, 1u);
}

TEST(IrPairing, PartnersTooFarApartAreNotPaired) {
  IrPairingConfig c = config();
  c.max_pair_gap = from_millis(10);  // less than one period
  Feed s(c);
  EXPECT_EQ(s.push(0, 0, 200), IrFramePairer::Result::pending);
  EXPECT_EQ(s.push(1, 1, 100), IrFramePairer::Result::pending);
  EXPECT_EQ(s.pairer.stats().pairs, 0u);
  EXPECT_EQ(s.pairer.stats().unpaired, 1u);
}

TEST(IrPairing, PersistentBrightnessContradictionFlipsThePhase) {
  Feed s(config());  // flip_after = 3
  // The strobe actually started off-axis: even slots are dark.
  for (int k = 0; k < 2; ++k) {
    s.push(static_cast<std::uint64_t>(2 * k), 2 * k, 100);
    ASSERT_EQ(s.push(static_cast<std::uint64_t>(2 * k + 1), 2 * k + 1, 200), IrFramePairer::Result::paired);
    EXPECT_EQ(s.out.on_axis.frame_id, static_cast<std::uint64_t>(2 * k));  // labelled by the rule, not yet corrected
  }
  s.push(4, 4, 100);
  ASSERT_EQ(s.push(5, 5, 200), IrFramePairer::Result::paired);
  EXPECT_EQ(s.pairer.stats().phase_flips, 1u);
  EXPECT_EQ(s.out.on_axis.frame_id, 5u);  // the third pair is relabelled
  EXPECT_EQ(s.out.off_axis.frame_id, 4u);
  // From now on odd slots are on-axis: off(6) on(7).
  EXPECT_EQ(s.pairer.phase_of_slot(6), IrIllumination::off_axis);
  s.push(6, 6, 100);
  ASSERT_EQ(s.push(7, 7, 200), IrFramePairer::Result::paired);
  EXPECT_EQ(s.out.on_axis.frame_id, 7u);
  EXPECT_EQ(s.pairer.stats().contradictions, 3u);
}

TEST(IrPairing, SimilarBrightnessDoesNotFlip) {
  Feed s(config());
  for (int k = 0; k < 10; ++k) {
    s.push(static_cast<std::uint64_t>(2 * k), 2 * k, 100);
    s.push(static_cast<std::uint64_t>(2 * k + 1), 2 * k + 1, 101);  // within the 2 % margin
  }
  EXPECT_EQ(s.pairer.stats().pairs, 10u);
  EXPECT_EQ(s.pairer.stats().phase_flips, 0u);
  EXPECT_EQ(s.pairer.stats().contradictions, 0u);
}

TEST(IrPairing, OversizeFrameAndBackwardStampAreRejected) {
  Feed s(config());
  IrFrame big;
  big.allocate(kW * 2, kH, 8);
  EXPECT_EQ(s.pairer.push(big, s.out), IrFramePairer::Result::rejected);
  EXPECT_EQ(s.push(0, 5, 200), IrFramePairer::Result::pending);
  EXPECT_EQ(s.push(1, 4, 100), IrFramePairer::Result::rejected);  // earlier than the last frame
  EXPECT_EQ(s.pairer.stats().rejected, 2u);
}

TEST(IrPairing, PushDoesNotAllocate) {
  Feed s(config());
  std::vector<std::uint8_t> px(kW * kH, 50);
  ASSERT_TRUE(s.f.copy_pixels(px.data(), kW, kH, 8, kW));
  carenav::testing::AllocationScope scope;
  for (int i = 0; i < 100; ++i) {
    s.f.host_stamp = 1'000'000'000 + i * kPeriod;
    (void)s.pairer.push(s.f, s.out);
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(s.pairer.stats().pairs, 50u);
}

TEST(IrPairing, ConfigValidation) {
  IrPairingConfig c;
  c.first_frame = IrIllumination::unknown;
  c.frame_rate_hz = 0;
  c.flip_after = 0;
  Validator v;
  c.validate(v);
  ASSERT_EQ(v.issues().size(), 3u);
  EXPECT_EQ(v.issues()[0].key, "first_frame");
  EXPECT_EQ(v.issues()[1].key, "frame_rate_hz");
  EXPECT_EQ(v.issues()[2].key, "flip_after");
}

}  // namespace
}  // namespace carenav::hal::camera
