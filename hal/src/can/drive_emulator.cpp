#include "carenav/hal/can/drive_emulator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace carenav::hal::can {
namespace {

constexpr std::uint32_t kCobInvalid = 0x80000000u;
constexpr std::uint16_t kRpdo1Comm = 0x1400, kRpdo1Map = 0x1600;
constexpr std::uint16_t kTpdo1Comm = 0x1800, kTpdo2Comm = 0x1801, kTpdo1Map = 0x1A00, kTpdo2Map = 0x1A01;
constexpr std::uint8_t kErrGeneric = 0x01, kErrCurrent = 0x02, kErrCommunication = 0x10;

bool finite(double x) { return std::isfinite(x); }

bool valid_transmission_type(std::uint32_t t) { return t <= 240 || t == 254 || t == 255; }

std::uint32_t mapping_entry(std::uint16_t index, std::uint8_t sub, std::uint8_t bits) {
  return (static_cast<std::uint32_t>(index) << 16) | (static_cast<std::uint32_t>(sub) << 8) | bits;
}

}  // namespace

void DriveEmulatorConfig::validate(Validator& v) const {
  v.check(valid_node_id(node_id), "node_id", static_cast<unsigned>(node_id), "must be in [1, 127]");
  v.check(counts_per_rev >= 1, "counts_per_rev", counts_per_rev, "must be >= 1");
  v.check(gear_motor_revs >= 1, "gear_motor_revs", gear_motor_revs, "must be >= 1");
  v.check(gear_shaft_revs >= 1, "gear_shaft_revs", gear_shaft_revs, "must be >= 1");
  v.check(velocity_unit > 0.0 && finite(velocity_unit), "velocity_unit", velocity_unit, "must be > 0 (counts/s)");
  v.check(motor_time_constant > 0.0 && motor_time_constant <= 10.0, "motor_time_constant", motor_time_constant,
          "must be in (0, 10] s");
  v.check(max_acceleration > 0.0 && finite(max_acceleration), "max_acceleration", max_acceleration,
          "must be > 0 (rad/s^2)");
  v.check(max_velocity > 0.0 && finite(max_velocity), "max_velocity", max_velocity, "must be > 0 (rad/s)");
  v.check(boot_time >= 0.0 && boot_time <= 60.0, "boot_time", boot_time, "must be in [0, 60] s");
  v.check(standstill_velocity > 0.0 && finite(standstill_velocity), "standstill_velocity", standstill_velocity,
          "must be > 0 (rad/s)");
  v.check(drop_probability >= 0.0 && drop_probability <= 1.0, "drop_probability", drop_probability,
          "must be in [0, 1]");
  v.check(delay >= 0.0 && delay <= 10.0, "delay", delay, "must be in [0, 10] s");
  v.check(delay_queue_capacity >= 1 && delay_queue_capacity <= 65536, "delay_queue_capacity", delay_queue_capacity,
          "must be in [1, 65536]");
}

DriveEmulator::DriveEmulator(const DriveEmulatorConfig& config)
    : config_(config),
      rng_(config.seed),
      drop_probability_(config.drop_probability),
      delay_(from_seconds(config.delay)) {
  Validator v;
  config.validate(v);
  throw_if_invalid(v, "drive emulator");
  build_dictionary();
  delayed_.resize(config.delay_queue_capacity);
}

