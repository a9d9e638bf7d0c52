#include "carenav/rt/controller.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <cmath>
#include <numeric>
#include <sstream>
#include <thread>

#include "carenav/hal/can/can_transport_factory.hpp"
#include "carenav/hal/map/map_file.hpp"
#include "carenav/rt/devices/depth_camera_device.hpp"
#include "carenav/rt/devices/laser_device.hpp"
#include "carenav/rt/stages/can_bus_stage.hpp"
#include "carenav/rt/periodic_loop.hpp"
#include "carenav/rt/stages/drive_stage.hpp"
#include "carenav/rt/stages/estimation_stage.hpp"
#include "carenav/rt/telemetry/run_log.hpp"

namespace carenav::rt {
namespace {

std::string describe_point(double x, double y) {
  std::ostringstream os;
  os << "(" << x << ", " << y << ")";
  return os.str();
}

/// Throws ConfigError unless (x, y) is a free cell of the map.
void require_free(const OccupancyGrid& map, double x, double y, const std::string& key, const std::string& map_name) {
  const Eigen::Vector2i c = map.geometry.cell(x, y);
  if (!map.geometry.contains(c.x(), c.y())) {
    throw ConfigError(key + " = " + describe_point(x, y) + ": must lie inside map " + map_name);
  }
  const auto v = map.at(c.x(), c.y());
  if (v != kCellFree) {
    throw ConfigError(key + " = " + describe_point(x, y) + ": must lie in free space of map " + map_name + " (the cell is " +
                      (v == kCellUnknown ? "unknown" : "occupied") + ")");
  }
}

LaserScan scan_prototype(const ControllerConfig& c, const hal::sim::SimWorld& world) {
  return c.sensors.laser.is_scip() ? LaserDevice::make_prototype(c.sensors.laser) : world.make_scan_prototype();
}

/// The estimation configuration as this run uses it: the people tracker runs in
/// `pipeline` perception, on scans of the laser's beam count (also when a test
/// changed the configuration after loading it).
estimation::EstimationConfig estimation_config(const ControllerConfig& c, const LaserScan& scan_proto) {
  estimation::EstimationConfig e = c.estimation;
  e.track_people = c.perception.tracks_people();
  e.people_tracker.beams = static_cast<int>(scan_proto.ranges.size());
  return e;
}

DeviceReport report_of(const std::string& name, Mailbox<DeviceHealthSnapshot>& mb) {
  DeviceReport d;
  d.name = name;
  mb.fetch();
  if (mb.version() == 0) {
    d.state = "not started";
    return d;
  }
  const DeviceHealthSnapshot& s = mb.read();
  d.state = to_string(s.state);
  d.samples = s.health.frames;
  d.rate_hz = s.health.rate_hz();
  d.drops = s.health.drops;
  d.errors = s.health.errors;
  d.last_error = std::string(s.health.last_error_text());
  d.counters = {{"queue_drops", s.queue_drops}};
  return d;
}

TimeNs gcd_period(std::initializer_list<TimeNs> periods) {
  TimeNs g = 0;
  for (TimeNs p : periods) g = std::gcd(g, p);
  // Rates that share no common millisecond grid fall back to a 1 ms tick; the
  // device stage then emits each sample at the first tick after it falls due.
  return g >= kNsPerMillisecond ? g : kNsPerMillisecond;
}

}  // namespace

struct Controller::Parts {
  explicit Parts(const ControllerConfig& c)
      : map(hal::load_map_server(c.map)),
        world(map, c.world, c.start, c.seed),
        pipeline(estimation_config(c, scan_prototype(c, world))),
        planner(map, c.planner),
        wiring(scan_prototype(c, world), pipeline.make_snapshot_prototype()) {
    for (const auto& dc : c.sensors.depth_cameras) {
      wiring.depth_points.push_back(std::make_unique<SpscQueue<DepthPoints, 4>>(DepthCameraDevice::make_prototype(dc)));
      wiring.depth_health.push_back(std::make_unique<Mailbox<DeviceHealthSnapshot>>());
    }
  }

