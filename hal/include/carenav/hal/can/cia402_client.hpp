#pragma once
// The controller side of the wheel-drive bus: a CANopen master for two CiA 402
// drives (left and right wheel). Pure state machine: received frames go to
// on_frame(), time to step(now), emitted frames into the caller's FrameSink; the
// CAN thread moves frames between it and a CanTransport.
//
// Bring-up (start): NMT reset communication → boot-up heartbeat of each drive →
// SDO configuration (device type checked; target 0 and a quick stop for a drive
// still enabled from before; heartbeat time; encoder resolution checked; gear
// ratio, mode, ramps, PDO mapping, consumer heartbeat; mode display, heartbeat
// times read back) → NMT start → shutdown → switch on → enable operation, driven
// by the statusword in TPDO1 (no RPDO goes to a drive before its first TPDO).
// Lost NMT commands are repeated (reset to a silent drive every boot_timeout/4,
// start to a drive whose heartbeat still says pre-operational). Running: SYNC at the configured rate, then one RPDO1 per
// drive (controlword + target velocity). Safety: controller heartbeat producer
// (the drives quick-stop when it stops), heartbeat consumer per drive, EMCY and
// statusword monitoring, bus-off; any of these latches a safe state (quick stop
// of the healthy drive, zero targets) that only fault_reset() leaves.
//
// PDO layout (why two TPDOs): 8 bytes cannot hold statusword (16) + position (32)
// + velocity (32) at full resolution, and scaling velocity to 16 bits would cap it
// (±32767 counts/s is 0.5 rad/s at 65536 counts per wheel revolution). So
//   RPDO1 0x200+n: controlword (0x6040, 16) + target velocity (0x60FF, 32)
//   TPDO1 0x180+n: statusword (0x6041, 16) + velocity actual (0x606C, 32)
//   TPDO2 0x280+n: position actual (0x6064, 32)
// both TPDOs with transmission type 1 (every SYNC), so one SYNC samples both.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "carenav/core/samples.hpp"
#include "carenav/core/time.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/hal/can/can_transport.hpp"
#include "carenav/hal/can/canopen_codec.hpp"
#include "carenav/hal/can/cia402_state_machine.hpp"

namespace carenav::hal::can {

struct DriveBusConfig {
  std::uint8_t left_node_id = 1;
  std::uint8_t right_node_id = 2;
  std::uint8_t controller_node_id = 127;  ///< our heartbeat goes out as 0x700 + this
  bool invert_left = false;   ///< wheel turns backwards for positive drive velocity (mirrored mounting)
  bool invert_right = false;
  // Scaling: counts per wheel radian = counts_per_rev × gear_motor_revs / gear_shaft_revs / 2π.
  std::uint32_t counts_per_rev = 4096;  ///< encoder increments per motor revolution (checked against 0x608F:1)
  std::uint32_t gear_motor_revs = 16;   ///< written to 0x6091:1
  std::uint32_t gear_shaft_revs = 1;    ///< written to 0x6091:2
  double velocity_unit = 1.0;           ///< counts/s per unit of 0x60FF / 0x606C (the drive's setting)
  std::int8_t operation_mode = 3;       ///< 3 profile velocity, 9 cyclic synchronous velocity
  double profile_acceleration = 20.0;     ///< rad/s² at the wheel (0x6083)
  double profile_deceleration = 20.0;     ///< rad/s² (0x6084)
  double quick_stop_deceleration = 40.0;  ///< rad/s² (0x6085)
  double max_wheel_velocity = 20.0;       ///< rad/s, commands are clamped to ±this
  std::uint16_t drive_heartbeat_ms = 50;          ///< producer time the drives are given (0x1017)
  std::uint16_t drive_heartbeat_timeout_ms = 0;   ///< consumer timeout per drive; 0 = 3 × drive_heartbeat_ms
  std::uint16_t controller_heartbeat_ms = 50;     ///< our producer period
  std::uint16_t drive_consumer_time_ms = 0;       ///< written to the drives' 0x1016:1; 0 = 3 × controller_heartbeat_ms
  double sync_rate = 100.0;       ///< Hz
  double sdo_timeout = 0.05;      ///< s per attempt
  int sdo_retries = 3;            ///< extra attempts after the first
  double boot_timeout = 2.0;      ///< s from NMT reset communication to the boot-up heartbeat
  double enable_timeout = 1.0;    ///< s for shutdown → switch on → enable (and fault reset)
  double disable_timeout = 3.0;   ///< s for disable()'s ramp to standstill before shutdown anyway
  double standstill_velocity = 0.05;  ///< rad/s, disable() counts a wheel as stopped below

