#pragma once
// The IR camera on its own device thread (DESIGN §3): on/off-axis frame pairs
// go to a queue for the social layer's gaze detector.
#include <cstdint>

#include "carenav/core/camera_samples.hpp"
#include "carenav/hal/camera/v4l2_ir_camera.hpp"
#include "carenav/rt/devices/device_health_snapshot.hpp"
#include "carenav/rt/devices/sensors_config.hpp"
#include "carenav/rt/doorbell.hpp"
#include "carenav/rt/mailbox.hpp"
#include "carenav/rt/spsc_queue.hpp"

namespace carenav::rt {

using IrPairQueue = SpscQueue<IrFramePair, 4>;

class IrCameraDevice {
 public:
  /// A pair sized for the configuration: the queue's prototype. Not real-time safe.
  static IrFramePair make_prototype(const IrSourceConfig& cfg);

  /// Validates (ConfigError; source must not be "none") and preallocates; opens
  /// on the first poll(). `doorbell` may be null. Not real-time safe.
  IrCameraDevice(const IrSourceConfig& cfg, IrPairQueue& pairs, Doorbell* doorbell,
                 Mailbox<DeviceHealthSnapshot>& health, hal::camera::HostClock clock = {});
  IrCameraDevice(const IrCameraDevice&) = delete;
  IrCameraDevice& operator=(const IrCameraDevice&) = delete;

  /// One step of the device thread: (re)opens when closed (at most every
  /// reopen_interval_s), else grabs one frame and pushes a pair when one
  /// completes; publishes the health. When the source gives nothing (end of an
  /// image sequence, device lost) it sleeps up to max_wait. The copy into the
  /// queue does not allocate; OpenCV's grab may (image decoding).
  void poll(TimeNs max_wait);
  /// Re-evaluates the state at `now` and publishes the snapshot. Real-time safe.
  void publish(TimeNs now);

  /// A second reader of the snapshots (a Mailbox has one reader: e.g. the main
  /// thread's report and the planner each get their own). Call before the device
  /// thread starts. Not real-time safe.
  void also_publish_to(Mailbox<DeviceHealthSnapshot>& second) { second_ = &second; }

  DeviceState state() const { return state_; }
  const hal::DeviceHealth& health() const { return health_; }
  const hal::camera::V4l2IrCamera& camera() const { return camera_; }
  TimeNs period() const { return period_; }

 private:
  TimeNs now() const;

  IrSourceConfig cfg_;
  hal::camera::HostClock clock_;
  hal::camera::V4l2IrCamera camera_;
  IrPairQueue& queue_;
  Doorbell* doorbell_;
  Mailbox<DeviceHealthSnapshot>& mailbox_;
  Mailbox<DeviceHealthSnapshot>* second_ = nullptr;
  IrFramePair pair_;
  hal::DeviceHealth health_;
  DeviceState state_ = DeviceState::connecting;
  TimeNs period_;
  TimeNs next_open_ = 0;
  std::uint64_t queue_drops_at_start_ = 0;
};

}  // namespace carenav::rt
