// IrCameraDevice on a PNG image sequence (no V4L2 device needed): pairs reach
// the queue, queue overflow counts as drops, the end of the sequence makes the
// device stale after stale_periods pair periods of the (passed-in) host clock.
#include <cstdio>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../../hal/camera/temp_dir.hpp"
#include "carenav/rt/devices/ir_camera_device.hpp"

namespace carenav::rt {
namespace {

constexpr int kW = 24, kH = 16;
constexpr TimeNs kFrame = 16'666'667;  // 60 Hz

void write_sequence(const std::filesystem::path& dir, int frames) {
  for (int i = 0; i < frames; ++i) {
    const bool on_axis = i % 2 == 0;
    cv::Mat m(kH, kW, CV_8UC1, cv::Scalar(on_axis ? 180 : 40));
    m.at<std::uint8_t>(0, 0) = static_cast<std::uint8_t>(i);  // identifies the frame
    char name[32];
    std::snprintf(name, sizeof name, "ir_%04d.png", i);
    ASSERT_TRUE(cv::imwrite((dir / name).string(), m));
  }
}

IrSourceConfig images_config(const std::filesystem::path& dir) {
  IrSourceConfig c;
  c.source = "images";
  c.stale_periods = 5;
  c.camera.source = (dir / "ir_%04d.png").string();
  c.camera.width = kW;
  c.camera.height = kH;
  c.camera.bits = 8;
  c.camera.fps = 60.0;
  c.camera.pairing.frame_rate_hz = 60.0;
  return c;
}

/// Host clock under the test's control: advances half a frame per call (the
/// camera and the device each read it once per frame).
hal::camera::HostClock half_frame_clock(std::shared_ptr<TimeNs> t) {
  return [t] {
    *t += kFrame / 2;
    return *t;
  };
}

TEST(IrCameraDevice, PairsFromAnImageSequenceReachTheQueue) {
  carenav::testing::TempDir dir("ir_device");
  write_sequence(dir.path(), 12);
  const IrSourceConfig cfg = images_config(dir.path());
  IrPairQueue queue(IrCameraDevice::make_prototype(cfg));
  Doorbell bell;
  Mailbox<DeviceHealthSnapshot> mailbox;
  auto t = std::make_shared<TimeNs>(1'000'000'000);
  IrCameraDevice dev(cfg, queue, &bell, mailbox, half_frame_clock(t));
  EXPECT_EQ(dev.state(), DeviceState::connecting);
  for (int i = 0; i < 13; ++i) dev.poll(kNsPerMillisecond);  // 12 frames (+ the open)
  EXPECT_EQ(dev.state(), DeviceState::streaming) << dev.health().last_error_text();
  EXPECT_EQ(dev.camera().pairer().stats().pairs, 6u);
  EXPECT_EQ(queue.pushed(), 6u);
  EXPECT_EQ(queue.drops(), 2u) << "a queue of 4 keeps the newest 4 of 6 pairs";
  EXPECT_GE(dev.health().drops, 2u);
  IrFramePair p = IrCameraDevice::make_prototype(cfg);
  int n = 0;
  std::uint8_t expect_first = 4;  // pairs 0 and 1 (frames 0..3) were dropped
  while (queue.pop(p)) {
    EXPECT_EQ(p.on_axis.illumination, IrIllumination::on_axis);
    EXPECT_GT(p.on_axis.mean_intensity, p.off_axis.mean_intensity);
    EXPECT_EQ(p.on_axis.pixel(0, 0) & 0xFE, expect_first) << "pair " << n;
    expect_first = static_cast<std::uint8_t>(expect_first + 2);
    ++n;
  }
  EXPECT_EQ(n, 4);
  ASSERT_TRUE(mailbox.fetch());
  EXPECT_EQ(mailbox.read().queue_drops, 2u);
  EXPECT_EQ(mailbox.read().period, from_seconds(2.0 / 60.0));
}

TEST(IrCameraDevice, EndOfSequenceGoesStaleAfterStalePeriods) {
  carenav::testing::TempDir dir("ir_device_stale");
  write_sequence(dir.path(), 4);
  const IrSourceConfig cfg = images_config(dir.path());
  IrPairQueue queue(IrCameraDevice::make_prototype(cfg));
  Mailbox<DeviceHealthSnapshot> mailbox;
  auto t = std::make_shared<TimeNs>(1'000'000'000);
  IrCameraDevice dev(cfg, queue, nullptr, mailbox, half_frame_clock(t));
  Mailbox<DeviceHealthSnapshot> second;
  dev.also_publish_to(second);
  for (int i = 0; i < 5; ++i) dev.poll(kNsPerMillisecond);
  ASSERT_EQ(queue.pushed(), 2u);
  ASSERT_EQ(dev.state(), DeviceState::streaming);
  const TimeNs last = dev.health().last_frame_time;
  // With nothing more to read, each poll advances the clock half a frame.
  int polls = 0;
  while (dev.state() == DeviceState::streaming && polls < 100) {
    dev.poll(kNsPerMillisecond);
    ++polls;
  }
  EXPECT_EQ(dev.state(), DeviceState::stale);
  EXPECT_GT(*t - last, 5 * 2 * kFrame);
  EXPECT_LE(*t - last, 5 * 2 * kFrame + 2 * kFrame) << "detected within a poll or two of the limit";
  EXPECT_GT(dev.health().errors, 0u) << "the exhausted source is counted";
  ASSERT_TRUE(mailbox.fetch());
  ASSERT_TRUE(second.fetch());
  EXPECT_EQ(mailbox.read().state, DeviceState::stale);
  EXPECT_EQ(second.read().state, DeviceState::stale);
  EXPECT_EQ(second.read().at, mailbox.read().at);
}

TEST(IrCameraDevice, MissingSourceIsReportedAndRetried) {
  carenav::testing::TempDir dir("ir_device_missing");
  IrSourceConfig cfg = images_config(dir.path());  // no images written
  cfg.reopen_interval_s = 0.05;
  IrPairQueue queue(IrCameraDevice::make_prototype(cfg));
  Mailbox<DeviceHealthSnapshot> mailbox;
  auto t = std::make_shared<TimeNs>(0);
  IrCameraDevice dev(cfg, queue, nullptr, mailbox, half_frame_clock(t));
  for (int i = 0; i < 3; ++i) dev.poll(kNsPerMillisecond);
  EXPECT_EQ(dev.state(), DeviceState::connecting);
  EXPECT_FALSE(dev.health().last_error_text().empty());
  ASSERT_TRUE(mailbox.fetch());
  EXPECT_EQ(mailbox.read().state, DeviceState::connecting);
}

TEST(IrCameraDevice, SourceNoneIsRefused) {
  IrSourceConfig cfg;
  IrPairQueue queue(IrCameraDevice::make_prototype(cfg));
  Mailbox<DeviceHealthSnapshot> mailbox;
  EXPECT_THROW(IrCameraDevice(cfg, queue, nullptr, mailbox), ConfigError);
}

}  // namespace
}  // namespace carenav::rt
