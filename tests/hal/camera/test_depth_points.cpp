// Depth → base_link points on synthetic images: a wall, a floor, invalid pixels,
// decimation, range and band limits, buffer overflow, no allocation.
#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "carenav/estimation/obstacles/depth_points.hpp"

namespace carenav::estimation {
namespace {

constexpr int kW = 64, kH = 48;

DepthFrame frame_filled(std::uint16_t mm) {
  DepthFrame f;
  f.allocate(kW, kH);
  f.intrinsics = {60.0, 60.0, 31.5, 23.5};
  std::fill(f.depth_mm.begin(), f.depth_mm.end(), mm);
  return f;
}

DepthPointsConfig level_camera() {
  DepthPointsConfig c;
  c.X_base_depth = {0.2, 0.0, 0.5, 0.0, 0.0, 0.0};  // 0.5 m up, looking straight ahead
  c.stride = 1;
  c.range_min = 0.1;
  c.range_max = 6.0;
  c.z_min = -1.0;  // the synthetic wall reaches below the floor; floor tests set their own band
  c.z_max = 2.0;
  return c;
}

TEST(DepthPoints, WallAheadGivesPointsAtItsDistance) {
  const DepthFrame f = frame_filled(2000);  // a wall 2 m in front of the camera
  DepthPointCloud cloud(level_camera());
  std::vector<Eigen::Vector3f> pts(cloud.max_points(kW, kH));
  const DepthPointsStats st = cloud.convert(f, pts);
  ASSERT_FALSE(st.bad_frame);
  EXPECT_EQ(st.points, static_cast<std::size_t>(kW * kH));
  EXPECT_EQ(st.invalid + st.out_of_range + st.out_of_band + st.overflow, 0u);
  float ymin = 1e9f, ymax = -1e9f, zmin = 1e9f, zmax = -1e9f;
  for (std::size_t i = 0; i < st.points; ++i) {
    EXPECT_NEAR(pts[i].x(), 2.2f, 1e-5f);  // 0.2 m mount offset + 2 m
    ymin = std::min(ymin, pts[i].y());
    ymax = std::max(ymax, pts[i].y());
    zmin = std::min(zmin, pts[i].z());
    zmax = std::max(zmax, pts[i].z());
  }
  // Image left (u = 0) is +y (left of the robot); top (v = 0) is up.
  EXPECT_NEAR(ymax, 2.0 * 31.5 / 60.0, 1e-5);
  EXPECT_NEAR(ymin, -2.0 * 31.5 / 60.0, 1e-5);
  EXPECT_NEAR(zmax, 0.5 + 2.0 * 23.5 / 60.0, 1e-5);
  EXPECT_NEAR(zmin, 0.5 - 2.0 * 23.5 / 60.0, 1e-5);
  EXPECT_GT(pts[0].y(), 0.0f);  // pixel (0, 0)
  EXPECT_GT(pts[0].z(), 0.5f);
}

TEST(DepthPoints, FloorIsDroppedByTheHeightBand) {
  // A camera 0.8 m up pitched 0.6 rad down sees only floor: render the floor's depth per pixel.
  DepthPointsConfig c = level_camera();
  c.X_base_depth = {0.0, 0.0, 0.8, 0.0, 0.6, 0.0};
  c.z_min = 0.05;
  DepthFrame f = frame_filled(0);
  const double h = 0.8, pitch = 0.6;
  int rendered = 0;
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      // Ray in body frame for optical direction (rx, ry, 1): forward 1, left −rx, up −ry; pitch down.
      const double ry = (v - f.intrinsics.cy) / f.intrinsics.fy;
      const double down = std::sin(pitch) * 1.0 + std::cos(pitch) * ry;  // descent per unit depth
      if (down <= 0.01) continue;
      const double z = h / down;
      if (z > 6.0) continue;
      f.depth_mm[static_cast<std::size_t>(v * kW + u)] = static_cast<std::uint16_t>(std::lround(z * 1000.0));
      ++rendered;
    }
  }
  ASSERT_GT(rendered, kW * kH / 2);
  DepthPointCloud cloud(c);
  std::vector<Eigen::Vector3f> pts(cloud.max_points(kW, kH));
  const DepthPointsStats st = cloud.convert(f, pts);
  EXPECT_EQ(st.points, 0u);
  EXPECT_EQ(st.out_of_band, static_cast<std::size_t>(rendered));
  EXPECT_EQ(st.invalid, static_cast<std::size_t>(kW * kH - rendered));

  // The same floor with the band opened below the floor comes back at z ≈ 0 (mm rounding).
  c.z_min = -0.05;
  DepthPointCloud open_band(c);
  const DepthPointsStats st2 = open_band.convert(f, pts);
  ASSERT_EQ(st2.points, static_cast<std::size_t>(rendered));
  for (std::size_t i = 0; i < st2.points; ++i) EXPECT_NEAR(pts[i].z(), 0.0f, 0.01f) << i;
}