void DriveEmulator::build_dictionary() {
  const std::uint32_t node = config_.node_id;
  using A = OdAccess;
  od_.add(0x1000, 0, 4, A::kConst, false, 0x00020192);  // CiA 402 drive, servo
  od_.add(0x1001, 0, 1, A::kReadOnly, false, 0);
  od_.add(0x1016, 0, 1, A::kConst, false, 1);
  od_.add(0x1016, 1, 4, A::kReadWrite, false, 0);  // (producer node << 16) | consumer time ms
  od_.add(0x1017, 0, 2, A::kReadWrite, false, config_.default_heartbeat_ms);
  // RPDO1 comm / mapping (power-on default: controlword only, as CiA 402 suggests).
  od_.add(kRpdo1Comm, 0, 1, A::kConst, false, 2);
  od_.add(kRpdo1Comm, 1, 4, A::kReadWrite, false, cob::kRpdo1 + node);
  od_.add(kRpdo1Comm, 2, 1, A::kReadWrite, false, 255);
  od_.add(kRpdo1Map, 0, 1, A::kReadWrite, false, 1);
  for (std::uint8_t s = 1; s <= 8; ++s)
    od_.add(kRpdo1Map, s, 4, A::kReadWrite, false, s == 1 ? mapping_entry(0x6040, 0, 16) : 0);
  // TPDO1 (statusword default) and TPDO2 (invalid by default).
  od_.add(kTpdo1Comm, 0, 1, A::kConst, false, 2);
  od_.add(kTpdo1Comm, 1, 4, A::kReadWrite, false, cob::kTpdo1 + node);
  od_.add(kTpdo1Comm, 2, 1, A::kReadWrite, false, 1);
  od_.add(kTpdo2Comm, 0, 1, A::kConst, false, 2);
  od_.add(kTpdo2Comm, 1, 4, A::kReadWrite, false, (cob::kTpdo2 + node) | kCobInvalid);
  od_.add(kTpdo2Comm, 2, 1, A::kReadWrite, false, 255);
  od_.add(kTpdo1Map, 0, 1, A::kReadWrite, false, 1);
  for (std::uint8_t s = 1; s <= 8; ++s)
    od_.add(kTpdo1Map, s, 4, A::kReadWrite, false, s == 1 ? mapping_entry(0x6041, 0, 16) : 0);
  od_.add(kTpdo2Map, 0, 1, A::kReadWrite, false, 0);
  for (std::uint8_t s = 1; s <= 8; ++s) od_.add(kTpdo2Map, s, 4, A::kReadWrite, false, 0);
  // Drive profile objects.
  od_.add(0x603F, 0, 2, A::kReadOnly, false, 0);
  od_.add(0x6040, 0, 2, A::kReadWrite, true, 0);
  od_.add(0x6041, 0, 2, A::kReadOnly, true, 0);
  od_.add(0x6060, 0, 1, A::kReadWrite, true, 0);
  od_.add(0x6061, 0, 1, A::kReadOnly, true, 0);
  od_.add(0x6064, 0, 4, A::kReadOnly, true, 0);
  od_.add(0x606C, 0, 4, A::kReadOnly, true, 0);
  od_.add(0x6083, 0, 4, A::kReadWrite, true, 100000);
  od_.add(0x6084, 0, 4, A::kReadWrite, true, 100000);
  od_.add(0x6085, 0, 4, A::kReadWrite, true, 200000);
  od_.add(0x608F, 0, 1, A::kConst, false, 2);
  od_.add(0x608F, 1, 4, A::kConst, false, config_.counts_per_rev);
  od_.add(0x608F, 2, 4, A::kConst, false, 1);
  od_.add(0x6091, 0, 1, A::kConst, false, 2);
  od_.add(0x6091, 1, 4, A::kReadWrite, false, config_.gear_motor_revs);
  od_.add(0x6091, 2, 4, A::kReadWrite, false, config_.gear_shaft_revs);
  od_.add(0x60FF, 0, 4, A::kReadWrite, true, 0);
}

double DriveEmulator::counts_per_radian() const {
  const double motor = static_cast<double>(od_.get(0x6091, 1));
  const double shaft = static_cast<double>(std::max<std::uint32_t>(1, od_.get(0x6091, 2)));
  return static_cast<double>(od_.get(0x608F, 1)) * motor / shaft / (2.0 * std::numbers::pi);
}

double DriveEmulator::target_velocity() const {
  const double counts_per_s = static_cast<double>(od_.get_signed(0x60FF, 0)) * config_.velocity_unit;
  const double w = counts_per_s / counts_per_radian();
  return std::clamp(w, -config_.max_velocity, config_.max_velocity);
}

std::int32_t DriveEmulator::position_counts() const {
  // Two's-complement wrap of the unbounded count, as a 32-bit encoder register does.
  const auto counts = static_cast<std::int64_t>(std::llround(angle_ * counts_per_radian()));
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(static_cast<std::uint64_t>(counts) & 0xFFFFFFFFu));
}

