#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <unistd.h>

#include "carenav/hal/laser/recorded_scans.hpp"
#include "carenav/hal/laser/scip_device.hpp"

namespace carenav::hal::laser {
namespace {

namespace fs = std::filesystem;

const char* kSmall =
    "# a test recording\n"
    "# num_ranges: 4\n"
    "# angle_min: -0.0122718463\n"
    "# angle_increment: 0.006135923322290182\n"
    "# scan_time: 0.1\n"
    "# range_min: 0.02\n"
    "# range_max: 5.6\n"
    "t_s,stamp_s,r0,r1,r2,r3\n"
    "10.0,10.01,1.234,inf,nan,0\n"
    "10.1,10.11,0.5,5.6,5.7,0.019\n";

struct TempDir {
  TempDir() : path(fs::temp_directory_path() / ("carenav_laser_" + std::to_string(::getpid()))) {
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  fs::path path;
};

void check_small(const RecordedScans& r) {
  ASSERT_EQ(r.beams, 4u);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_DOUBLE_EQ(r.t_s[1], 10.1);
  EXPECT_FLOAT_EQ(r.scan(0)[0], 1.234f);
  EXPECT_TRUE(std::isinf(r.scan(0)[1]));
  EXPECT_TRUE(std::isnan(r.scan(0)[2]));
  EXPECT_FLOAT_EQ(r.scan(1)[3], 0.019f);
  const ScipGeometry g = r.geometry();
  EXPECT_EQ(g.ares, 1024);
  EXPECT_EQ(g.afrt, 2);
  EXPECT_EQ(g.amax, 3);
  EXPECT_EQ(g.dmin_mm, 20);
  EXPECT_EQ(g.dmax_mm, 5600);
  EXPECT_EQ(g.scan_rpm, 600);
  // Device values: finite mm, NaN → 1, inf or beyond DMAX → DMAX + 1.
  EXPECT_EQ(range_to_scip_mm(r.scan(0)[0], g), 1234u);
  EXPECT_EQ(range_to_scip_mm(r.scan(0)[1], g), 5601u);
  EXPECT_EQ(range_to_scip_mm(r.scan(0)[2], g), 1u);
  EXPECT_EQ(range_to_scip_mm(r.scan(1)[2], g), 5601u);
  EXPECT_EQ(range_to_scip_mm(r.scan(1)[1], g), 5600u);
}

TEST(RecordedScans, ReadsPlainAndGzip) {
  TempDir d;
  { std::ofstream(d.path / "s.csv") << kSmall; }
  check_small(load_recorded_scans(d.path / "s.csv"));
  gzFile f = gzopen((d.path / "s.csv.gz").c_str(), "wb");
  ASSERT_NE(f, nullptr);
  gzputs(f, kSmall);
  gzclose(f);
  check_small(load_recorded_scans(d.path / "s.csv.gz"));
}

TEST(RecordedScans, RejectsBadFilesWithTheLine) {
  TempDir d;
  auto write = [&](const std::string& text) {
    std::ofstream(d.path / "bad.csv") << text;
    return d.path / "bad.csv";
  };
  std::string s = kSmall;
  EXPECT_THROW(load_recorded_scans(d.path / "missing.csv"), ConfigError);
  try {
    load_recorded_scans(write(s + "10.2,10.21,1,2,3\n"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:11: expected 4 ranges"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_recorded_scans(write(s + "10.2,10.21,1,x,3,4\n")), ConfigError);
  EXPECT_THROW(load_recorded_scans(write(std::string(kSmall).replace(s.find("# num_ranges"), 15, "# nothing: 4\n"))),
               ConfigError);
  EXPECT_THROW(load_recorded_scans(write("t_s,stamp_s,r0\n")), ConfigError);
}

TEST(RecordedScans, SharedDemoRecording) {
  const fs::path p = fs::path(CARENAV_SHARED_DATA_DIR) / "laser/demo_stationary_simple_environment/scans.csv";
  if (!fs::exists(p)) GTEST_SKIP() << "shared data missing: " << p;
  const RecordedScans r = load_recorded_scans(p);
  EXPECT_EQ(r.size(), 1265u);
  EXPECT_EQ(r.beams, 512u);
  const ScipGeometry g = r.geometry();
  EXPECT_EQ(g.ares, 1024);
  EXPECT_EQ(g.afrt, 256);
  EXPECT_NEAR(g.step_angle(0), -std::numbers::pi / 2.0, 1e-6);
  EXPECT_EQ(g.scan_rpm, 600);
}

}  // namespace
}  // namespace carenav::hal::laser
