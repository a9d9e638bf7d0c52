#include "carenav/rt/telemetry/run_log.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "carenav/hal/log/foxglove_messages.hpp"
#include "carenav/hal/log/foxglove_schemas.hpp"
#include "carenav/hal/log/mcap_writer.hpp"
#include "carenav/rt/telemetry/log_codec.hpp"
#include "carenav/rt/version.hpp"

namespace carenav::rt::telemetry {
namespace fg = hal::foxglove;

namespace {

enum Ch : std::size_t {
  kScan,
  kTf,
  kPoseEstimate,
  kPoseTrue,
  kOdom,
  kPlanGlobal,
  kPlanLocal,
  kPeopleTrue,
  kPeopleEstimate,
  kPeopleDetections,
  kPeopleClusters,
  kCostmap,
  kNavigationFunction,
  kMap,
  kEvents,
  kCmdVel,
  kWheelState,
  kFix,
  kScanInput,
  kPeopleInput,
  kOutcome,
  kChannelCount
};

struct ChannelDef {
  std::string_view topic;
  std::string_view schema;  ///< foxglove.* (hal's schemas) or carenav.* (log_codec's)
};

// Topic names of the inputs and commands come from log_codec.hpp: replay reads them.
constexpr std::array<ChannelDef, kChannelCount> kChannels = {{
    {"/scan", "foxglove.LaserScan"},
    {"/tf", "foxglove.FrameTransform"},
    {"/pose/estimate", "foxglove.PoseInFrame"},
    {"/pose/true", "foxglove.PoseInFrame"},
    {"/odom", "carenav.Odometry"},
    {"/plan/global", "foxglove.SceneUpdate"},
    {"/plan/local", "foxglove.SceneUpdate"},
    {"/people/true", "foxglove.SceneUpdate"},
    {"/people/estimate", "foxglove.SceneUpdate"},
    {"/people/detections", "foxglove.SceneUpdate"},
    {"/people/clusters", "foxglove.SceneUpdate"},
    {"/costmap", "foxglove.Grid"},
    {"/navigation_function", "foxglove.Grid"},
    {"/map", "foxglove.Grid"},
    {"/events", "foxglove.Log"},
    {kTopicCmdVel, "carenav.VelocityCommand"},
    {kTopicWheelState, "carenav.WheelState"},
    {kTopicFix, "carenav.LocalisationFix"},
    {kTopicScanInput, "carenav.LaserScanInput"},
    {kTopicPeopleInput, "carenav.PeopleInput"},
    {kTopicOutcome, "carenav.Outcome"},
}};

constexpr std::size_t kChunkSize = 256 * 1024;  ///< a crash loses at most this much of the end

std::vector<PersonEstimate> people_of(std::span<const PersonRecord> in) {
  std::vector<PersonEstimate> out(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    out[i].id = in[i].id;
    out[i].p_map = {in[i].x, in[i].y};
    out[i].v_map = {in[i].vx, in[i].vy};
    out[i].cov = Eigen::Matrix4d::Zero();
    out[i].cov(0, 0) = in[i].cxx;
    out[i].cov(0, 1) = out[i].cov(1, 0) = in[i].cxy;
    out[i].cov(1, 1) = in[i].cyy;
    out[i].radius = in[i].radius;
  }
  return out;
}

std::vector<fg::GaussianMarker> markers_of(std::span<const GaussianRecord> in) {
  std::vector<fg::GaussianMarker> out(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) out[i] = {in[i].x, in[i].y, in[i].cxx, in[i].cxy, in[i].cyy};
  return out;
}

fg::ScenePath path_of(std::string id, const TrajectoryRecord& t, fg::Color c, double thickness) {
  fg::ScenePath p;
  p.id = std::move(id);
  p.color = c;
  p.thickness = thickness;
  p.points.reserve(t.n);
  for (std::size_t i = 0; i < t.n; ++i) p.points.emplace_back(t.points[i].x, t.points[i].y);
  return p;
}

/// foxglove.LaserScan (the same fields as hal's foxglove::laser_scan), with ranges
/// in millimetres: the picture needs no more, the JSON is a third of the size and
/// formatting it is several times faster. Invalid beams are 0 (JSON has no NaN);
/// the exact scan is on /input/scan.
std::string laser_scan_mm(const LaserScan& scan, const Pose2& origin) {
  std::string out;
  out.reserve(256 + scan.ranges.size() * 7);
  const TimeNs t = std::max<TimeNs>(scan.stamp, 0);
  const double n = scan.ranges.empty() ? 0.0 : static_cast<double>(scan.ranges.size() - 1);
  char buf[512];
  std::snprintf(buf, sizeof buf,
                R"({"timestamp":{"sec":%lld,"nsec":%lld},"frame_id":"laser","pose":{"position":{"x":%.17g,"y":%.17g,"z":0.0},)"
                R"("orientation":{"x":0.0,"y":0.0,"z":%.17g,"w":%.17g}},"start_angle":%.17g,"end_angle":%.17g,"ranges":[)",
                static_cast<long long>(t / kNsPerSecond), static_cast<long long>(t % kNsPerSecond), origin.x, origin.y,
                std::sin(0.5 * origin.yaw), std::cos(0.5 * origin.yaw), static_cast<double>(scan.angle_min),
                static_cast<double>(scan.angle_min) + static_cast<double>(scan.angle_increment) * n);
  out += buf;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.valid(i) ? static_cast<double>(scan.ranges[i]) : 0.0;
    const int len = std::snprintf(buf, sizeof buf, i == 0 ? "%.3f" : ",%.3f", r);
    out.append(buf, static_cast<std::size_t>(len));
  }
  out += R"(],"intensities":[]})";
  return out;
}

}  // namespace

