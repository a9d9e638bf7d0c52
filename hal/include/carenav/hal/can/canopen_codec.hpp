#pragma once
// CiA 301 frames on classic CAN with 11-bit identifiers: NMT, SYNC, heartbeat,
// EMCY, expedited SDO and little-endian PDO packing. Every decoder checks the
// identifier, the flags, the DLC and the command byte and returns an error
// instead of reading bytes that are not there. All functions are real-time safe.
#include <linux/can.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace carenav::hal::can {

/// Function codes (COB-ID bases); a node's id is added to all but NMT and SYNC.
namespace cob {
inline constexpr std::uint32_t kNmt = 0x000;
inline constexpr std::uint32_t kSync = 0x080;
inline constexpr std::uint32_t kEmcy = 0x080;
inline constexpr std::uint32_t kTpdo1 = 0x180;
inline constexpr std::uint32_t kRpdo1 = 0x200;
inline constexpr std::uint32_t kTpdo2 = 0x280;
inline constexpr std::uint32_t kSdoTx = 0x580;  ///< server → client (responses)
inline constexpr std::uint32_t kSdoRx = 0x600;  ///< client → server (requests)
inline constexpr std::uint32_t kHeartbeat = 0x700;
}  // namespace cob

inline constexpr std::uint8_t kMaxNodeId = 127;
constexpr bool valid_node_id(unsigned node) { return node >= 1 && node <= kMaxNodeId; }

enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

/// NMT state byte of a heartbeat (0x00 is the boot-up message).
enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};

const char* to_string(NmtCommand c);
const char* to_string(NmtState s);

enum class DecodeError : std::uint8_t {
  kOk,
  kNotStandard,  ///< extended id, RTR or error frame
  kWrongId,      ///< not this message's function code, or node id out of range
  kWrongDlc,
  kBadCommand,   ///< unknown NMT command, SDO command specifier or heartbeat state
  kBadSize,      ///< SDO size bits inconsistent
};
const char* to_string(DecodeError e);

/// What a received frame is, from its identifier alone.
enum class FrameKind : std::uint8_t {
  kNmt,
  kSync,
  kEmcy,
  kTpdo1,
  kTpdo2,
  kRpdo1,
  kSdoTx,
  kSdoRx,
  kHeartbeat,
  kError,  ///< CAN_ERR_FLAG set
  kOther,  ///< extended, RTR or a function code this layer does not use
};
struct FrameClass {
  FrameKind kind = FrameKind::kOther;
  std::uint8_t node = 0;  ///< 0 for NMT, SYNC, error and other
};
FrameClass classify(const can_frame& f);

