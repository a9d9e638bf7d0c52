#include "carenav/hal/camera/openni2_depth.hpp"

#include <OpenNI.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <thread>

namespace carenav::hal::camera {

void OpenNI2DepthConfig::validate(Validator& v) const {
  v.check(!uri.empty(), "uri", uri, "must name a device or be \"any\"");
  v.check(width > 0 && width <= 4096, "width", width, "must be in 1..4096 px");
  v.check(height > 0 && height <= 4096, "height", height, "must be in 1..4096 px");
  v.check(fps > 0 && fps <= 1000, "fps", fps, "must be in 1..1000 Hz");
  v.check(read_timeout_ms > 0, "read_timeout_ms", read_timeout_ms, "must be > 0 ms");
  v.check(stop_settle_ms >= 0, "stop_settle_ms", stop_settle_ms, "must be >= 0 ms");
  const bool all_zero = intrinsics.fx == 0.0 && intrinsics.fy == 0.0 && intrinsics.cx == 0.0 && intrinsics.cy == 0.0;
  v.check(all_zero || intrinsics.valid(), "intrinsics.fx", intrinsics.fx,
          "fx and fy must be > 0 px (or all intrinsics 0 to use the sensor's field of view)");
}

namespace {

const char* pixel_format_name(openni::PixelFormat f) {
  switch (f) {
    case openni::PIXEL_FORMAT_DEPTH_1_MM: return "DEPTH_1_MM";
    case openni::PIXEL_FORMAT_DEPTH_100_UM: return "DEPTH_100_UM";
    case openni::PIXEL_FORMAT_SHIFT_9_2: return "SHIFT_9_2";
    case openni::PIXEL_FORMAT_SHIFT_9_3: return "SHIFT_9_3";
    default: return "other";
  }
}

bool same_mode(const openni::VideoMode& m, int w, int h, int fps) {
  return m.getResolutionX() == w && m.getResolutionY() == h && m.getFps() == fps &&
         m.getPixelFormat() == openni::PIXEL_FORMAT_DEPTH_1_MM;
}

std::string extended_error() {
  std::string s = openni::OpenNI::getExtendedError();
  // OpenNI2 prefixes each line with a tab and ends with newlines.
  std::string out;
  for (char c : s) {
    if (c == '\n' || c == '\t') {
      if (!out.empty() && out.back() != ' ') out += ' ';
    } else {
      out += c;
    }
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

}  // namespace

struct OpenNI2DepthCamera::Impl {
  bool initialised = false;
  bool device_open = false;
  bool stream_created = false;
  bool started = false;
  openni::Device device;
  openni::VideoStream stream;
  openni::VideoFrameRef frame;
};

OpenNI2DepthCamera::OpenNI2DepthCamera(OpenNI2DepthConfig cfg, HostClock clock)
    : cfg_(std::move(cfg)), clock_(std::move(clock)), impl_(std::make_unique<Impl>()) {
  if (!clock_) clock_ = [] { return monotonic_now(); };
}

OpenNI2DepthCamera::~OpenNI2DepthCamera() { close(); }

bool OpenNI2DepthCamera::is_open() const { return impl_->started; }

void OpenNI2DepthCamera::fail(std::string_view what) noexcept { health_.record_error(clock_(), what); }

bool OpenNI2DepthCamera::open() {
  try {
    return open_device();
  } catch (const std::exception& e) {  // allocation failure while composing messages
    fail(e.what());
    close();
    return false;
  }
}

bool OpenNI2DepthCamera::open_device() {
  close();
  Impl& m = *impl_;
  if (openni::OpenNI::initialize() != openni::STATUS_OK) {
    fail("OpenNI2 initialise failed: " + extended_error());
    openni::OpenNI::shutdown();  // balances the reference count OpenNI2 took anyway
    return false;
  }
  m.initialised = true;

  const bool any = cfg_.uri == "any";
  if (m.device.open(any ? openni::ANY_DEVICE : cfg_.uri.c_str()) != openni::STATUS_OK) {
    const std::string detail = extended_error();
    fail(any ? "no OpenNI2 depth camera found (uri \"any\"): " + detail
             : "cannot open OpenNI2 device \"" + cfg_.uri + "\": " + detail);
    close();
    return false;
  }
  m.device_open = true;
  device_uri_ = m.device.getDeviceInfo().getUri();

  const openni::SensorInfo* info = m.device.getSensorInfo(openni::SENSOR_DEPTH);
  if (info == nullptr) {
    fail("OpenNI2 device \"" + device_uri_ + "\" has no depth sensor");
    close();
    return false;
  }
  const openni::Array<openni::VideoMode>& modes = info->getSupportedVideoModes();
  int chosen = -1;
  std::string offered;
  for (int i = 0; i < modes.getSize(); ++i) {
    const openni::VideoMode& vm = modes[i];
    if (chosen < 0 && same_mode(vm, cfg_.width, cfg_.height, cfg_.fps)) chosen = i;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%dx%d@%d %s", offered.empty() ? "" : ", ", vm.getResolutionX(),
                  vm.getResolutionY(), vm.getFps(), pixel_format_name(vm.getPixelFormat()));
    offered += buf;
  }
  if (chosen < 0) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "depth mode %dx%d@%d DEPTH_1_MM not offered by \"", cfg_.width, cfg_.height,
                  cfg_.fps);
    fail(buf + device_uri_ + "\"; it offers: " + (offered.empty() ? "none" : offered));
    close();
    return false;
  }

