#pragma once
// Reads the `sensors:` section (rt/include/carenav/rt/devices/sensors_config.hpp)
// with the strict YAML reader: unknown keys fail, keys are the struct field
// names. Validation is SensorsConfig::validate (ControllerConfig nests it).
#include <string>

#include "../yaml_reader.hpp"
#include "carenav/rt/devices/sensors_config.hpp"

namespace carenav::rt {

/// Reads the mapping `m` (the `sensors:` node; absent = all defaults) into out.
/// Throws ConfigError naming file, line, key path, value and rule.
void read_sensors(detail::YamlMap m, SensorsConfig& out);

/// Parses `yaml_text` (a document with an optional top-level `sensors:` and
/// nothing else), reads and validates it; `name` stands for the file in
/// messages. For tests and tools. Throws ConfigError.
SensorsConfig load_sensors_config_text(const std::string& yaml_text, const std::string& name);

}  // namespace carenav::rt
