#include "carenav/rt/config_loader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include <yaml-cpp/yaml.h>

#include "carenav/rt/people_tracker_yaml.hpp"
#include "devices/sensors_config_loader.hpp"
#include "yaml_reader.hpp"

namespace carenav::rt {
namespace {

using detail::YamlMap;

constexpr double kDegToRad = std::numbers::pi / 180.0;

Pose2 read_pose(YamlMap m) {
  Pose2 p;
  m.require("x", p.x);
  m.require("y", p.y);
  double yaw_deg = 0.0;
  m.get("yaw_deg", yaw_deg);
  p.yaw = wrap_angle(yaw_deg * kDegToRad);
  m.finish();
  return p;
}

Eigen::Vector2d read_point(YamlMap& parent, const YAML::Node& n, const std::string& key) {
  const auto v = parent.numbers(n, key, 2);
  return {v[0], v[1]};
}

/// An optional `key: [x, y]`; the default stays when the key is absent.
void read_xy(YamlMap& m, const std::string& key, Eigen::Vector2d& out) {
  if (!m.has(key)) {
    (void)m.sequence(key);
    return;
  }
  const auto seq = m.sequence(key);
  if (seq.size() != 2) m.fail(key, std::to_string(seq.size()) + " values", "must be [x, y]");
  out = {m.scalar<double>(seq[0], key), m.scalar<double>(seq[1], key)};
}

void read_footprint(YamlMap m, Footprint& f) {
  m.get("radius", f.radius);
  f.polygon.clear();
  for (const auto& n : m.sequence("polygon")) f.polygon.push_back(read_point(m, n, "polygon"));
  if (!f.polygon.empty()) {
    if (f.polygon.size() < 3) m.fail("polygon", std::to_string(f.polygon.size()) + " points", "needs at least 3 points");
    f.update_circumscribed();
  }
  m.finish();
}

void read_robot(YamlMap m, hal::sim::RobotConfig& r) {
  {
    YamlMap w = m.child("wheels");
    w.get("wheel_radius", r.wheels.wheel_radius);
    w.get("track_width", r.wheels.track_width);
    w.finish();
  }
  m.get("max_wheel_speed", r.max_wheel_speed);
  m.get("max_wheel_accel", r.max_wheel_accel);
  m.get("encoder_noise", r.encoder_noise);
  read_footprint(m.child("footprint"), r.footprint);
  m.finish();
}

void read_laser(YamlMap m, hal::sim::LaserModelConfig& l) {
  m.get("beams", l.beams);
  m.get("fov_deg", l.fov_deg);
  m.get("range_min", l.range_min);
  m.get("range_max", l.range_max);
  m.get("rate_hz", l.rate_hz);
  m.get("noise_sigma", l.noise_sigma);
  m.get("dropout_probability", l.dropout_probability);
  if (m.has("mount")) l.X_base_laser = read_pose(m.child("mount"));
  else (void)m.child("mount");
  m.finish();
}

void read_localisation(YamlMap m, hal::sim::LocalisationNoiseConfig& c) {
  m.get("rate_hz", c.rate_hz);
  m.get("sigma_xy", c.sigma_xy);
  m.get("sigma_yaw", c.sigma_yaw);
  m.finish();
}

void read_walker(YamlMap m, hal::sim::WalkerConfig& w) {
  for (const auto& n : m.sequence("waypoints")) w.waypoints.push_back(read_point(m, n, "waypoints"));
  if (w.waypoints.empty()) m.fail("waypoints", "(none)", "needs at least one [x, y] point");
  m.get("speed", w.speed);
  m.get("start_delay_s", w.start_delay_s);
  // A single number pauses at every waypoint; a list gives one pause per waypoint.
  if (m.is_sequence("pause_s")) {
    for (const auto& n : m.sequence("pause_s")) w.pause_s.push_back(m.scalar<double>(n, "pause_s"));
  } else if (m.has("pause_s")) {
    double p = 0.0;
    m.get("pause_s", p);
    w.pause_s = {p};
  }
  m.get("loop", w.loop);
  m.get("radius", w.radius);
  read_xy(m, "offset", w.offset);
  m.get("trigger_distance", w.trigger_distance);
  m.finish();
}

void read_replay(YamlMap& m, hal::sim::ReplayConfig& r, const std::filesystem::path& base) {
  std::string file;
  m.require("file", file);
  r.file = std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : base / file;
  double rot_deg = 0.0;
  m.get("rotation_deg", rot_deg);
  r.rotation_rad = rot_deg * kDegToRad;
  read_xy(m, "translation", r.translation);
  m.get("time_offset_s", r.time_offset_s);
  m.get("time_start_s", r.time_start_s);
  m.get("window_s", r.window_s);
  for (const auto& n : m.sequence("ids")) r.ids.push_back(m.scalar<int>(n, "ids"));
  m.get("radius", r.radius);
  m.finish();
}

void read_crowd_agent(YamlMap m, hal::sim::CrowdAgentConfig& a) {
  if (!m.has("start")) m.fail("start", "(missing)", "is required ([x, y] m)");
  if (!m.has("goal")) m.fail("goal", "(missing)", "is required ([x, y] m)");
  read_xy(m, "start", a.start);
  read_xy(m, "goal", a.goal);
  m.get("speed", a.speed);
  m.get("radius", a.radius);
  m.get("start_delay_s", a.start_delay_s);
  std::string then = "stop";
  m.get("then", then);
  if (then == "stop") a.then = hal::sim::CrowdGoalAction::Stop;
  else if (then == "return") a.then = hal::sim::CrowdGoalAction::Return;
  else if (then == "loop") a.then = hal::sim::CrowdGoalAction::Loop;
  else m.fail("then", then, "must be stop, return or loop");
  m.finish();
}

/// people.crowd: social-force agents (hal/sim/crowd.hpp has the model and the defaults).
void read_crowd(YamlMap m, hal::sim::CrowdConfig& c) {
  const auto agents = m.sequence("agents");
  for (std::size_t i = 0; i < agents.size(); ++i) {
    hal::sim::CrowdAgentConfig a;
    read_crowd_agent(m.element(agents[i], "agents", i), a);
    c.agents.push_back(a);
  }
  m.get("relaxation_time_s", c.relaxation_time_s);
  {
    YamlMap r = m.child("repulsion");
    r.get("strength", c.repulsion_strength);
    r.get("range", c.repulsion_range);
    r.get("step_s", c.repulsion_step_s);
    r.finish();
  }
  {
    YamlMap r = m.child("wall_repulsion");
    r.get("strength", c.wall_strength);
    r.get("range", c.wall_range);
    r.finish();
  }
  m.get("max_speed_factor", c.max_speed_factor);
  m.get("field_of_view_deg", c.field_of_view_deg);
  m.get("out_of_view_factor", c.out_of_view_factor);
  m.get("goal_tolerance", c.goal_tolerance);
  m.get("time_step_s", c.time_step_s);
  m.get("sees_robot", c.sees_robot);
  m.finish();
}

void read_people(YamlMap m, hal::sim::WorldConfig& w, const std::filesystem::path& base) {
  const auto walkers = m.sequence("walkers");
  for (std::size_t i = 0; i < walkers.size(); ++i) {
    hal::sim::WalkerConfig c;
    read_walker(m.element(walkers[i], "walkers", i), c);
    w.walkers.push_back(std::move(c));
  }
  const auto replays = m.sequence("replays");
  for (std::size_t i = 0; i < replays.size(); ++i) {
    hal::sim::ReplayConfig c;
    YamlMap e = m.element(replays[i], "replays", i);
    read_replay(e, c, base);
    w.replays.push_back(std::move(c));
  }
  read_crowd(m.child("crowd"), w.crowd);
  m.get("max_people", w.max_people);
  m.finish();
}

void read_estimation(YamlMap m, estimation::EstimationConfig& e) {
  {
    YamlMap o = m.child("odometry");
    o.get("alpha_trans", e.odometry.alpha_trans);
    o.get("alpha_rot", e.odometry.alpha_rot);
    o.finish();
  }
  {
    YamlMap p = m.child("pose");
    p.get("initial_sigma_xy", e.pose.initial_sigma_xy);
    p.get("initial_sigma_yaw", e.pose.initial_sigma_yaw);
    p.get("max_fix_age_s", e.pose.max_fix_age_s);
    p.finish();
  }
  {
    YamlMap c = m.child("costmap");
    c.get("size_x", e.costmap.size_x);
    c.get("size_y", e.costmap.size_y);
    c.get("resolution", e.costmap.resolution);
    c.get("obstacle_range", e.costmap.obstacle_range);
    c.get("raytrace_range", e.costmap.raytrace_range);
    c.get("clear_on_no_return", e.costmap.clear_on_no_return);
    c.get("inflation_radius", e.costmap.inflation_radius);
    c.get("cost_scaling", e.costmap.cost_scaling);
    c.get("max_distance", e.costmap.max_distance);
    c.get("scans_to_clear", e.costmap.scans_to_clear);
    c.finish();
  }
  read_people_tracker_config(m.raw("people_tracker"), m.qualify("people_tracker"), m.file(), e.people_tracker);
  m.finish();
}

void read_planner(YamlMap m, planning::PlannerConfig& p) {
  {
    YamlMap g = m.child("global");
    g.get("lookahead", p.global.lookahead);
    g.get("blocked_cycles_to_replan", p.global.blocked_cycles_to_replan);
    g.get("max_path_points", p.global.max_path_points);
    g.get("blocked_check_distance", p.global.blocked_check_distance);
    g.get("overlay_refresh_cycles", p.global.overlay_refresh_cycles);
    g.get("clearance_distance", p.global.nf.clearance_distance);
    g.get("clearance_weight", p.global.nf.clearance_weight);
    g.get("unknown_is_free", p.global.nf.unknown_is_free);
    g.finish();
  }
  {
    YamlMap d = m.child("dwa");
    auto& c = p.dwa;
    d.get("nv", c.nv);
    d.get("nw", c.nw);
    d.get("horizon_s", c.horizon_s);
    d.get("dt_s", c.dt_s);
    d.get("v_min", c.v_min);
    d.get("v_max", c.v_max);
    d.get("w_max", c.w_max);
    d.get("acc_v", c.acc_v);
    d.get("acc_w", c.acc_w);
    d.get("actuation_latency_s", c.actuation_latency_s);
    d.get("goal_tolerance", c.goal_tolerance);
    d.get("stuck_distance", c.stuck_distance);
    d.get("stuck_time_s", c.stuck_time_s);
    d.get("weight_progress", c.weight_progress);
    d.get("weight_speed", c.weight_speed);
    d.get("weight_heading", c.weight_heading);
    d.get("weight_clearance", c.weight_clearance);
    d.get("clearance_saturation", c.clearance_saturation);
    d.get("weight_oscillation", c.weight_oscillation);
    d.get("oscillation_window_s", c.oscillation_window_s);
    d.get("oscillation_w_epsilon", c.oscillation_w_epsilon);
    d.get("oscillation_v_epsilon", c.oscillation_v_epsilon);
    d.get("rotate_tolerance", c.rotate_tolerance);
    d.get("rollout", c.rollout);
    d.finish();
  }
  m.get("variant", p.variant);
  {
    YamlMap o = m.child("moving_obstacles");
    auto& c = p.moving_obstacles;
    o.get("margin", c.margin);
    o.get("horizon_s", c.horizon_s);
    o.get("max_age_s", c.max_age_s);
    o.get("max_position_sigma", c.max_position_sigma);
    o.get("max_velocity_sigma", c.max_velocity_sigma);
    o.get("weight", c.weight);
    o.get("clearance_saturation", c.clearance_saturation);
    o.finish();
  }
  {
    YamlMap o = m.child("collision_probability");
    auto& c = p.collision_probability;
    o.get("policy", c.policy);
    o.get("unexplored", c.unexplored);
    o.get("static_obstacles", c.static_obstacles);
    o.get("weight", c.weight);
    o.get("step_discount", c.step_discount);
    o.get("reject_above", c.reject_above);
    o.get("fallback_margin", c.fallback_margin);
    o.get("fallback_rule", c.fallback_rule);
    o.get("early_exit", c.early_exit);
    o.get("until_goal", c.until_goal);
    o.get("score_bound", c.score_bound);
    o.get("beta", c.beta);
    o.get("max_age_s", c.max_age_s);
    o.get("max_pose_sigma_xy", c.max_pose_sigma_xy);
    o.get("max_pose_sigma_yaw", c.max_pose_sigma_yaw);
    o.get("max_people", c.max_people);
    auto& q = c.people;
    o.get("beta_prior_shape", q.prior.shape);
    o.get("beta_prior_scale", q.prior.scale);
    o.get("beta_samples", q.prior.samples);
    o.get("q", q.q);
    o.get("q_standing", q.q_standing);
    o.get("standing_speed", q.standing_speed);
    o.get("walking_speed", q.walking_speed);
    o.get("mixture", q.mixture);
    o.get("history_s", q.history_s);
    o.get("negligible_probability", q.negligible_probability);
    o.get("max_person_speed", q.max_person_speed);
    o.get("unexplored_max_s", q.unexplored_max_s);
    o.get("alpha_trans", q.robot.alpha_trans);
    o.get("min_sigma_xy", q.robot.min_sigma_xy);
    o.finish();
  }
  m.finish();
}

void read_perception(YamlMap m, PerceptionConfig& p) {
  m.get("mode", p.mode);
  m.get("people_rate_hz", p.people_rate_hz);
  m.get("sigma_xy", p.oracle.sigma_xy);
  m.get("sigma_v", p.oracle.sigma_v);
  m.get("range", p.oracle.range);
  m.get("dropout_probability", p.oracle.dropout_probability);
  m.finish();
}

void read_thread(YamlMap m, ThreadSettings& t) {
  m.get("priority", t.priority);
  t.cpus.clear();
  for (const auto& n : m.sequence("cpus")) t.cpus.push_back(m.scalar<int>(n, "cpus"));
  m.finish();
}

void read_runtime(YamlMap m, RuntimeConfig& r) {
  m.get("planner_rate_hz", r.planner_rate_hz);
  m.get("drive_rate_hz", r.drive_rate_hz);
  m.get("physics_rate_hz", r.physics_rate_hz);
  m.get("wheel_state_rate_hz", r.wheel_state_rate_hz);
  m.get("snapshot_rate_hz", r.snapshot_rate_hz);
  m.get("log_grid_rate_hz", r.log_grid_rate_hz);
  m.get("log_truth_rate_hz", r.log_truth_rate_hz);
  m.get("max_consecutive_overruns", r.max_consecutive_overruns);
  m.get("command_timeout_periods", r.command_timeout_periods);
  m.get("stale_laser_periods", r.stale_laser_periods);
  m.get("ramp_decel_v", r.ramp_decel_v);
  m.get("ramp_decel_w", r.ramp_decel_w);
  m.get("end_on_safe_state", r.end_on_safe_state);
  m.get("lock_memory", r.process.lock_memory);
  YamlMap threads = m.child("threads");
  read_thread(threads.child("planner"), r.planner_thread);
  read_thread(threads.child("estimation"), r.estimation_thread);
  read_thread(threads.child("drive"), r.drive_thread);
  read_thread(threads.child("sim"), r.sim_thread);
  threads.finish();
  m.finish();
}

/// An integer key read wide and range-checked before narrowing (yaml-cpp reads
/// uint8_t as a character and wraps negative numbers into unsigned types).
template <class T>
void get_int(YamlMap& m, const std::string& key, T& out, std::int64_t lo, std::int64_t hi) {
  if (!m.has(key)) return;
  std::int64_t v = static_cast<std::int64_t>(out);
  m.get(key, v);
  if (v < lo || v > hi) {
    m.fail(key, std::to_string(v), "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  out = static_cast<T>(v);
}

void read_drive_fault(YamlMap m, DriveFaultEvent& f) {
  m.require("at_s", f.at_s);
  m.require("kind", f.kind);
  m.get("node", f.node);
  m.get("value", f.value);
  m.finish();
}

// Keys are the DriveBusConfig field names, so validation messages name the YAML key.
void read_drives(YamlMap m, DrivesConfig& d) {
  auto& c = d.can;
  m.get("backend", d.backend);
  m.get("bus", d.bus);
  get_int(m, "left_node_id", c.left_node_id, 0, 255);
  get_int(m, "right_node_id", c.right_node_id, 0, 255);
  get_int(m, "controller_node_id", c.controller_node_id, 0, 255);
  m.get("invert_left", c.invert_left);
  m.get("invert_right", c.invert_right);
  get_int(m, "counts_per_rev", c.counts_per_rev, 0, 0xFFFFFFFF);
  get_int(m, "gear_motor_revs", c.gear_motor_revs, 0, 0xFFFFFFFF);
  get_int(m, "gear_shaft_revs", c.gear_shaft_revs, 0, 0xFFFFFFFF);
  m.get("velocity_unit", c.velocity_unit);
  get_int(m, "operation_mode", c.operation_mode, -128, 127);
  m.get("profile_acceleration", c.profile_acceleration);
  m.get("profile_deceleration", c.profile_deceleration);
  m.get("quick_stop_deceleration", c.quick_stop_deceleration);
  m.get("max_wheel_velocity", c.max_wheel_velocity);
  get_int(m, "drive_heartbeat_ms", c.drive_heartbeat_ms, 0, 0xFFFF);
  get_int(m, "drive_heartbeat_timeout_ms", c.drive_heartbeat_timeout_ms, 0, 0xFFFF);
  get_int(m, "controller_heartbeat_ms", c.controller_heartbeat_ms, 0, 0xFFFF);
  get_int(m, "drive_consumer_time_ms", c.drive_consumer_time_ms, 0, 0xFFFF);
  m.get("sync_rate", c.sync_rate);
  m.get("sdo_timeout", c.sdo_timeout);
  m.get("sdo_retries", c.sdo_retries);
  m.get("boot_timeout", c.boot_timeout);
  m.get("enable_timeout", c.enable_timeout);
  m.get("disable_timeout", c.disable_timeout);
  {
    YamlMap e = m.child("emulator");
    e.get("motor_time_constant", d.emulator.motor_time_constant);
    e.get("max_acceleration", d.emulator.max_acceleration);
    e.get("boot_time", d.emulator.boot_time);
    e.get("seed", d.emulator.seed);
    e.finish();
  }
  const auto faults = m.sequence("faults");
  for (std::size_t i = 0; i < faults.size(); ++i) {
    DriveFaultEvent f;
    read_drive_fault(m.element(faults[i], "faults", i), f);
    d.faults.push_back(std::move(f));
  }
  m.finish();
}

/// The footprint grown by `pad` metres: a larger disc, or each polygon vertex
/// pushed out along its direction from base_link.
Footprint padded(const Footprint& f, double pad) {
  Footprint out = f;
  out.radius = f.radius + pad;
  for (auto& p : out.polygon) {
    const double n = p.norm();
    if (n > 0.0) p *= (n + pad) / n;
  }
  if (!out.polygon.empty()) out.update_circumscribed();
  return out;
}

/// Values that several modules must agree on come from one key each.
void propagate_shared(ControllerConfig& c) {
  c.estimation.odometry.wheels = c.world.robot.wheels;
  c.estimation.X_base_laser = c.world.laser.X_base_laser;
  c.estimation.max_people = c.world.max_people;
  // The people tracker: in `pipeline` perception, on scans of the laser's beam count.
  c.estimation.track_people = c.perception.tracks_people();
  c.estimation.people_tracker.beams = c.sensors.laser.is_scip() ? c.sensors.laser.expected_beams : c.world.laser.beams;
  c.planner.footprint = padded(c.world.robot.footprint, c.footprint_padding);
  c.planner.global.nf.robot_radius = c.planner.footprint.inscribed_radius();
  c.estimation.costmap.inscribed_radius = c.planner.footprint.inscribed_radius();
  c.planner.dwa.control_period_s = 1.0 / c.runtime.planner_rate_hz;
  // The emulated drives are the simulated robot's motors: same limits.
  c.drives.emulator.max_velocity = c.world.robot.max_wheel_speed;
  c.drives.emulator.max_acceleration = std::min(c.drives.emulator.max_acceleration, c.world.robot.max_wheel_accel);
  c.drives.can.max_wheel_velocity = std::min(c.drives.can.max_wheel_velocity, c.world.robot.max_wheel_speed);
}

}  // namespace

ControllerConfig load_controller_config(const std::filesystem::path& file) {
  const std::string name = file.string();
  if (!std::filesystem::exists(file)) throw ConfigError(name + ": file not found");
  YAML::Node root;
  try {
    root = YAML::LoadFile(name);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw ConfigError(name + ": cannot read: " + e.what());
  }
  ControllerConfig c = load_controller_config(root, std::filesystem::absolute(file).parent_path(), name);
  c.source = file;
  return c;
}

ControllerConfig load_controller_config(const YAML::Node& root, const std::filesystem::path& base,
                                        const std::string& name) {
  ControllerConfig c;
  c.source = name;
  YamlMap m(root, "", name);
  m.get("mode", c.mode);
  m.get("seed", c.seed);
  m.get("duration_s", c.duration_s);
  std::string map;
  m.require("map", map);
  c.map = std::filesystem::path(map).is_absolute() ? std::filesystem::path(map) : base / map;
  c.start = read_pose(m.child("start"));
  const auto goals = m.sequence("goals");
  for (std::size_t i = 0; i < goals.size(); ++i) {
    YamlMap g = m.element(goals[i], "goals", i);
    Goal goal;
    g.require("x", goal.x);
    g.require("y", goal.y);
    g.finish();
    c.goals.push_back(goal);
  }
  m.get("patrol", c.patrol);
  m.get("stop_on_collision", c.stop_on_collision);
  m.get("write_png", c.write_png);
  m.get("footprint_padding", c.footprint_padding);
  read_robot(m.child("robot"), c.world.robot);
  read_laser(m.child("laser"), c.world.laser);
  read_localisation(m.child("localisation"), c.world.localisation);
  read_people(m.child("people"), c.world, base);
  read_estimation(m.child("estimation"), c.estimation);
  read_planner(m.child("planner"), c.planner);
  read_runtime(m.child("runtime"), c.runtime);
  read_drives(m.child("drives"), c.drives);
  read_sensors(m.child("sensors"), c.sensors);
  read_perception(m.child("perception"), c.perception);
  m.finish();

  propagate_shared(c);
  Validator v;
  c.validate(v);
  throw_if_invalid(v, name);
  return c;
}

}  // namespace carenav::rt
