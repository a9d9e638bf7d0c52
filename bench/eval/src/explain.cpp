#include "carenav/eval/explain.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "carenav/core/validation.hpp"
#include "carenav/hal/log/mcap_reader.hpp"
#include "carenav/hal/map/map_file.hpp"
#include "carenav/rt/telemetry/log_codec.hpp"
#include "explain_frames.hpp"

namespace carenav::eval {
namespace fs = std::filesystem;

namespace {

/// v with `decimals` decimals; "–" when not defined.
std::string fmt(int decimals, double v) {
  if (!std::isfinite(v)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

void write_file(const fs::path& file, const std::string& text) {
  std::ofstream os(file, std::ios::binary);
  os << text;
  if (!os.flush()) throw std::runtime_error("cannot write " + file.string());
}

/// Where `rel` lies seen from a robot at heading yaw: "ahead", "front-left", ...
std::string side_of(double yaw, const Eigen::Vector2d& rel) {
  double a = std::atan2(rel.y(), rel.x()) - yaw;
  while (a > std::numbers::pi) a -= 2.0 * std::numbers::pi;
  while (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  const double deg = a * 180.0 / std::numbers::pi;
  if (std::abs(deg) <= 22.5) return "ahead";
  if (std::abs(deg) >= 157.5) return "behind";
  const std::string lr = deg > 0 ? "left" : "right";
  if (std::abs(deg) <= 67.5) return "front-" + lr;
  if (std::abs(deg) <= 112.5) return lr;
  return "rear-" + lr;
}

/// "min_risk 8, ok 2" over the cycles in [t0, t1], most frequent first (ties by name).
std::string status_counts(const std::vector<PlannerCycle>& cycles, double t0, double t1) {
  std::map<std::string, int> n;
  for (const auto& c : cycles) {
    if (c.t_s >= t0 - 1e-9 && c.t_s <= t1 + 1e-9) ++n[c.status];
  }
  std::vector<std::pair<std::string, int>> v(n.begin(), n.end());
  std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  std::string s;
  for (const auto& [k, c] : v) s += (s.empty() ? "" : ", ") + k + " " + std::to_string(c);
  return s.empty() ? "none" : s;
}

/// The factual sentence of explain.md: what ended the episode, in the terms of the run.
std::string reading_of(const EpisodeView& ev, const std::vector<PlannerCycle>& cycles) {
  const EpisodeMetrics& m = ev.metrics;
  const double t = m.sim_time_s;
  const std::string last_second = "planner status over the last 1 s: " + status_counts(cycles, t - 1.0, t);
  if (!ev.ran) return "The controller could not run this episode: " + m.detail + ".";
  if (ev.samples() == 0) return "The run recorded no sample; " + last_second + ".";
  const std::size_t k = ev.last;
  const Pose2& X = ev.robot(k);
  const double v = ev.robot_speed(k);
  const double to_goal = (ev.goal - X.translation()).norm();
  char buf[512];
  switch (m.outcome) {
    case EpisodeOutcome::CollisionPerson: {
      const auto& c = ev.result->collisions.front();
      const std::size_t i = c.person_id > 0 ? c.person_id - 1 : 0;
      const Eigen::Vector2d p = ev.person(i, k);
      const Eigen::Vector2d pv = ev.person_velocity(i, k);
      const Eigen::Vector2d rel = p - c.X_map_base.translation();
      // The angle between their directions of travel (180° = head-on) and how fast the gap closed.
      double heading = std::abs(std::atan2(pv.y(), pv.x()) - X.yaw) * 180.0 / std::numbers::pi;
      if (heading > 180.0) heading = 360.0 - heading;
      const std::size_t k1 = ev.sample_at(ev.time(k) - 1.0);
      const Eigen::Vector2d p1 = ev.person(i, k1);
      const double d1 = (p1 - ev.robot(k1).translation()).norm() - ev.person_radius(i) - ev.robot_radius;
      std::snprintf(buf, sizeof buf,
                    "Person %u (walking %.2f m/s, %.0f° from the robot's heading) touched the robot on its %s at "
                    "%.2f s while the robot %s; 1 s before, the gap was %s m; %s.",
                    c.person_id, pv.norm(), pv.norm() > 0.05 ? heading : 0.0, side_of(c.X_map_base.yaw, rel).c_str(),
                    to_seconds(c.t), std::abs(v) < 0.05 ? "stood still" : ("drove at " + fmt(2, v) + " m/s").c_str(),
                    fmt(2, p1.allFinite() ? d1 : std::numeric_limits<double>::quiet_NaN()).c_str(), last_second.c_str());
      return buf;
    }
    case EpisodeOutcome::CollisionWall: {
      const auto& c = ev.result->collisions.front();
      std::snprintf(buf, sizeof buf, "The robot touched a wall at (%.2f, %.2f) at %.2f s driving at %.2f m/s; %s.",
                    c.X_map_base.x, c.X_map_base.y, to_seconds(c.t), v, last_second.c_str());
      return buf;
    }
    case EpisodeOutcome::Timeout:
      std::snprintf(buf, sizeof buf,
                    "Time ran out at %.2f s with the robot %.2f m (straight line) from the goal after %.1f s "
                    "standing still; %s.",
                    t, to_goal, m.stalled_s, last_second.c_str());
      return buf;
    case EpisodeOutcome::Stuck:
      std::snprintf(buf, sizeof buf, "The planner's progress checker declared the robot stuck at %.2f s, %.2f m from the goal; %s.",
                    t, to_goal, last_second.c_str());
      return buf;
    case EpisodeOutcome::Success:
      std::snprintf(buf, sizeof buf, "The robot reached the goal at %.2f s; %s.", t, last_second.c_str());
      return buf;
    case EpisodeOutcome::Error: return "The run ended in error: " + m.detail + "; " + last_second + ".";
  }
  return {};
}

std::string markdown(const ExplainOptions& o, const Scenario& s, const PlannerSpec& planner, const ExplainResult& r,
                     const EpisodeView& ev, const std::vector<PlannerCycle>& cycles, const rt::ControllerConfig& cfg) {
  std::ostringstream os;
  const EpisodeMetrics& m = r.metrics;
  os << "# carenav-eval explain: " << s.name << ", episode " << r.episode << ", planner " << o.planner << "\n\n";
  os << "- scenario: `" << s.name << "` (" << s.file.filename().string() << (s.title.empty() ? "" : ": " + s.title)
     << ")\n";
  os << "- episode " << r.episode << " of suite seed " << o.seed << " (episode seed " << r.episode_seed
     << ", controller seed " << cfg.seed << "), planner `" << o.planner << "` (variant " << planner.name
     << "), perception " << cfg.perception.mode << "\n";
  if (o.first_failure) {
    os << "- searched episodes 0.." << (r.searched.empty() ? 0 : r.searched.size() - 1) << ":";
    for (const auto& [e, out] : r.searched) os << " " << e << " " << to_string(out) << (e + 1 == r.searched.size() ? "" : ",");
    os << "\n";
  }
  os << "- **outcome: " << to_string(m.outcome) << "** at " << fmt(2, m.sim_time_s) << " s";
  if (!m.detail.empty()) os << " (" << m.detail << ")";
  os << "\n";
  os << "- metrics (as in the suite's summary.json): path " << fmt(2, m.path_length_m) << " m, shortest path "
     << fmt(2, m.shortest_path_m) << " m, min person distance " << fmt(3, m.min_person_distance_m)
     << " m, time within 0.45 m " << fmt(1, 100.0 * m.share_within_045) << " %, within 1.2 m "
     << fmt(1, 100.0 * m.share_within_12) << " %, stalled " << fmt(1, m.stalled_s) << " s, jerk mean "
     << fmt(2, m.jerk_mean) << " m/s³\n";
  if (ev.ran) {
    os << "- command hash " << ev.result->command_hash << ", " << ev.result->planner_cycles << " planner cycles\n";
    os << "- log check (hal::McapReader): " << (r.log.ok ? "ok" : "FAILED") << ", " << r.log.messages << " messages"
       << (r.log.ok ? ", complete, CRCs verified" : "\n\n```\n" + r.log.issues + "```") << "\n";
  }
  os << "\n**Reading.** " << r.reading << "\n\n";

  os << "## Reproduce\n\n```sh\n" << o.command_line << "\n";
  if (o.first_failure) {
    os << "# the same episode directly:\ncarenav-eval explain --scenario " << o.scenario.string() << " --planner "
       << o.planner << " --episode " << r.episode << " --episodes " << o.episodes << " --seed " << o.seed
       << (o.perception.empty() ? "" : " --perception " + o.perception) << " --out " << o.out.string() << "\n";
  }
  os << (ev.ran ? "# the controller alone, on the instantiated configuration (writes the same log):\n"
                : "# the controller alone, on the instantiated configuration (rejects it the same way):\n")
     << "carenav --config " << (o.out / "config.yaml").string() << " --fast --log episode.mcap --summary run.json\n```\n\n";

  if (ev.ran && ev.samples() > 0) {
    const double t_end = ev.time(ev.last);
    os << "## The last " << fmt(0, o.end_window_s) << " s\n\n"
       << "Every recorded sample (true state, " << fmt(1, 1e-9 * static_cast<double>(ev.result->recording.stride))
       << " s period); distance = robot edge (circumscribed radius) to body edge, negative = overlap; the planner's "
          "command and status of the latest cycle at that time.\n\n"
       << "| t s | nearest person | distance m | its speed m/s | robot v m/s | cmd v m/s | cmd ω rad/s | planner status |\n"
       << "|--:|--:|--:|--:|--:|--:|--:|---|\n";
    for (std::size_t k = 0; k <= ev.last; ++k) {
      const double t = ev.time(k);
      if (t < t_end - o.end_window_s - 1e-9) continue;
      const auto [who, d] = ev.nearest(k);
      const PlannerCycle* c = latest_cycle(cycles, t);
      os << "| " << fmt(2, t) << " | " << (who < 0 ? std::string("–") : std::to_string(who + 1)) << " | "
         << fmt(3, d) << " | "
         << (who < 0 ? std::string("–") : fmt(2, ev.person_velocity(static_cast<std::size_t>(who), k).norm()))
         << " | " << fmt(2, ev.robot_speed(k)) << " | " << (c ? fmt(2, c->v) : "–") << " | "
         << (c ? fmt(2, c->w) : "–") << " | " << (c ? c->status : "–") << " |\n";
    }
    os << "\n## Planner statuses\n\n";
    // Runs of equal status over the last window, then the whole run's counts.
    std::size_t i = 0;
    while (i < cycles.size() && cycles[i].t_s < t_end - o.end_window_s - 1e-9) ++i;
    std::size_t n = i;
    while (n < cycles.size() && cycles[n].t_s <= t_end + 1e-9) ++n;
    while (i < n) {
      std::size_t j = i;
      while (j + 1 < n && cycles[j + 1].status == cycles[i].status) ++j;
      os << "- " << fmt(1, cycles[i].t_s) << "–" << fmt(1, cycles[j].t_s) << " s: " << cycles[i].status
         << " × " << (j - i + 1) << "\n";
      i = j + 1;
    }
    os << "- whole run (to " << fmt(2, t_end) << " s): " << status_counts(cycles, -1.0, t_end) << "\n\n";
  }
  os << "## Files\n\n";
  if (ev.ran) {
    os << "- `episode.mcap`: the controller's log of this run (open in Foxglove Studio: *Open local file*; "
          "`carenav --replay` it)\n";
  }
  os << "- `config.yaml`: the episode's instantiated configuration (absolute paths)\n";
  if (r.frames > 0) {
    os << "- `frames/frame_0000.png` … `frame_" << [&] {
         char b[16];
         std::snprintf(b, sizeof b, "%04zu", r.frames - 1);
         return std::string(b);
       }() << ".png`: "
       << r.frames << " frames, every " << fmt(1, o.frame_period_s) << " s and every "
       << fmt(1, o.end_period_s) << " s over the last " << fmt(0, o.end_window_s)
       << " s (map, the robot's footprint and path, goal, people with 1 s velocity arrows, nearest in red, "
          "the planner's chosen trajectory in green)\n";
  }
  return os.str();
}

}  // namespace

std::vector<double> frame_times(double end_s, const ExplainOptions& o) {
  std::vector<double> t;
  if (!(end_s >= 0.0)) return t;
  // Integer steps, so the times do not drift with repeated additions.
  for (long k = 0;; ++k) {
    const double v = static_cast<double>(k) * o.frame_period_s;
    if (v > end_s - o.end_window_s + 1e-9 || v > end_s + 1e-9) break;
    t.push_back(v);
  }
  const double start = std::max(0.0, end_s - o.end_window_s);
  const long n = std::lround((end_s - start) / o.end_period_s);
  for (long k = 0; k <= n; ++k) {
    const double v = std::max(0.0, end_s - static_cast<double>(n - k) * o.end_period_s);
    if (t.empty() || v > t.back() + 1e-9) t.push_back(v);
  }
  return t;
}

std::vector<PlannerCycle> read_planner_cycles(const fs::path& mcap, LogCheck& check) {
  std::vector<PlannerCycle> cycles;
  std::map<std::uint64_t, std::size_t> at;  // log time → cycle
  std::vector<std::pair<std::uint64_t, std::vector<Eigen::Vector2d>>> plans;
  hal::McapReader reader;
  const auto& report = reader.read(mcap, [&](const hal::McapMessageView& m) {
    if (m.channel == nullptr) return;
    const std::string_view json(reinterpret_cast<const char*>(m.data.data()), m.data.size());
    if (m.channel->topic == rt::telemetry::kTopicCmdVel) {
      rt::telemetry::CommandSample c;
      std::string error;
      if (!rt::telemetry::decode_command(json, c, error)) {
        ++check.undecodable;
        return;
      }
      at[m.log_time] = cycles.size();
      cycles.push_back({to_seconds(c.stamp), c.v, c.w, c.status, {}});
    } else if (m.channel->topic == "/plan/local") {
      try {
        const auto j = nlohmann::json::parse(json);
        for (const auto& e : j.at("entities")) {
          if (e.value("id", "") != "dwa/best" || e.at("lines").empty()) continue;
          std::vector<Eigen::Vector2d> pts;
          for (const auto& p : e["lines"][0].at("points")) pts.emplace_back(p.at("x").get<double>(), p.at("y").get<double>());
          plans.emplace_back(m.log_time, std::move(pts));
        }
      } catch (const nlohmann::json::exception&) {
        ++check.undecodable;
      }
    }
  });
  for (auto& [t, pts] : plans) {
    const auto it = at.find(t);
    if (it != at.end()) cycles[it->second].best = std::move(pts);
  }
  check.messages = report.messages;
  check.ok = report.ok() && report.data_crc_verified && report.summary_crc_verified && check.undecodable == 0;
  check.issues = report.ok() ? "" : report.describe(mcap);
  if (report.ok() && !(report.data_crc_verified && report.summary_crc_verified)) check.issues += "CRCs not verified\n";
  if (check.undecodable > 0) {
    check.issues += std::to_string(check.undecodable) + " /cmd_vel or /plan/local messages could not be decoded\n";
  }
  for (const auto& md : reader.metadata()) {
    if (md.name == rt::telemetry::kConfigMetadata) {
      const auto it = md.values.find("yaml");
      if (it != md.values.end()) check.config_yaml = it->second;
    }
  }
  std::stable_sort(cycles.begin(), cycles.end(), [](const auto& a, const auto& b) { return a.t_s < b.t_s; });
  return cycles;
}

ExplainResult explain(const ExplainOptions& o, const std::function<void(const std::string&)>& progress) {
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  // Everything that can be wrong with the input fails here, before anything runs.
  const PlannerSpec planner = [&] {
    try {
      return parse_planner(o.planner);
    } catch (const ConfigError& e) {  // its messages name the suite's option, --planners
      const std::string what = e.what();
      throw ConfigError(what.rfind("--planners ", 0) == 0 ? "--planner " + what.substr(11) : what);
    }
  }();
  if (!o.perception.empty() && o.perception != "oracle" && o.perception != "pipeline") {
    throw ConfigError("--perception " + o.perception + ": must be oracle or pipeline");
  }
  if (o.episodes == 0) throw ConfigError("--episodes 0: must be at least 1");
  if (!o.first_failure && o.episode >= o.episodes) {
    throw ConfigError("--episode " + std::to_string(o.episode) + ": out of range for a suite of " +
                      std::to_string(o.episodes) + " episodes (0.." + std::to_string(o.episodes - 1) +
                      "; --episodes M sets the suite's size)");
  }
  if (!(o.frame_period_s > 0.0) || !(o.end_period_s > 0.0) || !(o.end_window_s >= 0.0)) {
    throw ConfigError("frame periods must be > 0 and the end window >= 0");
  }
  if (!fs::is_regular_file(o.scenario)) throw ConfigError("--scenario " + o.scenario.string() + ": no such file");
  const Scenario s = load_scenario(o.scenario);
  if (const std::string why = skip_reason(s, o.data_dir); !why.empty()) {
    throw ConfigError("--scenario " + o.scenario.string() + ": cannot run: " + why);
  }
  SuiteOptions suite;
  suite.seed = o.seed;
  suite.data_dir = o.data_dir;
  suite.perception = o.perception;
  // Episode 0 must build, as in the suite (a bad scenario is a usage error there too).
  try {
    (void)instantiate(s, suite_episode_spec(suite, 0, &planner));
  } catch (const ConfigError& e) {
    throw ConfigError(s.file.string() + " (episode 0): " + e.what());
  }

  ExplainResult r;
  r.episode = o.episode;
  EpisodeMetrics searched_metrics;
  if (o.first_failure) {
    for (std::size_t e = 0; e < o.episodes && !r.found; ++e) {
      EpisodeMetrics m;
      try {
        m = run_episode(instantiate(s, suite_episode_spec(suite, e, &planner)), nullptr);
      } catch (const ConfigError& ex) {  // as the suite: that episode's error
        m.outcome = EpisodeOutcome::Error;
        m.detail = ex.what();
      }
      r.searched.emplace_back(e, m.outcome);
      say("episode " + std::to_string(e) + ": " + to_string(m.outcome) + " at " + fmt(2, m.sim_time_s) + " s");
      if (m.outcome != EpisodeOutcome::Success) {
        r.found = true;
        r.episode = e;
        searched_metrics = m;
      }
    }
    if (!r.found) return r;
  } else {
    r.found = true;
  }

  // The explained episode: the suite's configuration, with the log on.
  const EpisodeSpec spec = suite_episode_spec(suite, r.episode, &planner);
  r.episode_seed = episode_seed(o.seed, s.name, r.episode);
  std::error_code ec;
  fs::create_directories(o.out / "frames", ec);
  if (ec) throw std::runtime_error("cannot create " + (o.out / "frames").string() + ": " + ec.message());
  for (const auto& f : fs::directory_iterator(o.out / "frames")) {  // a previous run's frames
    const std::string n = f.path().filename().string();
    if (n.rfind("frame_", 0) == 0 && f.path().extension() == ".png") fs::remove(f.path());
  }
  fs::remove(o.out / "episode.mcap", ec);
  const fs::path config_file = fs::absolute(o.out / "config.yaml").lexically_normal();
  YAML::Emitter yaml;
  yaml << episode_tree(s, spec);
  write_file(config_file, "# carenav-eval explain: scenario " + s.name + ", episode " + std::to_string(r.episode) +
                              ", suite seed " + std::to_string(o.seed) + ", planner " + o.planner +
                              "\n# run it again with: carenav --config " + config_file.string() + " --fast\n" +
                              yaml.c_str() + "\n");
  rt::ControllerConfig cfg;
  try {
    cfg = instantiate(s, spec);
  } catch (const ConfigError& ex) {
    if (!o.first_failure) throw ConfigError("episode " + std::to_string(r.episode) + ": " + ex.what());
    cfg = {};
  }
  EpisodeRecording rec;
  rec.log_file = o.out / "episode.mcap";
  if (!cfg.source.empty()) {
    cfg.source = config_file;  // the log's configuration metadata: this file, which reproduces the run
    say("explaining episode " + std::to_string(r.episode) + " (log on)");
    r.metrics = run_episode(cfg, nullptr, nullptr, &rec);
  } else {
    r.metrics = searched_metrics;
  }
  if (o.first_failure && (r.metrics.outcome != searched_metrics.outcome ||
                          r.metrics.sim_time_s != searched_metrics.sim_time_s)) {
    throw std::runtime_error("episode " + std::to_string(r.episode) + " ended differently with the log on (" +
                             to_string(r.metrics.outcome) + " at " + fmt(2, r.metrics.sim_time_s) + " s, " +
                             to_string(searched_metrics.outcome) + " at " + fmt(2, searched_metrics.sim_time_s) +
                             " s without): the run is not deterministic");
  }

  std::vector<PlannerCycle> cycles;
  EpisodeView ev;
  ev.metrics = r.metrics;
  ev.ran = rec.ran;
  r.ran = rec.ran;
  if (rec.ran) {
    cycles = read_planner_cycles(rec.log_file, r.log);
    ev.result = &rec.result;
    ev.robot_radius = cfg.world.robot.footprint.radius;
    ev.footprint = cfg.world.robot.footprint;
    ev.start = cfg.start.translation();
    ev.goal = cfg.goals.empty() ? ev.start : Eigen::Vector2d(cfg.goals.back().x, cfg.goals.back().y);
    const OccupancyGrid map = hal::load_map_server(cfg.map);
    std::string error;
    const double t_fail = (r.metrics.outcome == EpisodeOutcome::CollisionPerson ||
                           r.metrics.outcome == EpisodeOutcome::CollisionWall) && !rec.result.collisions.empty()
                              ? to_seconds(rec.result.collisions.front().t)
                              : r.metrics.sim_time_s;
    const auto& ts = rec.result.recording.times;
    const auto it = std::lower_bound(ts.begin(), ts.end(), from_seconds(t_fail) - 1000);
    ev.last = ts.empty() ? 0 : std::min(static_cast<std::size_t>(it - ts.begin()), ts.size() - 1);
    const auto times = frame_times(ev.samples() > 0 ? ev.time(ev.last) : 0.0, o);
    if (!write_frames(map, ev, cycles, times, o.out / "frames", r.frames, error)) throw std::runtime_error(error);
  } else {
    fs::remove(rec.log_file, ec);
  }
  r.reading = reading_of(ev, cycles);
  write_file(o.out / "explain.md", markdown(o, s, planner, r, ev, cycles, cfg));
  return r;
}

}  // namespace carenav::eval
