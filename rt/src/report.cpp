#include "carenav/rt/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace carenav::rt {
namespace {

nlohmann::ordered_json percentiles_json(const Percentiles& p) {
  return {{"count", p.count}, {"p50_ms", p.p50_ms}, {"p90_ms", p.p90_ms}, {"p99_ms", p.p99_ms}, {"max_ms", p.max_ms}};
}

nlohmann::ordered_json people_tracker_json(const PeopleTrackerReport& t) {
  const auto& s = t.stats;
  nlohmann::ordered_json j = {
      {"mode", t.mode},
      {"map_registered", t.map_registered},
      {"scans",
       {{"accepted", s.scans_accepted},
        {"rejected",
         {{"beam_count", s.rejected_beam_count},
          {"time_backwards", s.rejected_time_backwards},
          {"time_repeated", s.rejected_time_repeated},
          {"bad_geometry", s.rejected_bad_geometry},
          {"bad_pose", s.rejected_bad_pose}}}}},
      {"beams",
       {{"valid", s.beams.valid},
        {"nan", s.beams.nan},
        {"inf", s.beams.inf},
        {"below_min", s.beams.below_min},
        {"max_range", s.beams.max_range}}},
      {"legs",
       {{"detections", t.legs.detections},
        {"dropped_over_capacity", t.legs.dropped_over_capacity},
        {"legs_apart", t.legs.legs_apart},
        {"one_leg_hidden", t.legs.one_leg_hidden},
        {"legs_together", t.legs.legs_together},
        {"single_legs", t.legs.single_legs},
        {"classifier", {{"segments", t.legs.classified_segments}, {"legs", t.legs.classified_legs}}}}},
      {"clusters",
       {{"clusters", t.clusters.clusters},
        {"rejected_size", t.clusters.rejected_size},
        {"dropped_over_capacity", t.clusters.dropped_over_capacity},
        {"points_static", t.clusters.points_static},
        {"points_kept", t.clusters.points_kept}}},
      {"tracks",
       {{"last", t.tracks},
        {"max", t.max_tracks},
        {"non_finite_dropped", s.non_finite_tracks_dropped},
        {"truncated_for_planner", t.people_truncated}}}};
  if (t.mode == "nn_kalman") {
    j["nn"] = {{"steps", t.nn.steps},
               {"created", t.nn.created},
               {"deleted", t.nn.deleted},
               {"updates", t.nn.updates},
               {"detections_dropped", t.nn.detections_dropped},
               {"tracks_full", t.nn.tracks_full},
               {"covariance_repairs", t.nn.covariance_repairs}};
  } else {
    j["phd"] = {{"steps", t.phd.steps},
                {"components", t.components},
                {"max_components", t.max_components},
                {"capped", t.phd.capped},
                {"cap_active", t.phd.cap_active},
                {"births", t.phd.births},
                {"births_dropped", t.phd.births_dropped},
                {"measurements_dropped", t.phd.measurements_dropped},
                {"pairs_dropped", t.phd.pairs_dropped},
                {"pruned", t.phd.pruned},
                {"merged", t.phd.merged},
                {"covariance_repairs", t.phd.covariance_repairs},
                {"non_finite_dropped", t.phd.non_finite_dropped},
                {"expected_people", t.phd.total_weight}};
  }
  return j;
}

}  // namespace

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string summary_json(const RunResult& r) {
  nlohmann::ordered_json j;
  j["outcome"] = to_string(r.outcome);
  j["mode"] = r.realtime ? "realtime" : "fast";
  j["config"] = r.config_file;
  j["seed"] = r.seed;
  j["sim_time_s"] = r.sim_time_s;
  j["wall_time_s"] = r.wall_time_s;
  j["realtime_factor"] = r.wall_time_s > 0.0 ? r.sim_time_s / r.wall_time_s : 0.0;
  j["time_to_goal_s"] = r.time_to_goal_s >= 0.0 ? nlohmann::ordered_json(r.time_to_goal_s) : nlohmann::ordered_json();
  j["goals_reached"] = r.goals_reached;
  j["path_length_m"] = r.path_length_m;
  j["min_person_distance_m"] =
      r.min_person_distance_m >= 0.0 ? nlohmann::ordered_json(r.min_person_distance_m) : nlohmann::ordered_json();
  auto cols = nlohmann::ordered_json::array();
  for (const auto& c : r.collisions) {
    cols.push_back({{"t_s", to_seconds(c.t)},
                    {"kind", c.kind == hal::sim::CollisionKind::Wall ? "wall" : "person"},
                    {"person_id", c.person_id},
                    {"x", c.X_map_base.x},
                    {"y", c.X_map_base.y}});
  }
  j["collisions"] = cols;
  j["planner"] = {{"cycles", r.planner_cycles},
                  {"cycle_time", percentiles_json(r.planner_cycle)},
                  {"wakeup_latency", percentiles_json(r.planner_wakeup)},
                  {"overruns", r.planner_overruns},
                  {"skipped_slots", r.planner_skipped_slots},
                  {"stale_sensing_cycles", r.stale_cycles},
                  {"fallback_cycles", r.fallback_cycles},
                  {"replans", r.replans},
                  {"overlay_refreshes", r.overlay_refreshes},
                  {"overlays_cleared", r.overlays_cleared}};
  j["queue_drops"] = {{"scans", r.drops_scans}, {"wheel_states", r.drops_wheel_states}, {"fixes", r.drops_fixes}};
  j["rejected_inputs"] = {
      {"scans", r.rejected_scans}, {"wheel_states", r.rejected_wheel_states}, {"fixes", r.rejected_fixes}};
  if (r.people_tracker.enabled) j["people_tracker"] = people_tracker_json(r.people_tracker);
  j["watchdog_trips"] = r.watchdog_trips;
  if (!r.safe_reason.empty()) {
    j["safe_state"] = {{"reason", r.safe_reason}, {"detail", r.safe_detail}, {"time_s", r.safe_time_s}};
  }
  auto devices = nlohmann::ordered_json::array();
  for (const auto& d : r.devices) {
    nlohmann::ordered_json dj = {{"name", d.name},     {"state", d.state},   {"samples", d.samples},
                                 {"rate_hz", d.rate_hz}, {"drops", d.drops}, {"errors", d.errors},
                                 {"last_error", d.last_error}};
    for (const auto& [k, v] : d.counters) dj["counters"][k] = v;
    devices.push_back(std::move(dj));
  }
  j["devices"] = std::move(devices);
  j["realtime_settings"] = r.rt_settings;
  j["command_stream_hash"] = hex64(r.command_hash);
  if (!r.log.file.empty()) {
    // The shape of tools/mcap-validate's EXPECTED.json (message_count, compression, channels).
    auto chans = nlohmann::ordered_json::array();
    for (const auto& c : r.log.channels) {
      chans.push_back({{"topic", c.topic}, {"schema_name", c.schema_name}, {"schema_encoding", c.schema_encoding},
                       {"message_encoding", c.message_encoding}, {"message_count", c.message_count}});
    }
    j["log"] = {{"file", r.log.file},           {"message_count", r.log.messages}, {"compression", r.log.compression},
                {"bytes", r.log.bytes},         {"telemetry_drops", r.log.telemetry_drops},
                {"events", r.log.events},       {"writer_cpu_s", r.log.writer_cpu_s},
                {"error", r.log.error},         {"channels", std::move(chans)}};
  }
  return j.dump(2) + "\n";
}

