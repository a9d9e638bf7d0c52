// Child process of test_depth_camera_device.cpp: runs a DepthCameraDevice the way
// its device thread would and prints key=value lines, so the parent can start it
// with LD_LIBRARY_PATH pointing OpenNI2 at a temporary driver repository (see
// tests/hal/camera/test_openni2_depth.cpp for why that needs a new process).
//
// usage: depth_device_probe where
//        depth_device_probe <uri> <samples>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "carenav/rt/devices/depth_camera_device.hpp"
#include "openni2_probe_util.hpp"

int main(int argc, char** argv) {
  using namespace carenav;
  using namespace carenav::rt;
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  if (argc == 2 && std::string(argv[1]) == "where") {
    carenav::testing::print_openni2_library();
    return 0;
  }
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s <uri> <samples>\n", argv[0]);
    return 2;
  }
  DepthCameraConfig cfg;
  cfg.camera.uri = argv[1];
  cfg.camera.width = 320;
  cfg.camera.height = 240;
  cfg.camera.fps = 30;
  cfg.camera.camera_index = 1;
  cfg.camera.intrinsics = {300.0, 300.0, 159.5, 119.5};
  cfg.camera.read_timeout_ms = 50;
  cfg.camera.stop_settle_ms = 1000;  // the Dummy driver's frame thread is not joined on stop
  // Looking straight ahead from 0.5 m up: the Dummy's 1000 mm disc and 2000 mm row 0.
  cfg.points.X_base_depth = {0.1, 0.0, 0.5, 0.0, 0.0, 0.0};
  cfg.points.stride = 2;
  cfg.points.z_min = -5.0;
  cfg.points.z_max = 5.0;
  cfg.reopen_interval_s = 0.2;
  const int want = std::atoi(argv[2]);

  DepthPointsQueue queue(DepthCameraDevice::make_prototype(cfg));
  Doorbell bell;
  Mailbox<DeviceHealthSnapshot> mailbox;
  DepthCameraDevice dev(cfg, queue, &bell, mailbox);
  DepthPoints out = DepthCameraDevice::make_prototype(cfg);
  std::printf("capacity=%zu\n", out.capacity());

  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(want > 0 ? 40 : 3);
  int got = 0;
  std::uint64_t allocations = 0;
  int measured_polls = 0;
  std::uint64_t measured_frames = 0;
  std::uint64_t pop_allocations = 0;
  std::vector<std::string> lines;
  lines.reserve(static_cast<std::size_t>(want) + 16);
  // want == 0: run the whole time (a device that never opens).
  while ((want == 0 || got < want) && std::chrono::steady_clock::now() < deadline) {
    // Count this thread's allocations once warm (after the first two samples).
    const bool warm = got >= 2;
    carenav::testing::AllocationScope scope;
    dev.poll(50 * kNsPerMillisecond);
    const std::uint64_t in_poll = scope.count();
    carenav::testing::AllocationScope pop_scope;
    int popped = 0;
    double xmin[4], xmax[4];
    std::size_t n[4];
    std::uint64_t ids[4], trunc[4];
    std::uint32_t cams[4];
    TimeNs stamps[4];
    while (popped < 4 && queue.pop(out)) {
      xmin[popped] = 1e9;
      xmax[popped] = -1e9;
      for (const auto& p : out.points()) {
        xmin[popped] = std::min(xmin[popped], static_cast<double>(p.x()));
        xmax[popped] = std::max(xmax[popped], static_cast<double>(p.x()));
      }
      n[popped] = out.size();
      ids[popped] = out.frame_id;
      trunc[popped] = out.truncated;
      cams[popped] = out.camera_index;
      stamps[popped] = out.stamp;
      ++popped;
    }
    const std::uint64_t in_pop = pop_scope.count();
    if (warm) {
      allocations += in_poll;
      pop_allocations += in_pop;
      measured_frames += static_cast<std::uint64_t>(popped);
      ++measured_polls;
    }
    for (int i = 0; i < popped; ++i) {
      ++got;
      std::printf("sample id=%llu cam=%u n=%zu truncated=%llu xmin_mm=%ld xmax_mm=%ld stamp=%lld\n",
                  static_cast<unsigned long long>(ids[i]), cams[i], n[i], static_cast<unsigned long long>(trunc[i]),
                  std::lround(xmin[i] * 1000.0), std::lround(xmax[i] * 1000.0), static_cast<long long>(stamps[i]));
    }
  }
  carenav::testing::print_openni2_library();
  (void)mailbox.fetch();
  const DeviceHealthSnapshot& s = mailbox.read();
  std::printf("state=%s\n", to_string(s.state));
  std::printf("error=%.*s\n", static_cast<int>(s.health.last_error_text().size()), s.health.last_error_text().data());
  std::printf("health frames=%llu drops=%llu errors=%llu queue_drops=%llu\n",
              static_cast<unsigned long long>(s.health.frames), static_cast<unsigned long long>(s.health.drops),
              static_cast<unsigned long long>(s.health.errors), static_cast<unsigned long long>(s.queue_drops));
  std::printf("allocations=%llu\n", static_cast<unsigned long long>(allocations));
  std::printf("pop_allocations=%llu\n", static_cast<unsigned long long>(pop_allocations));
  std::printf("measured_polls=%d\n", measured_polls);
  std::printf("measured_frames=%llu\n", static_cast<unsigned long long>(measured_frames));
  std::printf("period_ns=%lld\n", static_cast<long long>(s.period));
  std::printf("doorbell=%u\n", bell.sequence());
  return 0;
}
