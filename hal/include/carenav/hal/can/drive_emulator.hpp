#pragma once
// The device side of the CAN drive bus: a CiA 301/402 servo drive for one node
// (and DriveEmulatorSet for several), used by the simulator and the
// carenav-drive-emulator tool. Pure state machine: frames arrive through
// on_frame(), time through step(); emitted frames go into a caller's FrameSink.
//
// Model: the wheel's angular velocity ω follows a demand ω_d with a first-order
// lag (time constant τ) and an acceleration limit; in profile velocity mode (3)
// ω_d ramps toward the target at the profile acceleration/deceleration, in cyclic
// synchronous velocity mode (9) ω_d is the target. The encoder integrates ω.
// Units: position in encoder counts (0x608F:1 counts per motor revolution ×
// 0x6091 gear ratio per wheel revolution), velocity in `velocity_unit` counts/s,
// acceleration in velocity units per second.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "carenav/core/random.hpp"
#include "carenav/core/time.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/hal/can/canopen_codec.hpp"
#include "carenav/hal/can/cia402_state_machine.hpp"
#include "carenav/hal/can/object_dictionary.hpp"

namespace carenav::hal::can {

struct DriveEmulatorConfig {
  std::uint8_t node_id = 1;
  std::uint32_t counts_per_rev = 4096;      ///< encoder increments per motor revolution (0x608F:1)
  std::uint32_t gear_motor_revs = 16;       ///< 0x6091:1 default
  std::uint32_t gear_shaft_revs = 1;        ///< 0x6091:2 default
  double velocity_unit = 1.0;               ///< counts/s per unit of 0x606C / 0x60FF
  double motor_time_constant = 0.05;        ///< s, first-order lag of the wheel speed
  double max_acceleration = 60.0;           ///< rad/s² at the wheel (current limit)
  double max_velocity = 25.0;               ///< rad/s at the wheel; targets are clamped
  double boot_time = 0.05;                  ///< s from power-on / NMT reset to the boot-up message
  double standstill_velocity = 0.02;        ///< rad/s: a quick stop or fault reaction completes below
  std::uint16_t default_heartbeat_ms = 0;   ///< 0x1017 power-on value (0 = off)
  double drop_probability = 0.0;            ///< fault injection: each emitted frame is lost with this probability
  double delay = 0.0;                       ///< s, fault injection: every emitted frame is held this long
  std::uint64_t seed = 1;                   ///< for the drop decisions
  std::size_t delay_queue_capacity = 256;   ///< frames held for the delay; more are dropped and counted
  void validate(Validator& v) const;
};

struct DriveEmulatorStats {
  std::uint64_t syncs = 0;
  std::uint64_t rpdos = 0;
  std::uint64_t tpdos = 0;
  std::uint64_t sdo_requests = 0;
  std::uint64_t sdo_aborts = 0;
  std::uint64_t emcys = 0;
  std::uint64_t malformed = 0;  ///< frames addressed to this node that failed to decode
  std::uint64_t dropped = 0;    ///< emitted frames lost by the injected drop probability
  std::uint64_t delay_overflow = 0;
};

class DriveEmulator {
 public:
  /// Validates (throws ConfigError) and powers on: the boot-up message follows
  /// boot_time after the first step(). Not real-time safe.
  explicit DriveEmulator(const DriveEmulatorConfig& config);

  /// Handles one received frame (NMT, SYNC, RPDO, SDO requests, the consumed
  /// heartbeat); others are ignored. Real-time safe.
  void on_frame(const can_frame& frame, TimeNs now, FrameSink& sink);
  /// Advances the motor model to `now`, sends the boot-up message, heartbeats and
  /// delayed frames, and runs the heartbeat consumer. Real-time safe.
  void step(TimeNs now, FrameSink& sink);

  // --- fault injection (real-time safe) ---
  /// Over-current: EMCY 0x2310, error register current bit, Fault reaction → Fault.
  void inject_overcurrent(TimeNs now, FrameSink& sink);
  void set_heartbeat_enabled(bool enabled) { heartbeat_enabled_ = enabled; }
  void set_drop_probability(double p) { drop_probability_ = p < 0.0 ? 0.0 : (p > 1.0 ? 1.0 : p); }
  void set_delay(TimeNs delay) { delay_ = delay < 0 ? 0 : delay; }
  /// Power cycle: everything back to defaults, boot-up after boot_time.
  void power_cycle(TimeNs now);

