#pragma once
// Fixed-bucket latency histogram (DESIGN §3): the loop records into it every
// cycle without allocating, and the main thread prints it while the loop runs.
//
// Buckets: 4 linear sub-buckets per power of two of nanoseconds, from 2^10 ns
// (1.024 µs) to 2^30 ns (1.074 s): 80 buckets, each at most 25 % wider than its
// lower edge, plus an underflow bucket [0, 1.024 µs) and an overflow bucket
// [1.074 s, ∞). Negative values (a clock read before the deadline it measures
// against) count as 0. The exact min, max, sum and count are kept beside.
//
// Threading: one writer (record, merge, reset); any number of readers on other
// threads. Every field is a relaxed atomic, so readers never race; a reader may
// see a snapshot a few samples apart between fields, which is fine for statistics.
#include <array>
#include <atomic>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "carenav/core/time.hpp"

namespace carenav::rt {

class LatencyHistogram {
 public:
  static constexpr int kMinExponent = 10;  ///< first regular bucket starts at 2^10 ns
  static constexpr int kMaxExponent = 30;  ///< overflow starts at 2^30 ns
  static constexpr int kSubBuckets = 4;    ///< per power of two
  static constexpr std::size_t kBucketCount =
      static_cast<std::size_t>((kMaxExponent - kMinExponent) * kSubBuckets) + 2;
  static constexpr std::size_t kUnderflow = 0;
  static constexpr std::size_t kOverflow = kBucketCount - 1;

  /// Bucket holding value v (ns). real-time safe.
  static constexpr std::size_t bucket_index(TimeNs v) {
    if (v < (TimeNs{1} << kMinExponent)) return kUnderflow;
    if (v >= (TimeNs{1} << kMaxExponent)) return kOverflow;
    const auto u = static_cast<std::uint64_t>(v);
    const int e = static_cast<int>(std::bit_width(u)) - 1;  // floor(log2 v)
    const auto sub = static_cast<std::size_t>((u >> (e - 2)) & 3u);  // two bits after the leading one
    return 1 + static_cast<std::size_t>(e - kMinExponent) * kSubBuckets + sub;
  }
  /// Exclusive upper edge of bucket i (ns); the overflow bucket has none (max TimeNs).
  static constexpr TimeNs bucket_upper_edge(std::size_t i) {
    if (i == kUnderflow) return TimeNs{1} << kMinExponent;
    if (i >= kOverflow) return std::numeric_limits<TimeNs>::max();
    const std::size_t j = i - 1;
    const int e = kMinExponent + static_cast<int>(j / kSubBuckets);
    return static_cast<TimeNs>(kSubBuckets + j % kSubBuckets + 1) << (e - 2);
  }

  LatencyHistogram() = default;
  LatencyHistogram(const LatencyHistogram&) = delete;
  LatencyHistogram& operator=(const LatencyHistogram&) = delete;

  /// Adds one sample (ns). real-time safe, single writer, no allocation.
  void record(TimeNs v) noexcept {
    if (v < 0) v = 0;
    bump(buckets_[bucket_index(v)], 1);
    bump(count_, 1);
    sum_.store(sum_.load(kRelaxed) + v, kRelaxed);
    if (v < min_.load(kRelaxed)) min_.store(v, kRelaxed);
    if (v > max_.load(kRelaxed)) max_.store(v, kRelaxed);
  }

  std::uint64_t count() const { return count_.load(kRelaxed); }  ///< real-time safe
  /// Upper edge of the bucket holding the p-quantile (0 < p <= 1), clamped to the
  /// exact max, so it overstates by at most one bucket width (25 %) and p = 1 is
  /// the exact max. 0 when empty. real-time safe (82 loads).
  TimeNs percentile(double p) const;
  TimeNs max() const { return count() == 0 ? 0 : max_.load(kRelaxed); }  ///< exact; 0 when empty
  TimeNs min() const { return count() == 0 ? 0 : min_.load(kRelaxed); }  ///< exact; 0 when empty
  double mean_ns() const;                                                 ///< 0 when empty
  std::uint64_t bucket(std::size_t i) const { return buckets_[i].load(kRelaxed); }

  /// Adds other's samples (other may be written concurrently: its fields are read
  /// atomically). Writer side; real-time safe.
  void merge(const LatencyHistogram& other);
  /// Empties the histogram. Writer side; real-time safe.
  void reset();

 private:
  static constexpr auto kRelaxed = std::memory_order_relaxed;
  // Single writer: a load and a store is enough, and cheaper than a locked RMW.
  static void bump(std::atomic<std::uint64_t>& a, std::uint64_t n) { a.store(a.load(kRelaxed) + n, kRelaxed); }

  std::array<std::atomic<std::uint64_t>, kBucketCount> buckets_{};
  std::atomic<std::uint64_t> count_{0};
  std::atomic<TimeNs> sum_{0};
  std::atomic<TimeNs> min_{std::numeric_limits<TimeNs>::max()};
  std::atomic<TimeNs> max_{0};
};

}  // namespace carenav::rt