  std::uint16_t heartbeat_timeout_ms() const {
    return drive_heartbeat_timeout_ms != 0 ? drive_heartbeat_timeout_ms
                                           : static_cast<std::uint16_t>(3 * drive_heartbeat_ms);
  }
  std::uint16_t consumer_time_ms() const {
    return drive_consumer_time_ms != 0 ? drive_consumer_time_ms
                                       : static_cast<std::uint16_t>(3 * controller_heartbeat_ms);
  }
  double counts_per_radian() const;
  void validate(Validator& v) const;
};

enum class ClientPhase : std::uint8_t {
  kIdle,         ///< before start()
  kBooting,      ///< NMT reset communication sent, waiting for boot-up
  kConfiguring,  ///< SDO configuration
  kEnabling,     ///< NMT started, walking the CiA 402 states to Operation enabled
  kOperational,  ///< both drives Operation enabled, following set_wheel_velocity()
  kQuickStop,    ///< quick_stop() requested; enable() resumes
  kDisabling,    ///< disable(): ramping to zero
  kDisabled,     ///< disable() done (Ready to switch on); enable() resumes
  kFaultReset,   ///< fault_reset(): fault reset edge, then enabling
  kSafeState,    ///< latched; only fault_reset() leaves
};
const char* to_string(ClientPhase p);

enum class SafeReason : std::uint8_t {
  kNone,
  kDriveLost,         ///< heartbeat timeout, reboot or NMT state change of a drive
  kEmcy,              ///< emergency message with an error code
  kDriveFault,        ///< statusword Fault, or the drive left Operation enabled by itself
  kSdoConfigFailed,   ///< abort, timeout after retries, or read-back mismatch
  kBootTimeout,       ///< no boot-up message
  kEnableTimeout,     ///< the state machine did not reach Operation enabled
  kBusOff,            ///< reported by the transport
  kTransportClosed,   ///< the interface or the virtual bus went away
};
const char* to_string(SafeReason r);

/// What the transport reported (on_bus_error); from an error frame or an IoStatus.
enum class BusError : std::uint8_t {
  kBusOff,          ///< latches
  kClosed,          ///< latches
  kErrorPassive,    ///< counted
  kErrorFrame,      ///< any other error frame: counted
  kTransportError,  ///< a failed send/receive: counted
};
/// The class of an error frame (CAN_ERR_FLAG) by its CAN_ERR_* bits.
BusError classify_error_frame(const can_frame& f);
/// For a failed CanTransport::send/receive (kOk and kWouldBlock are not errors:
/// the result is then meaningless and `is_error` false).
BusError bus_error_from_status(IoStatus s, bool& is_error);

/// Feedback of one wheel, in wheel radians (direction inversion applied).
struct WheelFeedback {
  double position = 0.0;        ///< rad, accumulated from the unwrapped encoder count
  double velocity = 0.0;        ///< rad/s, from 0x606C
  std::int64_t counts = 0;      ///< unwrapped encoder counts (drive direction)
  TimeNs position_stamp = 0;    ///< SYNC time the position belongs to
  TimeNs velocity_stamp = 0;
  bool valid = false;
};

struct DriveStatus {
  std::uint8_t node = 0;
  DriveState state = DriveState::kUnknown;
  std::uint16_t statusword = 0;
  NmtState nmt = NmtState::kBootUp;
  bool heartbeat_seen = false;
  std::uint16_t last_emcy_code = 0;
  std::uint8_t last_error_register = 0;
  std::uint64_t tpdos = 0;
  std::uint64_t lost_tpdos = 0;  ///< TPDO1/TPDO2 missing when the next SYNC went out
  std::uint64_t sdo_retries = 0;
  std::uint64_t emcys = 0;
  std::uint64_t heartbeats = 0;
  std::size_t config_step = 0;  ///< SDO steps done
};

struct Cia402Status {
  ClientPhase phase = ClientPhase::kIdle;
  SafeReason reason = SafeReason::kNone;
  std::array<DriveStatus, 2> drives{};  ///< left, right
  std::uint64_t syncs = 0;
  std::uint64_t rpdos = 0;
  std::uint64_t tpdos = 0;
  std::uint64_t lost_tpdos = 0;
  std::uint64_t sdo_retries = 0;
  std::uint64_t emcys = 0;
  std::uint64_t heartbeats_sent = 0;
  std::uint64_t malformed = 0;     ///< frames from our drives that failed to decode
  std::uint64_t bus_errors = 0;
  std::uint64_t late_syncs = 0;    ///< SYNC slots skipped because step() came late
  std::uint64_t wheel_states = 0;  ///< complete WheelState samples produced
};

class Cia402Client {
 public:
  static constexpr std::size_t kLeft = 0, kRight = 1;

  /// Validates (throws ConfigError) and preallocates everything. Not real-time safe.
  explicit Cia402Client(const DriveBusConfig& config);

  /// Begins (or restarts) the bring-up; frames go out on the next step(). Real-time safe.
  void start(TimeNs now);
  /// One received frame; its timestamp is the time of arrival. Real-time safe.
  void on_frame(const RxFrame& rx);
  /// A transport-level failure (error frame, bus-off, closed). Real-time safe.
  void on_bus_error(BusError error, TimeNs now);
  /// Runs timers and emits due frames (NMT, SDO, SYNC, RPDOs, heartbeat). Real-time safe.
  void step(TimeNs now, FrameSink& sink);