struct RunLog::Pending {
  TimeNs log_time = 0;
  TimeNs publish_time = 0;
  std::size_t channel = 0;
  std::string data;
};

struct RunLog::Impl {
  Impl(TelemetryQueues& queues, EventSources ev) : q(queues), events(ev) {}
  hal::McapWriter writer;
  TelemetryQueues& q;
  EventSources events;
  RunLogInfo info;
  std::array<std::uint16_t, kChannelCount> ids{};
  std::array<std::uint32_t, kChannelCount> seq{};
  std::array<std::uint64_t, kChannelCount> counts{};
  std::vector<Pending> pending;
  TimeNs last_time = 0;
  // Event state.
  bool latch_seen = false;
  std::uint64_t drops_seen = 0, telemetry_drops_seen = 0, overruns_seen = 0, goals_seen = 0;
  TimeNs next_drop_event = 0, next_telemetry_drop_event = 0, next_overrun_event = 0;
  planning::PlanStatus last_status = planning::PlanStatus::Idle;
  bool have_status = false;
  TimeNs next_laser_tf = 0;
  std::uint64_t event_count = 0;
  double busy_s = 0.0;

  void add(TimeNs t, std::size_t ch, std::string data, TimeNs publish = -1) {
    pending.push_back({t, publish < 0 ? t : publish, ch, std::move(data)});
  }
  void event(TimeNs t, fg::LogLevel level, const std::string& text) {
    ++event_count;
    add(t, kEvents, fg::log_entry(t, level, text, "carenav"));
  }
  void flush_pending() {
    std::stable_sort(pending.begin(), pending.end(),
                     [](const Pending& a, const Pending& b) { return a.log_time < b.log_time; });
    for (auto& p : pending) {
      const TimeNs t = std::max({p.log_time, last_time, TimeNs{0}});
      writer.write(ids[p.channel], seq[p.channel]++, t, std::max<TimeNs>(p.publish_time, 0), p.data);
      ++counts[p.channel];
      last_time = t;
    }
    pending.clear();
  }
  void format_planner(const PlannerRecord& r);
  void format_grid(const GridRecord& g);
  void format_truth(const TruthRecord& r);
  void format_tracker(const PeopleTrackerRecord& r);
  void poll_events(TimeNs now);
};

