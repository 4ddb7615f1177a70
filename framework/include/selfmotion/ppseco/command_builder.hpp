// The command frame each DriverAction stands for (docs/PPSECO.md, "Driver actions"), so that the
// driver component only copies the controller's JointCommand into a ControllerSetpoint.
// Pure, thread-safe, real-time safe.
#pragma once

#include <array>
#include <cstdint>

#include "selfmotion/ppseco/driver_state_machine.hpp"
#include "selfmotion/ppseco/frames.hpp"

namespace selfmotion::ppseco {

// Same values as the JointCommand message's kCommandMode* constants.
enum class SetpointKind : std::uint8_t { hold = 0, torque = 1, position = 2 };

struct ControllerSetpoint {
  SetpointKind kind = SetpointKind::hold;
  std::array<double, kJointCount> torque{};    // N m, for SetpointKind::torque
  std::array<double, kJointCount> position{};  // rad, for SetpointKind::position
};

// A setpoint the driver may pass on: a known kind and finite values. Refuse anything else on
// receipt, before command_received(), so a bad controller command ends in safe hold.
bool is_valid(const ControllerSetpoint& setpoint) noexcept;

struct FrameStamp {
  std::uint32_t sequence = 0;
  std::uint64_t cycle = 0;
  std::uint8_t watchdog_cycles = kDefaultWatchdogCycles;
};

// Fills `out` with the command frame `action` stands for; `setpoint` is read only by
// send_torque_command. Returns false, leaving `out` alone, for send_enumeration_request.
bool build_command_frame(DriverAction action, const ControllerSetpoint& setpoint,
                         const FrameStamp& stamp, CommandFrame& out) noexcept;

}  // namespace selfmotion::ppseco