std::uint16_t DriveEmulator::statusword() const {
  std::uint16_t sw = statusword_bits(state_);
  if (state_ != DriveState::kNotReadyToSwitchOn && state_ != DriveState::kSwitchOnDisabled &&
      state_ != DriveState::kFault)
    sw = static_cast<std::uint16_t>(sw | statusword::kVoltageEnabled);
  sw = static_cast<std::uint16_t>(sw | statusword::kRemote);
  if (state_ == DriveState::kOperationEnabled && std::fabs(omega_ - target_velocity()) < 0.05)
    sw = static_cast<std::uint16_t>(sw | statusword::kTargetReached);
  if (consumer_lost_) sw = static_cast<std::uint16_t>(sw | statusword::kWarning);
  return sw;
}

void DriveEmulator::refresh_od() {
  od_.set(0x6041, 0, statusword());
  const double cpr = counts_per_radian();
  od_.set(0x606C, 0,
          static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(omega_ * cpr / config_.velocity_unit))));
  od_.set(0x6064, 0, static_cast<std::uint32_t>(position_counts()));
}

void DriveEmulator::emit(const can_frame& f, TimeNs now, FrameSink& sink) {
  if (drop_probability_ > 0.0 && rng_.uniform() < drop_probability_) {
    ++stats_.dropped;
    return;
  }
  if (delay_ <= 0) {
    sink.push(f);
    return;
  }
  if (delayed_count_ == delayed_.size()) {
    ++stats_.delay_overflow;
    return;
  }
  delayed_[(delayed_head_ + delayed_count_) % delayed_.size()] = {now + delay_, f};
  ++delayed_count_;
}

void DriveEmulator::power_cycle(TimeNs now) {
  od_.reset_range(0x0000, 0xFFFF);
  state_ = DriveState::kNotReadyToSwitchOn;
  previous_controlword_ = 0;
  omega_demand_ = 0.0;
  reset_communication(now);
}

void DriveEmulator::reset_communication(TimeNs now) {
  od_.reset_range(0x1000, 0x1FFF);
  booted_ = false;
  nmt_ = NmtState::kPreOperational;
  boot_at_ = now + from_seconds(config_.boot_time);
  consumer_armed_ = false;
  consumer_lost_ = false;
  rpdo_pending_ = false;
  sync_count_[0] = sync_count_[1] = 0;
}

void DriveEmulator::handle_nmt(const NmtMessage& m, TimeNs now) {
  if (m.node != 0 && m.node != config_.node_id) return;
  if (!booted_) return;  // still initialising: NMT has no effect until boot-up
  // Leaving Operational while enabled loses the PDO command channel: quick stop
  // (the 0x6007 "abort connection" reaction), also before a communication reset.
  if (nmt_ == NmtState::kOperational && m.command != NmtCommand::kStart && state_ == DriveState::kOperationEnabled)
    state_ = DriveState::kQuickStopActive;
  switch (m.command) {
    case NmtCommand::kStart: nmt_ = NmtState::kOperational; break;
    case NmtCommand::kStop: nmt_ = NmtState::kStopped; break;
    case NmtCommand::kPreOperational: nmt_ = NmtState::kPreOperational; break;
    case NmtCommand::kResetNode: power_cycle(now); return;
    case NmtCommand::kResetCommunication: reset_communication(now); return;
  }
}

void DriveEmulator::send_emcy(std::uint16_t code, TimeNs now, FrameSink& sink) {
  Emcy e;
  e.node = config_.node_id;
  e.error_code = code;
  e.error_register = static_cast<std::uint8_t>(od_.get(0x1001, 0));
  ++stats_.emcys;
  emit(encode_emcy(e), now, sink);
}

void DriveEmulator::enter_state(DriveState s, TimeNs now, FrameSink& sink) {
  if (state_ == DriveState::kFault && s == DriveState::kSwitchOnDisabled) {
    // Fault reset: the error is cleared and an "error reset" EMCY announces it.
    od_.set(0x1001, 0, 0);
    od_.set(0x603F, 0, 0);
    state_ = s;
    if (booted_) send_emcy(emcy_code::kNoError, now, sink);
    return;
  }
  state_ = s;
}

void DriveEmulator::controlword_written(TimeNs now, FrameSink& sink) {
  const auto cw = static_cast<std::uint16_t>(od_.get(0x6040, 0));
  const DriveCommand c = decode_controlword(cw, previous_controlword_);
  previous_controlword_ = cw;
  DriveState next = apply_command(state_, c);
  // While the controller's heartbeat is missing the drive refuses to be enabled again.
  if (next == DriveState::kOperationEnabled && consumer_lost_) next = state_;
  if (next != state_) enter_state(next, now, sink);
}

