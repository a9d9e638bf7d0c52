#pragma once
// The IR camera through OpenCV's capture: a V4L2 device delivering raw 8-bit
// GREY or 16-bit Y16 frames (no colour conversion), or any other OpenCV source
// (an image sequence "ir_%04d.png", a video file) for tests and replay. Frames
// are copied into preallocated IrFrames and paired on/off-axis (ir_pairing.hpp).
// No exception leaves this class.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "carenav/core/camera_samples.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/hal/camera/host_clock.hpp"
#include "carenav/hal/camera/ir_pairing.hpp"
#include "carenav/hal/device_health.hpp"

namespace carenav::hal::camera {

enum class IrCaptureBackend {
  v4l2,    ///< cv::CAP_V4L2: source is a device path ("/dev/video2") or index ("2")
  images,  ///< cv::CAP_IMAGES: source is a printf pattern ("dir/ir_%04d.png")
  any,     ///< cv::CAP_ANY: whatever OpenCV can open (video files)
};

struct IrCameraConfig {
  std::string source = "/dev/video0";
  IrCaptureBackend backend = IrCaptureBackend::v4l2;
  int width = 640;     ///< px; frames of another size are counted and skipped
  int height = 480;    ///< px
  double fps = 60.0;   ///< Hz requested from the device (V4L2 only)
  int bits = 8;        ///< 8 (V4L2 GREY) or 16 (V4L2 Y16); frames of another depth are skipped
  IrPairingConfig pairing;

  void validate(Validator& v) const;
};

class V4l2IrCamera {
 public:
  enum class ReadResult {
    pair,     ///< `out` holds a new on/off-axis pair
    pending,  ///< a frame was taken and is waiting for its partner
    skipped,  ///< a frame arrived but was unusable (size, depth, channels); counted
    no_frame, ///< the source gave nothing (end of an image sequence, device lost); counted
  };

  explicit V4l2IrCamera(IrCameraConfig cfg, HostClock clock = {});
  ~V4l2IrCamera();
  V4l2IrCamera(const V4l2IrCamera&) = delete;
  V4l2IrCamera& operator=(const V4l2IrCamera&) = delete;

  /// Opens the source and, for V4L2, requests raw GREY/Y16 at the configured
  /// size and rate and checks what the device granted. False with last_error()
  /// set on failure. Not real-time safe.
  [[nodiscard]] bool open();
  void close();  ///< Not real-time safe.
  bool is_open() const;

  IrFrame make_frame() const;      ///< sized for the configuration. Not real-time safe.
  IrFramePair make_pair() const;   ///< sized for the configuration. Not real-time safe.

  /// Grabs one frame into `frame` (allocated by make_frame()); no pairing.
  /// OpenCV itself may allocate inside the grab (image decoding); the copy into
  /// `frame` does not. Camera thread only.
  [[nodiscard]] ReadResult read_frame(IrFrame& frame) noexcept;

  /// Grabs one frame and feeds it to the pairer; `out` gets a pair when one completes.
  [[nodiscard]] ReadResult read(IrFramePair& out) noexcept;

  const DeviceHealth& health() const { return health_; }
  std::string_view last_error() const { return health_.last_error_text(); }
  std::uint64_t wrong_format_frames() const { return wrong_format_; }
  const IrFramePairer& pairer() const { return pairer_; }
  const IrCameraConfig& config() const { return cfg_; }

 private:
  struct Impl;
  void fail(std::string_view what) noexcept;

  IrCameraConfig cfg_;
  HostClock clock_;
  std::unique_ptr<Impl> impl_;
  IrFramePairer pairer_;
  IrFrame scratch_;
  DeviceHealth health_;
  std::uint64_t grabbed_ = 0;
  std::uint64_t wrong_format_ = 0;
};

}  // namespace carenav::hal::camera
