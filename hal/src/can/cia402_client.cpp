#include "carenav/hal/can/cia402_client.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace carenav::hal::can {
namespace {

constexpr std::uint32_t kCobInvalid = 0x80000000u;

std::uint32_t map_entry(std::uint16_t index, std::uint8_t sub, std::uint8_t bits) {
  return (static_cast<std::uint32_t>(index) << 16) | (static_cast<std::uint32_t>(sub) << 8) | bits;
}

bool finite(double x) { return std::isfinite(x); }

}  // namespace

const char* to_string(ClientPhase p) {
  switch (p) {
    case ClientPhase::kIdle: return "idle";
    case ClientPhase::kBooting: return "booting";
    case ClientPhase::kConfiguring: return "configuring";
    case ClientPhase::kEnabling: return "enabling";
    case ClientPhase::kOperational: return "operational";
    case ClientPhase::kQuickStop: return "quick stop";
    case ClientPhase::kDisabling: return "disabling";
    case ClientPhase::kDisabled: return "disabled";
    case ClientPhase::kFaultReset: return "fault reset";
    case ClientPhase::kSafeState: return "safe state";
  }
  return "unknown";
}

const char* to_string(SafeReason r) {
  switch (r) {
    case SafeReason::kNone: return "none";
    case SafeReason::kDriveLost: return "drive lost";
    case SafeReason::kEmcy: return "emergency message";
    case SafeReason::kDriveFault: return "drive fault";
    case SafeReason::kSdoConfigFailed: return "SDO configuration failed";
    case SafeReason::kBootTimeout: return "boot timeout";
    case SafeReason::kEnableTimeout: return "enable timeout";
    case SafeReason::kBusOff: return "bus off";
    case SafeReason::kTransportClosed: return "transport closed";
  }
  return "unknown";
}

