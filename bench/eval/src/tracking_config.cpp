// The tracker configuration YAML of `carenav-eval tracking` (tracking_eval.hpp).
#include <yaml-cpp/yaml.h>

#include <map>
#include <string>
#include <variant>

#include "carenav/core/validation.hpp"
#include "carenav/eval/tracking_eval.hpp"

namespace carenav::eval {
namespace {

using Slot = std::variant<double*, int*, bool*>;

/// The tunable keys of PeopleTrackerConfig (not the mode, beam count or mount,
/// which come from the tracker name and the data set).
std::map<std::string, Slot> slots(PeopleTrackerConfig& c) {
  std::map<std::string, Slot> s;
  s["detection_range"] = &c.detection_range;
  s["p_detect_occluded"] = &c.p_detect_occluded;
  s["occlusion_margin"] = &c.occlusion_margin;
  s["use_online_static_grid"] = &c.use_online_static_grid;
  s["legs_off_static_grid"] = &c.legs_off_static_grid;
  s["single_leg_birth_weight"] = &c.single_leg_birth_weight;
  s["confirm_distance"] = &c.confirm_distance;
  s["grid_track_radius"] = &c.grid_track_radius;
  s["grid_skip_legs"] = &c.grid_skip_legs;
  auto& l = c.legs;
  s["legs.jump_distance"] = &l.jump_distance;
  s["legs.jump_ratio"] = &l.jump_ratio;
  s["legs.max_invalid_gap"] = &l.max_invalid_gap;
  s["legs.min_points"] = &l.min_points;
  s["legs.max_range"] = &l.max_range;
  s["legs.leg_width_min"] = &l.leg_width_min;
  s["legs.leg_width_max"] = &l.leg_width_max;
  s["legs.hidden_leg_width_min"] = &l.hidden_leg_width_min;
  s["legs.legs_gap_max"] = &l.legs_gap_max;
  s["legs.legs_apart_span_max"] = &l.legs_apart_span_max;
  s["legs.max_background_segments"] = &l.max_background_segments;
  s["legs.together_width_min"] = &l.together_width_min;
  s["legs.together_width_max"] = &l.together_width_max;
  s["legs.hidden_step_max"] = &l.hidden_step_max;
  s["legs.hidden_span_max"] = &l.hidden_span_max;
  s["legs.centre_offset"] = &l.centre_offset;
  s["legs.single_leg"] = &l.single_leg;
  s["legs.single_leg_min_points"] = &l.single_leg_min_points;
  s["legs.single_leg_min_bulge"] = &l.single_leg_min_bulge;
  s["legs.single_leg_max_bulge"] = &l.single_leg_max_bulge;
  s["legs.single_leg_sigma"] = &l.single_leg_sigma;
  s["legs.sigma_along"] = &l.sigma_along;
  s["legs.sigma_across"] = &l.sigma_across;
  s["legs.max_detections"] = &l.max_detections;
  auto& k = c.clusters;
  s["clusters.static_margin"] = &k.static_margin;
  s["clusters.tolerance"] = &k.tolerance;
  s["clusters.min_points"] = &k.min_points;
  s["clusters.max_points"] = &k.max_points;
  s["clusters.min_width"] = &k.min_width;
  s["clusters.max_width"] = &k.max_width;
  s["clusters.max_range"] = &k.max_range;
  s["clusters.centre_offset"] = &k.centre_offset;
  s["clusters.sigma"] = &k.sigma;
  s["clusters.max_clusters"] = &k.max_clusters;
  auto& g = c.static_grid;
  s["static_grid.size"] = &g.size;
  s["static_grid.resolution"] = &g.resolution;
  s["static_grid.log_odds_hit"] = &g.log_odds_hit;
  s["static_grid.log_odds_miss"] = &g.log_odds_miss;
  s["static_grid.log_odds_max"] = &g.log_odds_max;
  s["static_grid.log_odds_min"] = &g.log_odds_min;
  s["static_grid.decay_rate"] = &g.decay_rate;
  s["static_grid.static_threshold"] = &g.static_threshold;
  s["static_grid.neighbourhood"] = &g.neighbourhood;
  s["static_grid.raytrace_range"] = &g.raytrace_range;
  s["static_grid.raytrace_beam_stride"] = &g.raytrace_beam_stride;
  auto& p = c.phd;
  s["phd.process_noise"] = &p.process_noise;
  s["phd.p_survival"] = &p.p_survival;
  s["phd.p_detect"] = &p.p_detect;
  s["phd.velocity_decay_time"] = &p.velocity_decay_time;
  s["phd.clutter_intensity"] = &p.clutter_intensity;
  s["phd.birth_weight"] = &p.birth_weight;
  s["phd.birth_velocity_sigma"] = &p.birth_velocity_sigma;
  s["phd.birth_gate"] = &p.birth_gate;
  s["phd.update_gate"] = &p.update_gate;
  s["phd.gate_distance"] = &p.gate_distance;
  s["phd.prune_threshold"] = &p.prune_threshold;
  s["phd.merge_threshold"] = &p.merge_threshold;
  s["phd.extract_threshold"] = &p.extract_threshold;
  s["phd.keep_threshold"] = &p.keep_threshold;
  s["phd.min_variance"] = &p.min_variance;
  s["phd.max_components"] = &p.max_components;
  s["phd.max_measurements"] = &p.max_measurements;
  s["phd.max_births"] = &p.max_births;
  s["phd.max_pairs_per_component"] = &p.max_pairs_per_component;
  auto& n = c.nn;
  s["nn.process_noise"] = &n.process_noise;
  s["nn.gate"] = &n.gate;
  s["nn.birth_velocity_sigma"] = &n.birth_velocity_sigma;
  s["nn.min_hits"] = &n.min_hits;
  s["nn.max_misses"] = &n.max_misses;
  s["nn.max_tracks"] = &n.max_tracks;
  s["nn.max_detections"] = &n.max_detections;
  s["nn.min_variance"] = &n.min_variance;
  return s;
}

[[noreturn]] void fail(const std::filesystem::path& file, const YAML::Node& n, const std::string& key,
                       const std::string& rule) {
  std::string where = file.string();
  if (n.Mark().line >= 0) where += ":" + std::to_string(n.Mark().line + 1);
  throw ConfigError(where + ": " + key + ": " + rule);
}

void apply(const std::filesystem::path& file, const YAML::Node& map, const std::string& prefix,
           PeopleTrackerConfig& c) {
  auto table = slots(c);
  for (const auto& kv : map) {
    const std::string key = prefix.empty() ? kv.first.as<std::string>() : prefix + "." + kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    if (v.IsMap()) {
      if (key != "legs" && key != "clusters" && key != "static_grid" && key != "phd" && key != "nn")
        fail(file, v, key, "unknown section (legs, clusters, static_grid, phd, nn)");
      apply(file, v, key, c);
      continue;
    }
    const auto it = table.find(key);
    if (it == table.end()) fail(file, v, key, "unknown key");
    if (!v.IsScalar()) fail(file, v, key, "must be a scalar");
    try {
      std::visit([&](auto* p) { *p = v.as<std::remove_pointer_t<decltype(p)>>(); }, it->second);
    } catch (const YAML::Exception&) {
      fail(file, v, key, "'" + v.Scalar() + "' has the wrong type");
    }
  }
}

}  // namespace

TrackingConfigSet read_tracking_config(const std::filesystem::path& file) {
  TrackingConfigSet s;
  s.source = file;
  if (!file.empty()) {
    YAML::Node root;
    try {
      root = YAML::LoadFile(file.string());
    } catch (const YAML::Exception& e) {
      throw ConfigError(file.string() + ": " + e.what());
    }
    if (!root.IsMap() && !root.IsNull()) fail(file, root, "(root)", "must be a map");
    YAML::Node common(YAML::NodeType::Map);
    std::map<std::string, YAML::Node> modes;
    for (const auto& kv : root) {
      const std::string key = kv.first.as<std::string>();
      TrackerMode m{};
      if (estimation::people::parse_tracker_mode(key, m)) {
        if (!kv.second.IsMap()) fail(file, kv.second, key, "must be a map of overrides");
        modes[key] = kv.second;
      } else {
        common[key] = kv.second;
      }
    }
    apply(file, common, "", s.common);
    for (auto m : {TrackerMode::kPhdLegsClusters, TrackerMode::kPhdLegs, TrackerMode::kNnKalman}) {
      PeopleTrackerConfig c = s.common;
      c.mode = m;
      const auto it = modes.find(estimation::people::to_string(m));
      if (it != modes.end()) apply(file, it->second, "", c);
      Validator v;
      c.validate(v);
      throw_if_invalid(v, file.string() + " (" + estimation::people::to_string(m) + ")");
      s.per_mode[static_cast<std::size_t>(m)] = c;
    }
    return s;
  }
  for (auto m : {TrackerMode::kPhdLegsClusters, TrackerMode::kPhdLegs, TrackerMode::kNnKalman}) {
    s.per_mode[static_cast<std::size_t>(m)] = s.common;
    s.per_mode[static_cast<std::size_t>(m)].mode = m;
  }
  return s;
}

}  // namespace carenav::eval
