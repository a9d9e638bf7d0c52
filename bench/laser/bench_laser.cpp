// SCIP 2.0 decoding: one 1081-beam MD reply (3-character encoding, UTM-30LX) —
// decode_reply alone, with the conversion to a LaserScan, and through the
// streaming session (framing + decode + conversion + time mapping).
// Run with --benchmark_repetitions=10 --benchmark_report_aggregates_only=true for the median.
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "carenav/hal/laser/scip_codec.hpp"
#include "carenav/hal/laser/scip_device.hpp"
#include "carenav/hal/laser/scip_session.hpp"

namespace {

using namespace carenav;
using namespace carenav::hal::laser;

std::string md_reply() {
  std::vector<std::uint32_t> mm(1081);
  for (std::size_t i = 0; i < mm.size(); ++i) mm[i] = static_cast<std::uint32_t>(300 + (i * 7919) % 29000);
  std::string out;
  append_scan_reply(out, "MD0000108001000", "99", 123456, mm, 3);
  return out;
}

void BM_DecodeMdReply(benchmark::State& state) {
  const std::string reply = md_reply();
  std::vector<std::uint32_t> values(2048);
  ScipReply r;
  for (auto _ : state) {
    const ScipError e = decode_reply(reply, values, r);
    benchmark::DoNotOptimize(e);
    benchmark::DoNotOptimize(values.data());
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(reply.size()));
}
BENCHMARK(BM_DecodeMdReply);

void BM_DecodeMdReplyToLaserScan(benchmark::State& state) {
  const std::string reply = md_reply();
  std::vector<std::uint32_t> values(2048);
  LaserScan scan;
  scan.ranges.reserve(2048);
  const ScipGeometry g;
  ScipReply r;
  for (auto _ : state) {
    decode_reply(reply, values, r);
    to_laser_scan(g, r.scan, std::span<const std::uint32_t>(values.data(), r.value_count), scan);
    benchmark::DoNotOptimize(scan.ranges.data());
  }
}
BENCHMARK(BM_DecodeMdReplyToLaserScan);

struct NullSink : ScanSink {
  float x = 0.0f;
  void on_scan(const LaserScan& s) override { x += s.ranges[540]; }
};

void BM_SessionReceiveMdReply(benchmark::State& state) {
  ScipDevice dev(
      ScipDeviceProfile{}, [](TimeNs, std::span<std::uint32_t> mm) {
        for (std::size_t i = 0; i < mm.size(); ++i) mm[i] = static_cast<std::uint32_t>(300 + (i * 7919) % 29000);
      },
      {}, 0);
  ScipSession ses{ScipClientConfig{}};
  NullSink sink;
  ses.start(0);
  std::string wire;
  for (int i = 0; i < 6 && !ses.streaming(); ++i) {
    const std::string cmd(ses.output());
    ses.consumed(cmd.size());
    dev.handle(std::string_view(cmd).substr(0, cmd.size() - 1), 0, wire);
    ses.receive(wire, 0, sink);
    wire.clear();
  }
  dev.tick(0, wire);
  TimeNs t = 0;
  for (auto _ : state) {
    ses.receive(wire, t, sink);
    t += 25'000'000;
  }
  benchmark::DoNotOptimize(sink.x);
  if (ses.counters().corrupt_replies != 0) state.SkipWithError("corrupt replies");
}
BENCHMARK(BM_SessionReceiveMdReply);

}  // namespace

BENCHMARK_MAIN();
