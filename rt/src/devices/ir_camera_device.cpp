#include "carenav/rt/devices/ir_camera_device.hpp"

#include "device_util.hpp"

namespace carenav::rt {
namespace {

IrSourceConfig checked(IrSourceConfig cfg) {
  Validator v("ir");
  cfg.validate(v);
  v.check(cfg.enabled(), "source", cfg.source, "must be \"v4l2\" or \"images\" for an IrCameraDevice");
  throw_if_invalid(v, "sensors");
  cfg.camera.backend =
      cfg.source == "images" ? hal::camera::IrCaptureBackend::images : hal::camera::IrCaptureBackend::v4l2;
  return cfg;
}

}  // namespace

IrFramePair IrCameraDevice::make_prototype(const IrSourceConfig& cfg) {
  IrFramePair p;
  p.allocate(cfg.camera.width, cfg.camera.height, cfg.camera.bits);
  return p;
}

IrCameraDevice::IrCameraDevice(const IrSourceConfig& cfg, IrPairQueue& pairs, Doorbell* doorbell,
                               Mailbox<DeviceHealthSnapshot>& health, hal::camera::HostClock clock)
    : cfg_(checked(cfg)),
      clock_(std::move(clock)),
      camera_(cfg_.camera, clock_),
      queue_(pairs),
      doorbell_(doorbell),
      mailbox_(health),
      pair_(camera_.make_pair()),
      period_(from_seconds(2.0 / cfg_.camera.fps)),  // a pair takes two frames
      queue_drops_at_start_(pairs.drops()) {}

TimeNs IrCameraDevice::now() const { return clock_ ? clock_() : hal::camera::monotonic_now(); }

void IrCameraDevice::poll(TimeNs max_wait) {
  if (!detail::open_when_due(camera_, next_open_, from_seconds(cfg_.reopen_interval_s), max_wait,
                             [this] { return now(); })) {
    publish(now());
    return;
  }
  switch (camera_.read(pair_)) {
    case hal::camera::V4l2IrCamera::ReadResult::pair:
      queue_.push(pair_);  // copy into a slot sized by make_prototype(): no allocation
      if (doorbell_ != nullptr) doorbell_->ring();
      break;
    case hal::camera::V4l2IrCamera::ReadResult::pending:
    case hal::camera::V4l2IrCamera::ReadResult::skipped:
      break;
    case hal::camera::V4l2IrCamera::ReadResult::no_frame:
      detail::sleep_ns(max_wait);  // end of a sequence or a lost device: do not spin
      break;
  }
  publish(now());
}

void IrCameraDevice::publish(TimeNs now) {
  const std::uint64_t qd = queue_.drops() - queue_drops_at_start_;
  hal::DeviceHealth h = camera_.health();
  h.drops += qd;
  // Frames of the camera are single images; the rate of interest is pairs.
  state_ = classify_device(h, now, period_, cfg_.stale_periods, false);
  detail::publish_health(mailbox_, second_, h, state_, now, period_, qd);
  health_ = h;
}

}  // namespace carenav::rt
