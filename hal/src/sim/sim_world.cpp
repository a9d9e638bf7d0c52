#include "carenav/hal/sim/sim_world.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

namespace carenav::hal::sim {
namespace {

// Stream ids for Rng::fork; the order of the forks fixes each source's stream.
constexpr std::uint64_t kStreamLaser = 1;
constexpr std::uint64_t kStreamOdometry = 2;
constexpr std::uint64_t kStreamLocalisation = 3;
constexpr std::uint64_t kStreamPersonBase = 1000;

const WorldConfig& validated(const WorldConfig& cfg) {
  Validator v;
  cfg.validate(v);
  throw_if_invalid(v, "WorldConfig");
  return cfg;
}

OccupancyGrid validated(OccupancyGrid map) {
  const GridGeometry& g = map.geometry;
  Validator v;
  v.check(g.width > 0 && g.height > 0, "map.geometry.width x height",
          std::to_string(g.width) + " x " + std::to_string(g.height), "must both be > 0");
  v.check(g.resolution > 0.0 && std::isfinite(g.resolution), "map.geometry.resolution", g.resolution,
          "must be > 0 (m)");
  v.check(map.cells.size() == g.size(), "map.cells.size()", map.cells.size(), "must equal width * height");
  throw_if_invalid(v, "SimWorld");
  return map;
}

Pose2 validated(const Pose2& p) {
  Validator v;
  v.check(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw), "X_map_base_start",
          std::to_string(p.x) + ", " + std::to_string(p.y) + ", " + std::to_string(p.yaw), "must be finite");
  throw_if_invalid(v, "SimWorld");
  return p;
}

}  // namespace

SimWorld::SimWorld(OccupancyGrid map, const WorldConfig& cfg, Pose2 X_map_base_start, std::uint64_t seed)
    : map_(validated(std::move(map))),
      cfg_(validated(cfg)),
      laser_(cfg_.laser, cfg_.body, map_),
      walls_(map_),
      robot_(cfg_.robot, validated(X_map_base_start)),
      master_(seed),
      rng_laser_(master_.fork(kStreamLaser)),
      encoders_(cfg_.robot.encoder_noise, master_.fork(kStreamOdometry)),
      rng_localisation_(master_.fork(kStreamLocalisation)),
      crowd_(cfg_.crowd, map_) {
  for (const WalkerConfig& w : cfg_.walkers) {
    walkers_.emplace_back(w);
    sources_.push_back({static_cast<int>(walkers_.size()) - 1, -1, -1});
  }
  std::vector<double> replay_radius;
  for (const ReplayConfig& r : cfg_.replays) {
    for (ReplayTrack& t : load_replay(r)) {
      replays_.push_back(std::move(t));
      replay_radius.push_back(r.radius);
      sources_.push_back({-1, static_cast<int>(replays_.size()) - 1, -1});
      if (sources_.size() > static_cast<std::size_t>(cfg_.max_people)) {
        throw ConfigError("WorldConfig: max_people = " + std::to_string(cfg_.max_people) +
                          ": walkers plus replayed tracks exceed it (at " + r.file.string() +
                          "); select tracks with replays[].ids or raise max_people");
      }
    }
  }
  for (std::size_t i = 0; i < crowd_.size(); ++i) sources_.push_back({-1, -1, static_cast<int>(i)});
  if (sources_.size() > static_cast<std::size_t>(cfg_.max_people)) {
    throw ConfigError("WorldConfig: max_people = " + std::to_string(cfg_.max_people) + ": walkers, replayed tracks (" +
                      std::to_string(replays_.size()) + ") and crowd agents exceed it; raise max_people");
  }
  people_.resize(sources_.size());
  motion_.resize(sources_.size());
  person_contact_.assign(sources_.size(), 0);
  for (std::size_t i = 0; i < sources_.size(); ++i) {
    Rng rng = master_.fork(kStreamPersonBase + i);
    PersonSource& src = sources_[i];
    src.phase_offset = rng.uniform();
    src.stride_scale = std::clamp(1.0 + 0.05 * normal_(rng), 0.85, 1.15);
    PersonState& p = people_[i];
    p.id = static_cast<std::uint32_t>(i + 1);
    if (src.walker >= 0) {
      p.radius = cfg_.walkers[static_cast<std::size_t>(src.walker)].radius;
    } else if (src.crowd >= 0) {
      p.radius = cfg_.crowd.agents[static_cast<std::size_t>(src.crowd)].radius;
      p.crowd = true;
    } else {
      const ReplayTrack& t = replays_[static_cast<std::size_t>(src.replay)];
      p.radius = replay_radius[static_cast<std::size_t>(src.replay)];
      p.replayed = true;
      p.source_id = t.source_id();
    }
  }
  collisions_.reserve(static_cast<std::size_t>(cfg_.max_collision_events));
  observe_robot();
  update_people();
  detect_contacts();
}