void DriveEmulator::inject_overcurrent(TimeNs now, FrameSink& sink) {
  if (state_ == DriveState::kFault || state_ == DriveState::kFaultReactionActive) return;
  od_.set(0x1001, 0, od_.get(0x1001, 0) | kErrGeneric | kErrCurrent);
  od_.set(0x603F, 0, emcy_code::kOverCurrent);
  state_ = DriveState::kFaultReactionActive;
  send_emcy(emcy_code::kOverCurrent, now, sink);
}

bool DriveEmulator::pdo_valid(std::uint16_t comm_index) const { return (od_.get(comm_index, 1) & kCobInvalid) == 0; }

std::uint32_t DriveEmulator::check_mapping(std::uint16_t mapping_index, std::uint32_t count) const {
  if (count > 8) return sdo_abort::kPdoLength;
  const bool receive = mapping_index == kRpdo1Map;
  std::uint32_t bits = 0;
  for (std::uint8_t s = 1; s <= count; ++s) {
    const std::uint32_t m = od_.get(mapping_index, s);
    const OdEntry* e = od_.find(static_cast<std::uint16_t>(m >> 16), static_cast<std::uint8_t>((m >> 8) & 0xFF));
    const std::uint32_t len = m & 0xFF;
    if (e == nullptr || !e->pdo_mappable || len != 8u * e->size) return sdo_abort::kNotMappable;
    // An RPDO may only map objects the controller may write.
    if (receive && (e->access == OdAccess::kReadOnly || e->access == OdAccess::kConst)) return sdo_abort::kNotMappable;
    bits += len;
  }
  return bits > 64 ? sdo_abort::kPdoLength : 0;
}

std::uint32_t DriveEmulator::write_object(std::uint16_t index, std::uint8_t sub, std::uint8_t size,
                                          std::uint32_t value, TimeNs now, FrameSink& sink) {
  if (const std::uint32_t abort = od_.check_write(index, sub, size); abort != 0) return abort;
  const OdEntry* e = od_.find(index, sub);
  if (size == 0 && e->size < 4 && (value >> (8u * e->size)) != 0) return sdo_abort::kValueRange;
  switch (index) {
    case 0x6060: {
      const std::int32_t mode = sign_extend(value, 1);
      if (mode != 3 && mode != 9) return sdo_abort::kValueRange;
      od_.set(0x6060, 0, value);
      od_.set(0x6061, 0, value);
      return 0;
    }
    case 0x6091:
      if (value == 0) return sdo_abort::kValueRange;
      break;
    case kRpdo1Comm:
    case kTpdo1Comm:
    case kTpdo2Comm:
      if (sub == 1) {
        // The identifier may change only while the PDO is invalid (bit 31).
        const std::uint32_t old = od_.get(index, 1);
        const bool both_valid = (old & kCobInvalid) == 0 && (value & kCobInvalid) == 0;
        if (both_valid && (old & CAN_SFF_MASK) != (value & CAN_SFF_MASK)) return sdo_abort::kValueRange;
        if ((value & 0x3FFFF800u) != 0) return sdo_abort::kValueRange;  // 29-bit ids not supported
      } else if (sub == 2 && !valid_transmission_type(value)) {
        return sdo_abort::kValueRange;
      }
      break;
    case kRpdo1Map:
    case kTpdo1Map:
    case kTpdo2Map: {
      const std::uint16_t comm = index == kRpdo1Map ? kRpdo1Comm : (index == kTpdo1Map ? kTpdo1Comm : kTpdo2Comm);
      if (pdo_valid(comm)) return sdo_abort::kDeviceState;  // CiA 301: disable the PDO first
      if (sub == 0) {
        if (const std::uint32_t abort = check_mapping(index, value); abort != 0) return abort;
      } else if (od_.get(index, 0) != 0) {
        return sdo_abort::kDeviceState;  // entries change only while sub 0 is 0
      }
      break;
    }
    default:
      break;
  }
  od_.set(index, sub, value);
  if (index == 0x6040) controlword_written(now, sink);
  if (index == 0x1016 && sub == 1) {
    consumer_armed_ = false;
    consumer_lost_ = false;
  }
  if (index == 0x1017) next_heartbeat_ = now;
  return 0;
}

