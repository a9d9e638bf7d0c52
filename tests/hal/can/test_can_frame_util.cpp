#include "carenav/hal/can/can_frame_util.hpp"

#include <gtest/gtest.h>

#include <array>
#include <vector>

namespace carenav::hal::can {
namespace {

TEST(CanFrameUtil, MakeFrameCopiesAtMostEightBytes) {
  const std::vector<std::uint8_t> bytes{1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  const can_frame f = make_frame(0x181, bytes);
  EXPECT_EQ(f.can_id, 0x181U);
  EXPECT_EQ(f.len, 8);
  EXPECT_EQ(f.data[7], 8);
  const can_frame g = make_frame(0x7FF, {0xAA});
  EXPECT_EQ(g.len, 1);
  EXPECT_EQ(g.data[0], 0xAA);
  EXPECT_EQ(g.data[1], 0);
}

TEST(CanFrameUtil, ErrorFrameHasFlagClassesAndDlc8) {
  const can_frame e = make_error_frame(CAN_ERR_CRTL, {0, CAN_ERR_CRTL_RX_WARNING});
  EXPECT_TRUE(is_error_frame(e));
  EXPECT_EQ(e.can_id, CAN_ERR_FLAG | CAN_ERR_CRTL);
  EXPECT_EQ(e.len, CAN_ERR_DLC);
  EXPECT_EQ(e.data[1], CAN_ERR_CRTL_RX_WARNING);
}

TEST(CanFrameUtil, ValidityChecksDlcAndStandardIdRange) {
  can_frame f = make_frame(0x123, {1});
  EXPECT_TRUE(is_valid_frame(f));
  f.len = 9;
  EXPECT_FALSE(is_valid_frame(f));
  EXPECT_FALSE(is_valid_frame(make_frame(0x800, {})));  // 12-bit id without CAN_EFF_FLAG
  EXPECT_TRUE(is_valid_frame(make_frame(0x800 | CAN_EFF_FLAG, {})));
  EXPECT_TRUE(is_valid_frame(make_error_frame(CAN_ERR_BUSOFF)));
  EXPECT_FALSE(is_valid_frame(make_error_frame(CAN_ERR_BUSOFF), false));
}

TEST(CanFrameUtil, FilterMatchesIdUnderMask) {
  const std::array<can_filter, 1> flt{{{0x180, 0x7F0}}};
  EXPECT_TRUE(frame_passes(make_frame(0x181, {}), flt, 0));
  EXPECT_TRUE(frame_passes(make_frame(0x18F, {}), flt, 0));
  EXPECT_FALSE(frame_passes(make_frame(0x191, {}), flt, 0));
}

TEST(CanFrameUtil, InvertedFilterPassesEverythingElse) {
  const std::array<can_filter, 1> flt{{{0x181 | CAN_INV_FILTER, CAN_SFF_MASK}}};
  EXPECT_FALSE(frame_passes(make_frame(0x181, {}), flt, 0));
  EXPECT_TRUE(frame_passes(make_frame(0x182, {}), flt, 0));
}

TEST(CanFrameUtil, AnyOfSeveralFiltersPasses) {
  const std::array<can_filter, 2> flt{{{0x181, CAN_SFF_MASK}, {0x281, CAN_SFF_MASK}}};
  EXPECT_TRUE(frame_passes(make_frame(0x181, {}), flt, 0));
  EXPECT_TRUE(frame_passes(make_frame(0x281, {}), flt, 0));
  EXPECT_FALSE(frame_passes(make_frame(0x381, {}), flt, 0));
}

TEST(CanFrameUtil, EffFlagInMaskSeparatesStandardAndExtended) {
  const std::array<can_filter, 1> flt{{{0x181, CAN_SFF_MASK | CAN_EFF_FLAG}}};
  EXPECT_TRUE(frame_passes(make_frame(0x181, {}), flt, 0));
  EXPECT_FALSE(frame_passes(make_frame(0x181 | CAN_EFF_FLAG, {}), flt, 0));
}

TEST(CanFrameUtil, NoFiltersReceivesOnlyErrorFramesByMask) {
  const std::span<const can_filter> none;
  EXPECT_FALSE(frame_passes(make_frame(0x181, {}), none, CAN_ERR_MASK));
  EXPECT_TRUE(frame_passes(make_error_frame(CAN_ERR_BUSOFF), none, CAN_ERR_BUSOFF));
  EXPECT_FALSE(frame_passes(make_error_frame(CAN_ERR_CRTL), none, CAN_ERR_BUSOFF));
  EXPECT_FALSE(frame_passes(make_error_frame(CAN_ERR_BUSOFF), none, 0));
  // Error frames ignore id filters, even accept-all ones.
  const std::array<can_filter, 1> all{kAcceptAll};
  EXPECT_FALSE(frame_passes(make_error_frame(CAN_ERR_BUSOFF), all, 0));
}

TEST(CanFrameUtil, FormatsLikeCandumpAbsoluteTime) {
  RxFrame rx{make_frame(0x181, {0x0F, 0, 0, 0, 0, 0, 0, 0}), 1'000'500'000};
  EXPECT_EQ(format_candump(rx, "vbus"), "(1.000500) vbus  181   [8]  0F 00 00 00 00 00 00 00");
  rx.frame = make_frame(0x12345678 | CAN_EFF_FLAG, {0xAB});
  EXPECT_EQ(format_candump(rx, "vbus"), "(1.000500) vbus  12345678   [1]  AB");
  rx.frame = make_frame(0x5 | CAN_RTR_FLAG, {});
  EXPECT_EQ(format_candump(rx, "can0"), "(1.000500) can0    5   [0]  remote request");
  rx.frame = make_error_frame(CAN_ERR_BUSOFF);
  const std::string e = format_candump(rx, "vbus");
  EXPECT_NE(e.find("20000040"), std::string::npos) << e;
  EXPECT_NE(e.find("ERRORFRAME bus-off"), std::string::npos) << e;
}

TEST(CanFrameUtil, DescribesErrorClasses) {
  EXPECT_EQ(describe_error_classes(CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_BUSOFF), "controller-problem,bus-off");
  EXPECT_EQ(describe_error_classes(CAN_ERR_FLAG), "");
}

TEST(CanFrameUtil, ParsesCandumpFilters) {
  auto f = parse_filter("181:7FF");
  ASSERT_TRUE(f);
  EXPECT_EQ(f->can_id, 0x181U);
  EXPECT_EQ(f->can_mask, 0x7FFU | CAN_EFF_FLAG);
  f = parse_filter("181~7FF");
  ASSERT_TRUE(f);
  EXPECT_EQ(f->can_id, 0x181U | CAN_INV_FILTER);
  f = parse_filter("00000181:1FFFFFFF");
  ASSERT_TRUE(f);
  EXPECT_EQ(f->can_id, 0x181U | CAN_EFF_FLAG);
  EXPECT_FALSE(parse_filter("181"));
  EXPECT_FALSE(parse_filter("xyz:7FF"));
  EXPECT_FALSE(parse_filter("181:"));
  EXPECT_FALSE(parse_filter("181:7FF0000000"));
  EXPECT_FALSE(parse_filter("FFFFFFFF:1"));
}

TEST(CanFrameUtil, IoStatusNames) {
  EXPECT_STREQ(to_string(IoStatus::kOk), "ok");
  EXPECT_STREQ(to_string(IoStatus::kWouldBlock), "would-block");
  EXPECT_STREQ(to_string(IoStatus::kBusOff), "bus-off");
  EXPECT_STREQ(to_string(IoStatus::kClosed), "closed");
  EXPECT_STREQ(to_string(IoStatus::kError), "error");
}

}  // namespace
}  // namespace carenav::hal::can
