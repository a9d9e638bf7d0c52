#include "carenav/rt/histogram.hpp"

#include <algorithm>
#include <cmath>

namespace carenav::rt {

TimeNs LatencyHistogram::percentile(double p) const {
  // Totals from the buckets themselves, so a concurrent writer cannot make the
  // rank point past the last counted sample.
  std::uint64_t total = 0;
  for (const auto& b : buckets_) total += b.load(kRelaxed);
  if (total == 0) return 0;
  if (!(p > 0.0)) return min();
  if (p >= 1.0) return max();
  const double want = std::ceil(p * static_cast<double>(total));
  const std::uint64_t rank = std::clamp<std::uint64_t>(static_cast<std::uint64_t>(want), 1, total);
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < kBucketCount; ++i) {
    seen += buckets_[i].load(kRelaxed);
    if (seen >= rank) return std::min(bucket_upper_edge(i), max_.load(kRelaxed));
  }
  return max();
}

double LatencyHistogram::mean_ns() const {
  const std::uint64_t n = count();
  return n == 0 ? 0.0 : static_cast<double>(sum_.load(kRelaxed)) / static_cast<double>(n);
}

void LatencyHistogram::merge(const LatencyHistogram& other) {
  if (other.count() == 0) return;
  for (std::size_t i = 0; i < kBucketCount; ++i) bump(buckets_[i], other.buckets_[i].load(kRelaxed));
  bump(count_, other.count_.load(kRelaxed));
  sum_.store(sum_.load(kRelaxed) + other.sum_.load(kRelaxed), kRelaxed);
  min_.store(std::min(min_.load(kRelaxed), other.min_.load(kRelaxed)), kRelaxed);
  max_.store(std::max(max_.load(kRelaxed), other.max_.load(kRelaxed)), kRelaxed);
}

void LatencyHistogram::reset() {
  for (auto& b : buckets_) b.store(0, kRelaxed);
  count_.store(0, kRelaxed);
  sum_.store(0, kRelaxed);
  min_.store(std::numeric_limits<TimeNs>::max(), kRelaxed);
  max_.store(0, kRelaxed);
}

}  // namespace carenav::rt
