// Child process of test_openni2_depth.cpp: opens an OpenNI2 depth camera with the
// carenav driver class and prints what happened as key=value lines, so the
// parent can run it with LD_LIBRARY_PATH pointing OpenNI2 at a temporary driver
// repository (OpenNI2 looks for drivers next to the libOpenNI2 it was loaded from).
//
// usage: openni2_dummy_probe where
//        openni2_dummy_probe <uri> <width> <height> <fps> <frames> <set_intrinsics 0|1>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "carenav/hal/camera/openni2_depth.hpp"
#include "openni2_probe_util.hpp"

int main(int argc, char** argv) {
  using carenav::hal::camera::OpenNI2DepthCamera;
  using carenav::hal::camera::OpenNI2DepthConfig;
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  if (argc == 2 && std::string(argv[1]) == "where") {
    carenav::testing::print_openni2_library();
    return 0;
  }
  if (argc != 7) {
    std::fprintf(stderr, "usage: %s <uri> <width> <height> <fps> <frames> <set_intrinsics>\n", argv[0]);
    return 2;
  }
  OpenNI2DepthConfig cfg;
  cfg.uri = argv[1];
  cfg.width = std::atoi(argv[2]);
  cfg.height = std::atoi(argv[3]);
  cfg.fps = std::atoi(argv[4]);
  const int frames = std::atoi(argv[5]);
  if (std::atoi(argv[6]) != 0) cfg.intrinsics = {300.0, 301.0, 159.5, 119.5};
  cfg.camera_index = 2;
  cfg.read_timeout_ms = 2000;
  cfg.stop_settle_ms = 1000;  // the Dummy driver's frame thread sleeps 33 ms and is not joined; margin for a loaded machine

  OpenNI2DepthCamera cam(cfg);
  const bool ok = cam.open();
  carenav::testing::print_openni2_library();
  std::printf("open_ok=%d\n", ok ? 1 : 0);
  if (!ok) {
    std::printf("error=%.*s\n", static_cast<int>(cam.last_error().size()), cam.last_error().data());
    return 0;
  }
  std::printf("uri=%s\n", cam.device_uri().c_str());
  carenav::DepthFrame f = cam.make_frame();
  int got = 0, timeouts = 0;
  while (got < frames && timeouts < 10) {
    switch (cam.read(f)) {
      case OpenNI2DepthCamera::ReadResult::frame:
        ++got;
        std::printf("frame id=%llu w=%d h=%d cam=%u px00=%u px_last=%u device_ns=%lld host_ns=%lld fx=%g\n",
                    static_cast<unsigned long long>(f.frame_id), f.width, f.height, f.camera_index, f.at(0, 0),
                    f.at(f.width - 1, 0), static_cast<long long>(f.device_stamp),
                    static_cast<long long>(f.host_stamp), f.intrinsics.fx);
        break;
      case OpenNI2DepthCamera::ReadResult::timeout: ++timeouts; break;
      case OpenNI2DepthCamera::ReadResult::skipped:
      case OpenNI2DepthCamera::ReadResult::error:
        std::printf("read_error=%.*s\n", static_cast<int>(cam.last_error().size()), cam.last_error().data());
        ++timeouts;
        break;
    }
  }
  const auto& h = cam.health();
  std::printf("health frames=%llu drops=%llu errors=%llu timeouts=%d\n", static_cast<unsigned long long>(h.frames),
              static_cast<unsigned long long>(h.drops), static_cast<unsigned long long>(h.errors), timeouts);
  cam.close();
  std::printf("closed=1\n");
  return 0;
}
