#pragma once
// Scenario files of the navigation suite (config/scenarios/*.yaml): a `scenario:`
// header, and an overlay on a base controller configuration whose scalars may be
// randomisers. Each episode draws its own values, so every seed is a new episode.
//
//   scenario: {name: corridor, title: "...", base: ../sim.yaml, requires: [pedestrians/eth.csv]}
//   map: ../maps/corridor.yaml            # everything else overlays the base:
//   start: {x: {uniform: [1.0, 1.5]}, y: 0, yaw_deg: 0}   # mappings merge, sequences replace
//
// Randomisers (a mapping with exactly one of these keys): {uniform: [lo, hi]},
// {uniform_int: [lo, hi]}, {normal: [mean, sigma]}, {choice: [a, b, ...]} (the chosen
// element may itself hold randomisers). Strings may contain ${data}, the data folder.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "carenav/core/random.hpp"
#include "carenav/rt/controller_config.hpp"

namespace carenav::eval {

struct Scenario {
  std::string name;                   ///< unique, [a-z0-9_]
  std::string title;
  std::filesystem::path file;         ///< absolute
  std::filesystem::path base;         ///< absolute path of the base configuration
  std::vector<std::string> requires_files;  ///< relative to the data folder
  YAML::Node base_tree;               ///< the base configuration, its paths made absolute
  YAML::Node overlay;                 ///< the file without `scenario:`, as written
};

/// Reads and checks the header, parses the base (ConfigError naming file, line and
/// key). Does not draw anything. Not real-time safe.
Scenario load_scenario(const std::filesystem::path& file);

/// The `requires` entries missing under data_dir (empty: the scenario can run).
std::vector<std::filesystem::path> missing_requirements(const Scenario& s, const std::filesystem::path& data_dir);

/// A planner of the suite, selected by name (issue 4's registry). needs_people:
/// it reads people's velocities, so it runs with oracle perception until tracking exists.
struct PlannerSpec {
  std::string_view name;
  bool needs_people = false;
  /// planner.collision_probability.<key> = value, from a spec "pa:policy=step:unexplored=off".
  std::vector<std::pair<std::string, std::string>> options;
};
/// Every planner the suite knows: the planning module's registry (planner.variant).
std::span<const PlannerSpec> planner_registry();
/// nullptr if unknown.
const PlannerSpec* find_planner(std::string_view name);
/// A planner with options: "name[:key=value]..." (on/off mean true/false), e.g.
/// "pa-beta:beta=1.59"; the keys are checked when the episode's config loads.
/// ConfigError naming the spec for an unknown planner or a malformed option.
PlannerSpec parse_planner(std::string_view spec);

/// How one episode's configuration is made.
struct EpisodeSpec {
  std::uint64_t suite_seed = 1;
  std::size_t episode = 0;
  std::filesystem::path data_dir;
  const PlannerSpec* planner = nullptr;  ///< nullptr: leave the planner keys alone
  std::string perception;                ///< "oracle" | "pipeline" | "" (planner's need or the base's)
};

/// The episode's seed: a hash of (suite seed, scenario name, episode index), the
/// same for every planner, so planners are compared on the same episodes.
std::uint64_t episode_seed(std::uint64_t suite_seed, std::string_view scenario, std::size_t episode);

/// Draws every randomiser of `node` in document order and substitutes ${data} in
/// strings; returns a new tree (the input is unchanged). `path` and `file` name the
/// node in messages. Throws ConfigError for a malformed randomiser.
YAML::Node draw_randomisers(const YAML::Node& node, Rng& rng, const std::string& data_dir, const std::string& file,
                            const std::string& path = "");

/// `overlay` on `base`: mappings merge key by key, anything else (sequences,
/// scalars) replaces. Returns a new tree; shares the unchanged subtrees of both.
YAML::Node merge_overlay(const YAML::Node& base, const YAML::Node& overlay);

/// The merged, drawn tree of one episode (with seed, planner and perception keys set).
YAML::Node episode_tree(const Scenario& s, const EpisodeSpec& e);
/// The episode's configuration, loaded and validated (ConfigError naming the
/// scenario file and key).
rt::ControllerConfig instantiate(const Scenario& s, const EpisodeSpec& e);

}  // namespace carenav::eval