// --- little-endian packing (PDO payloads, SDO data) ---
inline void put_le(std::uint8_t* p, std::uint32_t v, std::size_t bytes) {
  for (std::size_t i = 0; i < bytes; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline std::uint32_t get_le(const std::uint8_t* p, std::size_t bytes) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < bytes; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
/// Sign-extends the low `bytes` bytes of `raw`.
inline std::int32_t sign_extend(std::uint32_t raw, std::size_t bytes) {
  if (bytes >= 4) return static_cast<std::int32_t>(raw);
  const std::uint32_t sign = 1u << (8 * bytes - 1);
  const std::uint32_t mask = (1u << (8 * bytes)) - 1u;
  raw &= mask;
  return static_cast<std::int32_t>((raw ^ sign)) - static_cast<std::int32_t>(sign);
}

// --- NMT (0x000, DLC 2: command, node; node 0 addresses every node) ---
struct NmtMessage {
  NmtCommand command = NmtCommand::kStart;
  std::uint8_t node = 0;
};
can_frame encode_nmt(NmtCommand command, std::uint8_t node);
DecodeError decode_nmt(const can_frame& f, NmtMessage& out);

// --- SYNC (0x080, DLC 0; DLC 1 carries the optional counter, accepted and ignored) ---
can_frame encode_sync();
DecodeError decode_sync(const can_frame& f);

// --- heartbeat (0x700 + node, DLC 1) ---
struct Heartbeat {
  std::uint8_t node = 0;
  NmtState state = NmtState::kBootUp;
};
can_frame encode_heartbeat(std::uint8_t node, NmtState state);
DecodeError decode_heartbeat(const can_frame& f, Heartbeat& out);

// --- EMCY (0x080 + node, DLC 8: error code LE16, error register, 5 manufacturer bytes) ---
struct Emcy {
  std::uint8_t node = 0;
  std::uint16_t error_code = 0;  ///< 0x0000 = error reset / no error
  std::uint8_t error_register = 0;
  std::array<std::uint8_t, 5> manufacturer{};
};
can_frame encode_emcy(const Emcy& e);
DecodeError decode_emcy(const can_frame& f, Emcy& out);

// Standard EMCY error codes used here.
namespace emcy_code {
inline constexpr std::uint16_t kNoError = 0x0000;
inline constexpr std::uint16_t kOverCurrent = 0x2310;     ///< continuous over-current
inline constexpr std::uint16_t kHeartbeatError = 0x8130;  ///< life guard / heartbeat error
}  // namespace emcy_code

// --- expedited SDO (request 0x600 + node, response 0x580 + node, DLC 8) ---
namespace sdo_abort {
inline constexpr std::uint32_t kToggle = 0x05030000;
inline constexpr std::uint32_t kTimeout = 0x05040000;
inline constexpr std::uint32_t kCommandSpecifier = 0x05040001;
inline constexpr std::uint32_t kWriteOnly = 0x06010001;  ///< attempt to read a write-only object
inline constexpr std::uint32_t kReadOnly = 0x06010002;   ///< attempt to write a read-only object
inline constexpr std::uint32_t kNoObject = 0x06020000;
inline constexpr std::uint32_t kNotMappable = 0x06040041;
inline constexpr std::uint32_t kPdoLength = 0x06040042;  ///< mapped objects exceed the PDO length
inline constexpr std::uint32_t kLength = 0x06070010;     ///< data length does not match
inline constexpr std::uint32_t kNoSubindex = 0x06090011;
inline constexpr std::uint32_t kValueRange = 0x06090030;
inline constexpr std::uint32_t kGeneral = 0x08000000;
inline constexpr std::uint32_t kDeviceState = 0x08000022;  ///< not possible in the present device state
}  // namespace sdo_abort
/// Human text for an abort code ("unknown abort code" for others).
const char* sdo_abort_text(std::uint32_t code);

enum class SdoKind : std::uint8_t {
  kDownload,  ///< request: write; response: write confirmed
  kUpload,    ///< request: read; response: data
  kAbort,
};
/// One expedited transfer step. `size` is 1, 2 or 4 bytes, or 0 for "size not
/// indicated" (4 data bytes, the receiver uses the object's own size).
struct SdoMessage {
  SdoKind kind = SdoKind::kUpload;
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint8_t size = 0;
  std::uint32_t value = 0;       ///< data (download request, upload response)
  std::uint32_t abort_code = 0;  ///< kAbort only
};
/// Request (client → server, ccs: 1 download, 2 upload, 4 abort).
can_frame encode_sdo_request(std::uint8_t node, const SdoMessage& m);
/// Response (server → client, scs: 3 download ack, 2 upload data, 4 abort).
can_frame encode_sdo_response(std::uint8_t node, const SdoMessage& m);
/// Segmented transfers are rejected with kBadCommand (this layer is expedited only).
DecodeError decode_sdo_request(const can_frame& f, std::uint8_t& node, SdoMessage& out);
DecodeError decode_sdo_response(const can_frame& f, std::uint8_t& node, SdoMessage& out);

// --- a preallocated outgoing frame buffer ---
/// Where protocol state machines put the frames they emit. Sized at construction;
/// push() never allocates and counts what did not fit.
class FrameSink {
 public:
  explicit FrameSink(std::size_t capacity = 64) { frames_.reserve(capacity); }  // not real-time safe
  /// Real-time safe. False (and counted) when full.
  bool push(const can_frame& f) {
    if (frames_.size() == frames_.capacity()) {
      ++overflows_;
      return false;
    }
    frames_.push_back(f);
    return true;
  }
  void clear() { frames_.clear(); }  ///< real-time safe (keeps the capacity)
  std::size_t size() const { return frames_.size(); }
  bool empty() const { return frames_.empty(); }
  const can_frame& operator[](std::size_t i) const { return frames_[i]; }
  const can_frame* begin() const { return frames_.data(); }
  const can_frame* end() const { return frames_.data() + frames_.size(); }
  std::size_t capacity() const { return frames_.capacity(); }
  std::uint64_t overflows() const { return overflows_; }

 private:
  std::vector<can_frame> frames_;
  std::uint64_t overflows_ = 0;
};

}  // namespace carenav::hal::can
