// Foxglove schemas and message builders: every builder's JSON is checked against
// its schema (required keys, types, enum constants, recursively).
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "carenav/hal/log/foxglove_messages.hpp"
#include "carenav/hal/log/foxglove_schemas.hpp"

namespace carenav::hal::foxglove {
namespace {

using nlohmann::json;

// A small JSON Schema checker for the subset Foxglove's schemas use.
void check(const json& value, const json& schema, const std::string& path, std::vector<std::string>& errors) {
  if (schema.contains("oneOf")) {
    bool match = false;
    for (const auto& alt : schema["oneOf"]) match = match || (alt.contains("const") && value == alt["const"]);
    if (!match) errors.push_back(path + ": " + value.dump() + " is none of the enum constants");
    return;
  }
  const std::string type = schema.value("type", "");
  const bool type_ok = (type == "object" && value.is_object()) || (type == "array" && value.is_array()) ||
                       (type == "string" && value.is_string()) || (type == "boolean" && value.is_boolean()) ||
                       (type == "integer" && value.is_number_integer()) ||
                       (type == "number" && value.is_number());
  if (!type_ok) {
    errors.push_back(path + ": expected " + type + ", got " + value.dump());
    return;
  }
  if (schema.contains("minimum") && value.is_number() && value.get<double>() < schema["minimum"].get<double>()) {
    errors.push_back(path + ": below minimum");
  }
  if (schema.contains("maximum") && value.is_number() && value.get<double>() > schema["maximum"].get<double>()) {
    errors.push_back(path + ": above maximum");
  }
  if (type == "object") {
    for (const auto& key : schema.value("required", json::array())) {
      if (!value.contains(key.get<std::string>())) errors.push_back(path + ": missing required " + key.get<std::string>());
    }
    for (const auto& [key, v] : value.items()) {
      if (!schema["properties"].contains(key)) {
        errors.push_back(path + ": unknown field " + key);
        continue;
      }
      check(v, schema["properties"][key], path + "." + key, errors);
    }
  }
  if (type == "array") {
    for (std::size_t i = 0; i < value.size(); ++i) check(value[i], schema["items"], path + "[" + std::to_string(i) + "]", errors);
  }
}

void expect_valid(Schema s, const std::string& message) {
  const json schema = json::parse(schema_json(s));
  const json value = json::parse(message);
  std::vector<std::string> errors;
  check(value, schema, std::string(schema_name(s)), errors);
  std::string all;
  for (const auto& e : errors) all += e + "\n";
  EXPECT_TRUE(errors.empty()) << all;
}

TEST(FoxgloveSchemas, NamesTitlesAndFields) {
  for (const Schema s : kAllSchemas) {
    const json j = json::parse(schema_json(s));
    EXPECT_EQ(j["title"], schema_name(s));
    EXPECT_EQ(j["type"], "object");
    EXPECT_FALSE(j["required"].empty());
  }
  // Field names as in Foxglove's schemas/jsonschema files.
  const json scan = json::parse(schema_json(Schema::kLaserScan));
  for (const char* k : {"timestamp", "frame_id", "pose", "start_angle", "end_angle", "ranges", "intensities"}) {
    EXPECT_TRUE(scan["properties"].contains(k)) << k;
  }
  EXPECT_EQ(scan["properties"]["timestamp"]["properties"]["nsec"]["maximum"], 999999999);
  const json grid = json::parse(schema_json(Schema::kGrid));
  EXPECT_EQ(grid["properties"]["data"]["contentEncoding"], "base64");
  const json tf = json::parse(schema_json(Schema::kFrameTransform));
  for (const char* k : {"parent_frame_id", "child_frame_id", "translation", "rotation"}) {
    EXPECT_TRUE(tf["properties"].contains(k)) << k;
  }
  const json scene = json::parse(schema_json(Schema::kSceneUpdate));
  const json& entity = scene["properties"]["entities"]["items"];
  EXPECT_EQ(entity["title"], "foxglove.SceneEntity");
  for (const char* k : {"arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"}) {
    EXPECT_TRUE(entity["properties"].contains(k)) << k;
  }
  // The checker itself catches a missing key and a wrong type.
  std::vector<std::string> errors;
  check(json{{"timestamp", {{"sec", 1}}}}, json::parse(schema_json(Schema::kLog)), "Log", errors);
  EXPECT_GE(errors.size(), 5u);
}

TEST(FoxgloveMessages, LaserScan) {
  LaserScan scan;
  scan.stamp = 12 * kNsPerSecond + 345;
  scan.angle_min = -1.0f;
  scan.angle_increment = 0.5f;
  scan.range_min = 0.1f;
  scan.range_max = 10.0f;
  scan.ranges = {1.0f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), 20.0f, 2.5f};
  const std::string s = laser_scan(scan, "laser");
  expect_valid(Schema::kLaserScan, s);
  const json j = json::parse(s);
  EXPECT_EQ(j["timestamp"]["sec"], 12);
  EXPECT_EQ(j["timestamp"]["nsec"], 345);
  EXPECT_DOUBLE_EQ(j["end_angle"].get<double>(), 1.0);
  EXPECT_EQ(j["ranges"], json({1.0, 0.0, 0.0, 0.0, 2.5}));
}

TEST(FoxgloveMessages, TransformsAndPoses) {
  const Pose2 p{1.0, -2.0, M_PI / 2};
  const std::string tf = frame_transform(5, "map", "base_link", p);
  expect_valid(Schema::kFrameTransform, tf);
  const json j = json::parse(tf);
  EXPECT_NEAR(j["rotation"]["z"].get<double>(), std::sin(M_PI / 4), 1e-12);
  EXPECT_NEAR(j["rotation"]["w"].get<double>(), std::cos(M_PI / 4), 1e-12);
  EXPECT_EQ(j["translation"]["y"], -2.0);
  expect_valid(Schema::kPoseInFrame, pose_in_frame(5, "map", p));
  EXPECT_EQ(json::parse(pose_in_frame(-7, "map", p))["timestamp"]["sec"], 0) << "negative times clamp to 0";
}

TEST(FoxgloveMessages, PeopleScene) {
  std::vector<PersonEstimate> people(2);
  people[0].id = 7;
  people[0].p_map = {3.0, 4.0};
  people[0].cov.topLeftCorner<2, 2>() << 0.09, 0.0, 0.0, 0.01;  // sigma 0.3 along x, 0.1 along y
  people[1].id = 9;
  const std::string s = people_scene(10, "map", people);
  expect_valid(Schema::kSceneUpdate, s);
  const json j = json::parse(s);
  ASSERT_EQ(j["entities"].size(), 2u);
  EXPECT_EQ(j["deletions"][0]["type"], 1);
  const json& e = j["entities"][0];
  EXPECT_EQ(e["id"], "person/7");
  EXPECT_EQ(e["texts"][0]["text"], "7");
  people[1].p_standing = 0.786;  // the tracker's standing mode
  EXPECT_EQ(json::parse(people_scene(10, "map", people))["entities"][1]["texts"][0]["text"], "9 standing 0.79");
  ASSERT_EQ(e["cylinders"].size(), 2u);
  const json& ellipse = e["cylinders"][1];
  EXPECT_NEAR(ellipse["size"]["x"].get<double>(), 2 * 2 * 0.3, 1e-9);  // 2-sigma half axes, diameter
  EXPECT_NEAR(ellipse["size"]["y"].get<double>(), 2 * 2 * 0.1, 1e-9);
  EXPECT_NEAR(std::abs(ellipse["pose"]["orientation"]["z"].get<double>()), 0.0, 1e-9) << "major axis along x";
  expect_valid(Schema::kSceneUpdate, people_scene(10, "map", {}));
}

TEST(FoxgloveMessages, GaussiansScene) {
  std::vector<GaussianMarker> m(2);
  m[0] = {1.0, 2.0, 0.0, 0.0, 0.04};  // sigma 0.2 along y only
  m[1] = {-1.0, 0.5, 0.01, 0.0, 0.01};
  const std::string s = gaussians_scene(10, "map", "clusters", m);
  expect_valid(Schema::kSceneUpdate, s);
  const json j = json::parse(s);
  EXPECT_EQ(j["deletions"][0]["type"], 1);
  ASSERT_EQ(j["entities"].size(), 1u);
  const json& e = j["entities"][0];
  EXPECT_EQ(e["id"], "clusters");
  ASSERT_EQ(e["spheres"].size(), 2u);
  EXPECT_EQ(e["spheres"][0]["pose"]["position"]["y"], 2.0);
  ASSERT_EQ(e["cylinders"].size(), 2u);
  const json& ellipse = e["cylinders"][0];
  EXPECT_NEAR(ellipse["size"]["x"].get<double>(), 2 * 2 * 0.2, 1e-9) << "major axis first";
  EXPECT_NEAR(ellipse["size"]["y"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(std::abs(ellipse["pose"]["orientation"]["z"].get<double>()), std::sin(M_PI / 4), 1e-9) << "along y";
  MarkerStyle points_only;
  points_only.ellipses = false;
  const json p = json::parse(gaussians_scene(10, "map", "legs", m, points_only));
  EXPECT_TRUE(p["entities"][0]["cylinders"].empty());
  // Nothing detected: the update still clears the previous markers.
  const std::string empty = gaussians_scene(10, "map", "legs", {});
  expect_valid(Schema::kSceneUpdate, empty);
  EXPECT_TRUE(json::parse(empty)["entities"][0]["spheres"].empty());
  // A broken covariance draws a point-sized ellipse, never NaN (JSON has none).
  m[0].cxx = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(gaussians_scene(10, "map", "x", m).find("null"), std::string::npos);
}

TEST(FoxgloveMessages, Paths) {
  std::vector<ScenePath> paths(2);
  paths[0].id = "global_path";
  paths[0].points = {{0, 0}, {1, 0}, {1, 1}};
  paths[1].id = "dwa/best";
  paths[1].color = {0, 1, 0, 1};
  const std::string s = paths_scene(1, "map", paths);
  expect_valid(Schema::kSceneUpdate, s);
  const json j = json::parse(s);
  EXPECT_EQ(j["entities"][0]["lines"][0]["points"].size(), 3u);
  EXPECT_EQ(j["entities"][0]["lines"][0]["type"], 0);
  EXPECT_TRUE(json::parse(paths_scene(1, "map", paths, false))["deletions"].empty());
}

TEST(FoxgloveMessages, GridsAndBase64) {
  EXPECT_EQ(base64_encode({}), "");
  const std::uint8_t man[] = {'M', 'a', 'n'};
  EXPECT_EQ(base64_encode(man), "TWFu");
  EXPECT_EQ(base64_encode(std::span(man, 2)), "TWE=");
  EXPECT_EQ(base64_encode(std::span(man, 1)), "TQ==");

  OccupancyGrid map;
  map.geometry = {0.5, -1.0, 2.0, 3, 2};
  map.cells = {0, 100, -1, 50, 0, 0};
  const std::string s = occupancy_grid(3, "map", map);
  expect_valid(Schema::kGrid, s);
  const json j = json::parse(s);
  EXPECT_EQ(j["column_count"], 3);
  EXPECT_EQ(j["row_stride"], 3);
  EXPECT_EQ(j["fields"][0]["type"], 1);
  const std::uint8_t cells[] = {0, 100, 255, 50, 0, 0};
  EXPECT_EQ(j["data"], base64_encode(cells));
  EXPECT_EQ(j["pose"]["position"]["x"], -1.0);

  const std::vector<double> nf = {0.0, 1.0, 2.0, std::numeric_limits<double>::infinity(), 5.0, std::nan("")};
  const json n = json::parse(navigation_function_grid(3, "map", map.geometry, nf, 2.0));
  const std::uint8_t want[] = {0, 127, 254, 255, 254, 255};
  EXPECT_EQ(n["data"], base64_encode(want));
  EXPECT_THROW(grid(0, "map", map.geometry, std::span(want, 5)), std::invalid_argument);
  EXPECT_THROW(navigation_function_grid(0, "map", map.geometry, nf, 0.0), std::invalid_argument);
}

TEST(FoxgloveMessages, RawImageAndLog) {
  const std::uint8_t px[] = {1, 2, 3, 4};
  expect_valid(Schema::kRawImage, raw_image(1, "ir", 2, 2, "mono8", 2, px));
  const std::string s = log_entry(2, LogLevel::kWarning, "stuck: no progress for 10 s", "planner", "dwa.cpp", 42);
  expect_valid(Schema::kLog, s);
  EXPECT_EQ(json::parse(s)["level"], 3);
  // Invalid UTF-8 in an event text does not throw.
  EXPECT_NO_THROW(json::parse(log_entry(2, LogLevel::kError, "bad \xff byte")));
}

}  // namespace
}  // namespace carenav::hal::foxglove
