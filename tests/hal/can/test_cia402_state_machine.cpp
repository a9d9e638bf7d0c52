#include <gtest/gtest.h>

#include "carenav/hal/can/cia402_state_machine.hpp"

namespace carenav::hal::can {
namespace {

using S = DriveState;
using C = DriveCommand;

TEST(Cia402StateMachine, StatuswordDecodingTable) {
  struct Row {
    std::uint16_t sw;
    S state;
  };
  const Row rows[] = {
      {0x0000, S::kNotReadyToSwitchOn}, {0x0250, S::kSwitchOnDisabled},  {0x0040, S::kSwitchOnDisabled},
      {0x0231, S::kReadyToSwitchOn},    {0x0233, S::kSwitchedOn},        {0x0637, S::kOperationEnabled},
      {0x0217, S::kQuickStopActive},    {0x021F, S::kFaultReactionActive}, {0x0218, S::kFault},
      {0x0238, S::kFault},  // quick stop bit is don't-care in Fault
      {0x0001, S::kUnknown},
  };
  for (const Row& r : rows) EXPECT_EQ(state_from_statusword(r.sw), r.state) << std::hex << r.sw;
  for (S s : {S::kNotReadyToSwitchOn, S::kSwitchOnDisabled, S::kReadyToSwitchOn, S::kSwitchedOn,
              S::kOperationEnabled, S::kQuickStopActive, S::kFaultReactionActive, S::kFault})
    EXPECT_EQ(state_from_statusword(statusword_bits(s)), s) << to_string(s);
}

TEST(Cia402StateMachine, ControlwordDecoding) {
  EXPECT_EQ(decode_controlword(0x06, 0x00), C::kShutdown);
  EXPECT_EQ(decode_controlword(0x0E, 0x00), C::kShutdown);  // bit 3 don't-care
  EXPECT_EQ(decode_controlword(0x07, 0x06), C::kSwitchOn);
  EXPECT_EQ(decode_controlword(0x0F, 0x07), C::kEnableOperation);
  EXPECT_EQ(decode_controlword(0x00, 0x0F), C::kDisableVoltage);
  EXPECT_EQ(decode_controlword(0x0D, 0x0F), C::kDisableVoltage);
  EXPECT_EQ(decode_controlword(0x02, 0x0F), C::kQuickStop);
  EXPECT_EQ(decode_controlword(0x0B, 0x0F), C::kQuickStop);
  // Fault reset only on the rising edge of bit 7.
  EXPECT_EQ(decode_controlword(0x80, 0x00), C::kFaultReset);
  EXPECT_EQ(decode_controlword(0x80, 0x80), C::kNone);
  EXPECT_EQ(decode_controlword(0x8F, 0x0F), C::kFaultReset);
  for (C c : {C::kShutdown, C::kSwitchOn, C::kEnableOperation, C::kDisableVoltage, C::kQuickStop})
    EXPECT_EQ(decode_controlword(controlword_for(c), 0), c) << to_string(c);
}

TEST(Cia402StateMachine, TransitionTable) {
  struct Row {
    S from;
    C cmd;
    S to;
  };
  const Row rows[] = {
      {S::kSwitchOnDisabled, C::kShutdown, S::kReadyToSwitchOn},          // 2
      {S::kSwitchOnDisabled, C::kEnableOperation, S::kSwitchOnDisabled},  // no shortcut
      {S::kReadyToSwitchOn, C::kSwitchOn, S::kSwitchedOn},                // 3
      {S::kReadyToSwitchOn, C::kEnableOperation, S::kOperationEnabled},   // 3+4
      {S::kReadyToSwitchOn, C::kDisableVoltage, S::kSwitchOnDisabled},    // 7
      {S::kReadyToSwitchOn, C::kQuickStop, S::kSwitchOnDisabled},         // 7
      {S::kSwitchedOn, C::kEnableOperation, S::kOperationEnabled},        // 4
      {S::kSwitchedOn, C::kShutdown, S::kReadyToSwitchOn},                // 6
      {S::kSwitchedOn, C::kQuickStop, S::kSwitchOnDisabled},              // 10
      {S::kOperationEnabled, C::kSwitchOn, S::kSwitchedOn},               // 5
      {S::kOperationEnabled, C::kShutdown, S::kReadyToSwitchOn},          // 8
      {S::kOperationEnabled, C::kDisableVoltage, S::kSwitchOnDisabled},   // 9
      {S::kOperationEnabled, C::kQuickStop, S::kQuickStopActive},         // 11
      {S::kOperationEnabled, C::kFaultReset, S::kOperationEnabled},
      {S::kQuickStopActive, C::kDisableVoltage, S::kSwitchOnDisabled},    // 12
      {S::kQuickStopActive, C::kEnableOperation, S::kQuickStopActive},    // 16 not supported (option code 2)
      {S::kFault, C::kFaultReset, S::kSwitchOnDisabled},                  // 15
      {S::kFault, C::kShutdown, S::kFault},
      {S::kFault, C::kEnableOperation, S::kFault},
      {S::kFaultReactionActive, C::kFaultReset, S::kFaultReactionActive},
      {S::kNotReadyToSwitchOn, C::kShutdown, S::kNotReadyToSwitchOn},
  };
  for (const Row& r : rows)
    EXPECT_EQ(apply_command(r.from, r.cmd), r.to) << to_string(r.from) << " + " << to_string(r.cmd);
}

TEST(Cia402StateMachine, EnableSequenceReachesOperationEnabled) {
  S s = S::kSwitchOnDisabled;
  int steps = 0;
  while (s != S::kOperationEnabled && steps < 10) {
    s = apply_command(s, next_command_to_enable(s));
    ++steps;
  }
  EXPECT_EQ(s, S::kOperationEnabled);
  EXPECT_EQ(steps, 3);  // shutdown, switch on, enable operation
  EXPECT_EQ(next_command_to_enable(S::kFault), C::kNone);
  EXPECT_EQ(next_command_to_enable(S::kQuickStopActive), C::kQuickStop);
}

}  // namespace
}  // namespace carenav::hal::can
