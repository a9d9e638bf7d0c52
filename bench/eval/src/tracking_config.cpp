// The tracker configuration YAML of `carenav-eval tracking` (tracking_eval.hpp).
// The keys are the controller's estimation.people_tracker keys, read by the same
// reader (rt/people_tracker_yaml.hpp), so a setting tuned here can be pasted into
// a robot's configuration unchanged.
#include <yaml-cpp/yaml.h>

#include <array>
#include <string>
#include <string_view>

#include "carenav/core/validation.hpp"
#include "carenav/eval/tracking_eval.hpp"
#include "carenav/rt/people_tracker_yaml.hpp"

namespace carenav::eval {
namespace {

constexpr std::array<TrackerMode, 3> kModes = {TrackerMode::kPhdLegsClusters, TrackerMode::kPhdLegs,
                                               TrackerMode::kNnKalman};
constexpr std::array<std::string_view, 3> kModeSections = {"phd_legs_clusters", "phd_legs", "nn_kalman"};

}  // namespace

TrackingConfigSet read_tracking_config(const std::filesystem::path& file) {
  TrackingConfigSet s;
  s.source = file;
  YAML::Node root;
  if (!file.empty()) {
    try {
      root = YAML::LoadFile(file.string());
    } catch (const YAML::Exception& e) {
      throw ConfigError(file.string() + ": " + e.what());
    }
    // The mode is the tracker's name, not a key of these files.
    if (root.IsMap() && root["mode"]) {
      throw ConfigError(file.string() + ":" + std::to_string(root["mode"].Mark().line + 1) +
                        ": mode: not a key here (name a tracker's section instead: phd_legs_clusters, phd_legs, "
                        "nn_kalman)");
    }
    rt::read_people_tracker_config(root, "", file.string(), s.common, kModeSections);
  }
  for (std::size_t i = 0; i < kModes.size(); ++i) {
    PeopleTrackerConfig c = s.common;
    if (root.IsMap()) {
      const YAML::Node section = root[std::string(kModeSections[i])];
      if (section && !section.IsNull()) {
        if (!section.IsMap()) {
          throw ConfigError(file.string() + ":" + std::to_string(section.Mark().line + 1) + ": " +
                            std::string(kModeSections[i]) + ": must be a map of overrides");
        }
        if (section["mode"]) {
          throw ConfigError(file.string() + ":" + std::to_string(section["mode"].Mark().line + 1) + ": " +
                            std::string(kModeSections[i]) + ".mode: not a key here (the section names the tracker)");
        }
        rt::read_people_tracker_config(section, std::string(kModeSections[i]), file.string(), c);
      }
    }
    c.mode = kModes[i];
    if (!file.empty()) {
      Validator v;
      c.validate(v);
      throw_if_invalid(v, file.string() + " (" + estimation::people::to_string(kModes[i]) + ")");
    }
    s.per_mode[static_cast<std::size_t>(kModes[i])] = c;
  }
  return s;
}

}  // namespace carenav::eval
