// OpenNI2 depth camera against OpenNI2's Dummy device, in a driver repository of
// its own so the machine's OpenNI2 set-up is neither needed nor touched.
//
// How this OpenNI2 (Debian 2.2.0.33) finds drivers: it reads /etc/openni2/OpenNI.ini
// (Debian's fixed path; Repository is unset there) and loads every lib*.so.0 in
// <directory of the loaded libOpenNI2.so.0>/OpenNI2/Drivers. There is no
// environment variable for the repository. So each test makes a temporary
// directory with a symlink to the real libOpenNI2.so.0 and
// OpenNI2/Drivers/libDummyDevice.so.0 → the real Dummy driver, and runs the
// probe program (openni2_dummy_probe.cpp) with LD_LIBRARY_PATH set to it. The
// Dummy device opens by URI "Dummy" only (it enumerates nothing) and streams
// 320 x 240 DEPTH_1_MM at 30 Hz: row 0 is 2000 mm, a moving disc near 1000 mm.
#include <chrono>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "carenav/hal/camera/openni2_depth.hpp"
#include "openni2_sandbox.hpp"
#include "temp_dir.hpp"

namespace carenav::hal::camera {
namespace {

namespace fs = std::filesystem;
using carenav::testing::field;
using carenav::testing::ProbeResult;

constexpr std::chrono::seconds kProbeTimeout{60};

ProbeResult run_probe(const std::vector<std::string>& args, const std::string& lib_dir) {
  return carenav::testing::run_probe(CARENAV_OPENNI2_PROBE, args, lib_dir, "frame ", kProbeTimeout);
}

class OpenNI2Dummy : public carenav::testing::OpenNI2Sandbox {
 protected:
  OpenNI2Dummy() : OpenNI2Sandbox(CARENAV_OPENNI2_PROBE, "openni2", "frame ", kProbeTimeout) {}
};

TEST_F(OpenNI2Dummy, CopiesFramesWithIncreasingIndices) {
  const ProbeResult r = run({"Dummy", "320", "240", "30", "12", "1"});
  ASSERT_EQ(r.kv.at("open_ok"), "1") << r.out;
  EXPECT_EQ(r.kv.at("uri"), "Dummy");
  ASSERT_EQ(r.records.size(), 12u) << r.out;
  long long prev_id = -1, prev_dev = -1, prev_host = -1;
  for (const auto& line : r.records) {
    EXPECT_EQ(field(line, "w"), 320);
    EXPECT_EQ(field(line, "h"), 240);
    EXPECT_EQ(field(line, "cam"), 2);
    EXPECT_EQ(field(line, "px00"), 2000) << "the Dummy device's first row is 2000 mm";
    EXPECT_EQ(field(line, "px_last"), 2000);
    EXPECT_EQ(field(line, "fx"), 300);
    const long long id = field(line, "id");
    EXPECT_GT(id, prev_id) << line;
    // The Dummy device stamps frame k at k * 33 ms.
    EXPECT_EQ(field(line, "device_ns"), id * 33'000'000LL) << line;
    EXPECT_GT(field(line, "device_ns"), prev_dev);
    EXPECT_GE(field(line, "host_ns"), prev_host);
    prev_id = id;
    prev_dev = field(line, "device_ns");
    prev_host = field(line, "host_ns");
  }
  // Every index between the first and the last frame is either delivered or counted as a drop.
  const long long first = field(r.records.front(), "id"), last = field(r.records.back(), "id");
  const std::string h = " " + r.kv.at("health");
  EXPECT_EQ(field(h, "frames"), 12);
  EXPECT_EQ(field(h, "drops"), last - first + 1 - 12) << h;
  EXPECT_EQ(field(h, "errors"), 0) << h;
  EXPECT_EQ(r.kv.at("closed"), "1");
}

TEST_F(OpenNI2Dummy, AnyDeviceFindsNoneWithAClearError) {
  const ProbeResult r = run({"any", "320", "240", "30", "1", "1"});
  ASSERT_EQ(r.kv.at("open_ok"), "0") << r.out;
  EXPECT_NE(r.kv.at("error").find("no OpenNI2 depth camera found"), std::string::npos) << r.out;
}

TEST_F(OpenNI2Dummy, UnknownUriIsNamedInTheError) {
  const ProbeResult r = run({"carenav-no-such-camera", "320", "240", "30", "1", "1"});
  ASSERT_EQ(r.kv.at("open_ok"), "0") << r.out;
  EXPECT_NE(r.kv.at("error").find("cannot open OpenNI2 device \"carenav-no-such-camera\""), std::string::npos)
      << r.out;
}

TEST_F(OpenNI2Dummy, UnofferedModeListsTheOfferedOnes) {
  const ProbeResult r = run({"Dummy", "640", "480", "30", "1", "1"});
  ASSERT_EQ(r.kv.at("open_ok"), "0") << r.out;
  EXPECT_NE(r.kv.at("error").find("depth mode 640x480@30 DEPTH_1_MM not offered"), std::string::npos) << r.out;
  EXPECT_NE(r.kv.at("error").find("it offers: 320x240@30 DEPTH_1_MM"), std::string::npos) << r.out;
}

TEST_F(OpenNI2Dummy, NoFieldOfViewNeedsConfiguredIntrinsics) {
  const ProbeResult r = run({"Dummy", "320", "240", "30", "1", "0"});
  ASSERT_EQ(r.kv.at("open_ok"), "0") << r.out;
  EXPECT_NE(r.kv.at("error").find("reports no field of view"), std::string::npos) << r.out;
}

TEST(OpenNI2DepthCamera, EmptyRepositoryFailsToInitialiseClearly) {
  // A repository without drivers: OpenNI2's own message says where it looked.
  carenav::testing::TempDir repo("openni2_empty");
  const ProbeResult where = run_probe({"where"}, "");
  ASSERT_NE(where.kv.count("openni2_library"), 0u) << where.out;
  fs::create_directories(repo.path() / "OpenNI2" / "Drivers");
  fs::create_symlink(fs::canonical(where.kv.at("openni2_library")), repo.path() / "libOpenNI2.so.0");
  const ProbeResult r = run_probe({"Dummy", "320", "240", "30", "1", "1"}, repo.path().string());
  ASSERT_EQ(r.kv.at("open_ok"), "0") << r.out;
  EXPECT_NE(r.kv.at("error").find("OpenNI2 initialise failed"), std::string::npos) << r.out;
  EXPECT_NE(r.kv.at("error").find((repo.path() / "OpenNI2" / "Drivers").string()), std::string::npos) << r.out;
}

TEST(OpenNI2DepthCamera, ReadBeforeOpenIsAnErrorNotACrash) {
  OpenNI2DepthConfig cfg;
  cfg.width = 4;
  cfg.height = 3;
  OpenNI2DepthCamera cam(cfg);
  DepthFrame f = cam.make_frame();
  EXPECT_EQ(cam.read(f), OpenNI2DepthCamera::ReadResult::error);
  EXPECT_EQ(cam.health().errors, 1u);
  EXPECT_NE(cam.last_error().find("not open"), std::string_view::npos);
}

TEST(OpenNI2DepthCamera, ConfigValidation) {
  OpenNI2DepthConfig cfg;
  cfg.width = 0;
  cfg.intrinsics.fx = 500;  // fy missing
  Validator v;
  cfg.validate(v);
  ASSERT_EQ(v.issues().size(), 2u);
  EXPECT_EQ(v.issues()[0].key, "width");
  EXPECT_EQ(v.issues()[1].key, "intrinsics.fx");
}

}  // namespace
}  // namespace carenav::hal::camera
