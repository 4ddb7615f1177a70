#include "selfmotion/ppseco/command_builder.hpp"

#include <cmath>

namespace selfmotion::ppseco {
namespace {

JointCommand uniform_entry(JointMode mode, std::uint16_t flags) noexcept {
  JointCommand joint;
  joint.mode = mode;
  joint.flags = flags;
  return joint;
}

JointCommand setpoint_entry(const ControllerSetpoint& setpoint, std::size_t index) noexcept {
  JointCommand joint;
  switch (setpoint.kind) {
    case SetpointKind::torque:
      joint.mode = JointMode::torque;
      joint.torque = setpoint.torque[index];
      break;
    case SetpointKind::position:
      joint.mode = JointMode::position_hold;
      joint.flags = command_flags::kPositionValid;
      joint.position = setpoint.position[index];
      break;
    case SetpointKind::hold: joint.mode = JointMode::position_hold; break;
  }
  return joint;
}

}  // namespace

bool is_valid(const ControllerSetpoint& setpoint) noexcept {
  if (static_cast<std::uint8_t>(setpoint.kind) >
      static_cast<std::uint8_t>(SetpointKind::position)) {
    return false;
  }
  for (std::size_t i = 0; i < kJointCount; ++i) {
    if (!std::isfinite(setpoint.torque[i]) || !std::isfinite(setpoint.position[i])) return false;
  }
  return true;
}

bool build_command_frame(DriverAction action, const ControllerSetpoint& setpoint,
                         const FrameStamp& stamp, CommandFrame& out) noexcept {
  if (action == DriverAction::send_enumeration_request) return false;
  CommandFrame frame;
  frame.sequence = stamp.sequence;
  frame.cycle = stamp.cycle;
  frame.watchdog_cycles = stamp.watchdog_cycles;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    JointCommand joint;
    switch (action) {
      case DriverAction::send_brake: joint = uniform_entry(JointMode::brake, 0); break;
      case DriverAction::send_enable:
        joint = uniform_entry(JointMode::position_hold, command_flags::kEnable);
        break;
      case DriverAction::send_hold: joint = uniform_entry(JointMode::position_hold, 0); break;
      case DriverAction::send_clear_fault:
        joint = uniform_entry(JointMode::disable, command_flags::kClearFault);
        break;
      case DriverAction::send_torque_command: joint = setpoint_entry(setpoint, i); break;
      case DriverAction::send_enumeration_request: break;
    }
    joint.joint_id = static_cast<std::uint8_t>(i + 1);
    frame.joints[i] = joint;
  }
  out = frame;
  return true;
}

}  // namespace selfmotion::ppseco
