#pragma once
// One OpenNI2 depth camera on its own device thread (DESIGN §3): each frame is
// converted to obstacle points in base_link (estimation::DepthPointCloud) in a
// preallocated sample and pushed to the camera's queue for estimation.
#include <cstdint>

#include "carenav/core/camera_samples.hpp"
#include "carenav/core/depth_points_sample.hpp"
#include "carenav/estimation/obstacles/depth_points.hpp"
#include "carenav/hal/camera/openni2_depth.hpp"
#include "carenav/rt/devices/device_health_snapshot.hpp"
#include "carenav/rt/devices/sensors_config.hpp"
#include "carenav/rt/doorbell.hpp"
#include "carenav/rt/mailbox.hpp"
#include "carenav/rt/spsc_queue.hpp"

namespace carenav::rt {

using DepthPointsQueue = SpscQueue<DepthPoints, 4>;

class DepthCameraDevice {
 public:
  /// A sample sized for the camera's mode and decimation: the queue's prototype. Not real-time safe.
  static DepthPoints make_prototype(const DepthCameraConfig& cfg);

  /// Validates (ConfigError) and preallocates; opens the camera on the first poll().
  /// `doorbell` may be null (estimation polls the queue on its scan doorbell). Not real-time safe.
  DepthCameraDevice(const DepthCameraConfig& cfg, DepthPointsQueue& points, Doorbell* doorbell,
                    Mailbox<DeviceHealthSnapshot>& health, hal::camera::HostClock clock = {});
  DepthCameraDevice(const DepthCameraDevice&) = delete;
  DepthCameraDevice& operator=(const DepthCameraDevice&) = delete;

  /// One step of the device thread: (re)opens the camera when closed (at most
  /// every reopen_interval_s; opening allocates inside OpenNI2), else reads one
  /// frame (waiting up to the camera's read_timeout_ms), converts and pushes it;
  /// then publishes the health. No allocation per frame once open. While closed
  /// it sleeps up to max_wait.
  void poll(TimeNs max_wait);
  /// Re-evaluates the state at `now` and publishes the snapshot. Real-time safe.
  void publish(TimeNs now);

  /// A second reader of the snapshots (a Mailbox has one reader: e.g. the main
  /// thread's report and the planner each get their own). Call before the device
  /// thread starts. Not real-time safe.
  void also_publish_to(Mailbox<DeviceHealthSnapshot>& second) { second_ = &second; }

  DeviceState state() const { return state_; }
  const hal::DeviceHealth& health() const { return health_; }
  const hal::camera::OpenNI2DepthCamera& camera() const { return camera_; }
  /// Statistics of the last converted frame.
  const estimation::DepthPointsStats& last_stats() const { return stats_; }
  TimeNs period() const { return period_; }

 private:
  TimeNs now() const;

  DepthCameraConfig cfg_;
  hal::camera::HostClock clock_;
  hal::camera::OpenNI2DepthCamera camera_;
  estimation::DepthPointCloud cloud_;
  DepthPointsQueue& queue_;
  Doorbell* doorbell_;
  Mailbox<DeviceHealthSnapshot>& mailbox_;
  Mailbox<DeviceHealthSnapshot>* second_ = nullptr;
  DepthFrame frame_;
  DepthPoints sample_;
  estimation::DepthPointsStats stats_;
  hal::DeviceHealth own_;     ///< the device's own errors (unusable frames)
  hal::DeviceHealth health_;  ///< merged, as last published
  DeviceState state_ = DeviceState::connecting;
  TimeNs period_;
  TimeNs next_open_ = 0;
  std::uint64_t queue_drops_at_start_ = 0;
};

}  // namespace carenav::rt
