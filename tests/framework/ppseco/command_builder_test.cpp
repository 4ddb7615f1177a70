// Each driver action's frame, field by field, as docs/PPSECO.md "Driver actions" lists it.
#include "selfmotion/ppseco/command_builder.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "printers.hpp"
#include "selfmotion/ppseco/codec.hpp"

namespace selfmotion::ppseco {
namespace {

constexpr FrameStamp kStamp{41, 9000, 4};

CommandFrame built(DriverAction action, const ControllerSetpoint& setpoint = {}) {
  CommandFrame frame;
  EXPECT_TRUE(build_command_frame(action, setpoint, kStamp, frame));
  EXPECT_EQ(check(frame), FrameStatus::ok);
  EXPECT_EQ(frame.sequence, 41u);
  EXPECT_EQ(frame.cycle, 9000u);
  EXPECT_EQ(frame.watchdog_cycles, 4);
  for (std::size_t i = 0; i < kJointCount; ++i) EXPECT_EQ(frame.joints[i].joint_id, i + 1);
  return frame;
}

void expect_every_joint(const CommandFrame& frame, JointMode mode, std::uint16_t flags) {
  for (const JointCommand& joint : frame.joints) {
    EXPECT_EQ(joint.mode, mode);
    EXPECT_EQ(joint.flags, flags);
    EXPECT_EQ(joint.torque, 0.0);
    EXPECT_EQ(joint.position, 0.0);
  }
}

TEST(CommandBuilder, FixedActionsCommandEveryJointAlike) {
  expect_every_joint(built(DriverAction::send_brake), JointMode::brake, 0);
  expect_every_joint(built(DriverAction::send_enable), JointMode::position_hold,
                     command_flags::kEnable);
  expect_every_joint(built(DriverAction::send_hold), JointMode::position_hold, 0);
  expect_every_joint(built(DriverAction::send_clear_fault), JointMode::disable,
                     command_flags::kClearFault);
}

TEST(CommandBuilder, TorqueSetpointsPassThrough) {
  ControllerSetpoint setpoint;
  setpoint.kind = SetpointKind::torque;
  for (std::size_t i = 0; i < kJointCount; ++i)
    setpoint.torque[i] = 1.5 * static_cast<double>(i) - 4.0;
  const CommandFrame frame = built(DriverAction::send_torque_command, setpoint);
  for (std::size_t i = 0; i < kJointCount; ++i) {
    EXPECT_EQ(frame.joints[i].mode, JointMode::torque);
    EXPECT_EQ(frame.joints[i].flags, 0);
    EXPECT_EQ(frame.joints[i].torque, setpoint.torque[i]);
  }
}

TEST(CommandBuilder, PositionAndHoldSetpointsBecomeJointSideHolds) {
  ControllerSetpoint setpoint;
  setpoint.kind = SetpointKind::position;
  setpoint.position = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7};
  setpoint.torque.fill(9.0);  // ignored: a position setpoint carries no torque
  CommandFrame frame = built(DriverAction::send_torque_command, setpoint);
  for (std::size_t i = 0; i < kJointCount; ++i) {
    EXPECT_EQ(frame.joints[i].mode, JointMode::position_hold);
    EXPECT_EQ(frame.joints[i].flags, command_flags::kPositionValid);
    EXPECT_EQ(frame.joints[i].position, setpoint.position[i]);
    EXPECT_EQ(frame.joints[i].torque, 0.0);
  }
  setpoint.kind = SetpointKind::hold;
  expect_every_joint(built(DriverAction::send_torque_command, setpoint), JointMode::position_hold,
                     0);
}

TEST(CommandBuilder, EnumerationIsNotACommandFrame) {
  CommandFrame frame;
  frame.sequence = 77;
  EXPECT_FALSE(build_command_frame(DriverAction::send_enumeration_request, {}, kStamp, frame));
  EXPECT_EQ(frame.sequence, 77u);
}

TEST(CommandBuilder, NonFiniteOrUnknownSetpointsAreInvalid) {
  ControllerSetpoint setpoint;
  EXPECT_TRUE(is_valid(setpoint));
  setpoint.torque[3] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(is_valid(setpoint));
  setpoint = {};
  setpoint.position[6] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(is_valid(setpoint));
  setpoint = {};
  setpoint.kind = static_cast<SetpointKind>(3);
  EXPECT_FALSE(is_valid(setpoint));
}

}  // namespace
}  // namespace selfmotion::ppseco
