#include "selfmotion/ppseco/driver_state_machine.hpp"

#include <stdexcept>
#include <string>

namespace selfmotion::ppseco {
namespace {

void require_positive(std::uint32_t value, const char* name) {
  if (value == 0) {
    throw std::invalid_argument(std::string("ppseco driver limits: ") + name +
                                ": expected at least 1, got 0");
  }
}

bool joint_faulted(const JointStatus& joint) noexcept {
  return joint.state == ServoState::fault || joint.faults != 0;
}

// Enabled and doing what the host commanded (holding, or torque while a hold takes effect).
bool joint_active(const JointStatus& joint) noexcept {
  return joint.state == ServoState::holding || joint.state == ServoState::torque;
}

bool lists_every_joint_in_order(const EnumerationResponse& response) noexcept {
  if (response.joint_count != kJointCount) return false;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    if (response.joints[i].joint_id != i + 1) return false;
  }
  return true;
}

bool sends_command_frame(DriverAction action) noexcept {
  return action != DriverAction::send_enumeration_request;
}

}  // namespace

DriverStateMachine::DriverStateMachine(const DriverLimits& limits) : limits_(limits) {
  require_positive(limits.max_command_age_cycles, "max_command_age_cycles");
  require_positive(limits.link_loss_cycles, "link_loss_cycles");
  require_positive(limits.enable_timeout_cycles, "enable_timeout_cycles");
  require_positive(limits.fault_clear_cycles, "fault_clear_cycles");
}

DriverDecision DriverStateMachine::cycle_tick() noexcept {
  ++cycle_;
  const bool answer_due = last_command_cycle_ == cycle_ - 1 && cycle_ > 1;
  if (answer_due && (!has_status_ || newest_status_cycle_ < cycle_ - 1)) {
    ++counters_.missed_status_cycles;
  }
  DriverAction action = DriverAction::send_enumeration_request;
  if (state_ != DriverState::disconnected &&
      cycle_ - last_heard_cycle_ > limits_.link_loss_cycles) {
    ++counters_.link_losses;
    state_ = DriverState::disconnected;
    fault_ = DriverFault::none;
    has_command_ = false;
    action = DriverAction::send_brake;  // best effort; the joints' watchdog brakes them anyway
  } else {
    switch (state_) {
      case DriverState::disconnected:
        state_ = DriverState::enumerating;
        last_heard_cycle_ = cycle_;  // link loss counts from the first request
        action = DriverAction::send_enumeration_request;
        break;
      case DriverState::enumerating: action = DriverAction::send_enumeration_request; break;
      case DriverState::enabled: action = tick_enabled(); break;
      case DriverState::operating:
        if (command_fresh()) {
          action = DriverAction::send_torque_command;
        } else {
          state_ = DriverState::safe_hold;
          phase_start_cycle_ = cycle_;
          ++counters_.stale_command_cycles;
          action = DriverAction::send_hold;
        }
        break;
      case DriverState::safe_hold:
        // Resume only on a command computed from a state in which the hold was already active.
        if (command_fresh() && command_state_cycle_ >= phase_start_cycle_) {
          state_ = DriverState::operating;
          action = DriverAction::send_torque_command;
        } else {
          ++counters_.stale_command_cycles;
          action = DriverAction::send_hold;
        }
        break;
      case DriverState::fault: action = tick_fault(); break;
    }
  }
  if (sends_command_frame(action)) last_command_cycle_ = cycle_;
  return {state_, action, cycle_};
}

DriverAction DriverStateMachine::tick_enabled() noexcept {
  if (!holding_confirmed_) {
    if (cycle_ - phase_start_cycle_ >= limits_.enable_timeout_cycles) {
      enter_fault(DriverFault::enable_timeout);
      return DriverAction::send_brake;
    }
    return DriverAction::send_enable;
  }
  if (command_fresh() && command_state_cycle_ >= holding_cycle_) {
    state_ = DriverState::operating;
    return DriverAction::send_torque_command;
  }
  return DriverAction::send_hold;
}

DriverAction DriverStateMachine::tick_fault() noexcept {
  if (clearing_ && cycle_ - phase_start_cycle_ < limits_.fault_clear_cycles) {
    return DriverAction::send_clear_fault;
  }
  clearing_ = false;
  return DriverAction::send_brake;
}

DriverState DriverStateMachine::enumeration_response_ok(
    const EnumerationResponse& response) noexcept {
  if (response.cycle > cycle_) {
    ++counters_.bad_frames;  // answers a request never sent
    return state_;
  }
  last_heard_cycle_ = cycle_;
  if (state_ != DriverState::enumerating) return state_;
  if (lists_every_joint_in_order(response)) {
    enter_enabled();
  } else {
    ++counters_.enumeration_mismatches;
  }
  return state_;
}

