#include "carenav/hal/map/map_file.hpp"

#include <algorithm>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "test_helpers.hpp"

namespace carenav::hal {
namespace {

using test::expect_config_error;
using test::temp_dir;
using test::write_file;

std::string pgm_p5(int w, int h, const std::string& pixels) {
  return "P5\n" + std::to_string(w) + " " + std::to_string(h) + "\n255\n" + pixels;
}

std::string bytes(std::initializer_list<int> v) {
  std::string s;
  for (int x : v) s.push_back(static_cast<char>(static_cast<unsigned char>(x)));
  return s;
}

const std::string kYamlTail = "resolution: 0.05\norigin: [0.0, 0.0, 0.0]\n";

class MapFileTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = temp_dir(); }
  /// Writes map.yaml with `yaml` and, if given, map.pgm with `pgm`.
  std::filesystem::path write(const std::string& yaml, const std::string& pgm = {}) {
    if (!pgm.empty()) write_file(dir_ / "map.pgm", pgm);
    write_file(dir_ / "map.yaml", yaml);
    return dir_ / "map.yaml";
  }
  std::filesystem::path dir_;
};

TEST_F(MapFileTest, RoundTripKeepsCellsAndGeometry) {
  OccupancyGrid g;
  g.geometry = {0.1, -1.5, 2.25, 7, 5};
  g.cells.resize(g.geometry.size());
  for (std::size_t i = 0; i < g.cells.size(); ++i) {
    const std::int8_t values[3] = {kCellFree, kCellOccupied, kCellUnknown};
    g.cells[i] = values[(i * 7 + i / 3) % 3];
  }
  save_map_server(g, dir_ / "saved.yaml");
  ASSERT_TRUE(std::filesystem::exists(dir_ / "saved.pgm"));
  const OccupancyGrid back = load_map_server(dir_ / "saved.yaml");
  EXPECT_EQ(back.geometry.width, 7);
  EXPECT_EQ(back.geometry.height, 5);
  EXPECT_EQ(back.geometry.resolution, 0.1);
  EXPECT_EQ(back.geometry.origin_x, -1.5);
  EXPECT_EQ(back.geometry.origin_y, 2.25);
  EXPECT_EQ(back.cells, g.cells);
}