void SimWorld::set_wheel_command(const WheelSpeeds& cmd) { robot_.set_wheel_command(cmd); }

void SimWorld::step(TimeNs dt) {
  if (dt <= 0) {
    ++rejected_steps_;
    return;
  }
  robot_.step(to_seconds(dt));
  now_ += dt;
  observe_robot();
  update_people();
  detect_contacts();
}

void SimWorld::observe_robot() {
  const double t = to_seconds(now_);
  const Pose2& X_map_base = robot_.pose();
  const Eigen::Vector2d p = X_map_base.translation();
  for (Walker& w : walkers_) w.observe_robot(p, t);
  if (crowd_.size() > 0) {
    const double v = robot_.twist().v;
    crowd_.advance_to(now_, p, Eigen::Vector2d(v * std::cos(X_map_base.yaw), v * std::sin(X_map_base.yaw)),
                      cfg_.robot.footprint.radius);
  }
}

void SimWorld::update_people() {
  const double t = to_seconds(now_);
  for (std::size_t i = 0; i < sources_.size(); ++i) {
    const PersonSource& src = sources_[i];
    const MotionSample m = src.walker >= 0  ? walkers_[static_cast<std::size_t>(src.walker)].at(t)
                           : src.crowd >= 0 ? crowd_.at(static_cast<std::size_t>(src.crowd), now_)
                                            : replays_[static_cast<std::size_t>(src.replay)].at(t);
    PersonState& p = people_[i];
    p.p_map = m.p;
    p.v_map = m.active ? m.v : Eigen::Vector2d::Zero();
    p.heading_map = m.heading;
    p.distance_walked = m.distance;
    p.active = m.active;
    motion_[i] = m;
  }
  legs_stale_ = true;
}

void SimWorld::refresh_legs() const {
  if (!legs_stale_) return;
  for (std::size_t i = 0; i < people_.size(); ++i) {
    place_legs(cfg_.body, motion_[i], sources_[i].phase_offset, sources_[i].stride_scale, people_[i]);
  }
  legs_stale_ = false;
}

void SimWorld::record(CollisionKind kind, std::uint32_t person_id) {
  ++collision_count_;
  if (collisions_.size() < static_cast<std::size_t>(cfg_.max_collision_events)) {  // reserved: no allocation
    collisions_.push_back({now_, kind, person_id, robot_.pose()});
  }
}

void SimWorld::detect_contacts() {
  const Footprint& fp = cfg_.robot.footprint;
  const Pose2& X_map_base = robot_.pose();
  const bool wall = walls_.in_contact(fp, X_map_base);
  if (wall && !wall_contact_) record(CollisionKind::Wall, 0);
  wall_contact_ = wall;

  const Eigen::Vector2d p_base = X_map_base.translation();
  for (std::size_t i = 0; i < people_.size(); ++i) {
    const PersonState& p = people_[i];
    bool touching = false;
    if (p.active) {
      const double gap = (p.p_map - p_base).norm() - p.radius - fp.radius;
      min_person_distance_ = std::min(min_person_distance_, gap);
      touching = gap < 0.0 && footprint_overlaps_disc(fp, X_map_base, p.p_map, p.radius);
    }
    if (touching && !person_contact_[i]) record(CollisionKind::Person, p.id);
    person_contact_[i] = touching ? 1 : 0;
  }
}

void SimWorld::scan(LaserScan& out) {
  refresh_legs();
  laser_.scan(robot_.pose(), people_, rng_laser_, normal_, out);
  out.stamp = now_;
  out.seq = scan_seq_++;
}

WheelState SimWorld::wheel_state() { return encoders_.read(robot_, now_, normal_); }

LocalisationFix SimWorld::localisation_fix() {
  const LocalisationNoiseConfig& c = cfg_.localisation;
  const Pose2& truth = robot_.pose();
  LocalisationFix fix;
  fix.stamp = now_;
  const double nx = normal_(rng_localisation_), ny = normal_(rng_localisation_), nyaw = normal_(rng_localisation_);
  fix.X_map_base = {truth.x + c.sigma_xy * nx, truth.y + c.sigma_xy * ny, wrap_angle(truth.yaw + c.sigma_yaw * nyaw)};
  fix.cov = PoseCovariance::Zero();
  fix.cov(0, 0) = fix.cov(1, 1) = c.sigma_xy * c.sigma_xy;
  fix.cov(2, 2) = c.sigma_yaw * c.sigma_yaw;
  return fix;
}

}  // namespace carenav::hal::sim
