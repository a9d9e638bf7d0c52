#pragma once
// A depth camera through OpenNI2 (PrimeSense / Orbbec / Asus sensors, or the
// driver repository's Dummy device). The driver's frame is copied into a
// carenav DepthFrame sized at start-up and released at once; the copy runs on
// the camera's own thread, off the real-time path. No exception leaves this class.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "carenav/core/camera_samples.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/hal/camera/host_clock.hpp"
#include "carenav/hal/device_health.hpp"

namespace carenav::hal::camera {

struct OpenNI2DepthConfig {
  /// Device URI (as OpenNI2 lists it, e.g. a USB path, or "Dummy" for the test
  /// driver), or "any" for the first device found.
  std::string uri = "any";
  int width = 640;              ///< px, must be one of the sensor's depth modes
  int height = 480;             ///< px
  int fps = 30;                 ///< Hz
  std::uint32_t camera_index = 0;  ///< N of frame depth_N, copied into every frame
  int read_timeout_ms = 100;    ///< ms, one read() waits at most this long
  /// Pinhole intrinsics. All zero: derived from the sensor's reported field of
  /// view (principal point at the image centre); open() fails if it reports none.
  CameraIntrinsics intrinsics{};
  /// ms to wait between stopping the stream and destroying it. Some drivers
  /// (OpenNI2's Dummy device among them) do not join their frame thread on stop
  /// and touch the stream once more a frame period later.
  int stop_settle_ms = 100;

  void validate(Validator& v) const;
};

class OpenNI2DepthCamera {
 public:
  enum class ReadResult {
    frame,    ///< `out` holds a new frame
    timeout,  ///< nothing within read_timeout_ms (not an error: counted by the caller's staleness check)
    skipped,  ///< a frame arrived but was unusable (wrong size or format); counted as an error
    error,    ///< the read failed or the camera is not open; counted, see last_error()
  };

  explicit OpenNI2DepthCamera(OpenNI2DepthConfig cfg, HostClock clock = {});
  ~OpenNI2DepthCamera();
  OpenNI2DepthCamera(const OpenNI2DepthCamera&) = delete;
  OpenNI2DepthCamera& operator=(const OpenNI2DepthCamera&) = delete;

  /// Initialises OpenNI2, opens the device, selects the configured depth mode
  /// (PIXEL_FORMAT_DEPTH_1_MM) and starts the stream. False with last_error()
  /// set on failure (no device, mode not offered — the message lists the modes
  /// that are). Not real-time safe.
  [[nodiscard]] bool open();
  /// Stops and releases everything; safe to call twice. Not real-time safe.
  void close();
  bool is_open() const;

  /// A frame sized for the configured mode with the intrinsics and camera index
  /// filled in; pass it to read(). Not real-time safe.
  DepthFrame make_frame() const;

  /// Waits up to read_timeout_ms for a frame, copies it into `out` (allocated by
  /// make_frame()) and releases the driver's buffer. Counts drops from gaps in the
  /// driver's frame index. Does not allocate; blocks on the driver (camera thread only).
  [[nodiscard]] ReadResult read(DepthFrame& out) noexcept;

  const DeviceHealth& health() const { return health_; }
  std::string_view last_error() const { return health_.last_error_text(); }
  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  const OpenNI2DepthConfig& config() const { return cfg_; }
  /// The device's URI once open (the one "any" resolved to).
  const std::string& device_uri() const { return device_uri_; }

 private:
  struct Impl;
  bool open_device();
  void fail(std::string_view what) noexcept;

  OpenNI2DepthConfig cfg_;
  HostClock clock_;
  std::unique_ptr<Impl> impl_;
  DeviceHealth health_;
  CameraIntrinsics intrinsics_{};
  std::string device_uri_;
  bool have_index_ = false;
  std::int64_t last_index_ = 0;
};

}  // namespace carenav::hal::camera
