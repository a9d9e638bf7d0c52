#pragma once
// Obstacle points of one depth frame in base_link, as they cross from a depth
// camera's thread to estimation (DESIGN §1). In core rather than rt because
// estimation consumes it (EstimationPipeline::on_depth_points) and may not
// depend on rt. Fixed capacity: storage is sized once (allocate()); copies
// move only the valid points and never allocate when the destination's
// capacity is large enough, so SpscQueue<DepthPoints, N> slots made from a
// sized prototype are filled without allocation.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/time.hpp"

namespace carenav {

struct DepthPoints {
  TimeNs stamp = 0;               ///< host time the frame was taken from the driver
  TimeNs device_stamp = 0;        ///< the camera's own clock, not comparable to host time
  std::uint64_t frame_id = 0;     ///< the driver's frame index
  std::uint32_t camera_index = 0; ///< N of depth_N
  std::uint64_t truncated = 0;    ///< points that did not fit (conversion overflow or a short copy)

  DepthPoints() = default;
  /// Copy construction allocates the source's capacity. Not real-time safe.
  DepthPoints(const DepthPoints& o) : DepthPoints() {
    storage_.resize(o.storage_.size());
    *this = o;
  }
  /// Copies the header and the valid points; real-time safe (no allocation): when
  /// this capacity is smaller, the excess points are dropped and counted in truncated.
  DepthPoints& operator=(const DepthPoints& o) {
    if (this == &o) return *this;
    stamp = o.stamp;
    device_stamp = o.device_stamp;
    frame_id = o.frame_id;
    camera_index = o.camera_index;
    count_ = std::min(o.count_, storage_.size());
    truncated = o.truncated + (o.count_ - count_);
    std::copy_n(o.storage_.begin(), count_, storage_.begin());
    return *this;
  }

  /// Sizes the storage for `capacity` points and empties it. Not real-time safe.
  void allocate(std::size_t capacity) {
    storage_.assign(capacity, Eigen::Vector3f::Zero());
    count_ = 0;
  }
  std::size_t capacity() const { return storage_.size(); }
  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  /// The valid points, m in base_link.
  std::span<const Eigen::Vector3f> points() const { return {storage_.data(), count_}; }
  /// The whole storage, to write into; then set_size(). Real-time safe.
  std::span<Eigen::Vector3f> storage() { return {storage_.data(), storage_.size()}; }
  void set_size(std::size_t n) { count_ = std::min(n, storage_.size()); }

 private:
  std::vector<Eigen::Vector3f> storage_;
  std::size_t count_ = 0;
};

}  // namespace carenav