  // --- observation (real-time safe) ---
  double wheel_velocity() const { return omega_; }  ///< rad/s, actual
  double wheel_angle() const { return angle_; }     ///< rad, integrated
  double demand_velocity() const { return omega_demand_; }
  double target_velocity() const;  ///< rad/s, from 0x60FF (clamped)
  std::int32_t position_counts() const;
  DriveState drive_state() const { return state_; }
  NmtState nmt_state() const { return nmt_; }
  bool booted() const { return booted_; }
  bool controller_heartbeat_lost() const { return consumer_lost_; }
  std::uint16_t statusword() const;
  std::uint8_t node_id() const { return config_.node_id; }
  const DriveEmulatorStats& stats() const { return stats_; }
  const ObjectDictionary& od() const { return od_; }
  const DriveEmulatorConfig& config() const { return config_; }
  /// Counts per radian of wheel rotation from the present 0x608F and 0x6091.
  double counts_per_radian() const;

 private:
  struct Delayed {
    TimeNs release = 0;
    can_frame frame{};
  };

  void build_dictionary();
  void emit(const can_frame& f, TimeNs now, FrameSink& sink);
  void reset_communication(TimeNs now);
  void handle_nmt(const NmtMessage& m, TimeNs now);
  void handle_sdo(const SdoMessage& m, TimeNs now, FrameSink& sink);
  std::uint32_t write_object(std::uint16_t index, std::uint8_t sub, std::uint8_t size, std::uint32_t value, TimeNs now,
                             FrameSink& sink);
  std::uint32_t check_mapping(std::uint16_t mapping_index, std::uint32_t count) const;
  bool pdo_valid(std::uint16_t comm_index) const;
  void handle_sync(TimeNs now, FrameSink& sink);
  void apply_rpdo(const can_frame& f, TimeNs now, FrameSink& sink);
  void send_tpdo(std::uint16_t comm_index, std::uint16_t mapping_index, TimeNs now, FrameSink& sink);
  void controlword_written(TimeNs now, FrameSink& sink);
  void enter_state(DriveState s, TimeNs now, FrameSink& sink);
  void send_emcy(std::uint16_t code, TimeNs now, FrameSink& sink);
  void integrate(double dt);
  void refresh_od();

  DriveEmulatorConfig config_;
  ObjectDictionary od_;
  Rng rng_;
  double drop_probability_;
  TimeNs delay_;
  std::vector<Delayed> delayed_;  ///< ring buffer, capacity fixed at construction
  std::size_t delayed_head_ = 0, delayed_count_ = 0;

  NmtState nmt_ = NmtState::kPreOperational;
  bool booted_ = false;
  bool started_ = false;  ///< step() seen once
  TimeNs boot_at_ = 0;
  TimeNs last_step_ = 0;
  TimeNs next_heartbeat_ = 0;
  bool heartbeat_enabled_ = true;
  TimeNs last_consumed_heartbeat_ = 0;
  bool consumer_armed_ = false;
  bool consumer_lost_ = false;

  DriveState state_ = DriveState::kNotReadyToSwitchOn;
  std::uint16_t previous_controlword_ = 0;
  bool rpdo_pending_ = false;
  can_frame rpdo_buffer_{};
  std::uint32_t sync_count_[2] = {0, 0};  ///< per TPDO, for transmission types 2..240

  double omega_ = 0.0;
  double omega_demand_ = 0.0;
  double angle_ = 0.0;
  DriveEmulatorStats stats_;
};

/// Several drives on one bus: every frame goes to every node. Not real-time safe
/// to construct; the rest is.
class DriveEmulatorSet {
 public:
  explicit DriveEmulatorSet(const std::vector<DriveEmulatorConfig>& configs);
  void on_frame(const can_frame& frame, TimeNs now, FrameSink& sink);
  void step(TimeNs now, FrameSink& sink);
  std::size_t size() const { return drives_.size(); }
  DriveEmulator& operator[](std::size_t i) { return drives_[i]; }
  const DriveEmulator& operator[](std::size_t i) const { return drives_[i]; }
  /// The drive with `node`, or nullptr.
  DriveEmulator* find(std::uint8_t node);

 private:
  std::vector<DriveEmulator> drives_;
};

}  // namespace carenav::hal::can
