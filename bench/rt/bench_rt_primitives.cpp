// Costs of the runtime primitives on the real-time path (single thread, so the
// figures are the operations themselves, not cache-line transfers).
#include <benchmark/benchmark.h>

#include <array>
#include <cstddef>

#include "carenav/core/samples.hpp"
#include "carenav/rt/histogram.hpp"
#include "carenav/rt/mailbox.hpp"
#include "carenav/rt/spsc_queue.hpp"

namespace {

using namespace carenav;
using namespace carenav::rt;

LaserScan make_scan() {
  LaserScan s;
  s.ranges.assign(1081, 1.5f);  // a 270° scanner at 0.25°
  return s;
}

void BM_SpscQueue_PushPop_LaserScan(benchmark::State& state) {
  const LaserScan proto = make_scan();
  SpscQueue<LaserScan, 8> q(proto);
  LaserScan in = proto;
  LaserScan out = proto;
  for (auto _ : state) {
    ++in.seq;
    benchmark::DoNotOptimize(q.push(in));
    benchmark::DoNotOptimize(q.pop(out));
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 2 * 1081 * 4);
}
BENCHMARK(BM_SpscQueue_PushPop_LaserScan);

void BM_SpscQueue_PushPopWith_LaserScan(benchmark::State& state) {
  const LaserScan proto = make_scan();
  SpscQueue<LaserScan, 8> q(proto);
  LaserScan in = proto;
  float sink = 0.0f;
  for (auto _ : state) {
    ++in.seq;
    benchmark::DoNotOptimize(q.push(in));
    benchmark::DoNotOptimize(q.pop_with([&](const LaserScan& s) { sink += s.ranges[540]; }));
  }
  benchmark::DoNotOptimize(sink);
}
BENCHMARK(BM_SpscQueue_PushPopWith_LaserScan);

void BM_SpscQueue_PushWhenFull_Int(benchmark::State& state) {
  SpscQueue<int, 8> q;
  int i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(q.push(++i));  // drop-oldest path after 8
}
BENCHMARK(BM_SpscQueue_PushWhenFull_Int);

struct Snapshot30k {
  std::array<std::byte, 30 * 1024> bytes{};
};

void BM_Mailbox_WriteFetch_30KB(benchmark::State& state) {
  Mailbox<Snapshot30k> box;
  Snapshot30k v;
  for (auto _ : state) {
    v.bytes[0] = static_cast<std::byte>(state.iterations());
    box.write(v);
    benchmark::DoNotOptimize(box.fetch());
    benchmark::DoNotOptimize(box.read().bytes[0]);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 30 * 1024);
}
BENCHMARK(BM_Mailbox_WriteFetch_30KB);

void BM_Mailbox_PublishFetch_InPlace(benchmark::State& state) {
  Mailbox<Snapshot30k> box;
  for (auto _ : state) {
    box.write_buffer().bytes[0] = std::byte{1};
    box.publish();
    benchmark::DoNotOptimize(box.fetch());
  }
}
BENCHMARK(BM_Mailbox_PublishFetch_InPlace);

void BM_LatencyHistogram_Record(benchmark::State& state) {
  LatencyHistogram h;
  TimeNs v = 1'000;
  for (auto _ : state) {
    h.record(v);
    v = (v * 7 + 13) & ((TimeNs{1} << 31) - 1);  // wander over all buckets
  }
  benchmark::DoNotOptimize(h.count());
}
BENCHMARK(BM_LatencyHistogram_Record);

void BM_LatencyHistogram_Percentile(benchmark::State& state) {
  LatencyHistogram h;
  for (TimeNs v = 1'000; v < 100'000'000; v += 9'973) h.record(v);
  for (auto _ : state) benchmark::DoNotOptimize(h.percentile(0.99));
}
BENCHMARK(BM_LatencyHistogram_Percentile);

}  // namespace

BENCHMARK_MAIN();