void DriveEmulator::handle_sdo(const SdoMessage& m, TimeNs now, FrameSink& sink) {
  ++stats_.sdo_requests;
  SdoMessage r;
  r.index = m.index;
  r.subindex = m.subindex;
  std::uint32_t abort = 0;
  switch (m.kind) {
    case SdoKind::kAbort:
      return;  // nothing outstanding in an expedited server
    case SdoKind::kUpload:
      abort = od_.check_read(m.index, m.subindex);
      if (abort == 0) {
        refresh_od();
        const OdEntry* e = od_.find(m.index, m.subindex);
        r.kind = SdoKind::kUpload;
        r.size = e->size;
        r.value = e->value;
      }
      break;
    case SdoKind::kDownload:
      abort = write_object(m.index, m.subindex, m.size, m.value, now, sink);
      r.kind = SdoKind::kDownload;
      break;
  }
  if (abort != 0) {
    ++stats_.sdo_aborts;
    r.kind = SdoKind::kAbort;
    r.abort_code = abort;
  }
  emit(encode_sdo_response(config_.node_id, r), now, sink);
}

void DriveEmulator::apply_rpdo(const can_frame& f, TimeNs now, FrameSink& sink) {
  const std::uint32_t count = od_.get(kRpdo1Map, 0);
  std::size_t offset = 0;
  bool controlword = false;
  for (std::uint8_t s = 1; s <= count && s <= 8; ++s) {
    const std::uint32_t m = od_.get(kRpdo1Map, s);
    const std::size_t bytes = (m & 0xFF) / 8;
    if (offset + bytes > f.len) break;  // checked by the caller; defensive
    const auto index = static_cast<std::uint16_t>(m >> 16);
    od_.set(index, static_cast<std::uint8_t>((m >> 8) & 0xFF), get_le(&f.data[offset], bytes));
    controlword = controlword || index == 0x6040;
    offset += bytes;
  }
  ++stats_.rpdos;
  if (controlword) controlword_written(now, sink);
}

void DriveEmulator::send_tpdo(std::uint16_t comm_index, std::uint16_t mapping_index, TimeNs now, FrameSink& sink) {
  can_frame f{};
  f.can_id = od_.get(comm_index, 1) & CAN_SFF_MASK;
  std::size_t offset = 0;
  const std::uint32_t count = od_.get(mapping_index, 0);
  for (std::uint8_t s = 1; s <= count && s <= 8; ++s) {
    const std::uint32_t m = od_.get(mapping_index, s);
    const std::size_t bytes = (m & 0xFF) / 8;
    if (offset + bytes > CAN_MAX_DLEN) break;
    put_le(&f.data[offset], od_.get(static_cast<std::uint16_t>(m >> 16), static_cast<std::uint8_t>((m >> 8) & 0xFF)),
           bytes);
    offset += bytes;
  }
  f.len = static_cast<std::uint8_t>(offset);
  ++stats_.tpdos;
  emit(f, now, sink);
}

void DriveEmulator::handle_sync(TimeNs now, FrameSink& sink) {
  ++stats_.syncs;
  if (nmt_ != NmtState::kOperational) return;
  // A synchronous RPDO received in the last cycle takes effect at this SYNC.
  if (rpdo_pending_) {
    rpdo_pending_ = false;
    apply_rpdo(rpdo_buffer_, now, sink);
  }
  refresh_od();
  const std::uint16_t comms[2] = {kTpdo1Comm, kTpdo2Comm};
  const std::uint16_t maps[2] = {kTpdo1Map, kTpdo2Map};
  for (std::size_t i = 0; i < 2; ++i) {
    if (!pdo_valid(comms[i])) continue;
    const std::uint32_t type = od_.get(comms[i], 2);
    if (type == 0 || type > 240) continue;  // 0 (acyclic) is sent on change; not used here
    if (++sync_count_[i] >= type) {
      sync_count_[i] = 0;
      send_tpdo(comms[i], maps[i], now, sink);
    }
  }
}

