#include "carenav/hal/can/cia402_state_machine.hpp"

namespace carenav::hal::can {

const char* to_string(DriveState s) {
  switch (s) {
    case DriveState::kNotReadyToSwitchOn: return "not ready to switch on";
    case DriveState::kSwitchOnDisabled: return "switch on disabled";
    case DriveState::kReadyToSwitchOn: return "ready to switch on";
    case DriveState::kSwitchedOn: return "switched on";
    case DriveState::kOperationEnabled: return "operation enabled";
    case DriveState::kQuickStopActive: return "quick stop active";
    case DriveState::kFaultReactionActive: return "fault reaction active";
    case DriveState::kFault: return "fault";
    case DriveState::kUnknown: return "unknown";
  }
  return "unknown";
}

const char* to_string(DriveCommand c) {
  switch (c) {
    case DriveCommand::kNone: return "none";
    case DriveCommand::kShutdown: return "shutdown";
    case DriveCommand::kSwitchOn: return "switch on";
    case DriveCommand::kEnableOperation: return "enable operation";
    case DriveCommand::kDisableVoltage: return "disable voltage";
    case DriveCommand::kQuickStop: return "quick stop";
    case DriveCommand::kFaultReset: return "fault reset";
  }
  return "unknown";
}

DriveState state_from_statusword(std::uint16_t sw) {
  // Patterns from CiA 402-2 table "statusword state coding" (x = don't care).
  const unsigned w = sw;
  if ((w & 0x4F) == 0x00) return DriveState::kNotReadyToSwitchOn;
  if ((w & 0x4F) == 0x40) return DriveState::kSwitchOnDisabled;
  if ((w & 0x6F) == 0x21) return DriveState::kReadyToSwitchOn;
  if ((w & 0x6F) == 0x23) return DriveState::kSwitchedOn;
  if ((w & 0x6F) == 0x27) return DriveState::kOperationEnabled;
  if ((w & 0x6F) == 0x07) return DriveState::kQuickStopActive;
  if ((w & 0x4F) == 0x0F) return DriveState::kFaultReactionActive;
  if ((w & 0x4F) == 0x08) return DriveState::kFault;
  return DriveState::kUnknown;
}

std::uint16_t statusword_bits(DriveState s) {
  switch (s) {
    case DriveState::kNotReadyToSwitchOn: return 0x00;
    case DriveState::kSwitchOnDisabled: return 0x40;
    case DriveState::kReadyToSwitchOn: return 0x21;
    case DriveState::kSwitchedOn: return 0x23;
    case DriveState::kOperationEnabled: return 0x27;
    case DriveState::kQuickStopActive: return 0x07;
    case DriveState::kFaultReactionActive: return 0x0F;
    case DriveState::kFault: return 0x08;
    case DriveState::kUnknown: return 0x00;
  }
  return 0x00;
}

std::uint16_t controlword_for(DriveCommand c) {
  switch (c) {
    case DriveCommand::kNone: return 0;
    case DriveCommand::kShutdown: return controlword::kShutdown;
    case DriveCommand::kSwitchOn: return controlword::kSwitchOn;
    case DriveCommand::kEnableOperation: return controlword::kEnableOperation;
    case DriveCommand::kDisableVoltage: return controlword::kDisableVoltage;
    case DriveCommand::kQuickStop: return controlword::kQuickStop;
    case DriveCommand::kFaultReset: return controlword::kFaultReset;
  }
  return 0;
}

DriveCommand decode_controlword(std::uint16_t cw, std::uint16_t previous_cw) {
  const unsigned w = cw;
  const bool reset_edge = (w & 0x80) != 0 && (previous_cw & 0x80) == 0;
  if (reset_edge) return DriveCommand::kFaultReset;
  if ((w & 0x80) != 0) return DriveCommand::kNone;  // bit 7 held high: no command while it stays set
  if ((w & 0x02) == 0) return DriveCommand::kDisableVoltage;
  if ((w & 0x04) == 0) return DriveCommand::kQuickStop;
  if ((w & 0x01) == 0) return DriveCommand::kShutdown;
  if ((w & 0x08) == 0) return DriveCommand::kSwitchOn;
  return DriveCommand::kEnableOperation;
}

DriveState apply_command(DriveState s, DriveCommand c) {
  using S = DriveState;
  using C = DriveCommand;
  switch (s) {
    case S::kSwitchOnDisabled:
      if (c == C::kShutdown) return S::kReadyToSwitchOn;  // 2
      break;
    case S::kReadyToSwitchOn:
      if (c == C::kSwitchOn) return S::kSwitchedOn;                            // 3
      if (c == C::kEnableOperation) return S::kOperationEnabled;               // 3 + 4
      if (c == C::kDisableVoltage || c == C::kQuickStop) return S::kSwitchOnDisabled;  // 7
      break;
    case S::kSwitchedOn:
      if (c == C::kEnableOperation) return S::kOperationEnabled;               // 4
      if (c == C::kShutdown) return S::kReadyToSwitchOn;                       // 6
      if (c == C::kDisableVoltage || c == C::kQuickStop) return S::kSwitchOnDisabled;  // 10
      break;
    case S::kOperationEnabled:
      if (c == C::kSwitchOn) return S::kSwitchedOn;            // 5 (disable operation)
      if (c == C::kShutdown) return S::kReadyToSwitchOn;       // 8
      if (c == C::kDisableVoltage) return S::kSwitchOnDisabled;  // 9
      if (c == C::kQuickStop) return S::kQuickStopActive;      // 11
      break;
    case S::kQuickStopActive:
      if (c == C::kDisableVoltage) return S::kSwitchOnDisabled;  // 12
      break;
    case S::kFault:
      if (c == C::kFaultReset) return S::kSwitchOnDisabled;  // 15
      break;
    case S::kNotReadyToSwitchOn:
    case S::kFaultReactionActive:
    case S::kUnknown:
      break;
  }
  return s;
}

DriveCommand next_command_to_enable(DriveState s) {
  switch (s) {
    case DriveState::kSwitchOnDisabled: return DriveCommand::kShutdown;
    case DriveState::kReadyToSwitchOn: return DriveCommand::kSwitchOn;
    case DriveState::kSwitchedOn: return DriveCommand::kEnableOperation;
    case DriveState::kOperationEnabled: return DriveCommand::kEnableOperation;
    case DriveState::kQuickStopActive: return DriveCommand::kQuickStop;  // let the ramp finish
    default: return DriveCommand::kNone;
  }
}

}  // namespace carenav::hal::can