  OccupancyGrid map;
  hal::sim::SimWorld world;
  estimation::EstimationPipeline pipeline;
  planning::Planner planner;
  Wiring wiring;
  TimeNs device_period = 0;
  std::unique_ptr<SimDevicesStage> devices;
  std::unique_ptr<EstimationStage> estimation;
  std::unique_ptr<PlannerStage> planning;
  std::unique_ptr<DriveStage> drive;
  // CAN backend: the client, its bus node, and (simulation) the emulated drives.
  std::unique_ptr<EmulatedDrives> emulated;
  std::unique_ptr<hal::can::CanTransport> can_transport;
  std::unique_ptr<hal::can::Cia402Client> can_client;
  std::unique_ptr<CanBusStage> can;
  // Real sensors (real time only), built when the run starts.
  std::unique_ptr<LaserDevice> laser;
  std::vector<std::unique_ptr<DepthCameraDevice>> depth;
  VirtualClock virtual_clock;
  LoopStats planner_loop{};
  LatencyHistogram planner_wakeup;
  std::string rt_settings = "not requested (deterministic simulation)";
  TimeNs end_time = 0;
  // --log (telemetry/run_log.hpp): queues, taps on the stages' threads, the writer.
  std::unique_ptr<telemetry::TelemetryQueues> telemetry;
  std::unique_ptr<telemetry::EstimationRecorder> estimation_recorder;
  std::unique_ptr<telemetry::PlannerTap> planner_tap;
  std::unique_ptr<telemetry::TruthTap> truth_tap;
  std::unique_ptr<telemetry::RunLog> log;
  std::unique_ptr<telemetry::LogDrainStage> log_drain;
  std::atomic<std::uint64_t> planner_overruns{0};
  std::string log_error;
};

Controller::Controller(const ControllerConfig& cfg) : cfg_(cfg) {
  parts_ = std::make_unique<Parts>(cfg_);
  Parts& p = *parts_;
  const std::string map_name = cfg_.map.string();
  require_free(p.map, cfg_.start.x, cfg_.start.y, "start", map_name);
  for (std::size_t i = 0; i < cfg_.goals.size(); ++i) {
    require_free(p.map, cfg_.goals[i].x, cfg_.goals[i].y, "goals[" + std::to_string(i) + "]", map_name);
  }
  p.pipeline.set_initial_pose(cfg_.start);
  // The static map's structure is not people (clusters and births on it are dropped).
  p.pipeline.set_people_map(p.map);

  const auto& rtc = cfg_.runtime;
  SimDevicesConfig dev;
  dev.laser_period = hz_to_period(cfg_.world.laser.rate_hz);
  dev.wheel_period = hz_to_period(rtc.wheel_state_rate_hz);
  dev.fix_period = hz_to_period(cfg_.world.localisation.rate_hz);
  dev.emit_laser = !cfg_.sensors.laser.is_scip();
  if (cfg_.perception.is_oracle()) {
    dev.people_period = hz_to_period(cfg_.perception.people_rate_hz);
    dev.people_oracle = cfg_.perception.oracle;
    dev.max_people = static_cast<std::size_t>(cfg_.estimation.max_people);
    dev.people_seed = cfg_.seed;
  }
  p.device_period = gcd_period({dev.laser_period, dev.wheel_period, dev.fix_period, hz_to_period(rtc.physics_rate_hz),
                                dev.people_period > 0 ? dev.people_period : dev.laser_period});
  const auto& dr = cfg_.drives;
  if (dr.backend == "can") {
    p.can_client = std::make_unique<hal::can::Cia402Client>(dr.can);
    if (dr.bus == "inprocess") {
      p.emulated = std::make_unique<EmulatedDrives>(dr);
      p.can_transport = p.emulated->connect_controller();
      dev.wheels = SimDevicesConfig::WheelSource::kEmulatedDrives;
    } else {
      std::string error;
      p.can_transport = hal::can::open_can_transport(dr.bus, error);
      if (!p.can_transport) throw ConfigError("drives.bus = " + dr.bus + ": " + error);
      dev.wheels = SimDevicesConfig::WheelSource::kDriveFeedback;
    }
    p.can = std::make_unique<CanBusStage>(p.wiring, *p.can_client, *p.can_transport);
  }
  p.devices = std::make_unique<SimDevicesStage>(p.world, p.wiring, dev, p.emulated.get());
  p.estimation = std::make_unique<EstimationStage>(p.pipeline, p.wiring, scan_prototype(cfg_, p.world),
                                                   hz_to_period(rtc.snapshot_rate_hz));

  PlannerStageConfig pc;
  pc.goals = cfg_.goals;
  pc.patrol = cfg_.patrol;
  pc.period = hz_to_period(rtc.planner_rate_hz);
  const TimeNs laser_period =
      cfg_.sensors.laser.is_scip() ? from_seconds(cfg_.sensors.laser.nominal_period_s) : dev.laser_period;
  pc.stale_laser_after = static_cast<TimeNs>(rtc.stale_laser_periods * static_cast<double>(laser_period));
  // Every goal must be reachable from where the robot will be when it is set: the
  // start, the previous goal, and for a patrol the last goal back to the first.
  // Checked now, with one wavefront per goal, so that the run cannot fail later.
  for (std::size_t i = 0; i < cfg_.goals.size(); ++i) {
    const auto& g = cfg_.goals[i];
    const Eigen::Vector2d from = i == 0 ? cfg_.start.translation() : Eigen::Vector2d(cfg_.goals[i - 1].x, cfg_.goals[i - 1].y);
    const std::string key = "goals[" + std::to_string(i) + "]";
    if (!p.planner.set_goal({g.x, g.y}) || !std::isfinite(p.planner.global().nf().value_at(from))) {
      throw ConfigError(key + " = " + describe_point(g.x, g.y) + ": must be reachable from " +
                        (i == 0 ? std::string("start") : "goals[" + std::to_string(i - 1) + "]") + " in map " + map_name);
    }
  }
  if (cfg_.patrol && cfg_.goals.size() > 1) {
    const auto& first = cfg_.goals.front();
    const auto& last = cfg_.goals.back();
    if (!p.planner.set_goal({first.x, first.y}) || !std::isfinite(p.planner.global().nf().value_at({last.x, last.y}))) {
      throw ConfigError("goals[0] = " + describe_point(first.x, first.y) + ": must be reachable from the last goal for a patrol");
    }
  }
  p.planning = std::make_unique<PlannerStage>(p.planner, p.wiring, pc);

  DriveStageConfig dc;
  dc.wheels = cfg_.world.robot.wheels;
  dc.period = hz_to_period(rtc.drive_rate_hz);
  dc.command_timeout = static_cast<TimeNs>(rtc.command_timeout_periods * static_cast<double>(pc.period));
  dc.decel_v = rtc.ramp_decel_v;
  dc.decel_w = rtc.ramp_decel_w;
  p.drive = std::make_unique<DriveStage>(p.wiring, dc);
  p.end_time = from_seconds(cfg_.duration_s);
}

Controller::~Controller() = default;

const OccupancyGrid& Controller::map() const { return parts_->map; }

bool Controller::check_end(TimeNs now) {
  Parts& p = *parts_;
  if (cfg_.runtime.end_on_safe_state && p.wiring.safety.latched()) p.planning->finish(Outcome::SafeStop, now);
  if (cfg_.stop_on_collision && p.devices->collisions() > 0) p.planning->finish(Outcome::Collision, now);
  if (now >= p.end_time) p.planning->finish(cfg_.patrol ? Outcome::PatrolDone : Outcome::Timeout, now);
  return p.planning->outcome() != Outcome::Running;
}

void Controller::run_deterministic(const RunOptions& options) {
  Parts& p = *parts_;
  DeterministicScheduler s(p.virtual_clock);
  // Fixed order per instant: devices (physics catch-up, then HAL samples) →
  // estimation → planner → drive; the drives' command reaches the physics at the
  // next device tick (DESIGN §3).
  s.add(*p.devices, p.device_period);
  if (p.truth_tap) s.add(*p.truth_tap, p.device_period);
  s.add(*p.estimation, 0);
  s.add(*p.planning, hz_to_period(cfg_.runtime.planner_rate_hz));
  if (p.planner_tap) s.add(*p.planner_tap, hz_to_period(cfg_.runtime.planner_rate_hz));
  s.add(*p.drive, hz_to_period(cfg_.runtime.drive_rate_hz));
  if (p.can) s.add(*p.can, hz_to_period(cfg_.runtime.drive_rate_hz));
  if (p.log_drain) s.add(*p.log_drain, 0);  // last: the log drains at the end of every instant
  if (options.on_ready) options.on_ready();
  s.run_until(
      p.end_time, [&] { return check_end(p.virtual_clock.now()) || (options.stop && options.stop->load()); },
      options.observer);
  if (options.stop && options.stop->load()) p.planning->finish(Outcome::Stopped, p.virtual_clock.now());
  check_end(p.virtual_clock.now());
  if (p.can && !p.wiring.safety.latched()) {
    // The orderly end, as on the robot: the wheels ramp to zero, then the drives
    // are disabled. Bounded by the client's own disable timeout.
    p.can->request_disable();
    const TimeNs limit = p.virtual_clock.now() + from_seconds(cfg_.drives.can.disable_timeout + 1.0);
    s.run_until(limit, [&] { return p.can->disabled() || p.wiring.safety.latched(); }, options.observer);
    // A few more cycles so the drives' last statuswords (Ready to switch on) arrive.
    const TimeNs settle = p.virtual_clock.now() + 50 * kNsPerMillisecond;
    s.run_until(settle, [] { return false; }, options.observer);
  }
}

void Controller::run_threads(const RunOptions& options) {
  Parts& p = *parts_;
  const auto& rtc = cfg_.runtime;
  MonotonicClock clock;
  std::string first_refusal;  // written by the reporter under its own lock, at start-up only
  RtSettingsReporter reporter([&](std::string_view m) {
    if (first_refusal.empty()) first_refusal = m;
    if (options.log) options.log(std::string(m));
  });
  reporter.report(apply_process_settings(rtc.process));
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> planner_cycles{0};  // the main thread's view of planner health
  const TimeNs t0 = clock.now() + 20 * kNsPerMillisecond;  // every loop starts on the same grid
  auto ctl_now = [&] { return clock.now() - t0; };

  // `then` runs right after `stage` in the same cycle (the CAN thread: actuation, then the bus).
  auto periodic = [&](const ThreadSettings& ts, TimeNs period, Stage& stage, bool is_planner, Stage* then = nullptr) {
    return std::thread([&, period, is_planner, then] {
      reporter.report(apply_thread_settings(ts));
      PeriodicLoopConfig lc;
      lc.period = period;
      lc.max_consecutive_overruns = rtc.max_consecutive_overruns;
      PeriodicLoop loop(clock, lc);
      loop.start(t0);
      while (!stop.load(std::memory_order_acquire)) {
        const TimeNs deadline = loop.wait_next();
        stage.tick(deadline - t0);
        if (then) then->tick(deadline - t0);
        if (is_planner) planner_cycles.store(p.planning->stats().cycles, std::memory_order_release);
        if (loop.end_cycle() && is_planner) {
          p.wiring.safety.latch(SafeReason::kPlannerOverruns, "consecutive planner overruns", deadline - t0);
        }
        if (is_planner) p.planner_overruns.store(loop.stats().overruns, std::memory_order_release);
      }
      if (is_planner) {
        p.planner_loop = loop.stats();
        p.planner_wakeup.merge(loop.wakeup_latency());
      }
    });
  };

  std::thread estimation([&] {
    reporter.report(apply_thread_settings(rtc.estimation_thread));
    while (!stop.load(std::memory_order_acquire)) {
      const std::uint32_t seen = p.wiring.estimation_bell.sequence();
      p.estimation->tick(ctl_now());
      p.wiring.estimation_bell.wait(seen, 50 * kNsPerMillisecond);
    }
  });
  // Real sensors: one thread each, polling with a bounded wait so stop is prompt.
  std::vector<std::thread> device_threads;
  if (cfg_.sensors.laser.is_scip()) {
    p.laser = std::make_unique<LaserDevice>(cfg_.sensors.laser, p.wiring.scans, p.wiring.estimation_bell,
                                            p.wiring.laser_health, t0);
    device_threads.emplace_back([&] {
      reporter.report(apply_thread_settings(rtc.sim_thread));
      while (!stop.load(std::memory_order_acquire)) p.laser->poll(50 * kNsPerMillisecond);
    });
  }
  for (std::size_t i = 0; i < cfg_.sensors.depth_cameras.size(); ++i) {
    p.depth.push_back(std::make_unique<DepthCameraDevice>(cfg_.sensors.depth_cameras[i], *p.wiring.depth_points[i],
                                                          &p.wiring.estimation_bell, *p.wiring.depth_health[i],
                                                          [&clock, t0] { return clock.now() - t0; }));
    DepthCameraDevice* d = p.depth.back().get();
    device_threads.emplace_back([&, d] {
      while (!stop.load(std::memory_order_acquire)) d->poll(50 * kNsPerMillisecond);
    });
  }
  std::thread sim = periodic(rtc.sim_thread, p.device_period, *p.devices, false, p.truth_tap.get());
  std::thread planner =
      periodic(rtc.planner_thread, hz_to_period(rtc.planner_rate_hz), *p.planning, true, p.planner_tap.get());
  // The log writer: its own thread at normal priority; a failure stops logging, never the run.
  std::atomic<bool> writer_stop{false};
  std::thread writer;
  if (p.log) {
    writer = std::thread([&] {
      try {
        while (!writer_stop.load(std::memory_order_acquire)) {
          p.log->drain(std::max<TimeNs>(ctl_now(), 0));
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
      } catch (const std::exception& e) {
        p.log_error = e.what();
      }
    });
  }
  std::thread drive = periodic(rtc.drive_thread, hz_to_period(rtc.drive_rate_hz), *p.drive, false, p.can.get());

  // Main thread: end conditions, stop requests, service notifications and one
  // status line a second.
  TimeNs next_status = 0;
  TimeNs ended_at = -1;
  bool ready_sent = false, stopping_sent = false;
  TimeNs drives_done_at = -1;
  std::uint64_t cycles_at_last_check = 0;
  TimeNs next_health = 0;
  const TimeNs disable_limit = from_seconds(cfg_.drives.can.disable_timeout + 0.5);
  while (true) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const TimeNs now = ctl_now();
    if (options.stop && options.stop->load()) {
      p.planning->finish(Outcome::Stopped, now);
      if (!stopping_sent && options.on_stopping) options.on_stopping();
      stopping_sent = true;
    }
    const bool ended = check_end(now);
    if (ended && ended_at < 0) {
      ended_at = now;
      if (p.can) p.can->request_disable();
    }
    const std::uint64_t cycles = planner_cycles.load(std::memory_order_acquire);
    // READY once the HAL is up: the drives enabled (CAN) and the planner has run.
    if (!ready_sent && cycles > 0 && (!p.can || p.can->enabled_once())) {
      ready_sent = true;
      if (options.on_ready) options.on_ready();
    }
    // The watchdog is fed only while the planner loop makes progress.
    if (now >= next_health) {
      if (ready_sent && cycles > cycles_at_last_check && options.on_healthy) options.on_healthy();
      cycles_at_last_check = cycles;
      next_health = now + kNsPerSecond / 2;
    }
    if ((options.log || options.on_status) && now >= next_status) {
      auto& mb = p.devices->progress();
      mb.fetch();
      const auto& pr = mb.read();
      std::ostringstream os;
      os.setf(std::ios::fixed);
      os.precision(2);
      os << "t=" << to_seconds(now) << " s  pose=(" << pr.X_map_base.x << ", " << pr.X_map_base.y << ")  v="
         << pr.twist.v << " m/s  goal " << p.planning->goal_index() + 1 << "/" << cfg_.goals.size()
         << "  status=" << planning::to_string(p.planning->last_result().status);
      if (p.wiring.safety.latched()) os << "  SAFE STATE: " << to_string(p.wiring.safety.reason());
      if (options.log) options.log(os.str());
      if (options.on_status) options.on_status(os.str());
      next_status = now + kNsPerSecond;
    }
    // After the end, keep the loops running so the wheels ramp to zero and the
    // drives are disabled (CAN); bounded, and not waited for in the safe state.
    if (ended) {
      const bool drives_done = !p.can || p.can->disabled() || p.wiring.safety.latched();
      if (drives_done && drives_done_at < 0) drives_done_at = now;
      const bool settled = drives_done && now - drives_done_at >= 60 * kNsPerMillisecond;
      if (now - ended_at > 300 * kNsPerMillisecond && (settled || now - ended_at > disable_limit)) break;
    }
  }
  stop.store(true, std::memory_order_release);
  p.wiring.estimation_bell.ring();
  sim.join();
  for (auto& t : device_threads) t.join();
  planner.join();
  drive.join();
  estimation.join();
  writer_stop.store(true, std::memory_order_release);
  if (writer.joinable()) writer.join();
  reporter.print_summary();
  p.rt_settings = reporter.refusals() == 0
                      ? "all requested settings granted"
                      : std::to_string(reporter.refusals()) + " refused (" + first_refusal + ")";
}

RunResult Controller::run(const RunOptions& options) {
  if (!options.realtime) {
    // Real devices and external buses run on their own clocks: the deterministic
    // scheduler cannot drive them.
    if (cfg_.drives.external_bus()) {
      throw ConfigError("drives.bus = " + cfg_.drives.bus + ": an external CAN bus runs in real time; start with --realtime");
    }
    if (cfg_.sensors.laser.is_scip()) {
      throw ConfigError("sensors.laser.source = scip: a real laser runs in real time; start with --realtime");
    }
    if (!cfg_.sensors.depth_cameras.empty()) {
      throw ConfigError("sensors.depth_cameras: real cameras run in real time; start with --realtime");
    }
  }
  if (!options.log_file.empty()) start_log(options);
  const auto w0 = std::chrono::steady_clock::now();
  if (options.realtime) run_threads(options);
  else run_deterministic(options);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  return collect(options, wall);
}

void Controller::start_log(const RunOptions& options) {
  Parts& p = *parts_;
  telemetry::RunLogInfo info;
  if (!cfg_.source.empty()) {
    std::ifstream in(cfg_.source, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    info.config_yaml = text.str();
    info.config_file = std::filesystem::absolute(cfg_.source).string();
  }
  info.seed = cfg_.seed;
  info.duration_s = cfg_.duration_s;
  info.realtime = options.realtime;
  info.map = &p.map;
  info.X_base_laser = cfg_.estimation.X_base_laser;
  const LaserScan proto = scan_prototype(cfg_, p.world);
  p.telemetry = std::make_unique<telemetry::TelemetryQueues>(proto, p.wiring.snapshot.read().costmap,
                                                             p.planner.global().nf().geometry(),
                                                             static_cast<std::size_t>(cfg_.estimation.max_people));
  p.estimation_recorder = std::make_unique<telemetry::EstimationRecorder>(*p.telemetry, proto);
  p.estimation->set_tap(p.estimation_recorder.get());
  p.planner_tap = std::make_unique<telemetry::PlannerTap>(*p.telemetry, *p.planning, p.planner, p.wiring,
                                                          from_seconds(1.0 / cfg_.runtime.log_grid_rate_hz));
  p.truth_tap = std::make_unique<telemetry::TruthTap>(*p.telemetry, p.world, from_seconds(1.0 / cfg_.runtime.log_truth_rate_hz));
  p.log = std::make_unique<telemetry::RunLog>(options.log_file, info, *p.telemetry,
                                              telemetry::EventSources{&p.wiring, p.planning.get(),
                                                                      options.realtime ? &p.planner_overruns : nullptr});
  if (!options.realtime) p.log_drain = std::make_unique<telemetry::LogDrainStage>(*p.log);
}

ReplayParts Controller::replay_parts() {
  Parts& p = *parts_;
  return {p.wiring, *p.estimation, *p.planning, p.virtual_clock, hz_to_period(cfg_.runtime.planner_rate_hz)};
}

RunResult Controller::collect(const RunOptions& options, double wall_s) {
  Parts& p = *parts_;
  RunResult r;
  if (p.log) {
    try {
      p.log->finish(to_string(p.planning->outcome()), p.planning->outcome_time());
    } catch (const std::exception& e) {
      if (p.log_error.empty()) p.log_error = e.what();
    }
    r.log = p.log->summary();
    r.log.error = p.log_error;
  }
  r.realtime = options.realtime;
  r.seed = cfg_.seed;
  r.config_file = cfg_.source.string();
  r.outcome = p.planning->outcome();
  r.sim_time_s = to_seconds(p.planning->outcome_time());
  r.wall_time_s = wall_s;
  if (r.outcome == Outcome::Goal) r.time_to_goal_s = r.sim_time_s;
  r.recording = p.devices->recording();
  r.path_length_m = r.recording.path_length;
  const double md = p.world.min_person_distance();
  r.min_person_distance_m = std::isfinite(md) ? md : -1.0;
  r.goals_reached = p.planning->stats().goals_reached;
  const auto cols = p.world.collisions();
  r.collisions.assign(cols.begin(), cols.end());
  r.planner_cycle = percentiles_of(p.planning->cycle_time());
  r.planner_wakeup = percentiles_of(p.planner_wakeup);
  r.planner_cycles = p.planning->stats().cycles;
  r.planner_overruns = p.planner_loop.overruns;
  r.planner_skipped_slots = p.planner_loop.skipped_slots;
  r.drops_scans = p.wiring.scans.drops();
  r.drops_wheel_states = p.wiring.wheel_states.drops();
  r.drops_fixes = p.wiring.fixes.drops();
  r.watchdog_trips = p.drive->watchdog_trips();
  r.stale_cycles = p.planning->stats().stale_cycles;
  r.fallback_cycles = p.planning->stats().fallback_cycles;
  r.replans = p.planner.global().replans();
  r.overlay_refreshes = p.planner.global().overlay_refreshes();
  r.overlays_cleared = p.planner.global().overlays_cleared();
  const auto& es = p.estimation->stats();
  r.rejected_scans = es.rejected_scans;
  r.rejected_wheel_states = es.rejected_wheel_states;
  r.rejected_fixes = es.rejected_fixes;
  if (const auto* t = p.pipeline.people_tracker()) {
    auto& pt = r.people_tracker;
    const auto& ps = p.pipeline.stats();
    pt.enabled = true;
    pt.mode = estimation::people::to_string(t->config().mode);
    pt.map_registered = t->has_map();
    pt.stats = t->stats();
    pt.phd = t->phd_stats();
    pt.legs = t->leg_stats();
    pt.clusters = t->cluster_stats();
    pt.nn = t->nn_stats();
    pt.tracks = t->tracks().size();
    pt.components = t->components().size();
    pt.max_tracks = ps.max_tracks;
    pt.max_components = ps.max_components;
    pt.people_truncated = ps.people_truncated;
  }
  r.command_hash = p.planning->command_hash();
  r.rt_settings = p.rt_settings;
  if (p.can) {
    const auto& st = p.can_client->status();
    const double t = std::max(r.sim_time_s, 1e-9);
    for (std::size_t i = 0; i < 2; ++i) {
      const auto& d = st.drives[i];
      DeviceReport dr;
      dr.name = std::string(i == 0 ? "left" : "right") + " drive (CAN node " + std::to_string(d.node) + ")";
      dr.state = hal::can::to_string(d.state);
      dr.samples = d.tpdos;
      dr.rate_hz = static_cast<double>(d.tpdos) / t;
      dr.drops = d.lost_tpdos;
      dr.errors = d.emcys;
      if (d.last_emcy_code != 0) {
        char buf[48];
        std::snprintf(buf, sizeof buf, "EMCY 0x%04X", unsigned{d.last_emcy_code});
        dr.last_error = buf;
      }
      dr.counters = {{"heartbeats", d.heartbeats}, {"sdo_retries", d.sdo_retries}, {"emcys", d.emcys}};
      r.devices.push_back(std::move(dr));
    }
    const auto& cc = p.can->counters();
    const auto ts = p.can_transport->stats();
    DeviceReport bus;
    bus.name = "CAN bus " + p.can_transport->name();
    bus.state = hal::can::to_string(st.phase);
    bus.samples = cc.rx_frames;
    bus.rate_hz = static_cast<double>(cc.rx_frames) / t;
    bus.drops = st.lost_tpdos;
    bus.errors = cc.tx_failed + cc.error_frames + st.malformed + ts.rx_malformed;
    bus.last_error = p.can_transport->last_error();
    if (p.can_client->in_safe_state()) bus.last_error = p.can_client->safe_reason_text();
    bus.counters = {{"tx_frames", cc.tx_frames},       {"rx_frames", cc.rx_frames},   {"tx_failed", cc.tx_failed},
                    {"error_frames", cc.error_frames}, {"syncs", st.syncs},           {"rpdos", st.rpdos},
                    {"tpdos", st.tpdos},               {"late_syncs", st.late_syncs}, {"malformed", st.malformed},
                    {"wheel_states", cc.wheel_states}};
    r.devices.push_back(std::move(bus));
  }
  if (cfg_.sensors.laser.is_scip()) {
    r.devices.push_back(report_of("laser (SCIP " + cfg_.sensors.laser.scip.host + ":" +
                                      std::to_string(cfg_.sensors.laser.scip.port) + ")",
                                  p.wiring.laser_health));
  }
  for (std::size_t i = 0; i < p.wiring.depth_health.size(); ++i) {
    r.devices.push_back(report_of("depth camera " + std::to_string(i) + " (" + cfg_.sensors.depth_cameras[i].camera.uri + ")",
                                  *p.wiring.depth_health[i]));
  }
  if (p.wiring.safety.latched()) {
    r.safe_reason = to_string(p.wiring.safety.reason());
    r.safe_detail = p.wiring.safety.detail();
    r.safe_time_s = to_seconds(p.wiring.safety.time());
  }
  r.goals = cfg_.goals;
  r.start = cfg_.start;
  return r;
}

Percentiles percentiles_of(const LatencyHistogram& h) {
  Percentiles p;
  p.count = h.count();
  if (p.count == 0) return p;
  p.p50_ms = static_cast<double>(h.percentile(0.5)) * 1e-6;
  p.p90_ms = static_cast<double>(h.percentile(0.9)) * 1e-6;
  p.p99_ms = static_cast<double>(h.percentile(0.99)) * 1e-6;
  p.max_ms = static_cast<double>(h.max()) * 1e-6;
  return p;
}

}  // namespace carenav::rt