void DriveEmulator::on_frame(const can_frame& frame, TimeNs now, FrameSink& sink) {
  if (!booted_) return;  // initialising: the node does not listen yet
  const FrameClass c = classify(frame);
  switch (c.kind) {
    case FrameKind::kNmt: {
      NmtMessage m;
      if (decode_nmt(frame, m) == DecodeError::kOk)
        handle_nmt(m, now);
      else
        ++stats_.malformed;
      return;
    }
    case FrameKind::kSync:
      if (decode_sync(frame) == DecodeError::kOk)
        handle_sync(now, sink);
      else
        ++stats_.malformed;
      return;
    case FrameKind::kHeartbeat: {
      const std::uint32_t consumer = od_.get(0x1016, 1);
      const auto producer = static_cast<std::uint8_t>((consumer >> 16) & 0xFF);
      Heartbeat hb;
      if (producer == 0 || c.node != producer || (consumer & 0xFFFF) == 0) return;
      if (decode_heartbeat(frame, hb) != DecodeError::kOk) {
        ++stats_.malformed;
        return;
      }
      last_consumed_heartbeat_ = now;
      consumer_armed_ = true;
      if (consumer_lost_) {
        consumer_lost_ = false;
        od_.set(0x1001, 0, od_.get(0x1001, 0) & ~static_cast<std::uint32_t>(kErrCommunication));
      }
      return;
    }
    case FrameKind::kSdoRx: {
      if (c.node != config_.node_id) return;
      if (nmt_ == NmtState::kStopped) return;
      std::uint8_t node = 0;
      SdoMessage m;
      const DecodeError e = decode_sdo_request(frame, node, m);
      if (e == DecodeError::kOk) {
        handle_sdo(m, now, sink);
      } else {
        ++stats_.malformed;
        if (e == DecodeError::kBadCommand || e == DecodeError::kBadSize) {
          // Answer so the client does not wait for its timeout.
          SdoMessage r;
          r.kind = SdoKind::kAbort;
          r.index = static_cast<std::uint16_t>(get_le(&frame.data[1], 2));
          r.subindex = frame.data[3];
          r.abort_code = sdo_abort::kCommandSpecifier;
          ++stats_.sdo_aborts;
          emit(encode_sdo_response(config_.node_id, r), now, sink);
        }
      }
      return;
    }
    default:
      break;
  }
  // RPDO1 by its configured identifier.
  const std::uint32_t rpdo_cob = od_.get(kRpdo1Comm, 1);
  if ((rpdo_cob & kCobInvalid) != 0 || nmt_ != NmtState::kOperational) return;
  if ((frame.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) != 0) return;
  if ((frame.can_id & CAN_SFF_MASK) != (rpdo_cob & CAN_SFF_MASK)) return;
  std::size_t needed = 0;
  for (std::uint8_t s = 1; s <= od_.get(kRpdo1Map, 0) && s <= 8; ++s) needed += (od_.get(kRpdo1Map, s) & 0xFF) / 8;
  if (frame.len < needed || frame.len > CAN_MAX_DLEN) {
    ++stats_.malformed;  // CiA 301 would send EMCY 0x8210 (PDO length error)
    return;
  }
  if (od_.get(kRpdo1Comm, 2) <= 240) {
    rpdo_buffer_ = frame;
    rpdo_pending_ = true;
  } else {
    apply_rpdo(frame, now, sink);
  }
}

void DriveEmulator::integrate(double dt) {
  const double w_target = target_velocity();
  const double qs_decel = static_cast<double>(od_.get(0x6085, 0)) * config_.velocity_unit / counts_per_radian();
  auto ramp = [dt](double from, double to, double rate) {
    const double step = rate * dt;
    if (to > from) return std::min(to, from + step);
    return std::max(to, from - step);
  };
  switch (state_) {
    case DriveState::kOperationEnabled: {
      const auto mode = sign_extend(od_.get(0x6061, 0), 1);
      if (mode == 9) {
        omega_demand_ = w_target;
      } else if (mode == 3) {
        const double acc = static_cast<double>(od_.get(0x6083, 0)) * config_.velocity_unit / counts_per_radian();
        const double dec = static_cast<double>(od_.get(0x6084, 0)) * config_.velocity_unit / counts_per_radian();
        // Speeding up (same sign, larger magnitude) uses the acceleration, the rest the deceleration.
        const bool speeding_up = w_target * omega_demand_ >= 0.0 && std::fabs(w_target) > std::fabs(omega_demand_);
        omega_demand_ = ramp(omega_demand_, w_target, speeding_up ? acc : dec);
      } else {
        omega_demand_ = 0.0;
      }
      break;
    }
    case DriveState::kQuickStopActive:
    case DriveState::kFaultReactionActive:
      omega_demand_ = ramp(omega_demand_, 0.0, qs_decel);
      break;
    default:
      omega_demand_ = 0.0;  // power stage off: the motor coasts down with its time constant
      break;
  }
  double dw = (omega_demand_ - omega_) * (1.0 - std::exp(-dt / config_.motor_time_constant));
  const double max_dw = config_.max_acceleration * dt;
  dw = std::clamp(dw, -max_dw, max_dw);
  const double w0 = omega_;
  omega_ += dw;
  angle_ += 0.5 * (w0 + omega_) * dt;
}

