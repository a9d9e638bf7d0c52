#pragma once
// The CiA 402 drive state machine (power drive system states), shared by the
// controller-side client (which reads the statusword and writes controlwords) and
// the drive emulator (which decodes controlwords and reports the statusword).
// Pure functions; all real-time safe.
#include <cstdint>

namespace carenav::hal::can {

enum class DriveState : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,  ///< a statusword matching no state pattern
};
const char* to_string(DriveState s);

/// Statusword bits (0x6041) used here.
namespace statusword {
inline constexpr std::uint16_t kReadyToSwitchOn = 1u << 0;
inline constexpr std::uint16_t kSwitchedOn = 1u << 1;
inline constexpr std::uint16_t kOperationEnabled = 1u << 2;
inline constexpr std::uint16_t kFault = 1u << 3;
inline constexpr std::uint16_t kVoltageEnabled = 1u << 4;
inline constexpr std::uint16_t kQuickStop = 1u << 5;  ///< 0 = quick stop active
inline constexpr std::uint16_t kSwitchOnDisabled = 1u << 6;
inline constexpr std::uint16_t kWarning = 1u << 7;
inline constexpr std::uint16_t kRemote = 1u << 9;
inline constexpr std::uint16_t kTargetReached = 1u << 10;
}  // namespace statusword

/// The state encoded in a statusword (bits 0-3, 5, 6 per CiA 402 table).
DriveState state_from_statusword(std::uint16_t sw);
/// The state bits of a statusword for `s` (bits 0-3, 5, 6 only; kUnknown → 0).
std::uint16_t statusword_bits(DriveState s);

enum class DriveCommand : std::uint8_t {
  kNone,              ///< the controlword holds no command (or repeats one with no effect)
  kShutdown,          ///< 0x06
  kSwitchOn,          ///< 0x07 (also "disable operation" from Operation enabled)
  kEnableOperation,   ///< 0x0F
  kDisableVoltage,    ///< bit 1 = 0
  kQuickStop,         ///< bit 1 = 1, bit 2 = 0 (0x02)
  kFaultReset,        ///< rising edge of bit 7
};
const char* to_string(DriveCommand c);

namespace controlword {
inline constexpr std::uint16_t kShutdown = 0x0006;
inline constexpr std::uint16_t kSwitchOn = 0x0007;
inline constexpr std::uint16_t kEnableOperation = 0x000F;
inline constexpr std::uint16_t kDisableVoltage = 0x0000;
inline constexpr std::uint16_t kQuickStop = 0x0002;
inline constexpr std::uint16_t kFaultReset = 0x0080;
inline constexpr std::uint16_t kFaultResetBit = 0x0080;
}  // namespace controlword

/// The controlword that issues `c` (kFaultReset: bit 7 set; the caller must have
/// sent it clear before, for the rising edge). kNone → 0.
std::uint16_t controlword_for(DriveCommand c);

/// Device side: which command a controlword carries, given the previous one
/// (needed for the fault-reset edge).
DriveCommand decode_controlword(std::uint16_t cw, std::uint16_t previous_cw);

/// Device side: the state after command `c` in state `s` (CiA 402 transitions 2-12,
/// 15; the automatic ones — 0/1 after power-on, 13/14 into Fault, quick-stop
/// completion — are the device's own). A command with no transition from `s`
/// leaves it unchanged.
DriveState apply_command(DriveState s, DriveCommand c);

/// Controller side: the next command that moves a drive in `s` toward Operation
/// enabled (kNone when only a fault reset helps; kQuickStop while a quick stop is
/// still ramping down, since disable voltage would cut the ramp short).
DriveCommand next_command_to_enable(DriveState s);

}  // namespace carenav::hal::can