  /// Wheel targets in rad/s (clamped; non-finite → 0); used only while Operational. Real-time safe.
  void set_wheel_velocity(double left_rad_s, double right_rad_s);
  /// Quick stop of both drives (quick-stop deceleration); enable() resumes. Real-time safe.
  void quick_stop();
  /// Ramp to zero with the profile deceleration, then shutdown; enable() resumes. Real-time safe.
  void disable();
  /// From kQuickStop or kDisabled back to Operation enabled. False otherwise. Real-time safe.
  bool enable();
  /// Leaves the safe state: faulted drives get a fault-reset edge and both are
  /// enabled again; after drive loss, a configuration failure or a bus failure the
  /// whole bring-up is repeated. False when not in the safe state. Real-time safe.
  bool fault_reset();

  /// The newest complete WheelState (both positions of one SYNC); true once per new sample. Real-time safe.
  bool poll_wheel_state(WheelState& out);
  const WheelState& wheel_state() const { return wheel_state_; }
  const WheelFeedback& feedback(std::size_t wheel) const { return drives_[wheel].feedback; }

  ClientPhase phase() const { return phase_; }
  bool operational() const { return phase_ == ClientPhase::kOperational; }
  bool in_safe_state() const { return phase_ == ClientPhase::kSafeState; }
  SafeReason safe_reason() const { return reason_; }
  /// Why the safe state was entered, e.g. "EMCY 0x2310 (error register 0x03) from node 1".
  const char* safe_reason_text() const { return reason_text_.data(); }
  std::uint32_t safe_abort_code() const { return abort_code_; }  ///< for kSdoConfigFailed
  const Cia402Status& status() const;
  const DriveBusConfig& config() const { return config_; }

 private:
  struct SdoStep {
    SdoKind kind = SdoKind::kDownload;  ///< kUpload = read and compare
    std::uint16_t index = 0;
    std::uint8_t subindex = 0;
    std::uint8_t size = 4;
    std::uint32_t value = 0;  ///< written, or expected (after mask) for reads
    std::uint32_t mask = 0xFFFFFFFFu;
  };
  struct Drive {
    std::uint8_t node = 0;
    bool invert = false;
    DriveStatus st;
    // boot and heartbeat consumer
    bool booted = false;
    bool start_pending = false;  ///< NMT start to (re)send
    bool consumer_armed = false;
    TimeNs last_heartbeat = 0;
    // SDO client (one outstanding request)
    std::size_t step = 0;
    bool outstanding = false;
    int attempt = 0;
    TimeNs deadline = 0;
    bool configured = false;
    // PDO exchange
    std::uint16_t controlword = 0;
    std::int32_t target_raw = 0;
    bool tpdo_seen = false;
    bool tpdo1_cycle = false, tpdo2_cycle = false;
    bool have_raw_position = false;
    std::int32_t last_raw_position = 0;
    WheelFeedback feedback;
  };

  void build_sdo_steps();
  void enter_safe_state(SafeReason r, TimeNs now, const char* text);
  void handle_heartbeat(Drive& d, const Heartbeat& hb, TimeNs now);
  void handle_emcy(Drive& d, const Emcy& e, TimeNs now);
  void handle_sdo(Drive& d, const SdoMessage& m, TimeNs now);
  void handle_tpdo1(Drive& d, const can_frame& f, TimeNs now);
  void handle_tpdo2(Drive& d, const can_frame& f, TimeNs now);
  void sdo_step(Drive& d, TimeNs now, FrameSink& sink);
  void send_sdo(Drive& d, FrameSink& sink);
  void update_controlwords(TimeNs now);
  void emit_sync_and_rpdos(TimeNs now, FrameSink& sink);
  void check_heartbeats(TimeNs now);
  void begin_bringup(TimeNs now);
  void publish_wheel_state_if_complete();
  Drive* drive_for(std::uint8_t node);
  bool pdo_phase() const;
  std::int32_t to_raw_velocity(double rad_s, bool invert) const;

  DriveBusConfig config_;
  double counts_per_rad_;
  std::vector<SdoStep> steps_;  ///< filled at construction
  std::array<Drive, 2> drives_{};
  ClientPhase phase_ = ClientPhase::kIdle;
  SafeReason reason_ = SafeReason::kNone;
  std::uint32_t abort_code_ = 0;
  std::array<char, 192> reason_text_{};
  TimeNs phase_deadline_ = 0;
  TimeNs phase_started_ = 0;
  TimeNs sync_period_;
  TimeNs next_sync_ = 0;
  TimeNs last_sync_ = 0;
  TimeNs heartbeat_period_;
  TimeNs next_heartbeat_ = 0;
  bool send_reset_ = false;
  TimeNs reset_resend_at_ = 0;  ///< NMT reset communication is repeated to silent drives
  bool fault_reset_edge_sent_ = false;
  double cmd_left_ = 0.0, cmd_right_ = 0.0;
  std::uint64_t sync_index_ = 0;
  std::array<std::uint64_t, 2> position_cycle_{};
  std::uint64_t published_cycle_ = 0;
  bool wheel_state_fresh_ = false;
  WheelState wheel_state_;
  mutable Cia402Status status_;
  TimeNs last_now_ = 0;
};

}  // namespace carenav::hal::can
