#pragma once
// Wire format of the userspace virtual CAN bus. One packet per SOCK_SEQPACKET
// message (the socket keeps message boundaries, so no framing is needed), host
// byte order (the bus never leaves the machine).
//
//   header (8 bytes): u32 magic 0x4256'4E43 ("CNVB" in memory on little-endian)
//                     u8 version (kVersion) | u8 type | u16 payload length
//   The payload length must equal the message size minus 8; a packet whose magic,
//   version, length, type or payload is wrong is counted (malformed) and skipped.
//
//   type           direction        payload
//   1  Hello       node -> hub      u8 role (0 node, 1 control) | u8 flags (bit 0:
//                                   recv_own_msgs) | char name[32], NUL-padded
//   2  HelloAck    hub -> node      u32 node index | u16 max filters | u16 reserved
//   3  Frame       both             i64 timestamp ns (hub -> node: delivery time on the
//                                   hub's clock; node -> hub: 0) | u32 can_id | u8 len |
//                                   u8 reserved[3] | u8 data[8]
//   4  SetFilters  node -> hub      u16 count (<= kMaxFilters) | u16 reserved |
//                                   count x (u32 can_id, u32 can_mask)
//   5  SetErrMask  node -> hub      u32 CAN_ERR_* mask
//   6  SetOptions  node -> hub      u8 recv_own_msgs
//   7  BusState    hub -> node      u8 bus_off (1) or error-active (0)
//   8  Command     control -> hub   u8 op | u8 reserved[3] | u32 arg32 | i64 arg64 |
//                                   u8 data[8]; ops in CommandOp
//   9  CommandAck  hub -> control   u8 op | u8 ok
//   10 StatsQuery  control -> hub   (empty)
//   11 StatsReply  hub -> control   14 x u64 (HubStats in declaration order) | u16 node
//                                   count | per node: char name[32] | u8 connected |
//                                   u8 control | u8 reserved[6] | 6 x u64 (HubNodeStats
//                                   counters in declaration order)
//
// A node that connects sends Hello and waits for HelloAck; a hub that gets a first
// packet with a wrong magic or version closes the connection (rejected peer), and a
// node whose hub answers with one reports "not a carenav virtual CAN hub".
#include <linux/can.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "carenav/core/time.hpp"
#include "carenav/hal/can/virtual_bus_stats.hpp"

namespace carenav::hal::can::wire {

inline constexpr std::uint32_t kMagic = 0x42564E43U;
inline constexpr std::uint8_t kVersion = 1;
inline constexpr std::size_t kHeaderSize = 8;
inline constexpr std::size_t kNameSize = 32;
inline constexpr std::size_t kMaxFilters = 512;  ///< CAN_RAW_FILTER_MAX
inline constexpr std::size_t kMaxPacket = 8192;  ///< receive buffers are this large
inline constexpr std::size_t kFrameSize = kHeaderSize + 24;
inline constexpr std::size_t kMaxStatsNodes = 64;

enum class Type : std::uint8_t {
  kHello = 1,
  kHelloAck = 2,
  kFrame = 3,
  kSetFilters = 4,
  kSetErrMask = 5,
  kSetOptions = 6,
  kBusState = 7,
  kCommand = 8,
  kCommandAck = 9,
  kStatsQuery = 10,
  kStatsReply = 11,
};

enum class Role : std::uint8_t { kNode = 0, kControl = 1 };

enum class CommandOp : std::uint8_t {
  kBusOff = 1,      ///< go bus-off now
  kRecover = 2,     ///< leave bus-off
  kErrorFrame = 3,  ///< arg32 = CAN_ERR_* classes, data = error frame data
  kDrop = 4,        ///< arg64 = drop probability in parts per billion
  kDelay = 5,       ///< arg64 = delay in ns
};

enum class DecodeStatus : std::uint8_t { kOk, kTooShort, kBadMagic, kBadVersion, kBadLength, kUnknownType };
const char* to_string(DecodeStatus s);

struct Packet {
  Type type{};
  std::span<const std::uint8_t> payload;
};

/// Checks the header of one received message. Real-time safe.
DecodeStatus decode(std::span<const std::uint8_t> message, Packet& out);

// Encoders write one packet into `out` (at least kMaxPacket bytes for stats and
// filters, kFrameSize for frames) and return its size. Real-time safe.
std::size_t encode_frame(std::span<std::uint8_t> out, const can_frame& f, TimeNs timestamp);
std::size_t encode_hello(std::span<std::uint8_t> out, Role role, bool recv_own_msgs, std::string_view name);
std::size_t encode_hello_ack(std::span<std::uint8_t> out, std::uint32_t node_index);
std::size_t encode_filters(std::span<std::uint8_t> out, std::span<const can_filter> filters);
std::size_t encode_err_mask(std::span<std::uint8_t> out, can_err_mask_t mask);
std::size_t encode_options(std::span<std::uint8_t> out, bool recv_own_msgs);
std::size_t encode_bus_state(std::span<std::uint8_t> out, bool bus_off);

struct Command {
  CommandOp op{};
  std::uint32_t arg32 = 0;
  std::int64_t arg64 = 0;
  std::uint8_t data[8]{};
};
std::size_t encode_command(std::span<std::uint8_t> out, const Command& c);
std::size_t encode_command_ack(std::span<std::uint8_t> out, CommandOp op, bool ok);
std::size_t encode_stats_query(std::span<std::uint8_t> out);
/// Not real-time safe (stats replies are for tools).
std::size_t encode_stats_reply(std::span<std::uint8_t> out, const HubStats& hub, std::span<const HubNodeStats> nodes);

// Payload decoders: false when the payload size or content is wrong. Real-time safe
// except decode_stats_reply.
bool decode_frame(std::span<const std::uint8_t> payload, can_frame& f, TimeNs& timestamp);
struct Hello {
  Role role = Role::kNode;
  bool recv_own_msgs = false;
  char name[kNameSize + 1]{};
};
bool decode_hello(std::span<const std::uint8_t> payload, Hello& h);
bool decode_hello_ack(std::span<const std::uint8_t> payload, std::uint32_t& node_index);
/// Writes up to kMaxFilters filters into `out` and their number into `count`.
bool decode_filters(std::span<const std::uint8_t> payload, std::span<can_filter> out, std::size_t& count);
bool decode_err_mask(std::span<const std::uint8_t> payload, can_err_mask_t& mask);
bool decode_options(std::span<const std::uint8_t> payload, bool& recv_own_msgs);
bool decode_bus_state(std::span<const std::uint8_t> payload, bool& bus_off);
bool decode_command(std::span<const std::uint8_t> payload, Command& c);
bool decode_command_ack(std::span<const std::uint8_t> payload, CommandOp& op, bool& ok);
bool decode_stats_reply(std::span<const std::uint8_t> payload, HubStats& hub, std::vector<HubNodeStats>& nodes);

}  // namespace carenav::hal::can::wire
