#include "carenav/hal/camera/v4l2_ir_camera.hpp"

#include <cstdio>
#include <exception>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

namespace carenav::hal::camera {

void IrCameraConfig::validate(Validator& v) const {
  v.check(!source.empty(), "source", source, "must name a device, an index or an OpenCV source");
  v.check(width > 0 && width <= 8192, "width", width, "must be in 1..8192 px");
  v.check(height > 0 && height <= 8192, "height", height, "must be in 1..8192 px");
  v.check(fps > 0.0 && fps <= 1000.0, "fps", fps, "must be in (0, 1000] Hz");
  v.check(bits == 8 || bits == 16, "bits", bits, "must be 8 or 16");
  v.nested("pairing", pairing);
}

namespace {

bool all_digits(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

std::string fourcc_text(int code) {
  std::string s(4, ' ');
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((code >> (8 * i)) & 0xff);
    s[static_cast<std::size_t>(i)] = (c >= 32 && c < 127) ? c : '?';
  }
  return s;
}

const char* backend_name(IrCaptureBackend b) {
  switch (b) {
    case IrCaptureBackend::v4l2: return "V4L2";
    case IrCaptureBackend::images: return "image sequence";
    case IrCaptureBackend::any: return "OpenCV";
  }
  return "?";
}

}  // namespace

struct V4l2IrCamera::Impl {
  cv::VideoCapture cap;
  cv::Mat mat;
};

V4l2IrCamera::V4l2IrCamera(IrCameraConfig cfg, HostClock clock)
    : cfg_(std::move(cfg)),
      clock_(std::move(clock)),
      impl_(std::make_unique<Impl>()),
      pairer_(cfg_.pairing, cfg_.width, cfg_.height, cfg_.bits) {
  if (!clock_) clock_ = [] { return monotonic_now(); };
  scratch_ = make_frame();
}

V4l2IrCamera::~V4l2IrCamera() { close(); }

bool V4l2IrCamera::is_open() const { return impl_->cap.isOpened(); }

void V4l2IrCamera::fail(std::string_view what) noexcept { health_.record_error(clock_(), what); }

IrFrame V4l2IrCamera::make_frame() const {
  IrFrame f;
  f.allocate(cfg_.width, cfg_.height, cfg_.bits);
  return f;
}

IrFramePair V4l2IrCamera::make_pair() const {
  IrFramePair p;
  p.allocate(cfg_.width, cfg_.height, cfg_.bits);
  return p;
}

bool V4l2IrCamera::open() {
  close();
  cv::VideoCapture& cap = impl_->cap;
  const std::string where = std::string(backend_name(cfg_.backend)) + " source \"" + cfg_.source + "\"";
  try {
    bool ok = false;
    switch (cfg_.backend) {
      case IrCaptureBackend::v4l2:
        ok = all_digits(cfg_.source) ? cap.open(std::stoi(cfg_.source), cv::CAP_V4L2)
                                     : cap.open(cfg_.source, cv::CAP_V4L2);
        break;
      case IrCaptureBackend::images: ok = cap.open(cfg_.source, cv::CAP_IMAGES); break;
      case IrCaptureBackend::any: ok = cap.open(cfg_.source, cv::CAP_ANY); break;
    }
    if (!ok || !cap.isOpened()) {
      fail("cannot open " + where +
           (cfg_.backend == IrCaptureBackend::v4l2 ? " (no such device, no permission, or busy)"
                                                    : " (missing first file or unreadable)"));
      cap.release();
      return false;
    }
    if (cfg_.backend == IrCaptureBackend::v4l2) {
      const int fourcc = cfg_.bits == 16 ? cv::VideoWriter::fourcc('Y', '1', '6', ' ')
                                         : cv::VideoWriter::fourcc('G', 'R', 'E', 'Y');
      // Raw buffers first, so the format change below re-creates the frame
      // header unconverted: GREY arrives as CV_8UC1, Y16 as CV_16UC1 (a
      // conversion to BGR would also cut Y16 to 8 bits).
      cap.set(cv::CAP_PROP_CONVERT_RGB, 0);
      cap.set(cv::CAP_PROP_FORMAT, -1);
      cap.set(cv::CAP_PROP_FOURCC, fourcc);
      cap.set(cv::CAP_PROP_FRAME_WIDTH, cfg_.width);
      cap.set(cv::CAP_PROP_FRAME_HEIGHT, cfg_.height);
      cap.set(cv::CAP_PROP_FPS, cfg_.fps);
      const int got_fourcc = static_cast<int>(cap.get(cv::CAP_PROP_FOURCC));
      const int got_w = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH));
      const int got_h = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
      if (got_fourcc != fourcc || got_w != cfg_.width || got_h != cfg_.height) {
        char buf[160];
        std::snprintf(buf, sizeof buf, " granted %dx%d %s, requested %dx%d %s", got_w, got_h,
                      fourcc_text(got_fourcc).c_str(), cfg_.width, cfg_.height, fourcc_text(fourcc).c_str());
        fail(where + buf);
        cap.release();
        return false;
      }
    }
  } catch (const std::exception& e) {
    fail("cannot open " + where + ": " + e.what());
    cap.release();
    return false;
  }
  pairer_.reset();
  return true;
}

