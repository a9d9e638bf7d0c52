#include "carenav/hal/log/foxglove_schemas.hpp"

#include <nlohmann/json.hpp>

namespace carenav::hal::foxglove {
namespace {

using nlohmann::json;

json type(const char* t, const char* description = nullptr) {
  json j = {{"type", t}};
  if (description != nullptr) j["description"] = description;
  return j;
}
json uint_(const char* description) {
  json j = type("integer", description);
  j["minimum"] = 0;
  return j;
}
json base64(const char* description) {
  json j = type("string", description);
  j["contentEncoding"] = "base64";
  return j;
}
// An object whose every property is required (see the header).
json object(const char* title, const char* description, json properties) {
  json required = json::array();
  for (const auto& [k, v] : properties.items()) required.push_back(k);
  json j = {{"type", "object"}, {"properties", std::move(properties)}, {"required", std::move(required)}};
  if (title != nullptr) j["title"] = title;
  if (description != nullptr) j["description"] = description;
  return j;
}
json array_of(json items, const char* description) {
  return {{"type", "array"}, {"items", std::move(items)}, {"description", description}};
}
json enumeration(const char* title, const char* description, std::initializer_list<const char*> names) {
  json one_of = json::array();
  int i = 0;
  for (const char* n : names) one_of.push_back({{"title", n}, {"const", i++}});
  return {{"title", title}, {"description", description}, {"oneOf", std::move(one_of)}};
}

json time(const char* description) {
  json nsec = uint_(nullptr);
  nsec["maximum"] = 999999999;
  json j = object(nullptr, description, {{"sec", uint_(nullptr)}, {"nsec", nsec}});
  j["title"] = "time";
  return j;
}
json duration(const char* description) {
  json nsec = uint_(nullptr);
  nsec["maximum"] = 999999999;
  json j = object(nullptr, description, {{"sec", type("integer")}, {"nsec", nsec}});
  j["title"] = "duration";
  return j;
}
json vector3(const char* description) {
  return object("foxglove.Vector3", description,
                {{"x", type("number", "x coordinate length")},
                 {"y", type("number", "y coordinate length")},
                 {"z", type("number", "z coordinate length")}});
}
json point3() {
  return object("foxglove.Point3", "A point representing a position in 3D space",
                {{"x", type("number", "x coordinate position")},
                 {"y", type("number", "y coordinate position")},
                 {"z", type("number", "z coordinate position")}});
}
json quaternion(const char* description) {
  return object("foxglove.Quaternion", description,
                {{"x", type("number", "x value")},
                 {"y", type("number", "y value")},
                 {"z", type("number", "z value")},
                 {"w", type("number", "w value")}});
}
json pose(const char* description) {
  return object("foxglove.Pose", description,
                {{"position", vector3("Point denoting position in 3D space")},
                 {"orientation", quaternion("Quaternion denoting orientation in 3D space")}});
}
json color(const char* description) {
  return object("foxglove.Color", description,
                {{"r", type("number", "Red value between 0 and 1")},
                 {"g", type("number", "Green value between 0 and 1")},
                 {"b", type("number", "Blue value between 0 and 1")},
                 {"a", type("number", "Alpha value between 0 and 1")}});
}
json indices() {
  json item = uint_(nullptr);
  return array_of(item, "Indices into the `points` and `colors` attribute arrays");
}

json laser_scan() {
  return object("foxglove.LaserScan", "A single scan from a planar laser range-finder",
                {{"timestamp", time("Timestamp of scan")},
                 {"frame_id", type("string", "Frame of reference")},
                 {"pose", pose("Origin of scan relative to frame of reference")},
                 {"start_angle", type("number", "Bearing of first point, in radians")},
                 {"end_angle", type("number", "Bearing of last point, in radians")},
                 {"ranges", array_of(type("number"), "Distance of detections from origin")},
                 {"intensities", array_of(type("number"), "Intensity of detections")}});
}

json frame_transform() {
  return object("foxglove.FrameTransform", "A transform between two reference frames in 3D space",
                {{"timestamp", time("Timestamp of transform")},
                 {"parent_frame_id", type("string", "Name of the parent frame")},
                 {"child_frame_id", type("string", "Name of the child frame")},
                 {"translation", vector3("Translation component of the transform")},
                 {"rotation", quaternion("Rotation component of the transform")}});
}

json pose_in_frame() {
  return object("foxglove.PoseInFrame", "A timestamped pose for an object or reference frame in 3D space",
                {{"timestamp", time("Timestamp of pose")},
                 {"frame_id", type("string", "Frame of reference for pose position and orientation")},
                 {"pose", pose("Pose in 3D space")}});
}

json scene_update() {
  const json deletion = object(
      "foxglove.SceneEntityDeletion", "Command to remove previously published entities",
      {{"timestamp", time("Timestamp of the deletion")},
       {"type", enumeration("foxglove.SceneEntityDeletionType", "Type of deletion action to perform",
                            {"MATCHING_ID", "ALL"})},
       {"id", type("string", "Identifier which must match if `type` is `MATCHING_ID`.")}});
  const json key_value = object("foxglove.KeyValuePair", "A key with its associated value",
                                {{"key", type("string", "Key")}, {"value", type("string", "Value")}});
  const json arrow = object("foxglove.ArrowPrimitive", "A primitive representing an arrow",
                            {{"pose", pose("Position of the arrow's tail and orientation of the arrow")},
                             {"shaft_length", type("number", "Length of the arrow shaft")},
                             {"shaft_diameter", type("number", "Diameter of the arrow shaft")},
                             {"head_length", type("number", "Length of the arrow head")},
                             {"head_diameter", type("number", "Diameter of the arrow head")},
                             {"color", color("Color of the arrow")}});
  const json cube = object("foxglove.CubePrimitive", "A primitive representing a cube or rectangular prism",
                           {{"pose", pose("Position of the center of the cube and orientation of the cube")},
                            {"size", vector3("Size of the cube along each axis")},
                            {"color", color("Color of the cube")}});
  const json sphere = object("foxglove.SpherePrimitive", "A primitive representing a sphere or ellipsoid",
                             {{"pose", pose("Position of the center of the sphere and orientation of the sphere")},
                              {"size", vector3("Size (diameter) of the sphere along each axis")},
                              {"color", color("Color of the sphere")}});
  const json cylinder = object(
      "foxglove.CylinderPrimitive", "A primitive representing a cylinder, elliptic cylinder, or truncated cone",
      {{"pose", pose("Position of the center of the cylinder and orientation of the cylinder")},
       {"size", vector3("Size of the cylinder's bounding box")},
       {"bottom_scale", type("number", "0-1, ratio of the diameter of the cylinder's bottom face")},
       {"top_scale", type("number", "0-1, ratio of the diameter of the cylinder's top face")},
       {"color", color("Color of the cylinder")}});
  const json line = object(
      "foxglove.LinePrimitive", "A primitive representing a series of points connected by lines",
      {{"type", enumeration("foxglove.LineType", "Drawing primitive to use for lines",
                            {"LINE_STRIP", "LINE_LOOP", "LINE_LIST"})},
       {"pose", pose("Origin of lines relative to reference frame")},
       {"thickness", type("number", "Line thickness")},
       {"scale_invariant", type("boolean", "Whether `thickness` is in screen pixels (true) or world units (false)")},
       {"points", array_of(point3(), "Points along the line")},
       {"color", color("Solid color to use for the whole line")},
       {"colors", array_of(color("A color in RGBA format"), "Per-point colors")},
       {"indices", indices()}});
  const json triangles = object(
      "foxglove.TriangleListPrimitive", "A primitive representing a set of triangles or a surface tiled by triangles",
      {{"pose", pose("Origin of triangles relative to reference frame")},
       {"points", array_of(point3(), "Vertices to use for triangles")},
       {"color", color("Solid color to use for the whole shape")},
       {"colors", array_of(color("A color in RGBA format"), "Per-vertex colors")},
       {"indices", indices()}});
  const json text = object(
      "foxglove.TextPrimitive", "A primitive representing a text label",
      {{"pose", pose("Position of the center of the text box and orientation of the text")},
       {"billboard", type("boolean", "Whether the text always faces the camera")},
       {"font_size", type("number", "Font size (height of one line of text)")},
       {"scale_invariant", type("boolean", "Whether `font_size` is in screen pixels (true) or world units (false)")},
       {"color", color("Color of the text")},
       {"text", type("string", "Text")}});
  const json model = object(
      "foxglove.ModelPrimitive", "A primitive representing a 3D model file loaded from an external URL or embedded data",
      {{"pose", pose("Origin of model relative to reference frame")},
       {"scale", vector3("Scale factor to apply to the model along each axis")},
       {"color", color("Solid color to use for the whole model if `override_color` is true.")},
       {"override_color", type("boolean", "Whether to use `color` instead of the model's materials")},
       {"url", type("string", "URL pointing to model file")},
       {"media_type", type("string", "Media type of embedded model")},
       {"data", base64("Embedded model")}});
  const json entity = object(
      "foxglove.SceneEntity", "A visual element in a 3D scene",
      {{"timestamp", time("Timestamp of the entity")},
       {"frame_id", type("string", "Frame of reference")},
       {"id", type("string", "Identifier for the entity")},
       {"lifetime", duration("Length of time after which the entity is removed; zero keeps it")},
       {"frame_locked", type("boolean", "Whether the entity follows `frame_id` as it moves (true)")},
       {"metadata", array_of(key_value, "Additional user-provided metadata associated with the entity")},
       {"arrows", array_of(arrow, "Arrow primitives")},
       {"cubes", array_of(cube, "Cube primitives")},
       {"spheres", array_of(sphere, "Sphere primitives")},
       {"cylinders", array_of(cylinder, "Cylinder primitives")},
       {"lines", array_of(line, "Line primitives")},
       {"triangles", array_of(triangles, "Triangle list primitives")},
       {"texts", array_of(text, "Text primitives")},
       {"models", array_of(model, "Model primitives")}});
  return object("foxglove.SceneUpdate", "An update to the entities displayed in a 3D scene",
                {{"deletions", array_of(deletion, "Scene entities to delete")},
                 {"entities", array_of(entity, "Scene entities to add or replace")}});
}

json grid() {
  const json field = object(
      "foxglove.PackedElementField", "A field present within each element in a byte array of packed elements.",
      {{"name", type("string", "Name of the field")},
       {"offset", uint_("Byte offset from start of data buffer")},
       {"type", enumeration("foxglove.NumericType", "Type of data in the field",
                            {"UNKNOWN", "UINT8", "INT8", "UINT16", "INT16", "UINT32", "INT32", "FLOAT32", "FLOAT64"})}});
  return object("foxglove.Grid", "A 2D grid of data",
                {{"timestamp", time("Timestamp of grid")},
                 {"frame_id", type("string", "Frame of reference")},
                 {"pose", pose("Origin of grid's corner relative to frame of reference")},
                 {"column_count", uint_("Number of grid columns")},
                 {"cell_size", object("foxglove.Vector2", "Size of single grid cell along x and y axes",
                                      {{"x", type("number", "x coordinate length")},
                                       {"y", type("number", "y coordinate length")}})},
                 {"row_stride", uint_("Number of bytes between rows in `data`")},
                 {"cell_stride", uint_("Number of bytes between cells within a row in `data`")},
                 {"fields", array_of(field, "Fields in `data`")},
                 {"data", base64("Grid cell data, interpreted using `fields`, in row-major (y-major) order")}});
}

json raw_image() {
  return object("foxglove.RawImage", "A raw image",
                {{"timestamp", time("Timestamp of image")},
                 {"frame_id", type("string", "Frame of reference for the image")},
                 {"width", uint_("Image width")},
                 {"height", uint_("Image height")},
                 {"encoding", type("string", "Encoding of the raw image data, e.g. mono8, mono16, rgb8")},
                 {"step", uint_("Byte length of a single row")},
                 {"data", base64("Raw image data")}});
}

json log() {
  return object("foxglove.Log", "A log message",
                {{"timestamp", time("Timestamp of log message")},
                 {"level", enumeration("foxglove.LogLevel", "Log level",
                                       {"UNKNOWN", "DEBUG", "INFO", "WARNING", "ERROR", "FATAL"})},
                 {"message", type("string", "Log message")},
                 {"name", type("string", "Process or node name")},
                 {"file", type("string", "Filename")},
                 {"line", uint_("Line number in the file")}});
}

std::string build(Schema s) {
  json j;
  switch (s) {
    case Schema::kLaserScan: j = laser_scan(); break;
    case Schema::kFrameTransform: j = frame_transform(); break;
    case Schema::kPoseInFrame: j = pose_in_frame(); break;
    case Schema::kSceneUpdate: j = scene_update(); break;
    case Schema::kGrid: j = grid(); break;
    case Schema::kRawImage: j = raw_image(); break;
    case Schema::kLog: j = log(); break;
  }
  return j.dump();
}

}  // namespace

std::string_view schema_name(Schema s) {
  switch (s) {
    case Schema::kLaserScan: return "foxglove.LaserScan";
    case Schema::kFrameTransform: return "foxglove.FrameTransform";
    case Schema::kPoseInFrame: return "foxglove.PoseInFrame";
    case Schema::kSceneUpdate: return "foxglove.SceneUpdate";
    case Schema::kGrid: return "foxglove.Grid";
    case Schema::kRawImage: return "foxglove.RawImage";
    case Schema::kLog: return "foxglove.Log";
  }
  return {};
}

const std::string& schema_json(Schema s) {
  static const std::array<std::string, kAllSchemas.size()> all = [] {
    std::array<std::string, kAllSchemas.size()> a;
    for (std::size_t i = 0; i < kAllSchemas.size(); ++i) a[i] = build(kAllSchemas[i]);
    return a;
  }();
  return all[static_cast<std::size_t>(s)];
}

}  // namespace carenav::hal::foxglove
