#include "carenav/rt/devices/depth_camera_device.hpp"

#include "device_util.hpp"

namespace carenav::rt {
namespace {

const DepthCameraConfig& checked(const DepthCameraConfig& cfg) {
  Validator v("depth_cameras[" + std::to_string(cfg.camera.camera_index) + "]");
  cfg.validate(v);
  throw_if_invalid(v, "sensors");
  return cfg;
}

}  // namespace

DepthPoints DepthCameraDevice::make_prototype(const DepthCameraConfig& cfg) {
  const estimation::DepthPointCloud cloud(cfg.points);
  DepthPoints p;
  p.allocate(cloud.max_points(cfg.camera.width, cfg.camera.height));
  p.camera_index = cfg.camera.camera_index;
  return p;
}

DepthCameraDevice::DepthCameraDevice(const DepthCameraConfig& cfg, DepthPointsQueue& points, Doorbell* doorbell,
                                     Mailbox<DeviceHealthSnapshot>& health, hal::camera::HostClock clock)
    : cfg_(checked(cfg)),
      clock_(std::move(clock)),
      camera_(cfg_.camera, clock_),
      cloud_(cfg_.points),
      queue_(points),
      doorbell_(doorbell),
      mailbox_(health),
      frame_(camera_.make_frame()),
      sample_(make_prototype(cfg_)),
      period_(from_seconds(1.0 / static_cast<double>(cfg_.camera.fps))),
      queue_drops_at_start_(points.drops()) {}

TimeNs DepthCameraDevice::now() const { return clock_ ? clock_() : hal::camera::monotonic_now(); }

void DepthCameraDevice::poll(TimeNs max_wait) {
  if (!detail::open_when_due(camera_, next_open_, from_seconds(cfg_.reopen_interval_s), max_wait,
                             [this] { return now(); })) {
    publish(now());
    return;
  }
  switch (camera_.read(frame_)) {
    case hal::camera::OpenNI2DepthCamera::ReadResult::frame: {
      stats_ = cloud_.convert(frame_, sample_.storage());
      if (stats_.bad_frame) {
        own_.record_error(now(), "depth frame unusable for conversion (intrinsics or size)");
        break;
      }
      sample_.set_size(stats_.points);
      sample_.stamp = frame_.host_stamp;
      sample_.device_stamp = frame_.device_stamp;
      sample_.frame_id = frame_.frame_id;
      sample_.camera_index = frame_.camera_index;
      sample_.truncated = stats_.overflow;
      queue_.push(sample_);  // copies the valid points into a sized slot: no allocation
      if (doorbell_ != nullptr) doorbell_->ring();
      break;
    }
    case hal::camera::OpenNI2DepthCamera::ReadResult::timeout:
    case hal::camera::OpenNI2DepthCamera::ReadResult::skipped:
      break;  // a timeout shows as staleness; a skipped frame is counted by the camera
    case hal::camera::OpenNI2DepthCamera::ReadResult::error:
      // Counted by the camera. A camera that stopped being open is reopened later.
      if (!camera_.is_open()) next_open_ = now() + from_seconds(cfg_.reopen_interval_s);
      break;
  }
  publish(now());
}

void DepthCameraDevice::publish(TimeNs now) {
  const std::uint64_t qd = queue_.drops() - queue_drops_at_start_;
  const hal::DeviceHealth merged = detail::merge_health(camera_.health(), own_, qd);
  state_ = classify_device(merged, now, period_, cfg_.stale_periods, false);
  detail::publish_health(mailbox_, second_, merged, state_, now, period_, qd);
  health_ = merged;
}

}  // namespace carenav::rt