  if (m.stream.create(m.device, openni::SENSOR_DEPTH) != openni::STATUS_OK) {
    fail("cannot create the depth stream of \"" + device_uri_ + "\": " + extended_error());
    close();
    return false;
  }
  m.stream_created = true;
  // Set the mode only when it differs: some drivers (Dummy) offer one mode and
  // refuse setVideoMode even for that one.
  if (!same_mode(m.stream.getVideoMode(), cfg_.width, cfg_.height, cfg_.fps) &&
      m.stream.setVideoMode(modes[chosen]) != openni::STATUS_OK) {
    fail("cannot select the depth mode of \"" + device_uri_ + "\": " + extended_error());
    close();
    return false;
  }

  intrinsics_ = cfg_.intrinsics;
  if (!intrinsics_.valid()) {
    const float hfov = m.stream.getHorizontalFieldOfView();
    const float vfov = m.stream.getVerticalFieldOfView();
    if (!(hfov > 0.0f && hfov < 3.1f && vfov > 0.0f && vfov < 3.1f)) {
      fail("\"" + device_uri_ +
           "\" reports no field of view; set intrinsics (fx, fy, cx, cy) in the configuration");
      close();
      return false;
    }
    intrinsics_.fx = 0.5 * cfg_.width / std::tan(0.5 * static_cast<double>(hfov));
    intrinsics_.fy = 0.5 * cfg_.height / std::tan(0.5 * static_cast<double>(vfov));
    intrinsics_.cx = 0.5 * (cfg_.width - 1);
    intrinsics_.cy = 0.5 * (cfg_.height - 1);
  }

  if (m.stream.start() != openni::STATUS_OK) {
    fail("cannot start the depth stream of \"" + device_uri_ + "\": " + extended_error());
    close();
    return false;
  }
  m.started = true;
  have_index_ = false;
  return true;
}

void OpenNI2DepthCamera::close() {
  Impl& m = *impl_;
  m.frame.release();
  if (m.started) {
    m.stream.stop();
    m.started = false;
    if (cfg_.stop_settle_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(cfg_.stop_settle_ms));
  }
  if (m.stream_created) {
    m.stream.destroy();
    m.stream_created = false;
  }
  if (m.device_open) {
    m.device.close();
    m.device_open = false;
  }
  if (m.initialised) {
    openni::OpenNI::shutdown();
    m.initialised = false;
  }
}

DepthFrame OpenNI2DepthCamera::make_frame() const {
  DepthFrame f;
  f.allocate(cfg_.width, cfg_.height);
  f.intrinsics = intrinsics_;
  f.camera_index = cfg_.camera_index;
  return f;
}

OpenNI2DepthCamera::ReadResult OpenNI2DepthCamera::read(DepthFrame& out) noexcept {
  Impl& m = *impl_;
  if (!m.started) {
    fail("read() on a depth camera that is not open");
    return ReadResult::error;
  }
  openni::VideoStream* streams[] = {&m.stream};
  int ready = -1;
  const openni::Status ws = openni::OpenNI::waitForAnyStream(streams, 1, &ready, cfg_.read_timeout_ms);
  if (ws == openni::STATUS_TIME_OUT) return ReadResult::timeout;
  if (ws != openni::STATUS_OK) {
    fail("OpenNI2 waitForAnyStream failed");
    return ReadResult::error;
  }
  if (m.stream.readFrame(&m.frame) != openni::STATUS_OK || !m.frame.isValid()) {
    m.frame.release();
    fail("OpenNI2 readFrame failed");
    return ReadResult::error;
  }
  const TimeNs host = clock_();
  const int w = m.frame.getWidth(), h = m.frame.getHeight();
  const int stride = m.frame.getStrideInBytes();
  const openni::PixelFormat pf = m.frame.getVideoMode().getPixelFormat();
  const std::int64_t index = m.frame.getFrameIndex();
  const auto device_us = static_cast<TimeNs>(m.frame.getTimestamp());
  bool ok = false;
  char why[128] = {};
  if (pf != openni::PIXEL_FORMAT_DEPTH_1_MM) {
    std::snprintf(why, sizeof why, "frame %lld: pixel format %s, expected DEPTH_1_MM", static_cast<long long>(index),
                  pixel_format_name(pf));
  } else if (w != cfg_.width || h != cfg_.height || stride < 0 ||
             m.frame.getDataSize() < stride * (h - 1) + w * 2) {
    std::snprintf(why, sizeof why, "frame %lld: %dx%d (stride %d, %d bytes), expected %dx%d",
                  static_cast<long long>(index), w, h, stride, m.frame.getDataSize(), cfg_.width, cfg_.height);
  } else {
    ok = out.copy_pixels(static_cast<const std::uint16_t*>(m.frame.getData()), w, h,
                         static_cast<std::size_t>(stride));
    if (!ok) std::snprintf(why, sizeof why, "frame %lld: destination not allocated for %dx%d",
                           static_cast<long long>(index), w, h);
  }
  m.frame.release();  // hand the buffer back to the driver before anything else

  if (have_index_) {
    if (index > last_index_ + 1) {
      health_.record_drops(static_cast<std::uint64_t>(index - last_index_ - 1));
    } else if (index <= last_index_) {
      char b[96];
      std::snprintf(b, sizeof b, "frame index went from %lld to %lld", static_cast<long long>(last_index_),
                    static_cast<long long>(index));
      health_.record_error(host, b);
    }
  }
  have_index_ = true;
  last_index_ = index;

  if (!ok) {
    health_.record_error(host, why);
    return ReadResult::skipped;
  }
  out.frame_id = static_cast<std::uint64_t>(index);
  out.device_stamp = device_us * kNsPerMicrosecond;
  out.host_stamp = host;
  out.camera_index = cfg_.camera_index;
  out.intrinsics = intrinsics_;
  health_.record_frame(host);
  return ReadResult::frame;
}

}  // namespace carenav::hal::camera
