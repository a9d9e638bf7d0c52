// The people tracker's keys, read strictly (yaml_reader.hpp): one reader for the
// controller's estimation.people_tracker and for carenav-eval tracking's files.
#include "carenav/rt/people_tracker_yaml.hpp"

#include <filesystem>

#include "yaml_reader.hpp"

namespace carenav::rt {

void read_people_tracker_config(const YAML::Node& node, const std::string& key_path, const std::string& file,
                                estimation::people::PeopleTrackerConfig& t,
                                std::span<const std::string_view> other_keys) {
  detail::YamlMap m(node, key_path, file);
  for (const auto k : other_keys) (void)m.raw(std::string(k));
  std::string mode = estimation::people::to_string(t.mode);
  m.get("mode", mode);
  if (!estimation::people::parse_tracker_mode(mode, t.mode)) {
    m.fail("mode", mode, "must be phd_legs_clusters, phd_legs or nn_kalman");
  }
  m.get("detection_range", t.detection_range);
  m.get("p_detect_occluded", t.p_detect_occluded);
  m.get("occlusion_margin", t.occlusion_margin);
  m.get("use_online_static_grid", t.use_online_static_grid);
  m.get("legs_off_static_grid", t.legs_off_static_grid);
  m.get("person_radius", t.person_radius);
  m.get("single_leg_birth_weight", t.single_leg_birth_weight);
  m.get("classified_leg_birth_weight", t.classified_leg_birth_weight);
  m.get("classified_legs_update", t.classified_legs_update);
  m.get("confirm_distance", t.confirm_distance);
  m.get("confirm_leg_distance", t.confirm_leg_distance);
  m.get("grid_track_radius", t.grid_track_radius);
  m.get("grid_skip_legs", t.grid_skip_legs);
  m.get("free_cluster_fraction", t.free_cluster_fraction);
  m.get("free_cluster_birth_weight", t.free_cluster_birth_weight);
  m.get("free_cluster_clutter_scale", t.free_cluster_clutter_scale);
  {
    detail::YamlMap l = m.child("legs");
    auto& c = t.legs;
    l.get("jump_distance", c.jump_distance);
    l.get("jump_ratio", c.jump_ratio);
    l.get("max_invalid_gap", c.max_invalid_gap);
    l.get("min_points", c.min_points);
    l.get("max_range", c.max_range);
    l.get("leg_width_min", c.leg_width_min);
    l.get("leg_width_max", c.leg_width_max);
    l.get("hidden_leg_width_min", c.hidden_leg_width_min);
    l.get("legs_gap_max", c.legs_gap_max);
    l.get("legs_apart_span_max", c.legs_apart_span_max);
    l.get("max_background_segments", c.max_background_segments);
    l.get("together_width_min", c.together_width_min);
    l.get("together_width_max", c.together_width_max);
    l.get("hidden_step_max", c.hidden_step_max);
    l.get("hidden_span_max", c.hidden_span_max);
    l.get("centre_offset", c.centre_offset);
    l.get("sigma_along", c.sigma_along);
    l.get("sigma_across", c.sigma_across);
    l.get("max_detections", c.max_detections);
    l.get("single_leg", c.single_leg);
    l.get("single_leg_min_points", c.single_leg_min_points);
    l.get("single_leg_min_bulge", c.single_leg_min_bulge);
    l.get("single_leg_max_bulge", c.single_leg_max_bulge);
    l.get("single_leg_sigma", c.single_leg_sigma);
    {
      detail::YamlMap k = l.child("classifier");
      auto& q = c.classifier;
      const bool named = k.has("model");
      k.get("model", q.model);
      // A relative model path is relative to the YAML file that names it.
      if (named && !q.model.empty() && std::filesystem::path(q.model).is_relative() && !file.empty())
        q.model = (std::filesystem::path(file).parent_path() / q.model).lexically_normal().string();
      k.get("threshold", q.threshold);
      k.get("min_points", q.min_points);
      k.get("max_width", q.max_width);
      k.get("sigma", q.sigma);
      k.get("max_fit_sigma", q.max_fit_sigma);
      k.get("fallback_sigma", q.fallback_sigma);
      k.finish();
    }
    l.finish();
  }
  {
    detail::YamlMap k = m.child("clusters");
    auto& c = t.clusters;
    k.get("static_margin", c.static_margin);
    k.get("tolerance", c.tolerance);
    k.get("min_points", c.min_points);
    k.get("max_points", c.max_points);
    k.get("min_width", c.min_width);
    k.get("max_width", c.max_width);
    k.get("max_range", c.max_range);
    k.get("centre_offset", c.centre_offset);
    k.get("sigma", c.sigma);
    k.get("max_clusters", c.max_clusters);
    k.get("free_log_odds", c.free_log_odds);
    k.finish();
  }
  {
    detail::YamlMap g = m.child("static_grid");
    auto& c = t.static_grid;
    g.get("size", c.size);
    g.get("resolution", c.resolution);
    g.get("log_odds_hit", c.log_odds_hit);
    g.get("log_odds_miss", c.log_odds_miss);
    g.get("log_odds_max", c.log_odds_max);
    g.get("log_odds_min", c.log_odds_min);
    g.get("decay_rate", c.decay_rate);
    g.get("static_threshold", c.static_threshold);
    g.get("neighbourhood", c.neighbourhood);
    g.get("raytrace_range", c.raytrace_range);
    g.get("raytrace_beam_stride", c.raytrace_beam_stride);
    g.finish();
  }
  {
    detail::YamlMap p = m.child("phd");
    auto& c = t.phd;
    p.get("process_noise", c.process_noise);
    p.get("p_survival", c.p_survival);
    p.get("p_detect", c.p_detect);
    p.get("clutter_intensity", c.clutter_intensity);
    p.get("birth_weight", c.birth_weight);
    p.get("birth_velocity_sigma", c.birth_velocity_sigma);
    p.get("birth_gate", c.birth_gate);
    p.get("update_gate", c.update_gate);
    p.get("gate_distance", c.gate_distance);
    p.get("prune_threshold", c.prune_threshold);
    p.get("merge_threshold", c.merge_threshold);
    p.get("extract_threshold", c.extract_threshold);
    p.get("keep_threshold", c.keep_threshold);
    p.get("min_variance", c.min_variance);
    p.get("max_components", c.max_components);
    p.get("max_measurements", c.max_measurements);
    p.get("max_births", c.max_births);
    p.get("max_pairs_per_component", c.max_pairs_per_component);
    p.get("velocity_decay_time", c.velocity_decay_time);
    p.get("stop_rate", c.stop_rate);
    p.get("start_rate", c.start_rate);
    p.get("standing_process_noise", c.standing_process_noise);
    p.get("standing_decay_time", c.standing_decay_time);
    p.finish();
  }
  {
    detail::YamlMap n = m.child("nn");
    auto& c = t.nn;
    n.get("process_noise", c.process_noise);
    n.get("gate", c.gate);
    n.get("birth_velocity_sigma", c.birth_velocity_sigma);
    n.get("min_hits", c.min_hits);
    n.get("max_misses", c.max_misses);
    n.get("max_tracks", c.max_tracks);
    n.get("max_detections", c.max_detections);
    n.get("min_variance", c.min_variance);
    n.finish();
  }
  m.finish();
}

}  // namespace carenav::rt