void RunLog::Impl::format_planner(const PlannerRecord& r) {
  const TimeNs t = r.stamp;
  add(t, kCmdVel, encode_command({r.stamp, r.cycle, r.cmd.v, r.cmd.w, planning::to_string(r.status)}));
  if (r.pose_valid) {
    add(t, kTf, fg::frame_transform(t, "map", "base_link", r.X_map_base));
    add(t, kPoseEstimate, fg::pose_in_frame(t, "map", r.X_map_base));
  }
  if (t >= next_laser_tf) {
    add(t, kTf, fg::frame_transform(t, "base_link", "laser", info.X_base_laser));
    next_laser_tf = t + kNsPerSecond;
  }
  {
    const TimeNs ts = std::max<TimeNs>(t, 0);
    char buf[160];
    std::snprintf(buf, sizeof buf, R"({"timestamp":{"sec":%lld,"nsec":%lld},"linear":%.17g,"angular":%.17g})",
                  static_cast<long long>(ts / kNsPerSecond), static_cast<long long>(ts % kNsPerSecond),
                  std::isfinite(r.velocity.v) ? r.velocity.v : 0.0, std::isfinite(r.velocity.w) ? r.velocity.w : 0.0);
    add(t, kOdom, buf);
  }
  std::vector<fg::ScenePath> paths;
  if (r.best.n > 0) paths.push_back(path_of("dwa/best", r.best, {0.1, 0.9, 0.2, 1.0}, 0.04));
  for (std::size_t k = 0; k < r.n_candidates; ++k) {
    const auto& c = r.candidates[k];
    paths.push_back(path_of("dwa/candidate/" + std::to_string(k), c,
                            c.valid ? fg::Color{0.6, 0.6, 0.6, 0.5} : fg::Color{0.9, 0.2, 0.2, 0.4}, 0.015));
  }
  add(t, kPlanLocal, fg::paths_scene(t, "map", paths, true));
  const auto people = people_of(std::span(r.people.data(), r.n_people));
  add(t, kPeopleEstimate, fg::people_scene(t, "map", people));
  // Events from the planner's own decisions.
  if (r.goals_reached > goals_seen) {
    goals_seen = r.goals_reached;
    event(t, fg::LogLevel::kInfo, "goal reached (" + std::to_string(goals_seen) + " so far)");
  }
  if (!have_status || r.status != last_status) {
    const bool bad = r.status == planning::PlanStatus::Stuck;
    event(t, bad ? fg::LogLevel::kWarning : fg::LogLevel::kInfo,
          std::string(bad ? "stuck: " : "planner status: ") + planning::to_string(r.status));
    last_status = r.status;
    have_status = true;
  }
}

void RunLog::Impl::format_grid(const GridRecord& g) {
  add(g.stamp, kCostmap, fg::grid(g.stamp, "map", g.costmap_geometry, g.costmap));
  fg::ScenePath path;
  path.id = "global_path";
  path.color = {0.2, 0.4, 1.0, 1.0};
  path.thickness = 0.05;
  for (std::size_t i = 0; i < g.n_path; ++i) path.points.emplace_back(g.path[i].x, g.path[i].y);
  add(g.stamp, kPlanGlobal, fg::paths_scene(g.stamp, "map", std::span(&path, 1), true));
  if (g.has_nf) add(g.stamp, kNavigationFunction, fg::grid(g.stamp, "map", g.nf_geometry, g.nf));
}

void RunLog::Impl::format_truth(const TruthRecord& r) {
  add(r.stamp, kPoseTrue, fg::pose_in_frame(r.stamp, "map", r.X_map_base));
  fg::PeopleStyle style;
  style.body = {0.9, 0.3, 0.9, 0.5};
  add(r.stamp, kPeopleTrue, fg::people_scene(r.stamp, "map", people_of(std::span(r.people.data(), r.n_people)), style));
}

