#include "carenav/rt/stages/sim_devices_stage.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace carenav::rt {

SimDevicesStage::SimDevicesStage(hal::sim::SimWorld& world, Wiring& wiring, const SimDevicesConfig& cfg,
                                 EmulatedDrives* drives)
    : world_(world), wiring_(wiring), drives_(drives), cfg_(cfg), scan_(world.make_scan_prototype()) {
  if (cfg_.wheels == SimDevicesConfig::WheelSource::kEmulatedDrives && drives_ == nullptr) {
    throw std::invalid_argument("sim devices: emulated drives requested but none given");
  }
  if (cfg_.people_period > 0) {
    oracle_ = std::make_unique<hal::sim::PeopleOracle>(cfg_.people_oracle, cfg_.people_seed);
    people_ = PeopleObservation(cfg_.max_people);
  }
  last_pose_ = world_.robot_pose();
  rec_.robot.reserve(cfg_.max_record_samples);
  rec_.twist.reserve(cfg_.max_record_samples);
  rec_.times.reserve(cfg_.max_record_samples);
  rec_.people.resize(world_.people().size());
  for (auto& p : rec_.people) p.reserve(cfg_.max_record_samples);
  for (const auto& p : world_.people()) rec_.people_radius.push_back(p.radius);
  rec_.stride = cfg_.record_period;
}

void SimDevicesStage::tick(TimeNs now) {
  // Physics first: the drives act on what the CAN stage sent so far, then the
  // world catches up with the wheel speeds.
  switch (cfg_.wheels) {
    case SimDevicesConfig::WheelSource::kCommand:
      if (wiring_.wheel_command.fetch()) world_.set_wheel_command(wiring_.wheel_command.read().speeds);
      break;
    case SimDevicesConfig::WheelSource::kEmulatedDrives:
      drives_->step(now);
      world_.set_wheel_command(drives_->wheel_speeds());
      break;
    case SimDevicesConfig::WheelSource::kDriveFeedback:
      if (wiring_.wheel_feedback.fetch()) world_.set_wheel_command(wiring_.wheel_feedback.read().speeds);
      break;
  }
  if (now > world_.now()) world_.step(now - world_.now());
  const Pose2& pose = world_.robot_pose();
  rec_.path_length += std::hypot(pose.x - last_pose_.x, pose.y - last_pose_.y);
  last_pose_ = pose;

  bool pushed = false;
  if (cfg_.wheels == SimDevicesConfig::WheelSource::kCommand && now >= next_wheel_) {
    wiring_.wheel_states.push(world_.wheel_state());
    next_wheel_ += cfg_.wheel_period * (1 + (now - next_wheel_) / cfg_.wheel_period);
    pushed = true;
  }
  if (now >= next_fix_) {
    wiring_.fixes.push(world_.localisation_fix());
    next_fix_ += cfg_.fix_period * (1 + (now - next_fix_) / cfg_.fix_period);
    pushed = true;
  }
  if (oracle_ && now >= next_people_) {
    oracle_->observe(world_.people(), pose, now, people_);
    wiring_.people.push(people_);
    next_people_ += cfg_.people_period * (1 + (now - next_people_) / cfg_.people_period);
    pushed = true;
  }
  if (cfg_.emit_laser && now >= next_laser_) {
    world_.scan(scan_);
    ++scans_;
    wiring_.scans.push(scan_);
    next_laser_ += cfg_.laser_period * (1 + (now - next_laser_) / cfg_.laser_period);
    pushed = true;
  }
  if (pushed) wiring_.estimation_bell.ring();
  collisions_.store(world_.collision_count(), std::memory_order_release);
  if (now >= next_record_) {
    record(now);
    next_record_ = now + rec_.stride;
  }
}

void SimDevicesStage::record(TimeNs now) {
  if (rec_.robot.size() == cfg_.max_record_samples) {
    // Full: keep every other sample and halve the rate, so a soak run never allocates.
    std::size_t j = 0;
    for (std::size_t i = 0; i < rec_.robot.size(); i += 2, ++j) {
      rec_.robot[j] = rec_.robot[i];
      rec_.twist[j] = rec_.twist[i];
      rec_.times[j] = rec_.times[i];
    }
    rec_.robot.resize(j);
    rec_.twist.resize(j);
    rec_.times.resize(j);
    for (auto& p : rec_.people) {
      std::size_t k = 0;
      for (std::size_t i = 0; i < p.size(); i += 2, ++k) p[k] = p[i];
      p.resize(k);
    }
    rec_.stride *= 2;
  }
  Progress& p = progress_.write_buffer();
  p.t = now;
  p.X_map_base = world_.robot_pose();
  p.twist = world_.robot_twist();
  progress_.publish();
  rec_.robot.push_back(world_.robot_pose());
  rec_.twist.push_back(world_.robot_twist());
  rec_.times.push_back(now);
  // One sample per person per time, NaN while inactive, so the arrays stay aligned
  // with `times` (the evaluation measures distances sample by sample).
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const auto people = world_.people();
  for (std::size_t i = 0; i < rec_.people.size(); ++i) {
    const bool active = i < people.size() && people[i].active;
    rec_.people[i].push_back(active ? people[i].p_map : Eigen::Vector2d(kNaN, kNaN));
  }
}

}  // namespace carenav::rt
