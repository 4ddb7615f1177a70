// JointSide: the seven joints' FPGA controllers of the PPSeCo bus, emulated on an ArmPlant
// (docs/PPSECO.md, "Joint side" is the specification this follows).
//
// Per joint: states disabled / braked / torque / holding / fault; torque mode clamps the setpoint
// to the joint's effort limit; brake and position hold are plant locks (a stiff one for the
// brake, a softer one, the joint-side position loop, for the hold); the watchdog counts 1 ms
// ticks without a valid command frame while enabled and brakes the joint into fault at N;
// position and velocity limits raise latched fault bits. A silent joint (fault injection) no
// longer hears commands, so its watchdog runs out, and its status entry stops changing.
//
// apply(), tick() and status() are real-time safe: no allocation, no locks, no exceptions.
#pragma once

#include <array>
#include <cstdint>

#include "arm_plant.hpp"
#include "selfmotion/ppseco/frames.hpp"
#include "selfmotion/sim/robot_description.hpp"

namespace selfmotion::sim {

// How a silent joint shows in the status frames (fault injection).
enum class SilentMode : std::uint8_t {
  kFrozen,         // its entry repeats what it last reported: applied_sequence stops advancing
  kInternalFault,  // the chain marks it: state fault, fault bit internal, values frozen
};

struct JointSideConfig {
  std::array<JointLimits, kArmJoints> limits{};
  bool enforce_limits = true;       // position and velocity limits raise faults
  double brake_timeconst = 0.002;   // [s] brake stiffness (two 1 ms steps: the stiffest stable)
  double hold_timeconst = 0.01;     // [s] joint-side position loop
  std::uint8_t watchdog_cycles = ppseco::kDefaultWatchdogCycles;  // N before any command frame
  double temperature = 35.0;        // [deg C] reported motor temperature
};

class JointSide {
 public:
  explicit JointSide(const JointSideConfig& config);

  // Power-up: every joint disabled, braked where the plant stands.
  void reset(ArmPlant& plant) noexcept;
  // A valid command frame (already decoded and checked): joint rules 1-6 of docs/PPSECO.md.
  void apply(const ppseco::CommandFrame& frame, ArmPlant& plant) noexcept;
  // One 1 ms tick before the plant steps: watchdog, limits, locks; the torques to apply.
  void tick(ArmPlant& plant, Vector7& tau) noexcept;
  // The status entries of the current plant state (the frame's header fields are the caller's).
  void status(const ArmPlant& plant, ppseco::StatusFrame& out) const noexcept;

  // Joint `joint` (1..7) stops answering from now on; 0 makes every joint answer again.
  void set_silent(int joint, SilentMode mode, const ArmPlant& plant) noexcept;
  int silent_joint() const noexcept { return silent_; }

  ppseco::ServoState state(int j) const noexcept { return joints_[j].state; }
  std::uint16_t faults(int j) const noexcept { return joints_[j].faults; }
  std::uint8_t watchdog_cycles() const noexcept { return watchdog_cycles_; }
  const Vector7& applied_torque() const noexcept { return tau_; }

 private:
  struct Joint {
    ppseco::ServoState state = ppseco::ServoState::disabled;
    std::uint16_t faults = 0;
    std::uint32_t applied_sequence = 0;
    double torque_setpoint = 0.0;
    double lock_target = 0.0;  // brake position, or hold target
    bool heard = false;        // a valid command frame since the last tick
    std::uint32_t silent_ticks = 0;  // ticks without one, while enabled
  };

  static bool braked_state(ppseco::ServoState s) noexcept;
  void enter(int j, ppseco::ServoState s, double q) noexcept;
  void raise_fault(int j, std::uint16_t bit, double q) noexcept;
  bool fault_condition_gone(int j, double q_dot) const noexcept;
  ppseco::JointStatus entry(int j, const ArmPlant& plant) const noexcept;

  JointSideConfig config_;
  std::array<Joint, kArmJoints> joints_{};
  std::uint8_t watchdog_cycles_ = ppseco::kDefaultWatchdogCycles;
  Vector7 tau_ = Vector7::Zero();
  int silent_ = 0;
  SilentMode silent_mode_ = SilentMode::kFrozen;
  ppseco::JointStatus silent_entry_{};
};

}  // namespace selfmotion::sim