void RunLog::Impl::format_tracker(const PeopleTrackerRecord& r) {
  // Leg detections: green points; cluster centres: orange points with 2σ ellipses.
  fg::MarkerStyle legs;
  legs.ellipses = false;
  legs.point_diameter = 0.06;
  add(r.tick_time, kPeopleDetections,
      fg::gaussians_scene(r.stamp, "map", "legs", markers_of(std::span(r.detections.data(), r.n_detections)), legs),
      r.stamp);
  fg::MarkerStyle clusters;
  clusters.point = {1.0, 0.55, 0.0, 0.9};
  clusters.ellipse = {1.0, 0.55, 0.0, 0.3};
  add(r.tick_time, kPeopleClusters,
      fg::gaussians_scene(r.stamp, "map", "clusters", markers_of(std::span(r.clusters.data(), r.n_clusters)), clusters),
      r.stamp);
}

void RunLog::Impl::poll_events(TimeNs now) {
  if (events.wiring != nullptr) {
    const auto& s = events.wiring->safety;
    if (!latch_seen && s.latched()) {
      latch_seen = true;
      event(std::max(s.time(), TimeNs{0}), fg::LogLevel::kError,
            std::string("safe state latched: ") + to_string(s.reason()) + ": " + s.detail());
    }
    const std::uint64_t d = events.wiring->total_drops();
    if (d > drops_seen && now >= next_drop_event) {
      event(now, fg::LogLevel::kWarning,
            "sensor queue drops: " + std::to_string(d) + " (+" + std::to_string(d - drops_seen) + ")");
      drops_seen = d;
      next_drop_event = now + kNsPerSecond;
    }
  }
  const std::uint64_t td = q.drops();
  if (td > telemetry_drops_seen && now >= next_telemetry_drop_event) {
    event(now, fg::LogLevel::kWarning,
          "log telemetry drops: " + std::to_string(td) + " (+" + std::to_string(td - telemetry_drops_seen) +
              "): the writer fell behind");
    telemetry_drops_seen = td;
    next_telemetry_drop_event = now + kNsPerSecond;
  }
  if (events.planner_overruns != nullptr) {
    const std::uint64_t o = events.planner_overruns->load(std::memory_order_acquire);
    if (o > overruns_seen && now >= next_overrun_event) {
      event(now, fg::LogLevel::kWarning,
            "planner overruns: " + std::to_string(o) + " (+" + std::to_string(o - overruns_seen) + ")");
      overruns_seen = o;
      next_overrun_event = now + kNsPerSecond;
    }
  }
}

RunLog::RunLog(const std::filesystem::path& path, const RunLogInfo& info, TelemetryQueues& queues, EventSources events)
    : impl_(std::make_unique<Impl>(queues, events)) {
  Impl& m = *impl_;
  m.info = info;
  m.info.config_yaml.clear();
  hal::McapWriterOptions o;
  o.compression = hal::McapCompression::kZstd;
  o.chunk_size = kChunkSize;
  o.library = "carenav " + std::string(version());
  m.writer.open(path, o);
  m.writer.add_metadata(kConfigMetadata, {{"yaml", info.config_yaml},
                                          {"config_file", info.config_file},
                                          {"seed", std::to_string(info.seed)},
                                          {"duration_s", std::to_string(info.duration_s)},
                                          {"mode", info.realtime ? "realtime" : "fast"},
                                          {"version", std::string(version())}});
  std::map<std::string, std::uint16_t, std::less<>> schema_ids;
  for (std::size_t c = 0; c < kChannelCount; ++c) {
    const auto& def = kChannels[c];
    auto it = schema_ids.find(def.schema);
    if (it == schema_ids.end()) {
      std::string text;
      if (def.schema.starts_with("foxglove.")) {
        for (const auto s : fg::kAllSchemas) {
          if (fg::schema_name(s) == def.schema) text = fg::schema_json(s);
        }
      } else {
        text = own_schema(def.schema);
      }
      it = schema_ids.emplace(std::string(def.schema), m.writer.add_schema(def.schema, fg::kSchemaEncoding, text)).first;
    }
    m.ids[c] = m.writer.add_channel(it->second, def.topic, fg::kMessageEncoding);
    LogChannelSummary cs;
    cs.topic = def.topic;
    cs.schema_name = def.schema;
    cs.schema_encoding = fg::kSchemaEncoding;
    cs.message_encoding = fg::kMessageEncoding;
    summary_.channels.push_back(cs);
  }
  if (info.map != nullptr) m.add(0, kMap, fg::occupancy_grid(0, "map", *info.map));
  summary_.file = path.string();
  summary_.compression = "zstd";
}

