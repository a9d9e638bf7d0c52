#include "carenav/hal/can/can_frame_util.hpp"

#include <charconv>
#include <cinttypes>
#include <cstdio>

namespace carenav::hal::can {

can_frame make_frame(canid_t id, std::span<const std::uint8_t> data) {
  can_frame f{};
  f.can_id = id;
  const std::size_t n = data.size() < CAN_MAX_DLEN ? data.size() : CAN_MAX_DLEN;
  f.len = static_cast<std::uint8_t>(n);
  for (std::size_t i = 0; i < n; ++i) f.data[i] = data[i];
  return f;
}

can_frame make_frame(canid_t id, std::initializer_list<std::uint8_t> data) {
  return make_frame(id, std::span<const std::uint8_t>(data.begin(), data.size()));
}

can_frame make_error_frame(can_err_mask_t classes, const std::array<std::uint8_t, 8>& data) {
  can_frame f{};
  f.can_id = CAN_ERR_FLAG | (classes & CAN_ERR_MASK);
  f.len = CAN_ERR_DLC;
  for (std::size_t i = 0; i < data.size(); ++i) f.data[i] = data[i];
  return f;
}

bool is_valid_frame(const can_frame& f, bool allow_error) {
  if (f.len > CAN_MAX_DLEN) return false;
  if (is_error_frame(f)) return allow_error;
  if ((f.can_id & CAN_EFF_FLAG) == 0 && (f.can_id & CAN_SFF_MASK) != (f.can_id & CAN_EFF_MASK)) return false;
  return true;
}

bool frame_passes(const can_frame& f, std::span<const can_filter> filters, can_err_mask_t err_mask) {
  if (is_error_frame(f)) return (f.can_id & err_mask & CAN_ERR_MASK) != 0;
  for (const can_filter& flt : filters) {
    const bool inverted = (flt.can_id & CAN_INV_FILTER) != 0;
    const canid_t fid = flt.can_id & ~static_cast<canid_t>(CAN_INV_FILTER);
    const bool match = ((f.can_id ^ fid) & flt.can_mask) == 0;
    if (match != inverted) return true;
  }
  return false;
}

std::string describe_error_classes(canid_t can_id) {
  static constexpr struct {
    canid_t bit;
    const char* name;
  } kNames[] = {
      {CAN_ERR_TX_TIMEOUT, "tx-timeout"},   {CAN_ERR_LOSTARB, "lost-arbitration"},
      {CAN_ERR_CRTL, "controller-problem"}, {CAN_ERR_PROT, "protocol-violation"},
      {CAN_ERR_TRX, "transceiver-status"},  {CAN_ERR_ACK, "no-acknowledgement"},
      {CAN_ERR_BUSOFF, "bus-off"},          {CAN_ERR_BUSERROR, "bus-error"},
      {CAN_ERR_RESTARTED, "restarted"},
  };
  std::string out;
  for (const auto& n : kNames) {
    if ((can_id & n.bit) == 0) continue;
    if (!out.empty()) out += ',';
    out += n.name;
  }
  return out;
}

std::string format_candump(const RxFrame& rx, std::string_view iface) {
  char buf[160];
  const TimeNs sec = rx.timestamp / kNsPerSecond;
  const TimeNs usec = (rx.timestamp % kNsPerSecond) / kNsPerMicrosecond;
  int n = std::snprintf(buf, sizeof buf, "(%" PRId64 ".%06" PRId64 ") %.*s  ", sec, usec,
                        static_cast<int>(iface.size()), iface.data());
  std::string out(buf, static_cast<std::size_t>(n));
  const can_frame& f = rx.frame;
  if (is_error_frame(f)) {
    n = std::snprintf(buf, sizeof buf, "%08X", static_cast<unsigned>(f.can_id & (CAN_ERR_MASK | CAN_ERR_FLAG)));
  } else if ((f.can_id & CAN_EFF_FLAG) != 0) {
    n = std::snprintf(buf, sizeof buf, "%08X", static_cast<unsigned>(f.can_id & CAN_EFF_MASK));
  } else {
    n = std::snprintf(buf, sizeof buf, "%3X", static_cast<unsigned>(f.can_id & CAN_SFF_MASK));
  }
  out.append(buf, static_cast<std::size_t>(n));
  const unsigned len = f.len > CAN_MAX_DLEN ? CAN_MAX_DLEN : f.len;
  n = std::snprintf(buf, sizeof buf, "   [%u] ", len);
  out.append(buf, static_cast<std::size_t>(n));
  if ((f.can_id & CAN_RTR_FLAG) != 0 && !is_error_frame(f)) {
    out += " remote request";
    return out;
  }
  for (unsigned i = 0; i < len; ++i) {
    n = std::snprintf(buf, sizeof buf, " %02X", static_cast<unsigned>(f.data[i]));
    out.append(buf, static_cast<std::size_t>(n));
  }
  if (is_error_frame(f)) {
    out += "   ERRORFRAME ";
    out += describe_error_classes(f.can_id);
  }
  return out;
}

namespace {
std::optional<std::uint32_t> parse_hex(std::string_view s) {
  if (s.starts_with("0x") || s.starts_with("0X")) s.remove_prefix(2);
  if (s.empty() || s.size() > 8) return std::nullopt;
  std::uint32_t v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v, 16);
  if (ec != std::errc{} || p != s.data() + s.size()) return std::nullopt;
  return v;
}
}  // namespace

std::optional<can_filter> parse_filter(std::string_view text) {
  const std::size_t pos = text.find_first_of(":~");
  if (pos == std::string_view::npos) return std::nullopt;
  const std::string_view id_text = text.substr(0, pos);
  const auto id = parse_hex(id_text);
  const auto mask = parse_hex(text.substr(pos + 1));
  if (!id || !mask) return std::nullopt;
  can_filter f{};
  const bool extended = id_text.size() == 8 || *id > CAN_SFF_MASK;
  if (*id > CAN_EFF_MASK) return std::nullopt;
  f.can_id = *id | (extended ? CAN_EFF_FLAG : 0U);
  // The mask also compares the EFF flag, so "181:7FF" does not match the
  // extended id 0x181 (RTR frames pass like data frames).
  f.can_mask = *mask | CAN_EFF_FLAG;
  if (text[pos] == '~') f.can_id |= CAN_INV_FILTER;
  return f;
}

}  // namespace carenav::hal::can