TEST(DepthPoints, ObstacleAboveTheFloorIsKeptAndCeilingDropped) {
  DepthPointsConfig c = level_camera();
  c.z_max = 1.0;
  DepthFrame f = frame_filled(1500);
  DepthPointCloud cloud(c);
  std::vector<Eigen::Vector3f> pts(cloud.max_points(kW, kH));
  const DepthPointsStats st = cloud.convert(f, pts);
  // z = 0.5 + 1.5 (cy − v)/60 > 1.0 ⇔ v < cy − 20 = 3.5: rows 0..3 are "ceiling".
  EXPECT_EQ(st.out_of_band, static_cast<std::size_t>(4 * kW));
  EXPECT_EQ(st.points, static_cast<std::size_t>((kH - 4) * kW));
}

TEST(DepthPoints, InvalidAndOutOfRangeAreCountedAndStrideDecimates) {
  DepthPointsConfig c = level_camera();
  c.stride = 4;
  c.range_min = 0.5;
  c.range_max = 3.0;
  DepthFrame f = frame_filled(2000);
  f.depth_mm[0] = 0;                 // sampled (0, 0): invalid
  f.depth_mm[4] = 400;               // sampled (4, 0): too near
  f.depth_mm[8] = 3500;              // sampled (8, 0): too far
  f.depth_mm[1] = 0;                 // not sampled at stride 4
  DepthPointCloud cloud(c);
  ASSERT_EQ(cloud.max_points(kW, kH), static_cast<std::size_t>(16 * 12));
  std::vector<Eigen::Vector3f> pts(cloud.max_points(kW, kH));
  const DepthPointsStats st = cloud.convert(f, pts);
  EXPECT_EQ(st.invalid, 1u);
  EXPECT_EQ(st.out_of_range, 2u);
  EXPECT_EQ(st.points, 16u * 12u - 3u);
}

TEST(DepthPoints, FullBufferCountsOverflow) {
  const DepthFrame f = frame_filled(2000);
  DepthPointCloud cloud(level_camera());
  std::vector<Eigen::Vector3f> pts(100);
  const DepthPointsStats st = cloud.convert(f, pts);
  EXPECT_EQ(st.points, 100u);
  EXPECT_EQ(st.overflow, static_cast<std::size_t>(kW * kH - 100));
}

TEST(DepthPoints, BadFramesAreRejected) {
  DepthPointCloud cloud(level_camera());
  std::vector<Eigen::Vector3f> pts(16);
  DepthFrame no_k = frame_filled(1000);
  no_k.intrinsics = {};
  EXPECT_TRUE(cloud.convert(no_k, pts).bad_frame);
  DepthFrame short_data = frame_filled(1000);
  short_data.width = kW + 1;  // header does not match the pixels
  EXPECT_TRUE(cloud.convert(short_data, pts).bad_frame);
  DepthFrame nan_k = frame_filled(1000);
  nan_k.intrinsics.cx = std::nan("");
  EXPECT_TRUE(cloud.convert(nan_k, pts).bad_frame);
}

TEST(DepthPoints, YawedMountRotatesPoints) {
  DepthPointsConfig c = level_camera();
  c.X_base_depth = {0.0, 0.0, 0.5, 0.0, 0.0, M_PI / 2};  // looking left
  DepthFrame f = frame_filled(0);
  f.depth_mm[static_cast<std::size_t>(23 * kW + 31)] = 1000;  // near the principal point
  DepthPointCloud cloud(c);
  std::vector<Eigen::Vector3f> pts(4);
  const DepthPointsStats st = cloud.convert(f, pts);
  ASSERT_EQ(st.points, 1u);
  EXPECT_NEAR(pts[0].y(), 1.0f, 1e-5f);
  EXPECT_NEAR(pts[0].x(), -0.5f / 60.0f, 1e-5f);  // u = 31 is 0.5 px right of cx → toward −y_cam → +x_base
}

TEST(DepthPoints, ConvertDoesNotAllocate) {
  const DepthFrame f = frame_filled(2000);
  DepthPointCloud cloud(level_camera());
  std::vector<Eigen::Vector3f> pts(cloud.max_points(kW, kH));
  carenav::testing::AllocationScope scope;
  const DepthPointsStats st = cloud.convert(f, pts);
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_GT(st.points, 0u);
}

TEST(DepthPoints, ConfigValidation) {
  DepthPointsConfig c;
  c.stride = 0;
  c.range_max = 0.1;  // < range_min
  c.z_max = c.z_min;
  Validator v("depth");
  c.validate(v);
  ASSERT_EQ(v.issues().size(), 3u);
  EXPECT_EQ(v.issues()[0].key, "depth.stride");
  EXPECT_EQ(v.issues()[1].key, "depth.range_max");
  EXPECT_EQ(v.issues()[2].key, "depth.z_max");
}

}  // namespace
}  // namespace carenav::estimation
