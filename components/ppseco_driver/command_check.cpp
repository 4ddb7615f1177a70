#include "command_check.hpp"

#include <cmath>

namespace selfmotion::components::ppseco_driver {

const char* to_string(CommandVerdict verdict) noexcept {
  switch (verdict) {
    case CommandVerdict::ok: return "ok";
    case CommandVerdict::bad_mode: return "unknown mode";
    case CommandVerdict::non_finite: return "non-finite value";
    case CommandVerdict::over_effort: return "torque above the effort limit";
    case CommandVerdict::outside_position: return "hold target outside the position limits";
    case CommandVerdict::unknown_state: return "built on a state this driver did not publish recently";
    case CommandVerdict::out_of_order: return "built on a state older than the kept command's";
  }
  return "unknown";
}

CommandCheck to_setpoint(const msg::JointCommand& command, const CommandLimits& limits,
                         ppseco::ControllerSetpoint& out) noexcept {
  ppseco::ControllerSetpoint sp;
  switch (command.mode) {
    case selfmotion_msgs_kCommandModeHold: sp.kind = ppseco::SetpointKind::hold; break;
    case selfmotion_msgs_kCommandModeTorque: sp.kind = ppseco::SetpointKind::torque; break;
    case selfmotion_msgs_kCommandModePosition: sp.kind = ppseco::SetpointKind::position; break;
    default: return {CommandVerdict::bad_mode, 0, static_cast<double>(command.mode)};
  }
  // Both arrays must be finite whatever the mode: a NaN anywhere means the controller is broken.
  for (int i = 0; i < 7; ++i) {
    if (!std::isfinite(command.tau[i])) return {CommandVerdict::non_finite, i + 1, command.tau[i]};
    if (!std::isfinite(command.q[i])) return {CommandVerdict::non_finite, i + 1, command.q[i]};
  }
  for (std::size_t i = 0; i < 7; ++i) {
    const int joint = static_cast<int>(i) + 1;
    if (sp.kind == ppseco::SetpointKind::torque) {
      if (std::fabs(command.tau[i]) > limits.effort[i]) return {CommandVerdict::over_effort, joint, command.tau[i]};
      sp.torque[i] = command.tau[i];
    } else if (sp.kind == ppseco::SetpointKind::position) {
      if (command.q[i] < limits.lower[i] || command.q[i] > limits.upper[i]) {
        return {CommandVerdict::outside_position, joint, command.q[i]};
      }
      sp.position[i] = command.q[i];
    }
  }
  out = sp;
  return {};
}

}  // namespace selfmotion::components::ppseco_driver