TEST_F(MapFileTest, SaveWritesMapSaverPixelValues) {
  OccupancyGrid g;
  g.geometry = {0.05, 0.0, 0.0, 3, 1};
  g.cells = {kCellFree, kCellOccupied, kCellUnknown};
  save_map_server(g, dir_ / "m.yaml");
  const cv::Mat img = cv::imread((dir_ / "m.pgm").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(img.cols, 3);
  EXPECT_EQ(img.at<std::uint8_t>(0, 0), 254);
  EXPECT_EQ(img.at<std::uint8_t>(0, 1), 0);
  EXPECT_EQ(img.at<std::uint8_t>(0, 2), 205);
}

TEST_F(MapFileTest, TopImageRowIsLargestY) {
  // 3 x 2 image: only the top-left pixel is black.
  const auto yaml = write("image: map.pgm\nresolution: 0.5\norigin: [10.0, -4.0, 0.0]\n",
                          pgm_p5(3, 2, bytes({0, 254, 254, 254, 254, 254})));
  const OccupancyGrid g = load_map_server(yaml);
  ASSERT_EQ(g.geometry.height, 2);
  EXPECT_EQ(g.at(0, 1), kCellOccupied);  // cy = 1 is the largest y
  EXPECT_EQ(g.at(0, 0), kCellFree);
  const Eigen::Vector2i c = g.geometry.cell(10.25, -3.25);  // centre of the top-left pixel in the world
  EXPECT_EQ(c, Eigen::Vector2i(0, 1));
  EXPECT_EQ(g.geometry.origin_x, 10.0);
  EXPECT_EQ(g.geometry.origin_y, -4.0);
}

TEST_F(MapFileTest, AsciiPgmLoads) {
  const auto yaml = write("image: map.pgm\n" + kYamlTail, "P2\n2 1\n255\n0 255\n");
  const OccupancyGrid g = load_map_server(yaml);
  EXPECT_EQ(g.at(0, 0), kCellOccupied);
  EXPECT_EQ(g.at(1, 0), kCellFree);
}

TEST_F(MapFileTest, DefaultThresholdsClassifyLikeMapServer) {
  // p = (255 - v) / 255: v <= 89 → p > 0.65 occupied; v >= 206 → p < 0.196 free.
  const auto yaml = write("image: map.pgm\n" + kYamlTail,
                          pgm_p5(9, 1, bytes({0, 88, 89, 90, 204, 205, 206, 254, 255})));
  const OccupancyGrid g = load_map_server(yaml);
  const std::vector<std::int8_t> expected = {100, 100, 100, -1, -1, -1, 0, 0, 0};
  EXPECT_EQ(g.cells, expected);
}

TEST_F(MapFileTest, CustomThresholds) {
  const auto yaml = write("image: map.pgm\n" + kYamlTail + "occupied_thresh: 0.5\nfree_thresh: 0.4\n",
                          pgm_p5(4, 1, bytes({127, 128, 153, 154})));
  const OccupancyGrid g = load_map_server(yaml);
  const std::vector<std::int8_t> expected = {100, -1, -1, 0};
  EXPECT_EQ(g.cells, expected);
}

TEST_F(MapFileTest, NegateSwapsBlackAndWhite) {
  const auto yaml = write("image: map.pgm\n" + kYamlTail + "negate: 1\n",
                          pgm_p5(4, 1, bytes({0, 88, 205, 254})));
  const OccupancyGrid g = load_map_server(yaml);
  const std::vector<std::int8_t> expected = {0, -1, 100, 100};
  EXPECT_EQ(g.cells, expected);
  const auto yaml_bool = write("image: map.pgm\n" + kYamlTail + "negate: true\n");
  EXPECT_EQ(load_map_server(yaml_bool).cells, expected);
}

TEST_F(MapFileTest, ColourPngUsesChannelMean) {
  cv::Mat img(1, 2, CV_8UC3);
  img.at<cv::Vec3b>(0, 0) = {0, 0, 60};       // mean 20 → occupied
  img.at<cv::Vec3b>(0, 1) = {255, 255, 240};  // mean 250 → free
  ASSERT_TRUE(cv::imwrite((dir_ / "map.png").string(), img));
  const auto yaml = write("image: map.png\n" + kYamlTail);
  const OccupancyGrid g = load_map_server(yaml);
  const std::vector<std::int8_t> expected = {100, 0};
  EXPECT_EQ(g.cells, expected);
}

TEST_F(MapFileTest, MissingYamlFile) {
  const auto p = (dir_ / "nope.yaml").string();
  expect_config_error([&] { load_map_server(p); }, {p, "not found"});
}

TEST_F(MapFileTest, YamlSyntaxErrorNamesLine) {
  const auto yaml = write("image: map.pgm\nresolution: 0.05\norigin: [0.0, 0.0\nnegate: 0\n");
  expect_config_error([&] { load_map_server(yaml); }, {yaml.string() + ":", "YAML syntax error"});
}

TEST_F(MapFileTest, MissingKeys) {
  expect_config_error([&] { load_map_server(write(kYamlTail)); }, {"map.yaml", "image = (missing)", "required"});
  expect_config_error([&] { load_map_server(write("image: map.pgm\norigin: [0, 0, 0]\n")); },
                      {"resolution = (missing)", "required"});
  expect_config_error([&] { load_map_server(write("image: map.pgm\nresolution: 0.05\n")); },
                      {"origin = (missing)", "required"});
}

TEST_F(MapFileTest, WrongTypesAndValues) {
  expect_config_error([&] { load_map_server(write("image: map.pgm\nresolution: abc\norigin: [0, 0, 0]\n")); },
                      {"map.yaml:2", "resolution = abc", "must be a number"});
  expect_config_error([&] { load_map_server(write("image: map.pgm\nresolution: -0.05\norigin: [0, 0, 0]\n")); },
                      {"resolution = -0.05", "must be > 0"});
  expect_config_error([&] { load_map_server(write("image: map.pgm\nresolution: 0.05\norigin: [1, 2]\n")); },
                      {"origin = ", "sequence of 3 numbers"});
  expect_config_error([&] { load_map_server(write("image: map.pgm\nresolution: 0.05\norigin: [1, x, 0]\n")); },
                      {"origin[1] = x", "must be a number"});
  expect_config_error([&] { load_map_server(write("image: [a]\n" + kYamlTail)); },
                      {"image = (a sequence)", "non-empty file name"});
  expect_config_error([&] { load_map_server(write("image: map.pgm\n" + kYamlTail + "negate: 2\n")); },
                      {"negate = 2", "must be 0, 1, true or false"});
}

TEST_F(MapFileTest, RotatedOriginIsRejected) {
  expect_config_error([&] { load_map_server(write("image: map.pgm\nresolution: 0.05\norigin: [0, 0, 0.5]\n")); },
                      {"origin[2] = 0.5", "yaw != 0", "not supported"});
}

TEST_F(MapFileTest, ThresholdRules) {
  expect_config_error([&] { load_map_server(write("image: map.pgm\n" + kYamlTail + "occupied_thresh: 1.5\n")); },
                      {"occupied_thresh = 1.5", "must be in [0, 1]"});
  expect_config_error([&] { load_map_server(write("image: map.pgm\n" + kYamlTail + "free_thresh: -0.1\n")); },
                      {"free_thresh = -0.1", "must be in [0, 1]"});
  expect_config_error(
      [&] { load_map_server(write("image: map.pgm\n" + kYamlTail + "occupied_thresh: 0.6\nfree_thresh: 0.7\n")); },
      {"free_thresh = 0.7", "must be < occupied_thresh (0.6)"});
}

TEST_F(MapFileTest, UnsupportedModeAndUnknownKey) {
  expect_config_error([&] { load_map_server(write("image: map.pgm\n" + kYamlTail + "mode: scale\n")); },
                      {"mode = scale", "only 'trinary'"});
  expect_config_error([&] { load_map_server(write("image: map.pgm\n" + kYamlTail + "free_thres: 0.2\n")); },
                      {"free_thres = 0.2", "unknown key"});
}

TEST_F(MapFileTest, BadImages) {
  const std::string yaml_text = "image: map.pgm\n" + kYamlTail;
  expect_config_error([&] { load_map_server(write(yaml_text)); }, {"image = ", "map.pgm", "image file not found"});
  write_file(dir_ / "map.pgm", "this is not an image");
  expect_config_error([&] { load_map_server(write(yaml_text)); }, {"image = ", "cannot be decoded"});
  write_file(dir_ / "map.pgm", "");
  expect_config_error([&] { load_map_server(write(yaml_text)); }, {"image = ", "cannot be decoded"});
  write_file(dir_ / "map.pgm", "P5\n1 1\n65535\n" + bytes({1, 2}));
  expect_config_error([&] { load_map_server(write(yaml_text)); }, {"image = ", "8-bit"});
}

TEST_F(MapFileTest, SaveRejectsInconsistentGrid) {
  OccupancyGrid g;
  g.geometry = {0.05, 0.0, 0.0, 3, 3};
  g.cells.assign(4, kCellFree);
  expect_config_error([&] { save_map_server(g, dir_ / "bad.yaml"); }, {"cells.size() = 4", "width * height"});
}

TEST(MapFileSharedData, WillowFullMatchesTheDocumentedStatistics) {
  const std::filesystem::path yaml = std::filesystem::path(CARENAV_SHARED_DATA_DIR) / "maps/willow-full.yaml";
  if (!std::filesystem::exists(yaml)) GTEST_SKIP() << "shared data not found: " << yaml;
  const OccupancyGrid g = load_map_server(yaml);
  EXPECT_EQ(g.geometry.width, 584);
  EXPECT_EQ(g.geometry.height, 526);
  EXPECT_EQ(g.geometry.resolution, 0.1);
  const double n = static_cast<double>(g.cells.size());
  const auto count = [&](std::int8_t v) { return static_cast<double>(std::count(g.cells.begin(), g.cells.end(), v)) / n; };
  // /work/shared/data/README.md §4: 2.3 % occupied, 43.9 % free, 53.9 % unknown.
  EXPECT_NEAR(count(kCellOccupied), 0.023, 0.0006);
  EXPECT_NEAR(count(kCellFree), 0.439, 0.0006);
  EXPECT_NEAR(count(kCellUnknown), 0.539, 0.0006);
}

TEST(MapFileShipped, WardMapLoads) {
  const OccupancyGrid g = load_map_server(std::filesystem::path(CARENAV_SOURCE_DIR) / "config/maps/ward.yaml");
  EXPECT_EQ(g.geometry.width, 800);
  EXPECT_EQ(g.geometry.height, 400);
  EXPECT_EQ(g.geometry.resolution, 0.05);
  EXPECT_EQ(g.at(g.geometry.cell(5.0, 10.0).x(), g.geometry.cell(5.0, 10.0).y()), kCellFree);  // corridor
  EXPECT_EQ(g.at(g.geometry.cell(5.0, 11.3).x(), g.geometry.cell(5.0, 11.3).y()), kCellOccupied);  // its north wall
}

}  // namespace
}  // namespace carenav::hal
