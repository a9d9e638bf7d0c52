// Virtual CAN bus: one frame from node A through the hub to node B, over the
// in-process pump (deterministic mode) and over the threaded hub's socket, plus
// the pump's throughput with a batch fanned out to several nodes.
#include <benchmark/benchmark.h>
#include <poll.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "carenav/hal/can/can_frame_util.hpp"
#include "carenav/hal/can/virtual_bus_hub.hpp"

namespace {

using namespace carenav::hal::can;

void BM_PumpOneFrameAtoB(benchmark::State& state) {
  VirtualBusHub hub;
  auto a = hub.connect_inprocess("a");
  auto b = hub.connect_inprocess("b");
  const can_frame f = make_frame(0x181, {1, 2, 3, 4, 5, 6, 7, 8});
  carenav::TimeNs now = 0;
  RxFrame rx;
  for (auto _ : state) {
    if (a->send(f) != IoStatus::kOk) state.SkipWithError("send failed");
    hub.pump(now += 1000);
    if (b->receive(rx) != IoStatus::kOk) state.SkipWithError("frame not delivered");
    benchmark::DoNotOptimize(rx);
  }
}
BENCHMARK(BM_PumpOneFrameAtoB);

void BM_ThreadedOneFrameAtoB(benchmark::State& state) {
  char tmpl[] = "/tmp/carenav-bench-can-XXXXXX";
  const char* dir = ::mkdtemp(tmpl);
  if (dir == nullptr) {
    state.SkipWithError("mkdtemp failed");
    return;
  }
  const std::string path = std::string(dir) + "/bus.sock";
  {
    VirtualBusHub hub;
    hub.start(path);
    auto a = VirtualBusTransport::connect(path);
    auto b = VirtualBusTransport::connect(path);
    const can_frame f = make_frame(0x181, {1, 2, 3, 4, 5, 6, 7, 8});
    RxFrame rx;
    for (auto _ : state) {
      if (a->send(f) != IoStatus::kOk) state.SkipWithError("send failed");
      for (;;) {  // wait for B the way a CAN thread would: poll on its descriptor
        const IoStatus st = b->receive(rx);
        if (st == IoStatus::kOk) break;
        if (st != IoStatus::kWouldBlock) {
          state.SkipWithError("receive failed");
          break;
        }
        pollfd p{b->poll_fd(), POLLIN, 0};
        (void)::poll(&p, 1, 1000);
      }
      benchmark::DoNotOptimize(rx);
    }
    hub.stop();
  }
  ::rmdir(dir);
}
BENCHMARK(BM_ThreadedOneFrameAtoB)->UseRealTime();

// A 100 Hz cycle's worth of traffic: `batch` frames from A fanned out to 3 nodes.
void BM_PumpFanout(benchmark::State& state) {
  const auto batch = static_cast<int>(state.range(0));
  VirtualBusHub hub;
  auto a = hub.connect_inprocess("a");
  std::unique_ptr<VirtualBusTransport> r[3] = {hub.connect_inprocess("r0"), hub.connect_inprocess("r1"),
                                               hub.connect_inprocess("r2")};
  carenav::TimeNs now = 0;
  RxFrame rx;
  for (auto _ : state) {
    for (int i = 0; i < batch; ++i) {
      if (a->send(make_frame(static_cast<canid_t>(0x180 + i), {})) != IoStatus::kOk) state.SkipWithError("send");
    }
    hub.pump(now += 10'000'000);
    for (auto& n : r) {
      while (n->receive(rx) == IoStatus::kOk) benchmark::DoNotOptimize(rx);
    }
  }
  state.SetItemsProcessed(state.iterations() * batch);
}
BENCHMARK(BM_PumpFanout)->Arg(16)->Arg(64);

}  // namespace

BENCHMARK_MAIN();