BusError classify_error_frame(const can_frame& f) {
  if ((f.can_id & CAN_ERR_BUSOFF) != 0) return BusError::kBusOff;
  if ((f.can_id & CAN_ERR_CRTL) != 0 && f.len > 1 &&
      (f.data[1] & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0)
    return BusError::kErrorPassive;
  return BusError::kErrorFrame;
}

BusError bus_error_from_status(IoStatus s, bool& is_error) {
  is_error = s != IoStatus::kOk && s != IoStatus::kWouldBlock;
  switch (s) {
    case IoStatus::kBusOff: return BusError::kBusOff;
    case IoStatus::kClosed: return BusError::kClosed;
    default: return BusError::kTransportError;
  }
}

double DriveBusConfig::counts_per_radian() const {
  return static_cast<double>(counts_per_rev) * static_cast<double>(gear_motor_revs) /
         static_cast<double>(std::max<std::uint32_t>(gear_shaft_revs, 1)) / (2.0 * std::numbers::pi);
}

void DriveBusConfig::validate(Validator& v) const {
  v.check(valid_node_id(left_node_id), "left_node_id", unsigned{left_node_id}, "must be in [1, 127]");
  v.check(valid_node_id(right_node_id), "right_node_id", unsigned{right_node_id}, "must be in [1, 127]");
  v.check(left_node_id != right_node_id, "right_node_id", unsigned{right_node_id}, "must differ from left_node_id");
  v.check(valid_node_id(controller_node_id) && controller_node_id != left_node_id &&
              controller_node_id != right_node_id,
          "controller_node_id", unsigned{controller_node_id}, "must be in [1, 127] and differ from the drives' ids");
  v.check(counts_per_rev >= 1, "counts_per_rev", counts_per_rev, "must be >= 1");
  v.check(gear_motor_revs >= 1, "gear_motor_revs", gear_motor_revs, "must be >= 1");
  v.check(gear_shaft_revs >= 1, "gear_shaft_revs", gear_shaft_revs, "must be >= 1");
  v.check(velocity_unit > 0.0 && finite(velocity_unit), "velocity_unit", velocity_unit, "must be > 0 (counts/s)");
  v.check(operation_mode == 3 || operation_mode == 9, "operation_mode", int{operation_mode},
          "must be 3 (profile velocity) or 9 (cyclic synchronous velocity)");
  v.check(profile_acceleration > 0.0 && finite(profile_acceleration), "profile_acceleration", profile_acceleration,
          "must be > 0 (rad/s^2)");
  v.check(profile_deceleration > 0.0 && finite(profile_deceleration), "profile_deceleration", profile_deceleration,
          "must be > 0 (rad/s^2)");
  v.check(quick_stop_deceleration > 0.0 && finite(quick_stop_deceleration), "quick_stop_deceleration",
          quick_stop_deceleration, "must be > 0 (rad/s^2)");
  v.check(max_wheel_velocity > 0.0 && finite(max_wheel_velocity), "max_wheel_velocity", max_wheel_velocity,
          "must be > 0 (rad/s)");
  const double cpr = counts_per_radian();
  const double max_raw = 2147483647.0;
  v.check(max_wheel_velocity * cpr / velocity_unit < max_raw, "max_wheel_velocity", max_wheel_velocity,
          "must fit the drive's 32-bit velocity at this scaling");
  v.check(quick_stop_deceleration * cpr / velocity_unit < 4294967295.0, "quick_stop_deceleration",
          quick_stop_deceleration, "must fit the drive's 32-bit acceleration at this scaling");
  v.check(std::max(profile_acceleration, profile_deceleration) * cpr / velocity_unit < 4294967295.0,
          "profile_acceleration", profile_acceleration, "must fit the drive's 32-bit acceleration at this scaling");
  v.check(drive_heartbeat_ms >= 1, "drive_heartbeat_ms", drive_heartbeat_ms, "must be >= 1 ms");
  v.check(drive_heartbeat_timeout_ms == 0 || drive_heartbeat_timeout_ms > drive_heartbeat_ms,
          "drive_heartbeat_timeout_ms", drive_heartbeat_timeout_ms,
          "must be 0 (3 x drive_heartbeat_ms) or longer than drive_heartbeat_ms");
  v.check(3u * drive_heartbeat_ms <= 65535u, "drive_heartbeat_ms", drive_heartbeat_ms, "3 x it must fit 16 bits");
  v.check(controller_heartbeat_ms >= 1, "controller_heartbeat_ms", controller_heartbeat_ms, "must be >= 1 ms");
  v.check(3u * controller_heartbeat_ms <= 65535u, "controller_heartbeat_ms", controller_heartbeat_ms,
          "3 x it must fit 16 bits");
  v.check(drive_consumer_time_ms == 0 || drive_consumer_time_ms > controller_heartbeat_ms, "drive_consumer_time_ms",
          drive_consumer_time_ms, "must be 0 (3 x controller_heartbeat_ms) or longer than controller_heartbeat_ms");
  v.check(sync_rate >= 1.0 && sync_rate <= 1000.0, "sync_rate", sync_rate, "must be in [1, 1000] Hz");
  v.check(sdo_timeout > 0.0 && sdo_timeout <= 10.0, "sdo_timeout", sdo_timeout, "must be in (0, 10] s");
  v.check(sdo_retries >= 0 && sdo_retries <= 20, "sdo_retries", sdo_retries, "must be in [0, 20]");
  v.check(boot_timeout > 0.0 && boot_timeout <= 60.0, "boot_timeout", boot_timeout, "must be in (0, 60] s");
  v.check(enable_timeout > 0.0 && enable_timeout <= 60.0, "enable_timeout", enable_timeout, "must be in (0, 60] s");
  v.check(disable_timeout > 0.0 && disable_timeout <= 60.0, "disable_timeout", disable_timeout,
          "must be in (0, 60] s");
  v.check(standstill_velocity > 0.0 && finite(standstill_velocity), "standstill_velocity", standstill_velocity,
          "must be > 0 (rad/s)");
}

Cia402Client::Cia402Client(const DriveBusConfig& config)
    : config_(config),
      counts_per_rad_(config.counts_per_radian()),
      sync_period_(0),
      heartbeat_period_(from_millis(config.controller_heartbeat_ms)) {
  Validator v;
  config.validate(v);
  throw_if_invalid(v, "drive bus");
  sync_period_ = hz_to_period(config.sync_rate);
  drives_[kLeft].node = config.left_node_id;
  drives_[kLeft].invert = config.invert_left;
  drives_[kRight].node = config.right_node_id;
  drives_[kRight].invert = config.invert_right;
  for (auto& d : drives_) d.st.node = d.node;
  build_sdo_steps();
  reason_text_[0] = '\0';
}

void Cia402Client::build_sdo_steps() {
  steps_.reserve(48);
  auto write = [this](std::uint16_t index, std::uint8_t sub, std::uint8_t size, std::uint32_t value) {
    steps_.push_back({SdoKind::kDownload, index, sub, size, value, 0xFFFFFFFFu});
  };
  auto verify = [this](std::uint16_t index, std::uint8_t sub, std::uint32_t expected, std::uint32_t mask) {
    steps_.push_back({SdoKind::kUpload, index, sub, 0, expected, mask});
  };
  const auto accel_raw = [this](double rad_s2) {
    return static_cast<std::uint32_t>(std::llround(rad_s2 * counts_per_rad_ / config_.velocity_unit));
  };
  // The node id is added per drive when the request is encoded (COB-ID steps carry
  // the function code only; see send_sdo).
  verify(0x1000, 0, 0x0192, 0xFFFF);  // CiA 402 device profile
  // A drive may still be enabled from before (controller restart, recovery): stop
  // it first — quick stop ramps an enabled drive down and disables the others.
  write(0x60FF, 0, 4, 0);
  write(0x6040, 0, 2, controlword::kQuickStop);
  // Heartbeat first, so the consumer can be armed before the long configuration.
  write(0x1017, 0, 2, config_.drive_heartbeat_ms);
  verify(0x1017, 0, config_.drive_heartbeat_ms, 0xFFFF);
  verify(0x608F, 1, config_.counts_per_rev, 0xFFFFFFFFu);
  write(0x6091, 1, 4, config_.gear_motor_revs);
  write(0x6091, 2, 4, config_.gear_shaft_revs);
  write(0x6060, 0, 1, static_cast<std::uint8_t>(config_.operation_mode));
  verify(0x6061, 0, static_cast<std::uint8_t>(config_.operation_mode), 0xFF);
  write(0x6083, 0, 4, accel_raw(config_.profile_acceleration));
  write(0x6084, 0, 4, accel_raw(config_.profile_deceleration));
  write(0x6085, 0, 4, accel_raw(config_.quick_stop_deceleration));
  const std::uint32_t rpdo_type = config_.operation_mode == 9 ? 1 : 255;
  // RPDO1: controlword + target velocity.
  write(0x1400, 1, 4, cob::kRpdo1 | kCobInvalid);
  write(0x1400, 2, 1, rpdo_type);
  write(0x1600, 0, 1, 0);
  write(0x1600, 1, 4, map_entry(0x6040, 0, 16));
  write(0x1600, 2, 4, map_entry(0x60FF, 0, 32));
  write(0x1600, 0, 1, 2);
  write(0x1400, 1, 4, cob::kRpdo1);
  // TPDO1: statusword + velocity actual, every SYNC.
  write(0x1800, 1, 4, cob::kTpdo1 | kCobInvalid);
  write(0x1800, 2, 1, 1);
  write(0x1A00, 0, 1, 0);
  write(0x1A00, 1, 4, map_entry(0x6041, 0, 16));
  write(0x1A00, 2, 4, map_entry(0x606C, 0, 32));
  write(0x1A00, 0, 1, 2);
  write(0x1800, 1, 4, cob::kTpdo1);
  // TPDO2: position actual, every SYNC.
  write(0x1801, 1, 4, cob::kTpdo2 | kCobInvalid);
  write(0x1801, 2, 1, 1);
  write(0x1A01, 0, 1, 0);
  write(0x1A01, 1, 4, map_entry(0x6064, 0, 32));
  write(0x1A01, 0, 1, 1);
  write(0x1801, 1, 4, cob::kTpdo2);
  // The drive watches our heartbeat.
  write(0x1016, 1, 4, (static_cast<std::uint32_t>(config_.controller_node_id) << 16) | config_.consumer_time_ms());
  verify(0x1016, 1, (static_cast<std::uint32_t>(config_.controller_node_id) << 16) | config_.consumer_time_ms(),
         0xFFFFFFFFu);
}

Cia402Client::Drive* Cia402Client::drive_for(std::uint8_t node) {
  for (auto& d : drives_)
    if (d.node == node) return &d;
  return nullptr;
}

bool Cia402Client::pdo_phase() const {
  switch (phase_) {
    case ClientPhase::kEnabling:
    case ClientPhase::kOperational:
    case ClientPhase::kQuickStop:
    case ClientPhase::kDisabling:
    case ClientPhase::kDisabled:
    case ClientPhase::kFaultReset:
      return true;
    case ClientPhase::kSafeState:
      return drives_[0].configured && drives_[1].configured;
    default:
      return false;
  }
}

std::int32_t Cia402Client::to_raw_velocity(double rad_s, bool invert) const {
  const double w = invert ? -rad_s : rad_s;
  return static_cast<std::int32_t>(std::lround(w * counts_per_rad_ / config_.velocity_unit));
}

void Cia402Client::begin_bringup(TimeNs now) {
  phase_ = ClientPhase::kBooting;
  phase_started_ = now;
  phase_deadline_ = now + from_seconds(config_.boot_timeout);
  send_reset_ = true;
  for (auto& d : drives_) {
    d.booted = false;
    d.start_pending = false;
    d.consumer_armed = false;
    d.configured = false;
    d.outstanding = false;
    d.step = 0;
    d.attempt = 0;
    d.tpdo_seen = false;
    d.controlword = controlword::kDisableVoltage;
    d.target_raw = 0;
    d.st.state = DriveState::kUnknown;
  }
}

void Cia402Client::start(TimeNs now) {
  reason_ = SafeReason::kNone;
  abort_code_ = 0;
  reason_text_[0] = '\0';
  cmd_left_ = cmd_right_ = 0.0;
  next_heartbeat_ = now;
  begin_bringup(now);
}

void Cia402Client::enter_safe_state(SafeReason r, TimeNs now, const char* text) {
  (void)now;
  if (phase_ == ClientPhase::kSafeState) return;  // the first cause is the one reported
  phase_ = ClientPhase::kSafeState;
  reason_ = r;
  std::snprintf(reason_text_.data(), reason_text_.size(), "%s", text);
  cmd_left_ = cmd_right_ = 0.0;
  for (auto& d : drives_) d.outstanding = false;
}

void Cia402Client::set_wheel_velocity(double left_rad_s, double right_rad_s) {
  const double lim = config_.max_wheel_velocity;
  cmd_left_ = finite(left_rad_s) ? std::clamp(left_rad_s, -lim, lim) : 0.0;
  cmd_right_ = finite(right_rad_s) ? std::clamp(right_rad_s, -lim, lim) : 0.0;
}

void Cia402Client::quick_stop() {
  if (phase_ == ClientPhase::kOperational || phase_ == ClientPhase::kEnabling ||
      phase_ == ClientPhase::kDisabling || phase_ == ClientPhase::kDisabled) {
    phase_ = ClientPhase::kQuickStop;
    cmd_left_ = cmd_right_ = 0.0;
  }
}

void Cia402Client::disable() {
  if (phase_ == ClientPhase::kOperational || phase_ == ClientPhase::kEnabling) {
    phase_ = ClientPhase::kDisabling;
    phase_started_ = last_now_;
    phase_deadline_ = last_now_ + from_seconds(config_.disable_timeout);
    cmd_left_ = cmd_right_ = 0.0;
  }
}

bool Cia402Client::enable() {
  if (phase_ != ClientPhase::kQuickStop && phase_ != ClientPhase::kDisabled) return false;
  phase_ = ClientPhase::kEnabling;
  phase_deadline_ = last_now_ + from_seconds(config_.enable_timeout);
  cmd_left_ = cmd_right_ = 0.0;
  return true;
}

bool Cia402Client::fault_reset() {
  if (phase_ != ClientPhase::kSafeState) return false;
  const SafeReason r = reason_;
  reason_ = SafeReason::kNone;
  abort_code_ = 0;
  reason_text_[0] = '\0';
  cmd_left_ = cmd_right_ = 0.0;
  const bool bus_level = r == SafeReason::kDriveLost || r == SafeReason::kSdoConfigFailed ||
                         r == SafeReason::kBootTimeout || r == SafeReason::kBusOff ||
                         r == SafeReason::kTransportClosed || !drives_[0].configured || !drives_[1].configured;
  if (bus_level) {
    begin_bringup(last_now_);
  } else {
    phase_ = ClientPhase::kFaultReset;
    phase_deadline_ = last_now_ + from_seconds(config_.enable_timeout);
    fault_reset_edge_sent_ = false;
  }
  return true;
}

void Cia402Client::on_bus_error(BusError error, TimeNs now) {
  ++status_.bus_errors;
  if (phase_ == ClientPhase::kIdle) return;
  if (error == BusError::kBusOff) enter_safe_state(SafeReason::kBusOff, now, "CAN controller bus-off");
  if (error == BusError::kClosed) enter_safe_state(SafeReason::kTransportClosed, now, "CAN transport closed");
}

void Cia402Client::handle_heartbeat(Drive& d, const Heartbeat& hb, TimeNs now) {
  ++d.st.heartbeats;
  d.st.heartbeat_seen = true;
  d.st.nmt = hb.state;
  d.last_heartbeat = now;
  char text[96];
  if (hb.state == NmtState::kBootUp) {
    if (phase_ == ClientPhase::kBooting || phase_ == ClientPhase::kConfiguring) {
      // (Re)start this drive's configuration: a boot-up during configuration
      // means our earlier requests went to a node that was resetting.
      d.booted = true;
      d.step = 0;
      d.outstanding = false;
      d.configured = false;
      d.consumer_armed = false;
      if (phase_ == ClientPhase::kBooting && drives_[0].booted && drives_[1].booted) {
        phase_ = ClientPhase::kConfiguring;
        phase_started_ = now;
      }
    } else if (phase_ != ClientPhase::kIdle && phase_ != ClientPhase::kSafeState) {
      std::snprintf(text, sizeof text, "drive node %u rebooted (boot-up message while running)", unsigned{d.node});
      enter_safe_state(SafeReason::kDriveLost, now, text);
    }
    return;
  }
  // A lost NMT start shows as a heartbeat that is still pre-operational: repeat it.
  if (phase_ == ClientPhase::kEnabling && hb.state == NmtState::kPreOperational) d.start_pending = true;
  const bool running = phase_ == ClientPhase::kOperational || phase_ == ClientPhase::kQuickStop ||
                       phase_ == ClientPhase::kDisabling || phase_ == ClientPhase::kDisabled;
  if (running && hb.state != NmtState::kOperational) {
    std::snprintf(text, sizeof text, "drive node %u left NMT operational (now %s)", unsigned{d.node},
                  to_string(hb.state));
    enter_safe_state(SafeReason::kDriveLost, now, text);
  }
}

void Cia402Client::handle_emcy(Drive& d, const Emcy& e, TimeNs now) {
  ++d.st.emcys;
  ++status_.emcys;
  d.st.last_emcy_code = e.error_code;
  d.st.last_error_register = e.error_register;
  if (e.error_code == emcy_code::kNoError) return;  // "error reset": the drive cleared its error
  if (phase_ == ClientPhase::kIdle) return;
  char text[96];
  std::snprintf(text, sizeof text, "EMCY 0x%04X (error register 0x%02X) from node %u", unsigned{e.error_code},
                unsigned{e.error_register}, unsigned{d.node});
  enter_safe_state(SafeReason::kEmcy, now, text);
}

void Cia402Client::handle_sdo(Drive& d, const SdoMessage& m, TimeNs now) {
  if (!d.outstanding || phase_ != ClientPhase::kConfiguring || d.step >= steps_.size()) return;
  const SdoStep& s = steps_[d.step];
  if (m.index != s.index || m.subindex != s.subindex) return;  // a late answer to something else
  char text[160];
  if (m.kind == SdoKind::kAbort) {
    abort_code_ = m.abort_code;
    std::snprintf(text, sizeof text, "SDO %s 0x%04X:%u of node %u aborted: 0x%08X (%s)",
                  s.kind == SdoKind::kDownload ? "write" : "read", unsigned{s.index}, unsigned{s.subindex},
                  unsigned{d.node}, m.abort_code, sdo_abort_text(m.abort_code));
    enter_safe_state(SafeReason::kSdoConfigFailed, now, text);
    return;
  }
  if (m.kind != s.kind) return;
  if (s.kind == SdoKind::kUpload && (m.value & s.mask) != s.value) {
    abort_code_ = sdo_abort::kGeneral;
    std::snprintf(text, sizeof text, "read-back of 0x%04X:%u from node %u is 0x%X, expected 0x%X", unsigned{s.index},
                  unsigned{s.subindex}, unsigned{d.node}, m.value & s.mask, s.value);
    enter_safe_state(SafeReason::kSdoConfigFailed, now, text);
    return;
  }
  d.outstanding = false;
  d.attempt = 0;
  if (s.kind == SdoKind::kDownload && s.index == 0x1017) {
    d.consumer_armed = true;  // the drive now produces heartbeats at the configured period
    d.last_heartbeat = now;
  }
  ++d.step;
  d.st.config_step = d.step;
  if (d.step == steps_.size()) d.configured = true;
  if (drives_[0].configured && drives_[1].configured) {
    phase_ = ClientPhase::kEnabling;
    phase_started_ = now;
    phase_deadline_ = now + from_seconds(config_.enable_timeout);
    for (auto& x : drives_) x.start_pending = true;
  }
}

void Cia402Client::handle_tpdo1(Drive& d, const can_frame& f, TimeNs now) {
  if (f.len != 6) {
    ++status_.malformed;
    return;
  }
  const auto sw = static_cast<std::uint16_t>(get_le(&f.data[0], 2));
  const std::int32_t vel = sign_extend(get_le(&f.data[2], 4), 4);
  d.st.statusword = sw;
  d.st.state = state_from_statusword(sw);
  d.tpdo_seen = true;
  d.tpdo1_cycle = true;
  ++d.st.tpdos;
  ++status_.tpdos;
  const double w = static_cast<double>(vel) * config_.velocity_unit / counts_per_rad_;
  d.feedback.velocity = d.invert ? -w : w;
  d.feedback.velocity_stamp = last_sync_;
  (void)now;
  char text[96];
  if (d.st.state == DriveState::kFault || d.st.state == DriveState::kFaultReactionActive) {
    if (phase_ != ClientPhase::kFaultReset) {
      std::snprintf(text, sizeof text, "drive node %u reports %s (statusword 0x%04X)", unsigned{d.node},
                    to_string(d.st.state), unsigned{sw});
      enter_safe_state(SafeReason::kDriveFault, now, text);
    }
  } else if (phase_ == ClientPhase::kOperational && d.st.state != DriveState::kOperationEnabled) {
    std::snprintf(text, sizeof text, "drive node %u left operation enabled by itself (now %s, statusword 0x%04X)",
                  unsigned{d.node}, to_string(d.st.state), unsigned{sw});
    enter_safe_state(SafeReason::kDriveFault, now, text);
  }
}

void Cia402Client::handle_tpdo2(Drive& d, const can_frame& f, TimeNs now) {
  (void)now;
  if (f.len != 4) {
    ++status_.malformed;
    return;
  }
  const std::int32_t raw = sign_extend(get_le(&f.data[0], 4), 4);
  if (!d.have_raw_position) {
    d.have_raw_position = true;
    d.feedback.counts = raw;
  } else {
    // The 32-bit register wraps; the unsigned difference is the signed step.
    const auto step = static_cast<std::int32_t>(static_cast<std::uint32_t>(raw) -
                                                static_cast<std::uint32_t>(d.last_raw_position));
    d.feedback.counts += step;
  }
  d.last_raw_position = raw;
  d.tpdo_seen = true;
  d.tpdo2_cycle = true;
  ++d.st.tpdos;
  ++status_.tpdos;
  const double angle = static_cast<double>(d.feedback.counts) / counts_per_rad_;
  d.feedback.position = d.invert ? -angle : angle;
  d.feedback.position_stamp = last_sync_;
  d.feedback.valid = true;
  const std::size_t i = &d == &drives_[kLeft] ? kLeft : kRight;
  position_cycle_[i] = sync_index_;
  publish_wheel_state_if_complete();
}

void Cia402Client::publish_wheel_state_if_complete() {
  if (position_cycle_[kLeft] != sync_index_ || position_cycle_[kRight] != sync_index_) return;
  if (published_cycle_ == sync_index_ || sync_index_ == 0) return;
  published_cycle_ = sync_index_;
  wheel_state_.stamp = last_sync_;
  wheel_state_.left_position = drives_[kLeft].feedback.position;
  wheel_state_.right_position = drives_[kRight].feedback.position;
  wheel_state_.left_velocity = drives_[kLeft].feedback.velocity;
  wheel_state_.right_velocity = drives_[kRight].feedback.velocity;
  wheel_state_fresh_ = true;
  ++status_.wheel_states;
}

bool Cia402Client::poll_wheel_state(WheelState& out) {
  if (!wheel_state_fresh_) return false;
  wheel_state_fresh_ = false;
  out = wheel_state_;
  return true;
}

void Cia402Client::on_frame(const RxFrame& rx) {
  const can_frame& f = rx.frame;
  const TimeNs now = rx.timestamp;
  const FrameClass c = classify(f);
  if (c.kind == FrameKind::kError) {
    on_bus_error(classify_error_frame(f), now);
    return;
  }
  Drive* d = c.node != 0 ? drive_for(c.node) : nullptr;
  if (d == nullptr) return;  // not one of ours (or our own kinds of frames echoed)
  switch (c.kind) {
    case FrameKind::kHeartbeat: {
      Heartbeat hb;
      if (decode_heartbeat(f, hb) == DecodeError::kOk)
        handle_heartbeat(*d, hb, now);
      else
        ++status_.malformed;
      break;
    }
    case FrameKind::kEmcy: {
      Emcy e;
      if (decode_emcy(f, e) == DecodeError::kOk)
        handle_emcy(*d, e, now);
      else
        ++status_.malformed;
      break;
    }
    case FrameKind::kSdoTx: {
      std::uint8_t node = 0;
      SdoMessage m;
      if (decode_sdo_response(f, node, m) == DecodeError::kOk)
        handle_sdo(*d, m, now);
      else
        ++status_.malformed;
      break;
    }
    case FrameKind::kTpdo1:
      if (pdo_phase()) handle_tpdo1(*d, f, now);
      break;
    case FrameKind::kTpdo2:
      if (pdo_phase()) handle_tpdo2(*d, f, now);
      break;
    default:
      break;
  }
}

void Cia402Client::send_sdo(Drive& d, FrameSink& sink) {
  const SdoStep& s = steps_[d.step];
  SdoMessage m;
  m.kind = s.kind;
  m.index = s.index;
  m.subindex = s.subindex;
  m.size = s.kind == SdoKind::kDownload ? s.size : 0;
  m.value = s.value;
  // PDO COB-IDs are per node: the steps hold the function code.
  if (s.kind == SdoKind::kDownload && s.subindex == 1 &&
      (s.index == 0x1400 || s.index == 0x1800 || s.index == 0x1801))
    m.value = s.value + d.node;
  sink.push(encode_sdo_request(d.node, m));
}

void Cia402Client::sdo_step(Drive& d, TimeNs now, FrameSink& sink) {
  if (!d.booted || d.configured) return;
  if (!d.outstanding) {
    send_sdo(d, sink);
    d.outstanding = true;
    d.attempt = 0;
    d.deadline = now + from_seconds(config_.sdo_timeout);
    return;
  }
  if (now < d.deadline) return;
  if (d.attempt < config_.sdo_retries) {
    ++d.attempt;
    ++d.st.sdo_retries;
    ++status_.sdo_retries;
    send_sdo(d, sink);
    d.deadline = now + from_seconds(config_.sdo_timeout);
    return;
  }
  const SdoStep& s = steps_[d.step];
  char text[160];
  abort_code_ = sdo_abort::kTimeout;
  std::snprintf(text, sizeof text, "SDO %s 0x%04X:%u of node %u timed out after %d attempts (0x%08X)",
                s.kind == SdoKind::kDownload ? "write" : "read", unsigned{s.index}, unsigned{s.subindex},
                unsigned{d.node}, config_.sdo_retries + 1, sdo_abort::kTimeout);
  enter_safe_state(SafeReason::kSdoConfigFailed, now, text);
}

void Cia402Client::check_heartbeats(TimeNs now) {
  const TimeNs timeout = from_millis(config_.heartbeat_timeout_ms());
  for (auto& d : drives_) {
    if (!d.consumer_armed) continue;
    if (now - d.last_heartbeat > timeout) {
      char text[96];
      std::snprintf(text, sizeof text, "drive node %u lost: no heartbeat for %.3f s (timeout %u ms)",
                    unsigned{d.node}, to_seconds(now - d.last_heartbeat), unsigned{config_.heartbeat_timeout_ms()});
      d.consumer_armed = false;
      enter_safe_state(SafeReason::kDriveLost, now, text);
    }
  }
}

void Cia402Client::update_controlwords(TimeNs now) {
  const bool both_enabled = drives_[0].st.state == DriveState::kOperationEnabled &&
                            drives_[1].st.state == DriveState::kOperationEnabled;
  switch (phase_) {
    case ClientPhase::kEnabling:
      for (auto& d : drives_) {
        d.controlword = controlword_for(next_command_to_enable(d.st.state));
        d.target_raw = 0;
      }
      if (both_enabled) {
        phase_ = ClientPhase::kOperational;
      } else if (now >= phase_deadline_) {
        char text[128];
        std::snprintf(text, sizeof text, "drives did not reach operation enabled within %.2f s (left %s, right %s)",
                      config_.enable_timeout, to_string(drives_[0].st.state), to_string(drives_[1].st.state));
        enter_safe_state(SafeReason::kEnableTimeout, now, text);
      }
      break;
    case ClientPhase::kOperational:
      drives_[kLeft].controlword = controlword::kEnableOperation;
      drives_[kRight].controlword = controlword::kEnableOperation;
      drives_[kLeft].target_raw = to_raw_velocity(cmd_left_, drives_[kLeft].invert);
      drives_[kRight].target_raw = to_raw_velocity(cmd_right_, drives_[kRight].invert);
      break;
    case ClientPhase::kQuickStop:
      for (auto& d : drives_) {
        d.controlword = controlword::kQuickStop;
        d.target_raw = 0;
      }
      break;
    case ClientPhase::kDisabling: {
      bool still = true;
      for (auto& d : drives_) {
        d.target_raw = 0;
        d.controlword = controlword::kEnableOperation;
        still = still && std::fabs(d.feedback.velocity) < config_.standstill_velocity;
      }
      if (still || now >= phase_deadline_) phase_ = ClientPhase::kDisabled;
      break;
    }
    case ClientPhase::kDisabled:
      for (auto& d : drives_) {
        d.controlword = controlword::kShutdown;
        d.target_raw = 0;
      }
      break;
    case ClientPhase::kFaultReset: {
      // One cycle with bit 7 clear, then bit 7 set until the drive leaves Fault.
      bool any_fault = false;
      for (auto& d : drives_) {
        const bool faulted = d.st.state == DriveState::kFault || d.st.state == DriveState::kFaultReactionActive;
        any_fault = any_fault || faulted;
        d.target_raw = 0;
        d.controlword = faulted ? (fault_reset_edge_sent_ ? controlword::kFaultReset : controlword::kDisableVoltage)
                                : controlword::kDisableVoltage;
      }
      if (!any_fault) {
        phase_ = ClientPhase::kEnabling;
        phase_deadline_ = now + from_seconds(config_.enable_timeout);
      } else if (now >= phase_deadline_) {
        enter_safe_state(SafeReason::kEnableTimeout, now, "fault reset did not clear the drive fault");
      }
      fault_reset_edge_sent_ = true;
      break;
    }
    case ClientPhase::kSafeState:
      // Healthy drives quick-stop (and keep the command until the ramp completes:
      // disable voltage would cut it short); faulted ones get bit 7 clear, ready
      // for a reset edge.
      for (auto& d : drives_) {
        d.target_raw = 0;
        const bool moving = d.st.state == DriveState::kOperationEnabled || d.st.state == DriveState::kQuickStopActive;
        d.controlword = moving ? controlword::kQuickStop : controlword::kDisableVoltage;
      }
      break;
    default:
      break;
  }
}

void Cia402Client::emit_sync_and_rpdos(TimeNs now, FrameSink& sink) {
  if (now < next_sync_) return;
  if (next_sync_ != 0 && now - next_sync_ >= sync_period_) {
    status_.late_syncs += static_cast<std::uint64_t>((now - next_sync_) / sync_period_);
    next_sync_ = now;
  }
  next_sync_ = (next_sync_ == 0 ? now : next_sync_) + sync_period_;
  // TPDOs that did not arrive since the previous SYNC are lost.
  for (auto& d : drives_) {
    if (d.tpdo_seen) {
      const std::uint64_t lost = (d.tpdo1_cycle ? 0u : 1u) + (d.tpdo2_cycle ? 0u : 1u);
      d.st.lost_tpdos += lost;
      status_.lost_tpdos += lost;
    }
    d.tpdo1_cycle = d.tpdo2_cycle = false;
  }
  sink.push(encode_sync());
  ++status_.syncs;
  ++sync_index_;
  last_sync_ = now;
  update_controlwords(now);
  for (auto& d : drives_) {
    // No command before the drive's state is known: any controlword is a command.
    if (!d.tpdo_seen) continue;
    can_frame f{};
    f.can_id = cob::kRpdo1 + d.node;
    f.len = 6;
    put_le(&f.data[0], d.controlword, 2);
    put_le(&f.data[2], static_cast<std::uint32_t>(d.target_raw), 4);
    sink.push(f);
    ++status_.rpdos;
  }
}

void Cia402Client::step(TimeNs now, FrameSink& sink) {
  last_now_ = now;
  if (phase_ == ClientPhase::kIdle) return;
  // Controller heartbeat: the drives quick-stop when it stops.
  if (now >= next_heartbeat_) {
    sink.push(encode_heartbeat(config_.controller_node_id, NmtState::kOperational));
    ++status_.heartbeats_sent;
    next_heartbeat_ = next_heartbeat_ + heartbeat_period_ > now ? next_heartbeat_ + heartbeat_period_
                                                                 : now + heartbeat_period_;
  }
  check_heartbeats(now);
  if (send_reset_) {
    send_reset_ = false;
    for (auto& d : drives_) sink.push(encode_nmt(NmtCommand::kResetCommunication, d.node));
    next_sync_ = 0;
    reset_resend_at_ = now + from_seconds(config_.boot_timeout / 4.0);
  } else if (phase_ == ClientPhase::kBooting && now >= reset_resend_at_) {
    // The command may have been lost: repeat it to the drives that have not booted.
    for (auto& d : drives_)
      if (!d.booted) sink.push(encode_nmt(NmtCommand::kResetCommunication, d.node));
    reset_resend_at_ = now + from_seconds(config_.boot_timeout / 4.0);
  }
  switch (phase_) {
    case ClientPhase::kBooting:
      if (now >= phase_deadline_) {
        char text[96];
        std::snprintf(text, sizeof text, "no boot-up message within %.2f s (left %s, right %s)", config_.boot_timeout,
                      drives_[0].booted ? "booted" : "silent", drives_[1].booted ? "booted" : "silent");
        enter_safe_state(SafeReason::kBootTimeout, now, text);
      }
      break;
    case ClientPhase::kConfiguring:
      for (auto& d : drives_) sdo_step(d, now, sink);
      break;
    default:
      break;
  }
  for (auto& d : drives_) {
    if (!d.start_pending || phase_ == ClientPhase::kSafeState) continue;
    d.start_pending = false;
    sink.push(encode_nmt(NmtCommand::kStart, d.node));
  }
  if (pdo_phase()) emit_sync_and_rpdos(now, sink);
}

const Cia402Status& Cia402Client::status() const {
  status_.phase = phase_;
  status_.reason = reason_;
  for (std::size_t i = 0; i < 2; ++i) status_.drives[i] = drives_[i].st;
  return status_;
}

}  // namespace carenav::hal::can