RunLog::~RunLog() = default;

void RunLog::drain(TimeNs now) {
  const auto w0 = std::chrono::steady_clock::now();
  Impl& m = *impl_;
  // Inputs first (the estimation stage consumed them before the planner of the
  // same instant decided); the merge below orders everything by time.
  while (m.q.inputs.pop_with([&](const InputRecord& r) {
    const TickInfo t{r.tick, r.tick_time};
    if (r.kind == InputKind::kWheelState) m.add(r.tick_time, kWheelState, encode_wheel_state(t, r.wheel), r.wheel.stamp);
    else m.add(r.tick_time, kFix, encode_fix(t, r.fix), r.fix.stamp);
  })) {
  }
  while (m.q.people_inputs.pop_with([&](const PeopleInputRecord& r) {
    m.add(r.tick_time, kPeopleInput, encode_people_input({r.tick, r.tick_time}, r.obs), r.obs.stamp);
  })) {
  }
  while (m.q.scans.pop_with([&](const ScanRecord& r) {
    m.add(r.tick_time, kScanInput, encode_scan_input({r.tick, r.tick_time}, r.scan), r.scan.stamp);
    m.add(r.tick_time, kScan, laser_scan_mm(r.scan, {}), r.scan.stamp);
  })) {
  }
  while (m.q.people_tracker.pop_with([&](const PeopleTrackerRecord& r) { m.format_tracker(r); })) {
  }
  while (m.q.truth.pop_with([&](const TruthRecord& r) { m.format_truth(r); })) {
  }
  while (m.q.planner.pop_with([&](const PlannerRecord& r) { m.format_planner(r); })) {
  }
  while (m.q.grids.pop_with([&](const GridRecord& g) { m.format_grid(g); })) {
  }
  m.poll_events(std::max(now, m.last_time));
  if (!m.pending.empty()) m.flush_pending();
  m.busy_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
}

void RunLog::finish(const std::string& outcome, TimeNs outcome_time) {
  Impl& m = *impl_;
  drain(std::max(outcome_time, m.last_time));
  const auto w0 = std::chrono::steady_clock::now();
  const TimeNs t = std::max(outcome_time, m.last_time);
  OutcomeSample o;
  o.outcome = outcome;
  o.time = outcome_time;
  if (m.events.wiring != nullptr && m.events.wiring->safety.latched()) {
    o.safe_reason = to_string(m.events.wiring->safety.reason());
    o.safe_time = m.events.wiring->safety.time();
  }
  const bool good = outcome == "goal" || outcome == "patrol_done" || outcome == "stopped";
  m.event(t, good ? fg::LogLevel::kInfo : fg::LogLevel::kError,
          "outcome: " + outcome + " at t = " + std::to_string(to_seconds(outcome_time)) + " s");
  m.add(t, kOutcome, encode_outcome(o));
  m.flush_pending();
  m.writer.close();
  m.busy_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  summary_.messages = 0;
  for (std::size_t c = 0; c < kChannelCount; ++c) {
    summary_.channels[c].message_count = m.counts[c];
    summary_.messages += m.counts[c];
  }
  summary_.bytes = m.writer.bytes_written();
  summary_.telemetry_drops = m.q.drops();
  summary_.events = m.event_count;
  summary_.writer_cpu_s = m.busy_s;
}

}  // namespace carenav::rt::telemetry
