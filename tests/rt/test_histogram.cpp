#include "carenav/rt/histogram.hpp"

#include <gtest/gtest.h>

#include <memory>

namespace carenav::rt {
namespace {

using H = LatencyHistogram;

TEST(LatencyHistogram, BucketLayout) {
  EXPECT_EQ(H::kBucketCount, 82u);
  EXPECT_EQ(H::bucket_index(-3), H::kUnderflow);
  EXPECT_EQ(H::bucket_index(1023), H::kUnderflow);
  EXPECT_EQ(H::bucket_index(1024), 1u);
  EXPECT_EQ(H::bucket_upper_edge(0), 1024);
  EXPECT_EQ(H::bucket_upper_edge(1), 1280);
  EXPECT_EQ(H::bucket_index(1279), 1u);
  EXPECT_EQ(H::bucket_index(1280), 2u);
  EXPECT_EQ(H::bucket_index((TimeNs{1} << 30) - 1), H::kOverflow - 1);
  EXPECT_EQ(H::bucket_upper_edge(H::kOverflow - 1), TimeNs{1} << 30);
  EXPECT_EQ(H::bucket_index(TimeNs{1} << 30), H::kOverflow);
  // Every value lands in the bucket whose edges enclose it; widths at most 25 %.
  for (std::size_t i = 1; i < H::kOverflow; ++i) {
    const TimeNs lo = H::bucket_upper_edge(i - 1);
    const TimeNs hi = H::bucket_upper_edge(i);
    ASSERT_LT(lo, hi);
    EXPECT_LE(static_cast<double>(hi - lo), 0.25 * static_cast<double>(lo) + 1e-9) << i;
    EXPECT_EQ(H::bucket_index(lo), i);
    EXPECT_EQ(H::bucket_index(hi - 1), i);
  }
}

TEST(LatencyHistogram, EmptyReportsZeros) {
  H h;
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.percentile(0.5), 0);
  EXPECT_EQ(h.min(), 0);
  EXPECT_EQ(h.max(), 0);
  EXPECT_EQ(h.mean_ns(), 0.0);
}

TEST(LatencyHistogram, UniformDistributionPercentilesWithinOneBucket) {
  H h;
  for (TimeNs us = 1; us <= 1000; ++us) h.record(us * 1000);  // 1..1000 µs
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_EQ(h.min(), 1000);
  EXPECT_EQ(h.max(), 1'000'000);
  EXPECT_DOUBLE_EQ(h.mean_ns(), 500'500.0);
  for (const double p : {0.1, 0.5, 0.9, 0.99}) {
    const double exact = p * 1e6;  // the p-quantile of 1..1000 µs
    const auto got = static_cast<double>(h.percentile(p));
    EXPECT_GE(got, exact) << p;
    EXPECT_LE(got, exact * 1.25) << p;
  }
  EXPECT_EQ(h.percentile(0.5), 524'288);  // bucket [458752, 524288) holds 500 µs
  EXPECT_EQ(h.percentile(1.0), 1'000'000);
}

TEST(LatencyHistogram, TailIsSeenAndClampedToTheExactMax) {
  H h;
  for (int i = 0; i < 99; ++i) h.record(10'000);  // 10 µs
  h.record(5'000'000);                            // one 5 ms outlier
  EXPECT_EQ(h.percentile(0.5), 10'240);           // upper edge of [8192+2048·0, 10240)
  EXPECT_EQ(h.percentile(0.99), 10'240);
  EXPECT_EQ(h.percentile(0.995), 5'000'000);      // bucket edge 5242880 clamped to max
  EXPECT_EQ(h.percentile(1.0), 5'000'000);
}

TEST(LatencyHistogram, OverflowAndUnderflow) {
  H h;
  h.record(-50);                 // counted as 0
  h.record(500);                 // underflow
  h.record(2 * kNsPerSecond);    // overflow
  h.record(30 * kNsPerSecond);   // overflow
  EXPECT_EQ(h.bucket(H::kUnderflow), 2u);
  EXPECT_EQ(h.bucket(H::kOverflow), 2u);
  EXPECT_EQ(h.min(), 0);
  EXPECT_EQ(h.max(), 30 * kNsPerSecond);
  EXPECT_EQ(h.percentile(0.5), 1024);  // upper edge of the underflow bucket
  EXPECT_EQ(h.percentile(0.75), 30 * kNsPerSecond);
}

TEST(LatencyHistogram, MergeEqualsRecordingEverythingInOne) {
  H a, b, all;
  for (TimeNs v = 1'000; v < 2'000'000; v += 7'919) {
    (v % 3 == 0 ? a : b).record(v);
    all.record(v);
  }
  a.merge(b);
  EXPECT_EQ(a.count(), all.count());
  EXPECT_EQ(a.min(), all.min());
  EXPECT_EQ(a.max(), all.max());
  EXPECT_DOUBLE_EQ(a.mean_ns(), all.mean_ns());
  for (std::size_t i = 0; i < H::kBucketCount; ++i) EXPECT_EQ(a.bucket(i), all.bucket(i)) << i;
  for (const double p : {0.01, 0.5, 0.99, 1.0}) EXPECT_EQ(a.percentile(p), all.percentile(p));
  H empty;
  a.merge(empty);  // merging nothing changes nothing (min stays exact)
  EXPECT_EQ(a.min(), all.min());
}

TEST(LatencyHistogram, ResetEmpties) {
  H h;
  h.record(1'000'000);
  h.reset();
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.max(), 0);
  h.record(3'000);
  EXPECT_EQ(h.min(), 3'000);
  EXPECT_EQ(h.max(), 3'000);
}

TEST(LatencyHistogram, OutOfRangeProbabilitiesAreClamped) {
  H h;
  h.record(2'000);
  h.record(9'000);
  EXPECT_EQ(h.percentile(0.0), 2'000);
  EXPECT_EQ(h.percentile(-1.0), 2'000);
  EXPECT_EQ(h.percentile(7.0), 9'000);
}

}  // namespace
}  // namespace carenav::rt
