#pragma once
// The people tracker's YAML keys: every PeopleTrackerConfig field (mode, detection_range,
// p_detect_occluded, occlusion_margin, use_online_static_grid, legs_off_static_grid,
// person_radius, single_leg_birth_weight, confirm_distance, grid_track_radius,
// grid_skip_legs, legs.*, clusters.*, static_grid.*, phd.*, nn.*) except the beam count
// and the laser mount, which belong to the laser's configuration. One reader serves
// the controller (estimation.people_tracker) and carenav-eval tracking's files, so a
// new tracker parameter is one more line here.
#include <span>
#include <string>
#include <string_view>

#include <yaml-cpp/yaml.h>

#include "carenav/estimation/people/people_tracker.hpp"

namespace carenav::rt {

/// Reads `node` (a mapping; null or absent changes nothing) over `out`: absent keys
/// keep their value. An unknown key, a wrong type or an unknown mode throws
/// ConfigError with file:line, the key path under `key_path`, the value and the rule.
/// Ranges are PeopleTrackerConfig::validate()'s. `other_keys` are keys of the same
/// mapping that the caller reads itself (not reported as unknown). Not real-time safe.
void read_people_tracker_config(const YAML::Node& node, const std::string& key_path, const std::string& file,
                                estimation::people::PeopleTrackerConfig& out,
                                std::span<const std::string_view> other_keys = {});

}  // namespace carenav::rt
