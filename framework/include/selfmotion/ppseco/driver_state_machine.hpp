// The PPSeCo driver's state machine (docs/PPSECO.md, "Driver state machine" is the spec), as a
// pure object: no I/O, no clock, no allocation, nothing thrown after construction. The driver
// component wires its transport, its clock and its ports to it:
//
//   every 1 ms:   d = sm.cycle_tick();  build and send the frame d.action asks for, stamped d.cycle
//   per frame:    decoded and sequence-accepted -> enumeration_response_ok / status_frame_ok,
//                 anything else -> status_frame_bad
//   per command:  command_received(JointCommand.state_cycle); keep it if that returns true
//   operator:     fault_reset_requested()
//
// Not thread-safe: one loop owns it. Real-time safe.
#pragma once

#include <cstdint>

#include "selfmotion/ppseco/frames.hpp"

namespace selfmotion::ppseco {

// Numeric values are what JointState.driver_state carries.
enum class DriverState : std::uint8_t {
  disconnected = 0,  // no link: at start and after link loss
  enumerating = 1,   // asking who is on the bus until joints 1..7 answer in chain order
  enabled = 2,       // joints enabled and holding, no fresh controller command yet
  operating = 3,     // torque commands from the controller reach the joints
  safe_hold = 4,     // controller command stale or missing: joints hold position
  fault = 5,         // a joint faulted or misbehaved: brakes until an operator reset
};

enum class DriverAction : std::uint8_t {
  send_enumeration_request,
  send_brake,           // command frame, every joint: mode brake
  send_enable,          // command frame, every joint: mode position_hold, kEnable
  send_hold,            // command frame, every joint: mode position_hold
  send_torque_command,  // command frame from the latest accepted controller command
  send_clear_fault,     // command frame, every joint: mode disable, kClearFault
};

enum class DriverFault : std::uint8_t {
  none = 0,
  joint_fault,        // a joint reported state fault or a fault bit
  joint_dropped_out,  // a joint left the state the driver commanded (disabled, braked)
  enable_timeout,     // joints did not all report holding in time after enabling
};

const char* to_string(DriverState state) noexcept;
const char* to_string(DriverAction action) noexcept;
const char* to_string(DriverFault fault) noexcept;

struct DriverLimits {
  std::uint32_t max_command_age_cycles = 3;   // K: newest state a torque command may be built on
  std::uint32_t link_loss_cycles = 20;        // L: cycles without any accepted frame
  std::uint32_t enable_timeout_cycles = 200;  // E: enable until all joints report holding
  std::uint32_t fault_clear_cycles = 50;      // how long one reset request sends clear-fault
};

struct DriverDecision {
  DriverState state = DriverState::disconnected;
  DriverAction action = DriverAction::send_enumeration_request;
  std::uint64_t cycle = 0;  // stamp of the frame to send this cycle
};

struct DriverCounters {
  std::uint64_t bad_frames = 0;              // status_frame_bad calls
  std::uint64_t late_status_frames = 0;      // accepted, but answering an earlier cycle
  std::uint64_t refused_status_frames = 0;   // not newer than the newest, or from the future
  std::uint64_t missed_status_cycles = 0;    // a command frame went out, no answer by next tick
  std::uint64_t refused_commands = 0;        // built on a state never reported, or out of order
  std::uint64_t stale_command_cycles = 0;    // ticks in safe hold (or entering it)
  std::uint64_t enumeration_mismatches = 0;  // responses without joints 1..7 in order
  std::uint64_t link_losses = 0;
};

class DriverStateMachine {
 public:
  // Throws std::invalid_argument when a limit is 0.
  explicit DriverStateMachine(const DriverLimits& limits = {});

  // Starts cycle `cycle() + 1` and says what to send in it.
  DriverDecision cycle_tick() noexcept;

  DriverState enumeration_response_ok(const EnumerationResponse& response) noexcept;
  DriverState status_frame_ok(const StatusFrame& frame) noexcept;
  // A frame that failed decoding or the sequence check: counted, and otherwise as if missing.
  DriverState status_frame_bad() noexcept;
  // A controller command computed from the JointState of `state_cycle`. Returns whether to keep
  // it as the command send_torque_command sends.
  bool command_received(std::uint64_t state_cycle) noexcept;
  // Operator reset: in fault, send clear-fault for up to fault_clear_cycles, then re-enable.
  DriverState fault_reset_requested() noexcept;

  DriverState state() const noexcept { return state_; }
  DriverFault fault() const noexcept { return fault_; }
  std::uint64_t cycle() const noexcept { return cycle_; }
  const DriverCounters& counters() const noexcept { return counters_; }
  const DriverLimits& limits() const noexcept { return limits_; }

 private:
  bool command_fresh() const noexcept;
  DriverAction tick_enabled() noexcept;
  DriverAction tick_fault() noexcept;
  void check_joints(const StatusFrame& frame) noexcept;
  void enter_enabled() noexcept;
  void enter_fault(DriverFault reason) noexcept;

  DriverLimits limits_;
  DriverState state_ = DriverState::disconnected;
  DriverFault fault_ = DriverFault::none;
  std::uint64_t cycle_ = 0;
  std::uint64_t last_heard_cycle_ = 0;    // cycle_ when the last frame was accepted
  std::uint64_t last_command_cycle_ = 0;  // cycle_ of the last command frame sent
  bool has_status_ = false;
  std::uint64_t newest_status_cycle_ = 0;  // cycle field of the newest accepted status frame
  bool has_command_ = false;
  std::uint64_t command_state_cycle_ = 0;
  std::uint64_t phase_start_cycle_ = 0;  // first cycle of enabling, holding or clearing
  bool holding_confirmed_ = false;       // enabled: all joints reported holding
  std::uint64_t holding_cycle_ = 0;      // status cycle that confirmed it
  bool clearing_ = false;                // fault: a reset request is being served
  DriverCounters counters_;
};

}  // namespace selfmotion::ppseco
