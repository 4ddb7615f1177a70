// A DriverStateMachine with a scripted bus around it: frames the joints would answer with, and
// shortcuts to bring the machine into each state along the documented path.
#pragma once

#include <gtest/gtest.h>

#include "printers.hpp"
#include "selfmotion/ppseco/driver_state_machine.hpp"

namespace selfmotion::ppseco::test {

inline StatusFrame status_at(std::uint64_t cycle, ServoState state, std::uint16_t faults = 0) {
  StatusFrame frame;
  frame.cycle = cycle;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    frame.joints[i].joint_id = static_cast<std::uint8_t>(i + 1);
    frame.joints[i].state = state;
    frame.joints[i].faults = faults;
  }
  return frame;
}

inline EnumerationResponse all_joints_at(std::uint64_t cycle) {
  EnumerationResponse response;
  response.cycle = cycle;
  response.joint_count = kJointCount;
  for (std::size_t i = 0; i < kJointCount; ++i)
    response.joints[i].joint_id = static_cast<std::uint8_t>(i + 1);
  return response;
}

class DriverFixture : public ::testing::Test {
 protected:
  static DriverLimits limits() {
    DriverLimits limits;
    limits.max_command_age_cycles = 3;
    limits.link_loss_cycles = 20;
    limits.enable_timeout_cycles = 10;
    limits.fault_clear_cycles = 5;
    return limits;
  }

  // Ticks, then lets the joints answer the frame of that cycle as `state`.
  DriverDecision tick_answered(ServoState state, std::uint16_t faults = 0) {
    const DriverDecision decision = machine_.cycle_tick();
    machine_.status_frame_ok(status_at(decision.cycle, state, faults));
    return decision;
  }

  void reach_enabled() {
    ASSERT_EQ(machine_.cycle_tick().state, DriverState::enumerating);
    ASSERT_EQ(machine_.enumeration_response_ok(all_joints_at(machine_.cycle())),
              DriverState::enabled);
  }

  // Enabled, joints confirmed holding, no command yet.
  void reach_holding() {
    reach_enabled();
    ASSERT_EQ(tick_answered(ServoState::holding).action, DriverAction::send_enable);
  }

  // Operating: a command from the latest state has been sent.
  void reach_operating() {
    reach_holding();
    ASSERT_TRUE(machine_.command_received(machine_.cycle()));
    const DriverDecision decision = machine_.cycle_tick();
    ASSERT_EQ(decision.state, DriverState::operating);
    ASSERT_EQ(decision.action, DriverAction::send_torque_command);
    machine_.status_frame_ok(status_at(decision.cycle, ServoState::torque));
  }

  void reach_fault() {
    reach_operating();
    machine_.cycle_tick();
    ASSERT_EQ(machine_.status_frame_ok(
                  status_at(machine_.cycle(), ServoState::fault, fault_bits::kOvercurrent)),
              DriverState::fault);
  }

  DriverStateMachine machine_{limits()};
};

}  // namespace selfmotion::ppseco::test
