#include "carenav/hal/can/virtual_bus_wire.hpp"

#include <cstring>

namespace carenav::hal::can::wire {
namespace {

// Appends fields to a packet; size() is 0 when the buffer was too small.
class Writer {
 public:
  Writer(std::span<std::uint8_t> out, Type type) : out_(out) {
    const std::uint32_t magic = kMagic;
    put(&magic, 4);
    put(&kVersion, 1);
    const auto t = static_cast<std::uint8_t>(type);
    put(&t, 1);
    const std::uint16_t zero = 0;
    put(&zero, 2);
  }
  template <class T>
  Writer& add(const T& v) {
    put(&v, sizeof v);
    return *this;
  }
  Writer& bytes(const void* p, std::size_t n) {
    put(p, n);
    return *this;
  }
  std::size_t finish() {
    if (!ok_ || pos_ - kHeaderSize > 0xFFFF) return 0;
    const auto len = static_cast<std::uint16_t>(pos_ - kHeaderSize);
    std::memcpy(out_.data() + 6, &len, 2);
    return pos_;
  }

 private:
  void put(const void* p, std::size_t n) {
    if (!ok_ || pos_ + n > out_.size()) {
      ok_ = false;
      return;
    }
    std::memcpy(out_.data() + pos_, p, n);
    pos_ += n;
  }
  std::span<std::uint8_t> out_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) : in_(in) {}
  template <class T>
  bool get(T& v) {
    return bytes(&v, sizeof v);
  }
  bool bytes(void* p, std::size_t n) {
    if (pos_ + n > in_.size()) return false;
    std::memcpy(p, in_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  bool done() const { return pos_ == in_.size(); }
  std::size_t left() const { return in_.size() - pos_; }

 private:
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
};

}  // namespace

const char* to_string(DecodeStatus s) {
  switch (s) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kTooShort: return "shorter than the header";
    case DecodeStatus::kBadMagic: return "bad magic";
    case DecodeStatus::kBadVersion: return "unsupported version";
    case DecodeStatus::kBadLength: return "length does not match the message";
    case DecodeStatus::kUnknownType: return "unknown type";
  }
  return "unknown";
}

DecodeStatus decode(std::span<const std::uint8_t> message, Packet& out) {
  if (message.size() < kHeaderSize) return DecodeStatus::kTooShort;
  std::uint32_t magic = 0;
  std::uint16_t len = 0;
  std::memcpy(&magic, message.data(), 4);
  std::memcpy(&len, message.data() + 6, 2);
  if (magic != kMagic) return DecodeStatus::kBadMagic;
  if (message[4] != kVersion) return DecodeStatus::kBadVersion;
  if (len != message.size() - kHeaderSize) return DecodeStatus::kBadLength;
  const std::uint8_t t = message[5];
  if (t < static_cast<std::uint8_t>(Type::kHello) || t > static_cast<std::uint8_t>(Type::kStatsReply)) {
    return DecodeStatus::kUnknownType;
  }
  out.type = static_cast<Type>(t);
  out.payload = message.subspan(kHeaderSize);
  return DecodeStatus::kOk;
}

std::size_t encode_frame(std::span<std::uint8_t> out, const can_frame& f, TimeNs timestamp) {
  const std::uint8_t reserved[3]{};
  return Writer(out, Type::kFrame).add(timestamp).add(f.can_id).add(f.len).bytes(reserved, 3).bytes(f.data, 8).finish();
}

bool decode_frame(std::span<const std::uint8_t> payload, can_frame& f, TimeNs& timestamp) {
  if (payload.size() != 24) return false;
  Reader r(payload);
  std::uint8_t reserved[3];
  f = can_frame{};
  r.get(timestamp);
  r.get(f.can_id);
  r.get(f.len);
  r.bytes(reserved, 3);
  r.bytes(f.data, 8);
  return f.len <= CAN_MAX_DLEN;
}

std::size_t encode_hello(std::span<std::uint8_t> out, Role role, bool recv_own_msgs, std::string_view name) {
  char padded[kNameSize]{};
  std::memcpy(padded, name.data(), name.size() < kNameSize ? name.size() : kNameSize);
  const auto r = static_cast<std::uint8_t>(role);
  const std::uint8_t flags = recv_own_msgs ? 1 : 0;
  return Writer(out, Type::kHello).add(r).add(flags).bytes(padded, kNameSize).finish();
}

bool decode_hello(std::span<const std::uint8_t> payload, Hello& h) {
  if (payload.size() != 2 + kNameSize) return false;
  Reader r(payload);
  std::uint8_t role = 0;
  std::uint8_t flags = 0;
  r.get(role);
  r.get(flags);
  if (role > 1) return false;
  h.role = static_cast<Role>(role);
  h.recv_own_msgs = (flags & 1) != 0;
  r.bytes(h.name, kNameSize);
  h.name[kNameSize] = '\0';
  return true;
}

std::size_t encode_hello_ack(std::span<std::uint8_t> out, std::uint32_t node_index) {
  const auto max_filters = static_cast<std::uint16_t>(kMaxFilters);
  const std::uint16_t reserved = 0;
  return Writer(out, Type::kHelloAck).add(node_index).add(max_filters).add(reserved).finish();
}

bool decode_hello_ack(std::span<const std::uint8_t> payload, std::uint32_t& node_index) {
  if (payload.size() != 8) return false;
  Reader r(payload);
  return r.get(node_index);
}

std::size_t encode_filters(std::span<std::uint8_t> out, std::span<const can_filter> filters) {
  if (filters.size() > kMaxFilters) return 0;
  const auto count = static_cast<std::uint16_t>(filters.size());
  const std::uint16_t reserved = 0;
  Writer w(out, Type::kSetFilters);
  w.add(count).add(reserved);
  for (const can_filter& f : filters) w.add(f.can_id).add(f.can_mask);
  return w.finish();
}

bool decode_filters(std::span<const std::uint8_t> payload, std::span<can_filter> out, std::size_t& count) {
  Reader r(payload);
  std::uint16_t n = 0;
  std::uint16_t reserved = 0;
  if (!r.get(n) || !r.get(reserved)) return false;
  if (n > kMaxFilters || n > out.size() || r.left() != std::size_t{n} * 8) return false;
  for (std::size_t i = 0; i < n; ++i) {
    r.get(out[i].can_id);
    r.get(out[i].can_mask);
  }
  count = n;
  return true;
}

std::size_t encode_err_mask(std::span<std::uint8_t> out, can_err_mask_t mask) {
  return Writer(out, Type::kSetErrMask).add(mask).finish();
}
bool decode_err_mask(std::span<const std::uint8_t> payload, can_err_mask_t& mask) {
  Reader r(payload);
  return r.get(mask) && r.done();
}

std::size_t encode_options(std::span<std::uint8_t> out, bool recv_own_msgs) {
  const std::uint8_t v = recv_own_msgs ? 1 : 0;
  return Writer(out, Type::kSetOptions).add(v).finish();
}
bool decode_options(std::span<const std::uint8_t> payload, bool& recv_own_msgs) {
  if (payload.size() != 1 || payload[0] > 1) return false;
  recv_own_msgs = payload[0] == 1;
  return true;
}

std::size_t encode_bus_state(std::span<std::uint8_t> out, bool bus_off) {
  const std::uint8_t v = bus_off ? 1 : 0;
  return Writer(out, Type::kBusState).add(v).finish();
}
bool decode_bus_state(std::span<const std::uint8_t> payload, bool& bus_off) {
  if (payload.size() != 1 || payload[0] > 1) return false;
  bus_off = payload[0] == 1;
  return true;
}

std::size_t encode_command(std::span<std::uint8_t> out, const Command& c) {
  const auto op = static_cast<std::uint8_t>(c.op);
  const std::uint8_t reserved[3]{};
  return Writer(out, Type::kCommand).add(op).bytes(reserved, 3).add(c.arg32).add(c.arg64).bytes(c.data, 8).finish();
}
bool decode_command(std::span<const std::uint8_t> payload, Command& c) {
  if (payload.size() != 24) return false;
  Reader r(payload);
  std::uint8_t op = 0;
  std::uint8_t reserved[3];
  r.get(op);
  r.bytes(reserved, 3);
  r.get(c.arg32);
  r.get(c.arg64);
  r.bytes(c.data, 8);
  if (op < static_cast<std::uint8_t>(CommandOp::kBusOff) || op > static_cast<std::uint8_t>(CommandOp::kDelay)) return false;
  c.op = static_cast<CommandOp>(op);
  return true;
}

std::size_t encode_command_ack(std::span<std::uint8_t> out, CommandOp op, bool ok) {
  const auto o = static_cast<std::uint8_t>(op);
  const std::uint8_t k = ok ? 1 : 0;
  return Writer(out, Type::kCommandAck).add(o).add(k).finish();
}
bool decode_command_ack(std::span<const std::uint8_t> payload, CommandOp& op, bool& ok) {
  if (payload.size() != 2) return false;
  op = static_cast<CommandOp>(payload[0]);
  ok = payload[1] == 1;
  return true;
}

std::size_t encode_stats_query(std::span<std::uint8_t> out) { return Writer(out, Type::kStatsQuery).finish(); }

namespace {
constexpr std::size_t kHubCounters = 14;
static_assert(sizeof(HubStats) == kHubCounters * sizeof(std::uint64_t));
constexpr std::size_t kNodeCounters = 6;
}  // namespace

std::size_t encode_stats_reply(std::span<std::uint8_t> out, const HubStats& hub, std::span<const HubNodeStats> nodes) {
  Writer w(out, Type::kStatsReply);
  w.bytes(&hub, sizeof hub);
  const std::size_t n = nodes.size() < kMaxStatsNodes ? nodes.size() : kMaxStatsNodes;
  w.add(static_cast<std::uint16_t>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const HubNodeStats& s = nodes[i];
    char name[kNameSize]{};
    std::memcpy(name, s.name.data(), s.name.size() < kNameSize ? s.name.size() : kNameSize);
    const std::uint8_t flags[8]{static_cast<std::uint8_t>(s.connected ? 1 : 0),
                                static_cast<std::uint8_t>(s.control ? 1 : 0)};
    w.bytes(name, kNameSize).bytes(flags, 8);
    w.add(s.frames_from).add(s.frames_to).add(s.filtered_out).add(s.rx_overflow).add(s.malformed).add(s.dropped_bus_off);
  }
  return w.finish();
}

bool decode_stats_reply(std::span<const std::uint8_t> payload, HubStats& hub, std::vector<HubNodeStats>& nodes) {
  Reader r(payload);
  std::uint16_t n = 0;
  if (!r.bytes(&hub, sizeof hub) || !r.get(n)) return false;
  if (n > kMaxStatsNodes || r.left() != std::size_t{n} * (kNameSize + 8 + kNodeCounters * 8)) return false;
  nodes.clear();
  for (std::size_t i = 0; i < n; ++i) {
    char name[kNameSize + 1]{};
    std::uint8_t flags[8];
    r.bytes(name, kNameSize);
    r.bytes(flags, 8);
    HubNodeStats s;
    s.name = name;
    s.connected = flags[0] == 1;
    s.control = flags[1] == 1;
    r.get(s.frames_from);
    r.get(s.frames_to);
    r.get(s.filtered_out);
    r.get(s.rx_overflow);
    r.get(s.malformed);
    r.get(s.dropped_bus_off);
    nodes.push_back(std::move(s));
  }
  return true;
}

}  // namespace carenav::hal::can::wire