void print_report(const RunResult& r, std::ostream& os) {
  char line[256];
  os << "carenav: " << to_string(r.outcome);
  if (r.time_to_goal_s >= 0.0) {
    std::snprintf(line, sizeof line, " after %.1f s", r.time_to_goal_s);
    os << line;
  }
  os << " (" << (r.realtime ? "real time" : "fast, deterministic") << ", seed " << r.seed << ")\n";
  std::snprintf(line, sizeof line, "  path %.2f m, %llu goal(s) reached, %zu collision(s)", r.path_length_m,
                static_cast<unsigned long long>(r.goals_reached), r.collisions.size());
  os << line;
  if (r.min_person_distance_m >= 0.0) {
    std::snprintf(line, sizeof line, ", closest person %.2f m", r.min_person_distance_m);
    os << line;
  }
  os << "\n";
  std::snprintf(line, sizeof line, "  planner: %llu cycles, compute p50 %.3f ms p99 %.3f ms max %.3f ms, %llu overruns\n",
                static_cast<unsigned long long>(r.planner_cycles), r.planner_cycle.p50_ms, r.planner_cycle.p99_ms,
                r.planner_cycle.max_ms, static_cast<unsigned long long>(r.planner_overruns));
  os << line;
  if (r.realtime) {
    std::snprintf(line, sizeof line, "  planner wake-up latency p50 %.3f ms p99 %.3f ms max %.3f ms\n",
                  r.planner_wakeup.p50_ms, r.planner_wakeup.p99_ms, r.planner_wakeup.max_ms);
    os << line;
  }
  std::snprintf(line, sizeof line, "  queue drops: scans %llu, wheel states %llu, fixes %llu; watchdog trips %llu\n",
                static_cast<unsigned long long>(r.drops_scans), static_cast<unsigned long long>(r.drops_wheel_states),
                static_cast<unsigned long long>(r.drops_fixes), static_cast<unsigned long long>(r.watchdog_trips));
  os << line;
  if (r.people_tracker.enabled) {
    const auto& t = r.people_tracker;
    const auto& s = t.stats;
    const std::uint64_t rejected = s.rejected_beam_count + s.rejected_time_backwards + s.rejected_time_repeated +
                                   s.rejected_bad_geometry + s.rejected_bad_pose;
    std::snprintf(line, sizeof line, "  people tracker (%s): %llu scans, %llu rejected, up to %zu tracks and %zu components%s\n",
                  t.mode.c_str(), static_cast<unsigned long long>(s.scans_accepted),
                  static_cast<unsigned long long>(rejected), t.max_tracks, t.max_components,
                  t.phd.capped > 0 ? " (component cap reached)" : "");
    os << line;
  }
  if (!r.safe_reason.empty()) {
    std::snprintf(line, sizeof line, "  SAFE STATE at %.2f s: %s (%s)\n", r.safe_time_s, r.safe_reason.c_str(),
                  r.safe_detail.c_str());
    os << line;
  }
  for (const auto& d : r.devices) {
    std::snprintf(line, sizeof line, "  device %s: %s, %llu samples at %.1f Hz, %llu drops, %llu errors%s%s\n",
                  d.name.c_str(), d.state.c_str(), static_cast<unsigned long long>(d.samples), d.rate_hz,
                  static_cast<unsigned long long>(d.drops), static_cast<unsigned long long>(d.errors),
                  d.last_error.empty() ? "" : ", last error: ", d.last_error.c_str());
    os << line;
  }
  std::snprintf(line, sizeof line, "  simulated %.1f s in %.2f s wall (%.0fx); command stream hash %s\n", r.sim_time_s,
                r.wall_time_s, r.wall_time_s > 0 ? r.sim_time_s / r.wall_time_s : 0.0, hex64(r.command_hash).c_str());
  os << line;
  if (!r.log.file.empty()) {
    std::snprintf(line, sizeof line, "  log %s: %llu messages, %.2f MB, %llu events, %llu telemetry drops%s%s\n",
                  r.log.file.c_str(), static_cast<unsigned long long>(r.log.messages),
                  static_cast<double>(r.log.bytes) * 1e-6, static_cast<unsigned long long>(r.log.events),
                  static_cast<unsigned long long>(r.log.telemetry_drops), r.log.error.empty() ? "" : "; STOPPED: ",
                  r.log.error.c_str());
    os << line;
  }
}

