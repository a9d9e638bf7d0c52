#pragma once
// Camera samples that cross threads (DESIGN §1, §2): depth frames from the depth
// cameras and on/off-axis IR frame pairs for the gaze detector. Pixel storage is
// sized once at start-up (allocate()); copying a frame into a sample whose
// capacity is large enough does not allocate, so the copy is real-time safe.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "carenav/core/time.hpp"

namespace carenav {

/// Pinhole intrinsics in pixels (optical frame: x right, y down, z forward).
struct CameraIntrinsics {
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;

  bool valid() const { return fx > 0.0 && fy > 0.0; }
};

/// One depth image, depth in millimetres along the optical axis, 0 = no reading.
struct DepthFrame {
  TimeNs device_stamp = 0;        ///< the camera's own clock (ns), not comparable to host time
  TimeNs host_stamp = 0;          ///< host clock when the frame was taken from the driver
  std::uint64_t frame_id = 0;     ///< the driver's frame index
  std::uint32_t camera_index = 0; ///< which depth camera (depth_N)
  int width = 0;
  int height = 0;
  CameraIntrinsics intrinsics;
  std::vector<std::uint16_t> depth_mm;  ///< row-major, width * height

  /// Reserves storage for max_width x max_height and sets the size. Not real-time safe.
  void allocate(int max_width, int max_height) {
    depth_mm.reserve(static_cast<std::size_t>(max_width) * static_cast<std::size_t>(max_height));
    resize(max_width, max_height);
  }
  std::size_t capacity_pixels() const { return depth_mm.capacity(); }

  /// Copies a w x h image with rows `stride_bytes` apart. False (and nothing changed)
  /// when w x h exceeds the allocated capacity or the stride is shorter than a row.
  /// Real-time safe.
  bool copy_pixels(const std::uint16_t* src, int w, int h, std::size_t stride_bytes) {
    const std::size_t row_bytes = static_cast<std::size_t>(w) * sizeof(std::uint16_t);
    if (w <= 0 || h <= 0 || stride_bytes < row_bytes ||
        static_cast<std::size_t>(w) * static_cast<std::size_t>(h) > depth_mm.capacity()) {
      return false;
    }
    resize(w, h);
    const auto* bytes = reinterpret_cast<const unsigned char*>(src);
    for (int v = 0; v < h; ++v) {
      std::memcpy(depth_mm.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(w),
                  bytes + static_cast<std::size_t>(v) * stride_bytes, row_bytes);
    }
    return true;
  }

  std::uint16_t at(int u, int v) const {
    return depth_mm[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u)];
  }

 private:
  void resize(int w, int h) {
    width = w;
    height = h;
    depth_mm.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  }
};

/// Which illumination lit an IR frame. On-axis light (next to the lens) makes
/// pupils bright; off-axis light does not (bright/dark pupil, DESIGN §4.6).
enum class IrIllumination : std::uint8_t { unknown = 0, on_axis = 1, off_axis = 2 };

inline IrIllumination other_illumination(IrIllumination i) {
  return i == IrIllumination::on_axis ? IrIllumination::off_axis
                                      : (i == IrIllumination::off_axis ? IrIllumination::on_axis : i);
}

/// One monochrome IR image, 8- or 16-bit, exactly as the sensor sent it.
struct IrFrame {
  TimeNs device_stamp = 0;     ///< driver/buffer time when known (ns), else 0
  TimeNs host_stamp = 0;       ///< host clock when the frame was grabbed
  std::uint64_t frame_id = 0;  ///< capture sequence number (counts every grabbed frame)
  int width = 0;
  int height = 0;
  int bits = 8;                ///< 8 or 16 bits per pixel
  IrIllumination illumination = IrIllumination::unknown;
  float mean_intensity = 0.0f; ///< mean pixel value (same units as the pixels)
  std::vector<std::uint8_t> data;  ///< row-major, width * height * bytes_per_pixel(); 16-bit in host byte order

  int bytes_per_pixel() const { return bits > 8 ? 2 : 1; }

  /// Reserves storage for max_width x max_height at `pixel_bits` and sets the size. Not real-time safe.
  void allocate(int max_width, int max_height, int pixel_bits) {
    bits = pixel_bits;
    data.reserve(static_cast<std::size_t>(max_width) * static_cast<std::size_t>(max_height) *
                 static_cast<std::size_t>(bytes_per_pixel()));
    resize(max_width, max_height);
  }

  /// Copies a w x h image of `pixel_bits` with rows `stride_bytes` apart and
  /// computes mean_intensity. False (nothing changed) when it does not fit the
  /// capacity, the stride is short or pixel_bits is not 8 or 16. Real-time safe.
  bool copy_pixels(const void* src, int w, int h, int pixel_bits, std::size_t stride_bytes) {
    if (pixel_bits != 8 && pixel_bits != 16) return false;
    const std::size_t bpp = pixel_bits > 8 ? 2 : 1;
    const std::size_t row_bytes = static_cast<std::size_t>(w) * bpp;
    if (w <= 0 || h <= 0 || stride_bytes < row_bytes ||
        row_bytes * static_cast<std::size_t>(h) > data.capacity()) {
      return false;
    }
    bits = pixel_bits;
    resize(w, h);
    const auto* in = static_cast<const unsigned char*>(src);
    double sum = 0.0;
    for (int v = 0; v < h; ++v) {
      unsigned char* row = data.data() + static_cast<std::size_t>(v) * row_bytes;
      std::memcpy(row, in + static_cast<std::size_t>(v) * stride_bytes, row_bytes);
      std::uint64_t row_sum = 0;
      if (bpp == 1) {
        for (std::size_t i = 0; i < row_bytes; ++i) row_sum += row[i];
      } else {
        for (std::size_t i = 0; i < row_bytes; i += 2) {
          std::uint16_t p;
          std::memcpy(&p, row + i, 2);
          row_sum += p;
        }
      }
      sum += static_cast<double>(row_sum);
    }
    mean_intensity = static_cast<float>(sum / (static_cast<double>(w) * static_cast<double>(h)));
    return true;
  }

  std::uint16_t pixel(int u, int v) const {
    const std::size_t i =
        (static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u));
    if (bytes_per_pixel() == 1) return data[i];
    std::uint16_t p;
    std::memcpy(&p, data.data() + 2 * i, 2);
    return p;
  }

 private:
  void resize(int w, int h) {
    width = w;
    height = h;
    data.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) *
                static_cast<std::size_t>(bytes_per_pixel()));
  }
};

/// One on-axis and one off-axis frame taken close together (the gaze detector
/// takes their difference).
struct IrFramePair {
  IrFrame on_axis;
  IrFrame off_axis;
  std::uint64_t seq = 0;  ///< pair counter

  void allocate(int max_width, int max_height, int pixel_bits) {
    on_axis.allocate(max_width, max_height, pixel_bits);
    off_axis.allocate(max_width, max_height, pixel_bits);
  }
  /// |t_on − t_off| in ns (host stamps).
  TimeNs gap() const {
    const TimeNs d = on_axis.host_stamp - off_axis.host_stamp;
    return d < 0 ? -d : d;
  }
};

}  // namespace carenav
