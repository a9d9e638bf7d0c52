#include "carenav/hal/can/canopen_codec.hpp"

namespace carenav::hal::can {
namespace {

can_frame make_frame(std::uint32_t id, std::uint8_t dlc) {
  can_frame f{};
  f.can_id = id;
  f.len = dlc;
  return f;
}

bool standard_data_frame(const can_frame& f) {
  return (f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) == 0 && f.len <= CAN_MAX_DLEN;
}

std::uint32_t sff_id(const can_frame& f) { return f.can_id & CAN_SFF_MASK; }

/// Node id behind function code `base` (0 when the id is not base + 1..127).
std::uint8_t node_of(const can_frame& f, std::uint32_t base) {
  const std::uint32_t id = sff_id(f);
  if (id <= base || id > base + kMaxNodeId) return 0;
  return static_cast<std::uint8_t>(id - base);
}

bool known_nmt(std::uint8_t c) {
  switch (static_cast<NmtCommand>(c)) {
    case NmtCommand::kStart:
    case NmtCommand::kStop:
    case NmtCommand::kPreOperational:
    case NmtCommand::kResetNode:
    case NmtCommand::kResetCommunication:
      return true;
  }
  return false;
}

bool known_state(std::uint8_t s) {
  switch (static_cast<NmtState>(s)) {
    case NmtState::kBootUp:
    case NmtState::kStopped:
    case NmtState::kOperational:
    case NmtState::kPreOperational:
      return true;
  }
  return false;
}

std::uint8_t size_bits(std::uint8_t size) {
  // e = 1 and, with a known size, s = 1 and n = 4 - size in bits 2..3.
  if (size == 1 || size == 2 || size == 4) return static_cast<std::uint8_t>(((4 - size) << 2) | 0x03);
  return 0x02;
}

void put_multiplexer(can_frame& f, const SdoMessage& m) {
  put_le(&f.data[1], m.index, 2);
  f.data[3] = m.subindex;
}

/// Decodes the e/s/n bits of an expedited initiate byte into a size.
DecodeError expedited_size(std::uint8_t cmd, std::uint8_t& size) {
  const bool expedited = (cmd & 0x02) != 0;
  const bool size_indicated = (cmd & 0x01) != 0;
  if (!expedited) return DecodeError::kBadCommand;  // segmented: not supported here
  if (!size_indicated) {
    size = 0;
    return DecodeError::kOk;
  }
  const auto n = static_cast<std::uint8_t>((cmd >> 2) & 0x03);
  size = static_cast<std::uint8_t>(4 - n);
  if (size == 3) return DecodeError::kBadSize;
  return DecodeError::kOk;
}

std::uint32_t masked_value(const can_frame& f, std::uint8_t size) {
  return get_le(&f.data[4], size == 0 ? 4 : size);
}

/// What every SDO frame on `base` (request or response) shares: a standard 8-byte
/// frame from a node, and the multiplexer. `node` is set once the id is known.
DecodeError decode_sdo_header(const can_frame& f, std::uint32_t base, std::uint8_t& node, SdoMessage& m) {
  if (!standard_data_frame(f)) return DecodeError::kNotStandard;
  node = node_of(f, base);
  if (node == 0) return DecodeError::kWrongId;
  if (f.len != 8) return DecodeError::kWrongDlc;
  m.index = static_cast<std::uint16_t>(get_le(&f.data[1], 2));
  m.subindex = f.data[3];
  return DecodeError::kOk;
}

/// An expedited initiate carrying a value (download request, upload response).
DecodeError decode_expedited(const can_frame& f, SdoKind kind, SdoMessage& m) {
  const std::uint8_t cmd = f.data[0];
  if ((cmd & 0x10) != 0) return DecodeError::kBadCommand;  // reserved bit
  const DecodeError e = expedited_size(cmd, m.size);
  if (e != DecodeError::kOk) return e;
  m.kind = kind;
  m.value = masked_value(f, m.size);
  return DecodeError::kOk;
}

/// A frame without a value (upload request, download response) or an abort: the
/// rest of the command byte is reserved.
DecodeError decode_plain(const can_frame& f, SdoKind kind, SdoMessage& m) {
  if ((f.data[0] & 0x1F) != 0) return DecodeError::kBadCommand;
  m.kind = kind;
  if (kind == SdoKind::kAbort) m.abort_code = get_le(&f.data[4], 4);
  return DecodeError::kOk;
}

}  // namespace

const char* to_string(NmtCommand c) {
  switch (c) {
    case NmtCommand::kStart: return "start";
    case NmtCommand::kStop: return "stop";
    case NmtCommand::kPreOperational: return "enter pre-operational";
    case NmtCommand::kResetNode: return "reset node";
    case NmtCommand::kResetCommunication: return "reset communication";
  }
  return "unknown";
}

const char* to_string(NmtState s) {
  switch (s) {
    case NmtState::kBootUp: return "boot-up";
    case NmtState::kStopped: return "stopped";
    case NmtState::kOperational: return "operational";
    case NmtState::kPreOperational: return "pre-operational";
  }
  return "unknown";
}

const char* to_string(DecodeError e) {
  switch (e) {
    case DecodeError::kOk: return "ok";
    case DecodeError::kNotStandard: return "not a standard data frame";
    case DecodeError::kWrongId: return "wrong identifier";
    case DecodeError::kWrongDlc: return "wrong DLC";
    case DecodeError::kBadCommand: return "bad command byte";
    case DecodeError::kBadSize: return "bad SDO size";
  }
  return "unknown";
}

const char* sdo_abort_text(std::uint32_t code) {
  switch (code) {
    case sdo_abort::kToggle: return "toggle bit not alternated";
    case sdo_abort::kTimeout: return "SDO protocol timed out";
    case sdo_abort::kCommandSpecifier: return "command specifier not valid or unknown";
    case sdo_abort::kWriteOnly: return "attempt to read a write only object";
    case sdo_abort::kReadOnly: return "attempt to write a read only object";
    case sdo_abort::kNoObject: return "object does not exist in the object dictionary";
    case sdo_abort::kNotMappable: return "object cannot be mapped to the PDO";
    case sdo_abort::kPdoLength: return "number and length of mapped objects exceed the PDO length";
    case sdo_abort::kLength: return "data type does not match, length of service parameter does not match";
    case sdo_abort::kNoSubindex: return "sub-index does not exist";
    case sdo_abort::kValueRange: return "value range of parameter exceeded";
    case sdo_abort::kGeneral: return "general error";
    case sdo_abort::kDeviceState: return "data cannot be transferred because of the present device state";
    default: return "unknown abort code";
  }
}

FrameClass classify(const can_frame& f) {
  if ((f.can_id & CAN_ERR_FLAG) != 0) return {FrameKind::kError, 0};
  if (!standard_data_frame(f)) return {FrameKind::kOther, 0};
  const std::uint32_t id = sff_id(f);
  if (id == cob::kNmt) return {FrameKind::kNmt, 0};
  if (id == cob::kSync) return {FrameKind::kSync, 0};
  struct Base {
    std::uint32_t base;
    FrameKind kind;
  };
  static constexpr Base kBases[] = {
      {cob::kEmcy, FrameKind::kEmcy},   {cob::kTpdo1, FrameKind::kTpdo1}, {cob::kRpdo1, FrameKind::kRpdo1},
      {cob::kTpdo2, FrameKind::kTpdo2}, {cob::kSdoTx, FrameKind::kSdoTx}, {cob::kSdoRx, FrameKind::kSdoRx},
      {cob::kHeartbeat, FrameKind::kHeartbeat},
  };
  for (const Base& b : kBases) {
    const std::uint8_t node = node_of(f, b.base);
    if (node != 0) return {b.kind, node};
  }
  return {FrameKind::kOther, 0};
}

can_frame encode_nmt(NmtCommand command, std::uint8_t node) {
  can_frame f = make_frame(cob::kNmt, 2);
  f.data[0] = static_cast<std::uint8_t>(command);
  f.data[1] = node;
  return f;
}

DecodeError decode_nmt(const can_frame& f, NmtMessage& out) {
  if (!standard_data_frame(f)) return DecodeError::kNotStandard;
  if (sff_id(f) != cob::kNmt) return DecodeError::kWrongId;
  if (f.len != 2) return DecodeError::kWrongDlc;
  if (!known_nmt(f.data[0])) return DecodeError::kBadCommand;
  if (f.data[1] > kMaxNodeId) return DecodeError::kWrongId;
  out.command = static_cast<NmtCommand>(f.data[0]);
  out.node = f.data[1];
  return DecodeError::kOk;
}

can_frame encode_sync() { return make_frame(cob::kSync, 0); }

DecodeError decode_sync(const can_frame& f) {
  if (!standard_data_frame(f)) return DecodeError::kNotStandard;
  if (sff_id(f) != cob::kSync) return DecodeError::kWrongId;
  if (f.len > 1) return DecodeError::kWrongDlc;
  return DecodeError::kOk;
}

can_frame encode_heartbeat(std::uint8_t node, NmtState state) {
  can_frame f = make_frame(cob::kHeartbeat + node, 1);
  f.data[0] = static_cast<std::uint8_t>(state);
  return f;
}

DecodeError decode_heartbeat(const can_frame& f, Heartbeat& out) {
  if (!standard_data_frame(f)) return DecodeError::kNotStandard;
  const std::uint8_t node = node_of(f, cob::kHeartbeat);
  if (node == 0) return DecodeError::kWrongId;
  if (f.len != 1) return DecodeError::kWrongDlc;
  // Bit 7 is the node-guarding toggle; heartbeats send it as 0.
  if (!known_state(f.data[0])) return DecodeError::kBadCommand;
  out.node = node;
  out.state = static_cast<NmtState>(f.data[0]);
  return DecodeError::kOk;
}

can_frame encode_emcy(const Emcy& e) {
  can_frame f = make_frame(cob::kEmcy + e.node, 8);
  put_le(&f.data[0], e.error_code, 2);
  f.data[2] = e.error_register;
  for (std::size_t i = 0; i < e.manufacturer.size(); ++i) f.data[3 + i] = e.manufacturer[i];
  return f;
}

DecodeError decode_emcy(const can_frame& f, Emcy& out) {
  if (!standard_data_frame(f)) return DecodeError::kNotStandard;
  const std::uint8_t node = node_of(f, cob::kEmcy);
  if (node == 0) return DecodeError::kWrongId;
  if (f.len != 8) return DecodeError::kWrongDlc;
  out.node = node;
  out.error_code = static_cast<std::uint16_t>(get_le(&f.data[0], 2));
  out.error_register = f.data[2];
  for (std::size_t i = 0; i < out.manufacturer.size(); ++i) out.manufacturer[i] = f.data[3 + i];
  return DecodeError::kOk;
}

can_frame encode_sdo_request(std::uint8_t node, const SdoMessage& m) {
  can_frame f = make_frame(cob::kSdoRx + node, 8);
  put_multiplexer(f, m);
  switch (m.kind) {
    case SdoKind::kDownload:
      f.data[0] = static_cast<std::uint8_t>(0x20 | size_bits(m.size));
      put_le(&f.data[4], m.value, m.size == 0 ? 4 : m.size);
      break;
    case SdoKind::kUpload:
      f.data[0] = 0x40;
      break;
    case SdoKind::kAbort:
      f.data[0] = 0x80;
      put_le(&f.data[4], m.abort_code, 4);
      break;
  }
  return f;
}

can_frame encode_sdo_response(std::uint8_t node, const SdoMessage& m) {
  can_frame f = make_frame(cob::kSdoTx + node, 8);
  put_multiplexer(f, m);
  switch (m.kind) {
    case SdoKind::kDownload:
      f.data[0] = 0x60;
      break;
    case SdoKind::kUpload:
      f.data[0] = static_cast<std::uint8_t>(0x40 | size_bits(m.size));
      put_le(&f.data[4], m.value, m.size == 0 ? 4 : m.size);
      break;
    case SdoKind::kAbort:
      f.data[0] = 0x80;
      put_le(&f.data[4], m.abort_code, 4);
      break;
  }
  return f;
}

DecodeError decode_sdo_request(const can_frame& f, std::uint8_t& node, SdoMessage& out) {
  SdoMessage m;
  DecodeError e = decode_sdo_header(f, cob::kSdoRx, node, m);
  if (e != DecodeError::kOk) return e;
  switch (f.data[0] >> 5) {
    case 1: e = decode_expedited(f, SdoKind::kDownload, m); break;  // initiate download
    case 2: e = decode_plain(f, SdoKind::kUpload, m); break;        // initiate upload
    case 4: e = decode_plain(f, SdoKind::kAbort, m); break;
    default: return DecodeError::kBadCommand;
  }
  if (e == DecodeError::kOk) out = m;
  return e;
}

DecodeError decode_sdo_response(const can_frame& f, std::uint8_t& node, SdoMessage& out) {
  SdoMessage m;
  DecodeError e = decode_sdo_header(f, cob::kSdoTx, node, m);
  if (e != DecodeError::kOk) return e;
  switch (f.data[0] >> 5) {
    case 3: e = decode_plain(f, SdoKind::kDownload, m); break;    // download response
    case 2: e = decode_expedited(f, SdoKind::kUpload, m); break;  // upload response
    case 4: e = decode_plain(f, SdoKind::kAbort, m); break;
    default: return DecodeError::kBadCommand;
  }
  if (e == DecodeError::kOk) out = m;
  return e;
}

}  // namespace carenav::hal::can
