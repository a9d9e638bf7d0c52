// The tracking data set folder reader (bench/eval tracking_dataset.hpp): the
// documented format, gzip, and a clear error naming file and line for each kind of
// bad input.
#include <zlib.h>

#include <algorithm>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "carenav/core/validation.hpp"
#include "carenav/eval/tracking_dataset.hpp"

namespace carenav::eval {
namespace {

namespace fs = std::filesystem;

class TrackingDatasetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("carenav_trkds_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    write("scan_geometry.txt",
          "# test geometry\nframe_id: /laser\nnum_ranges: 4\nangle_min: -0.3\nangle_max: 0.3\n"
          "angle_increment: 0.2\nrange_min: 0.05\nrange_max: 20\nscan_time: 0.1\n");
    write("scans.csv",
          "# scans\nt_s,stamp_s,r0,r1,r2,r3\n10.0,9.9,1,2,inf,nan\n10.1,10.0,1,2,3,0\n10.2,10.1,1,2,3,4\n");
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
  }
  void write_gz(const std::string& name, const std::string& text) {
    gzFile f = gzopen((dir_ / name).c_str(), "wb");
    gzwrite(f, text.data(), static_cast<unsigned>(text.size()));
    gzclose(f);
  }
  /// The ConfigError's message of loading the folder ("" when it loads).
  std::string error() {
    try {
      (void)load_tracking_dataset(dir_);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(TrackingDatasetTest, MinimalFolderTracksInTheLaserFrame) {
  const TrackingDataset d = load_tracking_dataset(dir_);
  EXPECT_EQ(d.laser_frame, "laser");
  EXPECT_EQ(d.beams, 4u);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_DOUBLE_EQ(d.scan_stamp[1], 10.0);
  EXPECT_TRUE(std::isinf(d.scan(0)[2]));
  EXPECT_TRUE(std::isnan(d.scan(0)[3]));
  EXPECT_FALSE(d.has_odom());
  EXPECT_FALSE(d.has_mount);
  EXPECT_TRUE(d.people.empty());
  EXPECT_TRUE(d.annotated_scans.empty());
  EXPECT_FALSE(d.notes.empty());
}

TEST_F(TrackingDatasetTest, FullFolderWithGzipOdometryMountAndAnnotatedList) {
  write_gz("odom.csv.gz", "t_s,stamp_s,x,y,yaw,vx,wz\n9.0,9.0,0,0,3.0,0,0\n11.0,11.0,2,4,-3.0,0,0\n");
  write("frames.txt",
        "# frames\nparent child x y z qx qy qz qw roll pitch yaw\n"
        "base_link /laser 0.5 0.25 0 0 0 0 1 0 0 0.7\nbase_link other 1 1 0 0 0 0 1 0 0 0\n");
  write("people_gt.csv", "t_s,id,x,y,frame,scan_index\n10.15,7,1.0,0.5,laser,2\n10.15,8,2.0,0.5,/laser,2\n"
                         "10.05,7,1.1,0.4,laser,0\n");
  write("annotated_scans.csv", "scan_index\n0\n1\n2\n");
  const TrackingDataset d = load_tracking_dataset(dir_);
  ASSERT_TRUE(d.has_odom());
  ASSERT_TRUE(d.has_mount);
  EXPECT_DOUBLE_EQ(d.X_base_laser.x, 0.5);
  EXPECT_DOUBLE_EQ(d.X_base_laser.yaw, 0.7);
  ASSERT_EQ(d.people.size(), 3u);
  EXPECT_EQ(d.people.front().scan, 0u);  // sorted by scan
  EXPECT_EQ(d.person_ids(), 2u);
  EXPECT_EQ(d.annotated_scans, (std::vector<std::size_t>{0, 1, 2}));  // scan 1: annotated, nobody there
  // Interpolation at the middle: position halfway, yaw on the short arc through pi.
  const auto X = d.odom_at(10.0);
  ASSERT_TRUE(X);
  EXPECT_NEAR(X->x, 1.0, 1e-12);
  EXPECT_NEAR(X->y, 2.0, 1e-12);
  EXPECT_NEAR(std::abs(X->yaw), std::numbers::pi, 1e-9);
  EXPECT_FALSE(d.odom_at(20.0));
}

TEST_F(TrackingDatasetTest, WithoutAnnotatedListTheAnnotatedScansAreThoseWithRows) {
  write("people_gt.csv", "t_s,id,x,y,frame,scan_index\n0,1,1,1,laser,2\n0,2,1,2,laser,2\n0,1,1,1,laser,0\n");
  const TrackingDataset d = load_tracking_dataset(dir_);
  EXPECT_EQ(d.annotated_scans, (std::vector<std::size_t>{0, 2}));
  EXPECT_FALSE(d.annotated_list_given);
}

TEST_F(TrackingDatasetTest, RangeCountDifferentFromTheGeometryNamesTheLine) {
  write("scans.csv", "t_s,stamp_s,r0,r1,r2,r3\n10.0,9.9,1,2,3,4\n10.1,10.0,1,2,3\n");
  const std::string e = error();
  EXPECT_NE(e.find("scans.csv:3: 3 ranges, scan_geometry.txt num_ranges = 4"), std::string::npos) << e;
}

TEST_F(TrackingDatasetTest, HeaderColumnsDifferentFromTheGeometry) {
  write("scans.csv", "t_s,stamp_s,r0,r1,r2\n10.0,9.9,1,2,3\n");
  EXPECT_NE(error().find("scans.csv:1: header has 3 range columns"), std::string::npos) << error();
}

TEST_F(TrackingDatasetTest, NonMonotonicScanStamps) {
  write("scans.csv", "t_s,stamp_s,r0,r1,r2,r3\n10.0,9.9,1,2,3,4\n10.1,9.8,1,2,3,4\n");
  EXPECT_NE(error().find("scans.csv:3: stamp_s 9.8"), std::string::npos) << error();
}

TEST_F(TrackingDatasetTest, BadRangeValue) {
  write("scans.csv", "t_s,stamp_s,r0,r1,r2,r3\n10.0,9.9,1,x,3,4\n");
  EXPECT_NE(error().find("scans.csv:2: bad range r1"), std::string::npos) << error();
}

TEST_F(TrackingDatasetTest, MissingScansOrGeometry) {
  fs::remove(dir_ / "scans.csv");
  EXPECT_NE(error().find("scans.csv:0: missing"), std::string::npos) << error();
  fs::remove(dir_ / "scan_geometry.txt");
  EXPECT_NE(error().find("scan_geometry.txt:0: cannot open"), std::string::npos) << error();
}

TEST_F(TrackingDatasetTest, InconsistentGeometry) {
  write("scan_geometry.txt", "frame_id: laser\nnum_ranges: 4\nangle_min: -0.3\nangle_max: 0.9\n"
                             "angle_increment: 0.2\nrange_min: 0.05\nrange_max: 20\nscan_time: 0.1\n");
  EXPECT_NE(error().find("scan_geometry.txt:4: angle_max disagrees"), std::string::npos) << error();
  write("scan_geometry.txt", "frame_id: laser\nnum_ranges: 4\nangle_min: -0.3\n"
                             "angle_increment: 0.2\nrange_min: 0.05\nrange_max: 20\n");
  EXPECT_NE(error().find("scan_geometry.txt:6: missing key scan_time"), std::string::npos) << error();
}

TEST_F(TrackingDatasetTest, NonMonotonicOdometry) {
  write("odom.csv", "t_s,stamp_s,x,y,yaw,vx,wz\n9,9.0,0,0,0,0,0\n9.1,9.0,0,0,0,0,0\n");
  EXPECT_NE(error().find("odom.csv:3: stamp_s 9.0 not after"), std::string::npos) << error();
}

TEST_F(TrackingDatasetTest, BadOdometryRow) {
  write("odom.csv", "t_s,stamp_s,x,y,yaw,vx,wz\n9,9.0,0,nan,0,0,0\n");
  EXPECT_NE(error().find("odom.csv:2: y = 'nan': not a finite number"), std::string::npos) << error();
  write("odom.csv", "t_s,stamp_s,x,y,yaw,vx,wz\n9,9.0,0,0,0,0\n");
  EXPECT_NE(error().find("odom.csv:2: 6 columns, expected 7"), std::string::npos) << error();
}

TEST_F(TrackingDatasetTest, ScanIndexOutOfRange) {
  write("people_gt.csv", "t_s,id,x,y,frame,scan_index\n0,1,1,1,laser,0\n0,1,1,1,laser,3\n");
  EXPECT_NE(error().find("people_gt.csv:3: scan_index = '3': must be a scan row in [0, 3)"), std::string::npos)
      << error();
  write("people_gt.csv", "t_s,id,x,y,frame,scan_index\n");
  write("annotated_scans.csv", "scan_index\n-1\n");
  EXPECT_NE(error().find("annotated_scans.csv:2: scan_index = '-1'"), std::string::npos) << error();
}

TEST_F(TrackingDatasetTest, UnknownAnnotationFrame) {
  write("people_gt.csv", "t_s,id,x,y,frame,scan_index\n0,1,1,1,odom,0\n");
  EXPECT_NE(error().find("people_gt.csv:2: frame 'odom' unknown: annotations must be in the laser frame 'laser'"),
            std::string::npos)
      << error();
}

TEST_F(TrackingDatasetTest, DuplicateIdInOneScanAndUnlistedAnnotatedScan) {
  write("people_gt.csv", "t_s,id,x,y,frame,scan_index\n0,1,1,1,laser,0\n0,1,2,1,laser,0\n");
  EXPECT_NE(error().find("people_gt.csv:3: id 1 appears twice in scan 0"), std::string::npos) << error();
  write("people_gt.csv", "t_s,id,x,y,frame,scan_index\n0,1,1,1,laser,1\n");
  write("annotated_scans.csv", "scan_index\n0\n");
  EXPECT_NE(error().find("scan 1 has people_gt rows but is not listed"), std::string::npos) << error();
}

TEST_F(TrackingDatasetTest, BadFramesRow) {
  write("frames.txt", "parent child x y z qx qy qz qw roll pitch yaw\nbase_link laser 0.5 0 0 0 0 0 1 0 0\n");
  EXPECT_NE(error().find("frames.txt:2: 11 fields, expected 12"), std::string::npos) << error();
}

// A recording without any transform (demo_stationary_simple_environment) ships a
// frames.txt of comments only: no mount, a note, no error. A data row without
// the header is still an error.
TEST_F(TrackingDatasetTest, FramesOfCommentsOnlyMeanNoTransforms) {
  write("frames.txt", "# coordinate frames\n# this bag contains no /tf messages\n");
  const TrackingDataset d = load_tracking_dataset(dir_);
  EXPECT_FALSE(d.has_mount);
  EXPECT_TRUE(std::any_of(d.notes.begin(), d.notes.end(),
                          [](const std::string& n) { return n.find("frames.txt: no transforms") != std::string::npos; }));
  write("frames.txt", "# comment\nbase_link laser 0.5 0 0 0 0 0 1 0 0 0\n");
  EXPECT_NE(error().find("frames.txt:2: expected the header"), std::string::npos) << error();
}

TEST_F(TrackingDatasetTest, UnregisteredMapIsNotUsed) {
  write("odom.csv", "t_s,stamp_s,x,y,yaw,vx,wz\n9,9.0,0,0,0,0,0\n11,11.0,0,0,0,0,0\n");
  write("map.yaml", "image: map.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n"
                    "free_thresh: 0.196\n");
  const TrackingDataset d = load_tracking_dataset(dir_);
  EXPECT_FALSE(d.map);
  EXPECT_EQ(d.map_file.filename(), "map.yaml");
}

}  // namespace
}  // namespace carenav::eval
