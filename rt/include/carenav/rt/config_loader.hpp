#pragma once
#include <filesystem>

#include "carenav/rt/controller_config.hpp"

namespace carenav::rt {

/// Reads and validates a controller configuration. Relative paths (map, replay
/// files) are resolved against the file's folder. Throws ConfigError whose
/// message names the file, line, key path, value and rule; nothing has started
/// when it throws. Not real-time safe.
ControllerConfig load_controller_config(const std::filesystem::path& file);

}  // namespace carenav::rt
