#pragma once
// Small helpers around `struct can_frame`: building frames, SocketCAN filter
// matching (shared by the virtual bus hub and its nodes so both agree with the
// kernel's CAN_RAW semantics), and candump-style formatting for tools and logs.
#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "carenav/hal/can/can_transport.hpp"

namespace carenav::hal::can {

/// Frame with identifier `id` (may carry CAN_EFF_FLAG / CAN_RTR_FLAG) and up to
/// 8 data bytes (extra bytes are ignored). Real-time safe.
can_frame make_frame(canid_t id, std::span<const std::uint8_t> data);
can_frame make_frame(canid_t id, std::initializer_list<std::uint8_t> data);

/// Error frame as the kernel builds it: can_id = CAN_ERR_FLAG | classes, DLC 8
/// (CAN_ERR_DLC), `data` per linux/can/error.h (e.g. data[1] = CAN_ERR_CRTL_RX_WARNING
/// for CAN_ERR_CRTL). Real-time safe.
can_frame make_error_frame(can_err_mask_t classes, const std::array<std::uint8_t, 8>& data = {});

inline bool is_error_frame(const can_frame& f) { return (f.can_id & CAN_ERR_FLAG) != 0; }

/// False when the frame cannot be on a classic CAN bus (DLC > 8, standard id with
/// bits above 11, or an error frame when `allow_error` is false). Real-time safe.
bool is_valid_frame(const can_frame& f, bool allow_error = true);

/// CAN_RAW_FILTER semantics: a data frame passes when any filter matches,
/// `(id & mask) == (filter.can_id & mask)`, inverted by CAN_INV_FILTER in the
/// filter's can_id. Error frames are not filtered by id but by `err_mask`
/// (CAN_RAW_ERR_FILTER): they pass when `(can_id & err_mask & CAN_ERR_MASK) != 0`.
/// Real-time safe.
bool frame_passes(const can_frame& f, std::span<const can_filter> filters, can_err_mask_t err_mask);

/// The kernel's default filter of a new CAN_RAW socket: everything passes.
inline constexpr can_filter kAcceptAll{0, 0};

/// candump `-t a` line: "(1699999999.123456) vbus  181   [8]  0F 00 00 00 00 00 00 00",
/// extended ids printed with 8 digits, RTR frames as "remote request", error frames
/// followed by "ERRORFRAME" and their class names. Not real-time safe (allocates).
std::string format_candump(const RxFrame& rx, std::string_view iface);
/// Names of the error classes set in `can_id` ("bus-off", "controller-problem", ...),
/// comma-separated. Not real-time safe.
std::string describe_error_classes(canid_t can_id);

/// Parses candump's filter syntax: "<id>:<mask>" (match) or "<id>~<mask>" (inverted),
/// both hexadecimal; an 8-digit id or id > 0x7FF means an extended id. nullopt when
/// malformed. Not real-time safe.
std::optional<can_filter> parse_filter(std::string_view text);

}  // namespace carenav::hal::can
