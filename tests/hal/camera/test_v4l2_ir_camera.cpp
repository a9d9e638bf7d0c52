// The IR camera on OpenCV image sequences (CAP_IMAGES): 8- and 16-bit PNGs come
// through without conversion, pairs follow the illumination, bad frames and bad
// sources are counted with clear messages. No V4L2 device is needed.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "carenav/hal/camera/v4l2_ir_camera.hpp"
#include "temp_dir.hpp"

namespace carenav::hal::camera {
namespace {

constexpr int kW = 24, kH = 16;
constexpr TimeNs kPeriod = 16'666'667;

/// Writes ir_%04d.png: frame i is bright (on-axis) when bright[i], with a pattern of exact values.
std::vector<cv::Mat> write_sequence(const std::filesystem::path& dir, int bits, const std::vector<bool>& bright,
                                    int odd_size_at = -1) {
  std::vector<cv::Mat> mats;
  std::uint32_t seed = 12345;
  for (std::size_t i = 0; i < bright.size(); ++i) {
    const bool odd = static_cast<int>(i) == odd_size_at;
    cv::Mat m(odd ? kH + 2 : kH, odd ? kW + 3 : kW, bits == 16 ? CV_16UC1 : CV_8UC1);
    for (int v = 0; v < m.rows; ++v) {
      for (int u = 0; u < m.cols; ++u) {
        seed = seed * 1664525u + 1013904223u;
        const std::uint32_t noise = seed >> 24;  // 0..255
        if (bits == 16) {
          m.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>((bright[i] ? 40000u : 1000u) + noise * 37u);
        } else {
          m.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>((bright[i] ? 128u : 0u) + (noise >> 1));
        }
      }
    }
    char name[32];
    std::snprintf(name, sizeof name, "ir_%04d.png", static_cast<int>(i));
    EXPECT_TRUE(cv::imwrite((dir / name).string(), m));
    mats.push_back(m);
  }
  return mats;
}

IrCameraConfig sequence_config(const std::filesystem::path& dir, int bits) {
  IrCameraConfig c;
  c.backend = IrCaptureBackend::images;
  c.source = (dir / "ir_%04d.png").string();
  c.width = kW;
  c.height = kH;
  c.bits = bits;
  c.pairing.frame_rate_hz = 60.0;
  return c;
}

/// A host clock advancing one period per frame, skipping `skip_before` (a lost frame).
HostClock stepping_clock(std::shared_ptr<TimeNs> t, int skip_before = -1) {
  auto calls = std::make_shared<int>(0);
  return [t, calls, skip_before] {
    if (*calls == skip_before) *t += kPeriod;
    ++*calls;
    *t += kPeriod;
    return *t;
  };
}

void expect_same_pixels(const IrFrame& f, const cv::Mat& m) {
  ASSERT_EQ(f.width, m.cols);
  ASSERT_EQ(f.height, m.rows);
  int mismatches = 0;
  for (int v = 0; v < m.rows; ++v)
    for (int u = 0; u < m.cols; ++u) {
      const int want = m.depth() == CV_16U ? m.at<std::uint16_t>(v, u) : m.at<std::uint8_t>(v, u);
      mismatches += f.pixel(u, v) != want;
    }
  EXPECT_EQ(mismatches, 0);
}

TEST(IrCamera, EightBitSequencePreservesPixelsAndPairs) {
  carenav::testing::TempDir dir("ir8");
  const std::vector<bool> bright{true, false, true, false, true, false};
  const auto mats = write_sequence(dir.path(), 8, bright);
  V4l2IrCamera cam(sequence_config(dir.path(), 8), stepping_clock(std::make_shared<TimeNs>(0)));
  ASSERT_TRUE(cam.open()) << cam.last_error();
  IrFramePair pair = cam.make_pair();
  int pairs = 0;
  for (;;) {
    const auto r = cam.read(pair);
    if (r == V4l2IrCamera::ReadResult::no_frame) break;
    if (r != V4l2IrCamera::ReadResult::pair) continue;
    ASSERT_LT(2 * pairs + 1, 6);
    EXPECT_EQ(pair.on_axis.frame_id, static_cast<std::uint64_t>(2 * pairs));
    EXPECT_EQ(pair.off_axis.frame_id, static_cast<std::uint64_t>(2 * pairs + 1));
    EXPECT_EQ(pair.on_axis.bits, 8);
    expect_same_pixels(pair.on_axis, mats[static_cast<std::size_t>(2 * pairs)]);
    expect_same_pixels(pair.off_axis, mats[static_cast<std::size_t>(2 * pairs + 1)]);
    EXPECT_GT(pair.on_axis.mean_intensity, pair.off_axis.mean_intensity);
    ++pairs;
  }
  EXPECT_EQ(pairs, 3);
  EXPECT_EQ(cam.health().frames, 6u);
  EXPECT_EQ(cam.wrong_format_frames(), 0u);
  EXPECT_EQ(cam.pairer().stats().unpaired, 0u);
  EXPECT_EQ(cam.pairer().stats().contradictions, 0u);
  EXPECT_NE(cam.last_error().find("end of sequence"), std::string_view::npos) << cam.last_error();
}

TEST(IrCamera, SixteenBitSequencePreservesFullRange) {
  carenav::testing::TempDir dir("ir16");
  const auto mats = write_sequence(dir.path(), 16, {true, false, true, false});
  V4l2IrCamera cam(sequence_config(dir.path(), 16), stepping_clock(std::make_shared<TimeNs>(0)));
  ASSERT_TRUE(cam.open()) << cam.last_error();
  IrFrame f = cam.make_frame();
  for (std::size_t i = 0; i < mats.size(); ++i) {
    ASSERT_EQ(cam.read_frame(f), V4l2IrCamera::ReadResult::pending) << cam.last_error();
    EXPECT_EQ(f.bits, 16);
    EXPECT_EQ(f.frame_id, i);
    expect_same_pixels(f, mats[i]);
  }
  // Values above 8 bits really arrived (a conversion to 8-bit would have lost them).
  EXPECT_GT(f.mean_intensity, 256.0f);
  EXPECT_EQ(cam.read_frame(f), V4l2IrCamera::ReadResult::no_frame);
}

TEST(IrCamera, LostFrameLeavesOneUnpaired) {
  carenav::testing::TempDir dir("irlost");
  // Captured: on off on | off lost | on off on — slots 0 1 2 4 5 6.
  const std::vector<bool> bright{true, false, true, true, false, true};
  write_sequence(dir.path(), 8, bright);
  V4l2IrCamera cam(sequence_config(dir.path(), 8), stepping_clock(std::make_shared<TimeNs>(0), 3));
  ASSERT_TRUE(cam.open()) << cam.last_error();
  IrFramePair pair = cam.make_pair();
  std::vector<std::pair<std::uint64_t, std::uint64_t>> got;
  while (true) {
    const auto r = cam.read(pair);
    if (r == V4l2IrCamera::ReadResult::no_frame) break;
    if (r == V4l2IrCamera::ReadResult::pair) got.emplace_back(pair.on_axis.frame_id, pair.off_axis.frame_id);
  }
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0], std::make_pair(std::uint64_t{0}, std::uint64_t{1}));
  EXPECT_EQ(got[1], std::make_pair(std::uint64_t{3}, std::uint64_t{4}));
  EXPECT_EQ(cam.pairer().stats().lost_frames, 1u);
  EXPECT_EQ(cam.pairer().stats().unpaired, 1u);  // frame 2 lost its partner
  EXPECT_EQ(cam.pairer().stats().contradictions, 0u);
}

