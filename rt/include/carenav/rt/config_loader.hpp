#pragma once
#include <filesystem>
#include <string>

#include "carenav/rt/controller_config.hpp"

namespace YAML {
class Node;
}

namespace carenav::rt {

/// Reads and validates a controller configuration. Relative paths (map, replay
/// files) are resolved against the file's folder. Throws ConfigError whose
/// message names the file, line, key path, value and rule; nothing has started
/// when it throws. Not real-time safe.
ControllerConfig load_controller_config(const std::filesystem::path& file);

/// The same from an already parsed (or generated) tree: relative paths are resolved
/// against `base_dir`, messages name `source_name`. Line numbers in messages are those
/// of the nodes, so they may be approximate for generated or merged trees (the
/// scenario suite). Not real-time safe.
ControllerConfig load_controller_config(const YAML::Node& root, const std::filesystem::path& base_dir,
                                        const std::string& source_name);

}  // namespace carenav::rt
