// Every transition of the driver state machine in docs/PPSECO.md, "Driver state machine".
#include "selfmotion/ppseco/driver_state_machine.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "driver_fixture.hpp"

namespace selfmotion::ppseco {
namespace {

using test::all_joints_at;
using test::status_at;
using Driver = test::DriverFixture;

TEST_F(Driver, StartsDisconnected) {
  EXPECT_EQ(machine_.state(), DriverState::disconnected);
  EXPECT_EQ(machine_.cycle(), 0u);
}

TEST_F(Driver, FirstTickStartsEnumerating) {
  const DriverDecision decision = machine_.cycle_tick();
  EXPECT_EQ(decision.state, DriverState::enumerating);
  EXPECT_EQ(decision.action, DriverAction::send_enumeration_request);
  EXPECT_EQ(decision.cycle, 1u);
}

TEST_F(Driver, EnumeratingRepeatsTheRequestUntilAnswered) {
  for (int i = 0; i < 5; ++i) {
    const DriverDecision decision = machine_.cycle_tick();
    EXPECT_EQ(decision.state, DriverState::enumerating);
    EXPECT_EQ(decision.action, DriverAction::send_enumeration_request);
  }
}

TEST_F(Driver, AnIncompleteOrMisorderedAnswerKeepsEnumerating) {
  machine_.cycle_tick();
  EnumerationResponse six = all_joints_at(1);
  six.joint_count = 6;
  EXPECT_EQ(machine_.enumeration_response_ok(six), DriverState::enumerating);
  EnumerationResponse swapped = all_joints_at(1);
  std::swap(swapped.joints[2], swapped.joints[3]);
  EXPECT_EQ(machine_.enumeration_response_ok(swapped), DriverState::enumerating);
  EXPECT_EQ(machine_.counters().enumeration_mismatches, 2u);
  EXPECT_EQ(machine_.cycle_tick().action, DriverAction::send_enumeration_request);
}

TEST_F(Driver, AllSevenJointsInOrderEnable) {
  reach_enabled();
  const DriverDecision decision = machine_.cycle_tick();
  EXPECT_EQ(decision.state, DriverState::enabled);
  EXPECT_EQ(decision.action, DriverAction::send_enable);
}

TEST_F(Driver, AnEnumerationAnswerFromTheFutureIsRefused) {
  machine_.cycle_tick();
  EXPECT_EQ(machine_.enumeration_response_ok(all_joints_at(2)), DriverState::enumerating);
  EXPECT_EQ(machine_.counters().bad_frames, 1u);
}

TEST_F(Driver, EnabledKeepsEnablingUntilEveryJointHolds) {
  reach_enabled();
  StatusFrame one_braked = status_at(machine_.cycle() + 1, ServoState::holding);
  one_braked.joints[5].state = ServoState::braked;
  EXPECT_EQ(machine_.cycle_tick().action, DriverAction::send_enable);
  machine_.status_frame_ok(one_braked);
  EXPECT_EQ(tick_answered(ServoState::holding).action, DriverAction::send_enable);
  const DriverDecision decision = machine_.cycle_tick();
  EXPECT_EQ(decision.state, DriverState::enabled);
  EXPECT_EQ(decision.action, DriverAction::send_hold);
}

TEST_F(Driver, HoldingReportedBeforeTheEnableDoesNotCount) {
  reach_enabled();  // at cycle 1; enabling starts at cycle 2
  machine_.status_frame_ok(status_at(1, ServoState::holding));
  EXPECT_EQ(machine_.cycle_tick().action, DriverAction::send_enable);
}

TEST_F(Driver, JointsThatNeverHoldTimeOutIntoFault) {
  reach_enabled();
  for (std::uint32_t i = 0; i < limits().enable_timeout_cycles; ++i) {
    EXPECT_EQ(tick_answered(ServoState::braked).action, DriverAction::send_enable) << i;
  }
  const DriverDecision decision = machine_.cycle_tick();
  EXPECT_EQ(decision.state, DriverState::fault);
  EXPECT_EQ(decision.action, DriverAction::send_brake);
  EXPECT_EQ(machine_.fault(), DriverFault::enable_timeout);
}

TEST_F(Driver, AFreshCommandStartsOperating) {
  reach_operating();
  EXPECT_EQ(machine_.state(), DriverState::operating);
}

TEST_F(Driver, ACommandFromBeforeTheJointsHeldIsNotUsed) {
  reach_enabled();
  tick_answered(ServoState::braked);
  ASSERT_TRUE(machine_.command_received(machine_.cycle()));
  tick_answered(ServoState::holding);
  EXPECT_EQ(machine_.cycle_tick().action, DriverAction::send_hold);
  machine_.status_frame_ok(status_at(machine_.cycle(), ServoState::holding));
  ASSERT_TRUE(machine_.command_received(machine_.cycle()));
  EXPECT_EQ(machine_.cycle_tick().action, DriverAction::send_torque_command);
}

TEST_F(Driver, OperatingSendsTorqueWhileCommandsStayFresh) {
  reach_operating();
  for (int i = 0; i < 50; ++i) {
    ASSERT_TRUE(machine_.command_received(machine_.cycle()));
    const DriverDecision decision = tick_answered(ServoState::torque);
    EXPECT_EQ(decision.state, DriverState::operating);
    EXPECT_EQ(decision.action, DriverAction::send_torque_command);
  }
}

TEST_F(Driver, ACommandOlderThanKCyclesTriggersSafeHold) {
  reach_operating();  // the kept command is one cycle old at this tick
  const std::uint32_t k = limits().max_command_age_cycles;
  for (std::uint32_t age = 2; age <= k; ++age) {
    EXPECT_EQ(tick_answered(ServoState::torque).action, DriverAction::send_torque_command) << age;
  }
  const DriverDecision decision = tick_answered(ServoState::holding);
  EXPECT_EQ(decision.state, DriverState::safe_hold);
  EXPECT_EQ(decision.action, DriverAction::send_hold);
  EXPECT_EQ(machine_.counters().stale_command_cycles, 1u);
}

TEST_F(Driver, SafeHoldResumesOnlyOnACommandFromAHeldState) {
  reach_operating();
  for (std::uint32_t i = 0; i < limits().max_command_age_cycles; ++i)
    tick_answered(ServoState::torque);
  const std::uint64_t hold_start = machine_.cycle();
  ASSERT_EQ(machine_.state(), DriverState::safe_hold);
  ASSERT_TRUE(machine_.command_received(hold_start - 1));  // fresh, but from before the hold
  EXPECT_EQ(tick_answered(ServoState::holding).action, DriverAction::send_hold);
  ASSERT_TRUE(machine_.command_received(hold_start));
  const DriverDecision decision = tick_answered(ServoState::torque);
  EXPECT_EQ(decision.state, DriverState::operating);
  EXPECT_EQ(decision.action, DriverAction::send_torque_command);
}

TEST_F(Driver, SafeHoldCountsEveryHeldCycle) {
  reach_operating();
  for (std::uint32_t i = 0; i < limits().max_command_age_cycles + 4; ++i)
    tick_answered(ServoState::holding);
  EXPECT_EQ(machine_.state(), DriverState::safe_hold);
  EXPECT_EQ(machine_.counters().stale_command_cycles, 5u);
}

TEST_F(Driver, AJointFaultFaultsFromEnabledOperatingAndSafeHold) {
  reach_enabled();
  tick_answered(ServoState::holding, fault_bits::kEncoder);
  EXPECT_EQ(machine_.state(), DriverState::fault);
  EXPECT_EQ(machine_.fault(), DriverFault::joint_fault);

  machine_ = DriverStateMachine(limits());
  reach_operating();
  StatusFrame one_faulted = status_at(machine_.cycle_tick().cycle, ServoState::torque);
  one_faulted.joints[0].state = ServoState::fault;
  EXPECT_EQ(machine_.status_frame_ok(one_faulted), DriverState::fault);

  machine_ = DriverStateMachine(limits());
  reach_operating();
  for (std::uint32_t i = 0; i < limits().max_command_age_cycles; ++i)
    tick_answered(ServoState::holding);
  ASSERT_EQ(machine_.state(), DriverState::safe_hold);
  tick_answered(ServoState::holding, fault_bits::kOvertemperature);
  EXPECT_EQ(machine_.state(), DriverState::fault);
}

TEST_F(Driver, AJointDroppingOutFaults) {
  for (const ServoState dropped : {ServoState::disabled, ServoState::braked}) {
    machine_ = DriverStateMachine(limits());
    reach_operating();
    StatusFrame frame = status_at(machine_.cycle_tick().cycle, ServoState::torque);
    frame.joints[4].state = dropped;
    EXPECT_EQ(machine_.status_frame_ok(frame), DriverState::fault);
    EXPECT_EQ(machine_.fault(), DriverFault::joint_dropped_out);
  }
  machine_ = DriverStateMachine(limits());
  reach_holding();
  tick_answered(ServoState::braked);
  EXPECT_EQ(machine_.fault(), DriverFault::joint_dropped_out);
}

TEST_F(Driver, TorqueReportedWhileAHoldTakesEffectIsNoDropOut) {
  reach_operating();
  for (std::uint32_t i = 0; i < limits().max_command_age_cycles + 2; ++i)
    tick_answered(ServoState::torque);
  EXPECT_EQ(machine_.state(), DriverState::safe_hold);
}

TEST_F(Driver, FaultBrakesUntilAReset) {
  reach_fault();
  for (int i = 0; i < 100; ++i) {
    const DriverDecision decision = tick_answered(ServoState::fault, fault_bits::kOvercurrent);
    EXPECT_EQ(decision.state, DriverState::fault);
    EXPECT_EQ(decision.action, DriverAction::send_brake);
  }
}

TEST_F(Driver, AResetClearsFaultsThenReEnables) {
  reach_fault();
  EXPECT_EQ(machine_.fault_reset_requested(), DriverState::fault);
  EXPECT_EQ(machine_.cycle_tick().action, DriverAction::send_clear_fault);
  machine_.status_frame_ok(status_at(machine_.cycle(), ServoState::disabled));
  EXPECT_EQ(machine_.state(), DriverState::enabled);
  EXPECT_EQ(machine_.fault(), DriverFault::none);
  EXPECT_EQ(tick_answered(ServoState::holding).action, DriverAction::send_enable);
  EXPECT_EQ(machine_.cycle_tick().action, DriverAction::send_hold);
}

TEST_F(Driver, AStatusFromBeforeTheResetDoesNotClear) {
  reach_fault();
  const std::uint64_t before = machine_.cycle_tick().cycle;  // answered by a brake frame's status
  machine_.fault_reset_requested();
  machine_.status_frame_ok(status_at(before, ServoState::braked));
  EXPECT_EQ(machine_.state(), DriverState::fault);
}

TEST_F(Driver, AResetGivesUpWhileFaultsPersist) {
  reach_fault();
  machine_.fault_reset_requested();
  for (std::uint32_t i = 0; i < limits().fault_clear_cycles; ++i) {
    EXPECT_EQ(tick_answered(ServoState::fault, fault_bits::kOvertemperature).action,
              DriverAction::send_clear_fault);
  }
  EXPECT_EQ(tick_answered(ServoState::fault, fault_bits::kOvertemperature).action,
            DriverAction::send_brake);
  EXPECT_EQ(machine_.state(), DriverState::fault);
}

TEST_F(Driver, AResetOutsideFaultDoesNothing) {
  reach_operating();
  EXPECT_EQ(machine_.fault_reset_requested(), DriverState::operating);
  ASSERT_TRUE(machine_.command_received(machine_.cycle()));
  EXPECT_EQ(machine_.cycle_tick().action, DriverAction::send_torque_command);
}

TEST_F(Driver, LosingTheLinkDisconnectsThenReEnumerates) {
  reach_operating();
  const std::uint64_t last_heard = machine_.cycle();
  DriverDecision decision;
  for (std::uint32_t i = 0; i < limits().link_loss_cycles; ++i) {
    machine_.status_frame_bad();
    decision = machine_.cycle_tick();
    ASSERT_NE(decision.state, DriverState::disconnected) << i;
  }
  EXPECT_EQ(decision.state, DriverState::safe_hold);
  decision = machine_.cycle_tick();
  EXPECT_EQ(decision.cycle, last_heard + limits().link_loss_cycles + 1);
  EXPECT_EQ(decision.state, DriverState::disconnected);
  EXPECT_EQ(decision.action, DriverAction::send_brake);
  EXPECT_EQ(machine_.counters().link_losses, 1u);
  decision = machine_.cycle_tick();
  EXPECT_EQ(decision.state, DriverState::enumerating);
  EXPECT_EQ(decision.action, DriverAction::send_enumeration_request);
}

TEST_F(Driver, ASilentBusWhileEnumeratingDisconnects) {
  for (std::uint32_t i = 0; i <= limits().link_loss_cycles; ++i) {
    EXPECT_EQ(machine_.cycle_tick().state, DriverState::enumerating);
  }
  EXPECT_EQ(machine_.cycle_tick().state, DriverState::disconnected);
}

TEST_F(Driver, BadFramesAreCountedAndChangeNothing) {
  reach_holding();
  EXPECT_EQ(machine_.status_frame_bad(), DriverState::enabled);
  EXPECT_EQ(machine_.status_frame_bad(), DriverState::enabled);
  EXPECT_EQ(machine_.counters().bad_frames, 2u);
}

TEST_F(Driver, StatusFramesMustBeNewerThanTheNewestAndNotFromTheFuture) {
  reach_holding();
  const std::uint64_t newest = machine_.cycle();
  machine_.status_frame_ok(status_at(newest, ServoState::braked));      // repeated
  machine_.status_frame_ok(status_at(newest - 1, ServoState::braked));  // older
  machine_.status_frame_ok(status_at(newest + 1, ServoState::braked));  // never asked for
  EXPECT_EQ(machine_.counters().refused_status_frames, 3u);
  EXPECT_EQ(machine_.state(), DriverState::enabled);  // a braked joint would have faulted it
}

TEST_F(Driver, LateStatusFramesAreUsedAndCounted) {
  reach_holding();
  const DriverDecision first = machine_.cycle_tick();
  machine_.cycle_tick();
  EXPECT_EQ(machine_.counters().missed_status_cycles, 1u);
  machine_.status_frame_ok(status_at(first.cycle, ServoState::holding));
  EXPECT_EQ(machine_.counters().late_status_frames, 1u);
  EXPECT_TRUE(machine_.command_received(first.cycle));
}

TEST_F(Driver, CommandsMustComeFromAReportedStateInOrder) {
  machine_.cycle_tick();
  EXPECT_FALSE(machine_.command_received(0));  // no state reported yet
  machine_ = DriverStateMachine(limits());
  reach_holding();
  const std::uint64_t newest = machine_.cycle();
  EXPECT_FALSE(machine_.command_received(newest + 1));
  EXPECT_TRUE(machine_.command_received(newest));
  EXPECT_TRUE(machine_.command_received(newest));  // recomputed from the same state
  EXPECT_FALSE(machine_.command_received(newest - 1));
  EXPECT_EQ(machine_.counters().refused_commands, 2u);
}

TEST(DriverLimits, ZeroLimitsAreRefusedByName) {
  DriverLimits limits;
  limits.link_loss_cycles = 0;
  try {
    DriverStateMachine machine(limits);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("link_loss_cycles: expected at least 1, got 0"),
              std::string::npos);
  }
}

TEST(DriverNames, AreTheDocumentedOnes) {
  EXPECT_STREQ(to_string(DriverState::safe_hold), "safe_hold");
  EXPECT_STREQ(to_string(DriverAction::send_clear_fault), "send_clear_fault");
  EXPECT_STREQ(to_string(DriverFault::enable_timeout), "enable_timeout");
  EXPECT_EQ(static_cast<int>(DriverState::fault), 5);
}

}  // namespace
}  // namespace selfmotion::ppseco
