#include "joint_side.hpp"

#include <algorithm>
#include <cmath>

namespace selfmotion::sim {

using ppseco::JointMode;
using ppseco::ServoState;
namespace flags = ppseco::command_flags;
namespace bits = ppseco::fault_bits;

JointSide::JointSide(const JointSideConfig& config) : config_(config), watchdog_cycles_(config.watchdog_cycles) {}

bool JointSide::braked_state(ServoState s) noexcept {
  return s == ServoState::disabled || s == ServoState::braked || s == ServoState::fault;
}

void JointSide::reset(ArmPlant& plant) noexcept {
  const Vector7 q = plant.q();
  for (int j = 0; j < kArmJoints; ++j) {
    joints_[j] = Joint{};
    joints_[j].lock_target = q[j];
  }
  watchdog_cycles_ = config_.watchdog_cycles;
  tau_.setZero();
}

void JointSide::enter(int j, ServoState s, double q) noexcept {
  Joint& joint = joints_[j];
  const bool was_braked = braked_state(joint.state);
  if (braked_state(s) && !was_braked) joint.lock_target = q;  // the brake bites where the joint is
  if (s == ServoState::holding && joint.state != ServoState::holding) joint.lock_target = q;
  if (s != ServoState::torque) joint.torque_setpoint = 0.0;
  joint.state = s;
}

void JointSide::raise_fault(int j, std::uint16_t bit, double q) noexcept {
  joints_[j].faults |= bit;
  enter(j, ServoState::fault, q);
}

bool JointSide::fault_condition_gone(int j, double q_dot) const noexcept {
  // A joint braked beyond its position limit may be re-enabled to move back (see tick()); a
  // watchdog fault is gone with the valid frame that asks to clear it.
  return !(joints_[j].faults & bits::kVelocityLimit) || std::abs(q_dot) <= config_.limits[j].velocity;
}

void JointSide::apply(const ppseco::CommandFrame& frame, ArmPlant& plant) noexcept {
  watchdog_cycles_ = frame.watchdog_cycles;
  const Vector7 q = plant.q();
  const Vector7 q_dot = plant.q_dot();
  for (int j = 0; j < kArmJoints; ++j) {
    if (j + 1 == silent_) continue;  // it no longer hears the bus
    Joint& joint = joints_[j];
    const ppseco::JointCommand& cmd = frame.joints[j];
    joint.applied_sequence = frame.sequence;
    joint.heard = true;
    if (joint.state == ServoState::fault) {
      if ((cmd.flags & flags::kClearFault) && fault_condition_gone(j, q_dot[j])) {
        joint.faults = 0;
        enter(j, ServoState::disabled, q[j]);
      }
      continue;
    }
    if (cmd.mode == JointMode::disable) {
      enter(j, ServoState::disabled, q[j]);
      continue;
    }
    if (joint.state == ServoState::disabled && !(cmd.flags & flags::kEnable)) continue;
    switch (cmd.mode) {
      case JointMode::brake:
        enter(j, ServoState::braked, q[j]);
        break;
      case JointMode::torque:
        enter(j, ServoState::torque, q[j]);
        joint.torque_setpoint = cmd.torque;
        break;
      case JointMode::position_hold:
        enter(j, ServoState::holding, q[j]);
        if (cmd.flags & flags::kPositionValid) joint.lock_target = cmd.position;
        break;
      case JointMode::disable:
        break;
    }
  }
}

void JointSide::tick(ArmPlant& plant, Vector7& tau) noexcept {
  const Vector7 q = plant.q();
  const Vector7 q_dot = plant.q_dot();
  for (int j = 0; j < kArmJoints; ++j) {
    Joint& joint = joints_[j];
    const JointLimits& lim = config_.limits[j];
    const bool enabled = joint.state == ServoState::braked || joint.state == ServoState::torque ||
                         joint.state == ServoState::holding;
    if (enabled) {
      joint.silent_ticks = joint.heard ? 0 : joint.silent_ticks + 1;
      if (joint.silent_ticks >= watchdog_cycles_) raise_fault(j, bits::kWatchdogExpired, q[j]);
    } else {
      joint.silent_ticks = 0;
    }
    joint.heard = false;
    const bool driven = joint.state == ServoState::torque || joint.state == ServoState::holding;
    if (driven && config_.enforce_limits) {
      // Beyond the limit and moving further out: a joint braked out there can be moved back.
      if ((q[j] > lim.upper && q_dot[j] > 0) || (q[j] < lim.lower && q_dot[j] < 0)) {
        raise_fault(j, bits::kPositionLimit, q[j]);
      } else if (std::abs(q_dot[j]) > lim.velocity) {
        raise_fault(j, bits::kVelocityLimit, q[j]);
      }
    }
    switch (joint.state) {
      case ServoState::torque:
        plant.unlock(j);
        tau[j] = std::clamp(joint.torque_setpoint, -lim.effort, lim.effort);
        break;
      case ServoState::holding:
        plant.lock(j, joint.lock_target, config_.hold_timeconst);
        tau[j] = 0.0;
        break;
      default:
        plant.lock(j, joint.lock_target, config_.brake_timeconst);
        tau[j] = 0.0;
        break;
    }
  }
  tau_ = tau;
}

ppseco::JointStatus JointSide::entry(int j, const ArmPlant& plant) const noexcept {
  const Joint& joint = joints_[j];
  ppseco::JointStatus s;
  s.joint_id = static_cast<std::uint8_t>(j + 1);
  s.state = joint.state;
  s.faults = joint.faults;
  s.applied_sequence = joint.applied_sequence;
  s.q = plant.joint_q(j);
  s.q_dot = plant.joint_q_dot(j);
  s.torque = tau_[j] + plant.lock_torque(j);
  s.temperature = config_.temperature;
  return s;
}

void JointSide::status(const ArmPlant& plant, ppseco::StatusFrame& out) const noexcept {
  out.watchdog_cycles = watchdog_cycles_;
  for (int j = 0; j < kArmJoints; ++j) {
    out.joints[j] = (j + 1 == silent_) ? silent_entry_ : entry(j, plant);
  }
}

void JointSide::set_silent(int joint, SilentMode mode, const ArmPlant& plant) noexcept {
  silent_ = (joint >= 1 && joint <= kArmJoints) ? joint : 0;
  silent_mode_ = mode;
  if (silent_ == 0) return;
  silent_entry_ = entry(silent_ - 1, plant);
  if (mode == SilentMode::kInternalFault) {
    silent_entry_.state = ServoState::fault;
    silent_entry_.faults |= bits::kInternal;
  }
}

}  // namespace selfmotion::sim