TEST(IrCamera, WrongSizeFrameIsCountedAndSkipped) {
  carenav::testing::TempDir dir("irsize");
  write_sequence(dir.path(), 8, {true, false, true, false}, /*odd_size_at=*/2);
  V4l2IrCamera cam(sequence_config(dir.path(), 8), stepping_clock(std::make_shared<TimeNs>(0)));
  ASSERT_TRUE(cam.open()) << cam.last_error();
  IrFrame f = cam.make_frame();
  EXPECT_EQ(cam.read_frame(f), V4l2IrCamera::ReadResult::pending);
  EXPECT_EQ(cam.read_frame(f), V4l2IrCamera::ReadResult::pending);
  EXPECT_EQ(cam.read_frame(f), V4l2IrCamera::ReadResult::skipped);
  EXPECT_EQ(cam.wrong_format_frames(), 1u);
  EXPECT_EQ(cam.health().errors, 1u);
  EXPECT_NE(cam.last_error().find("27x18"), std::string_view::npos) << cam.last_error();
  EXPECT_NE(cam.last_error().find("expected 24x16 mono 8-bit"), std::string_view::npos) << cam.last_error();
  EXPECT_EQ(f.width, kW);  // the skipped frame left the sample alone
  EXPECT_EQ(cam.read_frame(f), V4l2IrCamera::ReadResult::pending);
  EXPECT_EQ(f.frame_id, 3u);
  EXPECT_EQ(cam.health().frames, 3u);
}

TEST(IrCamera, EightBitFramesInSixteenBitConfigAreSkipped) {
  carenav::testing::TempDir dir("irdepth");
  write_sequence(dir.path(), 8, {true, false});
  V4l2IrCamera cam(sequence_config(dir.path(), 16), stepping_clock(std::make_shared<TimeNs>(0)));
  ASSERT_TRUE(cam.open()) << cam.last_error();
  IrFramePair pair = cam.make_pair();
  EXPECT_EQ(cam.read(pair), V4l2IrCamera::ReadResult::skipped);
  EXPECT_EQ(cam.read(pair), V4l2IrCamera::ReadResult::skipped);
  EXPECT_EQ(cam.wrong_format_frames(), 2u);
  EXPECT_EQ(cam.pairer().stats().frames, 0u);
}

TEST(IrCamera, UnopenableSourcesGiveClearErrors) {
  carenav::testing::TempDir dir("irnone");
  V4l2IrCamera seq(sequence_config(dir.path(), 8));
  EXPECT_FALSE(seq.open());
  EXPECT_NE(seq.last_error().find("cannot open image sequence source"), std::string_view::npos) << seq.last_error();
  EXPECT_NE(seq.last_error().find("ir_%04d.png"), std::string_view::npos) << seq.last_error();
  IrFramePair pair = seq.make_pair();
  EXPECT_EQ(seq.read(pair), V4l2IrCamera::ReadResult::no_frame);
  EXPECT_NE(seq.last_error().find("not open"), std::string_view::npos) << seq.last_error();

  IrCameraConfig c;
  c.source = "/dev/video-carenav-none";
  V4l2IrCamera dev(c);
  EXPECT_FALSE(dev.open());
  EXPECT_NE(dev.last_error().find("cannot open V4L2 source \"/dev/video-carenav-none\""), std::string_view::npos)
      << dev.last_error();
}

TEST(IrCamera, ConfigValidationNamesNestedKeys) {
  IrCameraConfig c;
  c.bits = 12;
  c.pairing.max_pair_gap = 0;
  Validator v("ir_camera");
  c.validate(v);
  ASSERT_EQ(v.issues().size(), 2u);
  EXPECT_EQ(v.issues()[0].key, "ir_camera.bits");
  EXPECT_EQ(v.issues()[1].key, "ir_camera.pairing.max_pair_gap");
}

}  // namespace
}  // namespace carenav::hal::camera
