#include <cmath>

#include "wire.hpp"

namespace selfmotion::ppseco {
namespace {

// Status frame body offsets (docs/PPSECO.md, "Status frame").
constexpr std::size_t kJointCountAt = kHeaderSize;
constexpr std::size_t kWatchdogAt = kHeaderSize + 1;
constexpr std::size_t kEntriesAt = kHeaderSize + 2;
constexpr std::size_t kStateAt = 1;
constexpr std::size_t kFaultsAt = 2;
constexpr std::size_t kAppliedSequenceAt = 4;
constexpr std::size_t kQAt = 8;
constexpr std::size_t kQDotAt = 16;
constexpr std::size_t kTorqueAt = 24;
constexpr std::size_t kTemperatureAt = 32;

FrameStatus check_entry(const JointStatus& joint, std::size_t index) noexcept {
  if (joint.joint_id != index + 1) return FrameStatus::bad_joint_id;
  if (static_cast<std::uint8_t>(joint.state) > static_cast<std::uint8_t>(ServoState::fault)) {
    return FrameStatus::bad_servo_state;
  }
  if ((joint.faults & ~fault_bits::kKnown) != 0) return FrameStatus::bad_flags;
  if (!std::isfinite(joint.q) || !std::isfinite(joint.q_dot) || !std::isfinite(joint.torque) ||
      !std::isfinite(joint.temperature)) {
    return FrameStatus::non_finite_value;
  }
  return FrameStatus::ok;
}

}  // namespace

FrameStatus check(const StatusFrame& frame) noexcept {
  if (frame.watchdog_cycles == 0) return FrameStatus::bad_watchdog;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    if (const FrameStatus status = check_entry(frame.joints[i], i); status != FrameStatus::ok) {
      return status;
    }
  }
  return FrameStatus::ok;
}

FrameStatus decode(std::span<const std::uint8_t> bytes, StatusFrame& out) noexcept {
  FrameHeader header;
  if (const FrameStatus status = wire::decode_header_as(bytes, FrameType::status, header);
      status != FrameStatus::ok) {
    return status;
  }
  if (bytes[kJointCountAt] != kJointCount) return FrameStatus::bad_joint_count;
  StatusFrame frame;
  frame.sequence = header.sequence;
  frame.cycle = header.cycle;
  frame.watchdog_cycles = bytes[kWatchdogAt];
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const std::size_t at = kEntriesAt + i * kStatusEntrySize;
    JointStatus& joint = frame.joints[i];
    joint.joint_id = bytes[at];
    joint.state = static_cast<ServoState>(bytes[at + kStateAt]);
    joint.faults = wire::load_u16(bytes, at + kFaultsAt);
    joint.applied_sequence = wire::load_u32(bytes, at + kAppliedSequenceAt);
    joint.q = wire::load_f64(bytes, at + kQAt);
    joint.q_dot = wire::load_f64(bytes, at + kQDotAt);
    joint.torque = wire::load_f64(bytes, at + kTorqueAt);
    joint.temperature = wire::load_f64(bytes, at + kTemperatureAt);
  }
  if (const FrameStatus status = check(frame); status != FrameStatus::ok) return status;
  out = frame;
  return FrameStatus::ok;
}

std::size_t encode(const StatusFrame& frame, std::span<std::uint8_t> buffer) noexcept {
  if (buffer.size() < kStatusFrameSize || check(frame) != FrameStatus::ok) return 0;
  const std::span<std::uint8_t> out = buffer.first(kStatusFrameSize);
  wire::store_header(out, FrameType::status, frame.sequence, frame.cycle);
  out[kJointCountAt] = kJointCount;
  out[kWatchdogAt] = frame.watchdog_cycles;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const std::size_t at = kEntriesAt + i * kStatusEntrySize;
    const JointStatus& joint = frame.joints[i];
    out[at] = joint.joint_id;
    out[at + kStateAt] = static_cast<std::uint8_t>(joint.state);
    wire::store_u16(out, at + kFaultsAt, joint.faults);
    wire::store_u32(out, at + kAppliedSequenceAt, joint.applied_sequence);
    wire::store_f64(out, at + kQAt, joint.q);
    wire::store_f64(out, at + kQDotAt, joint.q_dot);
    wire::store_f64(out, at + kTorqueAt, joint.torque);
    wire::store_f64(out, at + kTemperatureAt, joint.temperature);
  }
  wire::store_crc(out);
  return kStatusFrameSize;
}

}  // namespace selfmotion::ppseco