DriverState DriverStateMachine::status_frame_ok(const StatusFrame& frame) noexcept {
  if (frame.cycle > cycle_ || (has_status_ && frame.cycle <= newest_status_cycle_)) {
    ++counters_.refused_status_frames;
    return state_;
  }
  if (frame.cycle < cycle_) ++counters_.late_status_frames;
  has_status_ = true;
  newest_status_cycle_ = frame.cycle;
  last_heard_cycle_ = cycle_;
  check_joints(frame);
  return state_;
}

void DriverStateMachine::check_joints(const StatusFrame& frame) noexcept {
  bool any_faulted = false;
  bool all_holding = true;
  bool all_active = true;
  for (const JointStatus& joint : frame.joints) {
    any_faulted = any_faulted || joint_faulted(joint);
    all_holding = all_holding && joint.state == ServoState::holding;
    all_active = all_active && joint_active(joint);
  }
  switch (state_) {
    case DriverState::disconnected:
    case DriverState::enumerating: return;
    case DriverState::enabled:
      if (any_faulted) return enter_fault(DriverFault::joint_fault);
      if (holding_confirmed_ && !all_holding) return enter_fault(DriverFault::joint_dropped_out);
      if (!holding_confirmed_ && all_holding && frame.cycle >= phase_start_cycle_) {
        holding_confirmed_ = true;
        holding_cycle_ = frame.cycle;
      }
      return;
    case DriverState::operating:
    case DriverState::safe_hold:
      if (any_faulted) return enter_fault(DriverFault::joint_fault);
      if (!all_active) return enter_fault(DriverFault::joint_dropped_out);
      return;
    case DriverState::fault:
      if (clearing_ && !any_faulted && frame.cycle >= phase_start_cycle_) enter_enabled();
      return;
  }
}

DriverState DriverStateMachine::status_frame_bad() noexcept {
  ++counters_.bad_frames;
  return state_;
}

bool DriverStateMachine::command_received(std::uint64_t state_cycle) noexcept {
  const bool from_reported_state = has_status_ && state_cycle <= newest_status_cycle_;
  const bool in_order = !has_command_ || state_cycle >= command_state_cycle_;
  if (!from_reported_state || !in_order) {
    ++counters_.refused_commands;
    return false;
  }
  has_command_ = true;
  command_state_cycle_ = state_cycle;
  return true;
}

DriverState DriverStateMachine::fault_reset_requested() noexcept {
  if (state_ == DriverState::fault) {
    clearing_ = true;
    phase_start_cycle_ = cycle_ + 1;  // the first clear-fault frame goes out at the next tick
  }
  return state_;
}

bool DriverStateMachine::command_fresh() const noexcept {
  return has_command_ && cycle_ - command_state_cycle_ <= limits_.max_command_age_cycles;
}

void DriverStateMachine::enter_enabled() noexcept {
  state_ = DriverState::enabled;
  fault_ = DriverFault::none;
  clearing_ = false;
  holding_confirmed_ = false;
  phase_start_cycle_ = cycle_ + 1;  // the first enable frame goes out at the next tick
}

void DriverStateMachine::enter_fault(DriverFault reason) noexcept {
  state_ = DriverState::fault;
  fault_ = reason;
  clearing_ = false;
  has_command_ = false;
}

const char* to_string(DriverState state) noexcept {
  switch (state) {
    case DriverState::disconnected: return "disconnected";
    case DriverState::enumerating: return "enumerating";
    case DriverState::enabled: return "enabled";
    case DriverState::operating: return "operating";
    case DriverState::safe_hold: return "safe_hold";
    case DriverState::fault: return "fault";
  }
  return "unknown";
}

const char* to_string(DriverAction action) noexcept {
  switch (action) {
    case DriverAction::send_enumeration_request: return "send_enumeration_request";
    case DriverAction::send_brake: return "send_brake";
    case DriverAction::send_enable: return "send_enable";
    case DriverAction::send_hold: return "send_hold";
    case DriverAction::send_torque_command: return "send_torque_command";
    case DriverAction::send_clear_fault: return "send_clear_fault";
  }
  return "unknown";
}

const char* to_string(DriverFault fault) noexcept {
  switch (fault) {
    case DriverFault::none: return "none";
    case DriverFault::joint_fault: return "joint_fault";
    case DriverFault::joint_dropped_out: return "joint_dropped_out";
    case DriverFault::enable_timeout: return "enable_timeout";
  }
  return "unknown";
}

}  // namespace selfmotion::ppseco