bool write_run_png(const RunResult& r, const OccupancyGrid& map, const std::filesystem::path& png, std::string& error) {
  const GridGeometry& g = map.geometry;
  // Upscale small maps so that paths stay legible; top image row = largest y.
  const int scale = std::max(1, 1200 / std::max(g.width, g.height));
  cv::Mat img(g.height * scale, g.width * scale, CV_8UC3);
  for (int cy = 0; cy < g.height; ++cy) {
    for (int cx = 0; cx < g.width; ++cx) {
      const auto v = map.at(cx, cy);
      const cv::Vec3b c = v == kCellFree ? cv::Vec3b(250, 250, 250) : v == kCellOccupied ? cv::Vec3b(40, 40, 40)
                                                                                          : cv::Vec3b(190, 190, 190);
      const cv::Rect cell(cx * scale, (g.height - 1 - cy) * scale, scale, scale);
      img(cell).setTo(c);
    }
  }
  // Points far off the map (a robot that left it, garbage) are clamped to a frame
  // around the image so that drawing stays cheap and defined.
  auto px = [&](double x, double y) {
    auto clamp = [](double v, double lim) { return std::isfinite(v) ? std::clamp(v, -lim, 2.0 * lim) : -lim; };
    const double u = clamp((x - g.origin_x) / g.resolution * scale, img.cols);
    const double w = clamp((g.size_y() - (y - g.origin_y)) / g.resolution * scale, img.rows);
    return cv::Point(static_cast<int>(u), static_cast<int>(w));
  };
  const int thick = std::max(1, scale);
  // People: one muted colour each, from a fixed palette (deterministic).
  static const cv::Scalar palette[] = {{60, 140, 230}, {80, 180, 80}, {200, 120, 60}, {170, 90, 190},
                                       {60, 190, 190}, {120, 120, 220}, {90, 160, 140}, {200, 160, 90}};
  for (std::size_t i = 0; i < r.recording.people.size(); ++i) {
    const auto& path = r.recording.people[i];
    const cv::Scalar col = palette[i % std::size(palette)];
    for (std::size_t k = 1; k < path.size(); ++k) {
      if (!path[k - 1].allFinite() || !path[k].allFinite()) continue;  // not active then
      cv::line(img, px(path[k - 1].x(), path[k - 1].y()), px(path[k].x(), path[k].y()), col, thick, cv::LINE_AA);
    }
  }
  const auto& robot = r.recording.robot;
  for (std::size_t k = 1; k < robot.size(); ++k) {
    cv::line(img, px(robot[k - 1].x, robot[k - 1].y), px(robot[k].x, robot[k].y), cv::Scalar(200, 60, 20), 2 * thick,
             cv::LINE_AA);
  }
  const int mark = 6 * thick;
  cv::circle(img, px(r.start.x, r.start.y), mark, cv::Scalar(200, 60, 20), thick, cv::LINE_AA);
  for (const auto& goal : r.goals) {
    const cv::Point c = px(goal.x, goal.y);
    cv::drawMarker(img, c, cv::Scalar(30, 160, 30), cv::MARKER_STAR, 3 * mark, thick, cv::LINE_AA);
  }
  for (const auto& c : r.collisions) {
    cv::drawMarker(img, px(c.X_map_base.x, c.X_map_base.y), cv::Scalar(0, 0, 230), cv::MARKER_TILTED_CROSS, 3 * mark,
                   2 * thick, cv::LINE_AA);
  }
  char caption[200];
  std::snprintf(caption, sizeof caption, "carenav  %s  %.1f s  path %.1f m  seed %llu", to_string(r.outcome), r.sim_time_s,
                r.path_length_m, static_cast<unsigned long long>(r.seed));
  const double font = 0.5 * std::max(1.0, img.cols / 800.0);
  cv::putText(img, caption, cv::Point(8, 8 + static_cast<int>(28 * font)), cv::FONT_HERSHEY_SIMPLEX, font,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  try {
    if (!cv::imwrite(png.string(), img)) {
      error = "cannot write " + png.string();
      return false;
    }
  } catch (const cv::Exception& e) {
    error = "cannot write " + png.string() + ": " + e.what();
    return false;
  }
  return true;
}

}  // namespace carenav::rt