void V4l2IrCamera::close() {
  try {
    impl_->cap.release();
  } catch (...) {  // OpenCV may throw from a backend; closing must not
  }
}

V4l2IrCamera::ReadResult V4l2IrCamera::read_frame(IrFrame& frame) noexcept {
  cv::Mat& m = impl_->mat;
  TimeNs device = 0;
  try {
    if (!impl_->cap.isOpened()) {
      fail("read on an IR camera that is not open");
      return ReadResult::no_frame;
    }
    if (!impl_->cap.read(m) || m.empty()) {
      fail("IR source gave no frame (end of sequence or device lost)");
      return ReadResult::no_frame;
    }
    if (cfg_.backend == IrCaptureBackend::v4l2) {
      device = static_cast<TimeNs>(impl_->cap.get(cv::CAP_PROP_POS_MSEC) * 1e6);
    }
  } catch (const std::exception& e) {
    fail(e.what());
    return ReadResult::no_frame;
  }
  const TimeNs host = clock_();
  const std::uint64_t id = grabbed_++;

  const int want_depth = cfg_.bits == 16 ? CV_16U : CV_8U;
  const std::size_t bpp = cfg_.bits == 16 ? 2 : 1;
  const void* src = nullptr;
  std::size_t stride = 0;
  if (m.rows == cfg_.height && m.cols == cfg_.width && m.channels() == 1 && m.depth() == want_depth) {
    src = m.data;
    stride = m.step[0];
  } else if (m.rows == 1 && m.type() == CV_8UC1 &&
             static_cast<std::size_t>(m.cols) ==
                 static_cast<std::size_t>(cfg_.width) * static_cast<std::size_t>(cfg_.height) * bpp) {
    // V4L2 raw mode may hand over the buffer as one row of bytes (Y16 little-endian).
    src = m.data;
    stride = static_cast<std::size_t>(cfg_.width) * bpp;
  }
  if (src == nullptr || !frame.copy_pixels(src, cfg_.width, cfg_.height, cfg_.bits, stride)) {
    ++wrong_format_;
    char buf[128];
    std::snprintf(buf, sizeof buf, "IR frame %llu: %dx%d, %d channel(s), depth %d; expected %dx%d mono %d-bit",
                  static_cast<unsigned long long>(id), m.cols, m.rows, m.channels(), m.depth() == CV_16U ? 16 : 8,
                  cfg_.width, cfg_.height, cfg_.bits);
    health_.record_error(host, buf);
    return ReadResult::skipped;
  }
  frame.frame_id = id;
  frame.host_stamp = host;
  frame.device_stamp = device;
  frame.illumination = IrIllumination::unknown;
  health_.record_frame(host);
  return ReadResult::pending;
}

V4l2IrCamera::ReadResult V4l2IrCamera::read(IrFramePair& out) noexcept {
  const ReadResult r = read_frame(scratch_);
  if (r != ReadResult::pending) return r;
  switch (pairer_.push(scratch_, out)) {
    case IrFramePairer::Result::paired: return ReadResult::pair;
    case IrFramePairer::Result::pending: return ReadResult::pending;
    case IrFramePairer::Result::rejected: break;
  }
  health_.record_error(scratch_.host_stamp, "IR frame rejected by the pairer (size or stamp order)");
  return ReadResult::skipped;
}

}  // namespace carenav::hal::camera
