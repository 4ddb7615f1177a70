// The controller's JointCommand, checked before it may reach the bus: a known mode, every value
// finite, torques within the effort limits, hold targets within the position limits. A refused
// command is never sent; the driver keeps the last accepted one, which ages into a safe hold.
// The last two verdicts are the driver's, given after these checks. Pure, real-time safe.
#pragma once

#include <array>
#include <cstdint>

#include "selfmotion/ppseco/command_builder.hpp"
#include "selfmotion/runtime/messages.hpp"

namespace selfmotion::components::ppseco_driver {

enum class CommandVerdict : std::uint8_t {
  ok = 0,
  bad_mode,          // not one of kCommandModeHold / Torque / Position
  non_finite,        // NaN or infinity in tau or q
  over_effort,       // |tau| above the joint's effort limit (torque mode)
  outside_position,  // q outside the joint's position limits (position mode)
  unknown_state,     // state_cycle names no JointState this driver published recently
  out_of_order,      // the machine refused it: older than the kept command, or never reported
};

const char* to_string(CommandVerdict verdict) noexcept;

struct CommandLimits {
  std::array<double, 7> effort{};  // N m, > 0
  std::array<double, 7> lower{};   // rad
  std::array<double, 7> upper{};   // rad
};

struct CommandCheck {
  CommandVerdict verdict = CommandVerdict::ok;
  int joint = 0;       // 1..7: the first joint at fault (0 for bad_mode)
  double value = 0.0;  // the offending value
};

// Fills `out` and returns ok, or says why not and leaves `out` alone.
CommandCheck to_setpoint(const msg::JointCommand& command, const CommandLimits& limits,
                         ppseco::ControllerSetpoint& out) noexcept;

}  // namespace selfmotion::components::ppseco_driver