void DriveEmulator::step(TimeNs now, FrameSink& sink) {
  if (!started_) {
    started_ = true;
    last_step_ = now;
    boot_at_ = now + from_seconds(config_.boot_time);
  }
  // Integrate in slices of at most 1 ms so a late call stays accurate.
  constexpr TimeNs kSlice = kNsPerMillisecond;
  while (last_step_ < now) {
    const TimeNs dt = std::min(kSlice, now - last_step_);
    integrate(to_seconds(dt));
    last_step_ += dt;
  }
  if (!booted_ && now >= boot_at_) {
    booted_ = true;
    nmt_ = NmtState::kPreOperational;
    if (state_ == DriveState::kNotReadyToSwitchOn) state_ = DriveState::kSwitchOnDisabled;  // transition 1
    emit(encode_heartbeat(config_.node_id, NmtState::kBootUp), now, sink);
    next_heartbeat_ = now + from_millis(od_.get(0x1017, 0));
  }
  if (booted_) {
    // Automatic transitions: a stop completes at standstill.
    const bool still = std::fabs(omega_) < config_.standstill_velocity && std::fabs(omega_demand_) < 1e-9;
    if (state_ == DriveState::kQuickStopActive && still) state_ = DriveState::kSwitchOnDisabled;  // option code 2
    if (state_ == DriveState::kFaultReactionActive && still) state_ = DriveState::kFault;         // 14
    const TimeNs period = from_millis(od_.get(0x1017, 0));
    if (period > 0 && now >= next_heartbeat_) {
      if (heartbeat_enabled_) emit(encode_heartbeat(config_.node_id, nmt_), now, sink);
      next_heartbeat_ = next_heartbeat_ + period > now ? next_heartbeat_ + period : now + period;
    }
    const std::uint32_t consumer = od_.get(0x1016, 1);
    const TimeNs consumer_time = from_millis(consumer & 0xFFFF);
    if (consumer_armed_ && !consumer_lost_ && consumer_time > 0 && now - last_consumed_heartbeat_ > consumer_time) {
      consumer_lost_ = true;
      od_.set(0x1001, 0, od_.get(0x1001, 0) | kErrGeneric | kErrCommunication);
      send_emcy(emcy_code::kHeartbeatError, now, sink);
      if (state_ == DriveState::kOperationEnabled) state_ = DriveState::kQuickStopActive;
    }
  }
  while (delayed_count_ > 0 && delayed_[delayed_head_].release <= now) {
    sink.push(delayed_[delayed_head_].frame);
    delayed_head_ = (delayed_head_ + 1) % delayed_.size();
    --delayed_count_;
  }
}

DriveEmulatorSet::DriveEmulatorSet(const std::vector<DriveEmulatorConfig>& configs) {
  drives_.reserve(configs.size());
  for (const auto& c : configs) drives_.emplace_back(c);
}

void DriveEmulatorSet::on_frame(const can_frame& frame, TimeNs now, FrameSink& sink) {
  for (auto& d : drives_) d.on_frame(frame, now, sink);
}

void DriveEmulatorSet::step(TimeNs now, FrameSink& sink) {
  for (auto& d : drives_) d.step(now, sink);
}

DriveEmulator* DriveEmulatorSet::find(std::uint8_t node) {
  for (auto& d : drives_)
    if (d.node_id() == node) return &d;
  return nullptr;
}

}  // namespace carenav::hal::can
