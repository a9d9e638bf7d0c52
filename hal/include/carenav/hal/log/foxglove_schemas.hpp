#pragma once
// Foxglove's message schemas (github.com/foxglove/schemas, schemas/jsonschema) as
// JSON Schema text, for MCAP Schema records with encoding "jsonschema" and
// channels with message encoding "json". Field names and nesting follow Foxglove's
// files, so Foxglove recognises them by name; descriptions are shortened. Each
// object also lists all its properties as "required": our builders
// (foxglove_messages.hpp) always write every field, and tests check that.
#include <array>
#include <string>
#include <string_view>

namespace carenav::hal::foxglove {

inline constexpr std::string_view kSchemaEncoding = "jsonschema";
inline constexpr std::string_view kMessageEncoding = "json";

enum class Schema { kLaserScan, kFrameTransform, kPoseInFrame, kSceneUpdate, kGrid, kRawImage, kLog };
inline constexpr std::array<Schema, 7> kAllSchemas = {Schema::kLaserScan,   Schema::kFrameTransform, Schema::kPoseInFrame,
                                                      Schema::kSceneUpdate, Schema::kGrid,           Schema::kRawImage,
                                                      Schema::kLog};

/// "foxglove.LaserScan", ... (the MCAP schema name Foxglove looks for).
std::string_view schema_name(Schema s);
/// The JSON Schema document; built once, safe to call from any thread. Not real-time safe on first call.
const std::string& schema_json(Schema s);

}  // namespace carenav::hal::foxglove
