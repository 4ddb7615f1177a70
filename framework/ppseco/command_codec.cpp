#include <cmath>

#include "wire.hpp"

namespace selfmotion::ppseco {
namespace {

// Command frame body offsets (docs/PPSECO.md, "Command frame").
constexpr std::size_t kJointCountAt = kHeaderSize;
constexpr std::size_t kWatchdogAt = kHeaderSize + 1;
constexpr std::size_t kEntriesAt = kHeaderSize + 2;
constexpr std::size_t kModeAt = 1;
constexpr std::size_t kFlagsAt = 2;
constexpr std::size_t kTorqueAt = 4;
constexpr std::size_t kPositionAt = 12;

FrameStatus check_entry(const JointCommand& joint, std::size_t index) noexcept {
  if (joint.joint_id != index + 1) return FrameStatus::bad_joint_id;
  if (static_cast<std::uint8_t>(joint.mode) > static_cast<std::uint8_t>(JointMode::position_hold)) {
    return FrameStatus::bad_mode;
  }
  if ((joint.flags & ~command_flags::kKnown) != 0) return FrameStatus::bad_flags;
  if (!std::isfinite(joint.torque) || !std::isfinite(joint.position)) {
    return FrameStatus::non_finite_value;
  }
  return FrameStatus::ok;
}

}  // namespace

FrameStatus check(const CommandFrame& frame) noexcept {
  if (frame.watchdog_cycles == 0) return FrameStatus::bad_watchdog;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    if (const FrameStatus status = check_entry(frame.joints[i], i); status != FrameStatus::ok) {
      return status;
    }
  }
  return FrameStatus::ok;
}

FrameStatus decode(std::span<const std::uint8_t> bytes, CommandFrame& out) noexcept {
  FrameHeader header;
  if (const FrameStatus status = wire::decode_header_as(bytes, FrameType::command, header);
      status != FrameStatus::ok) {
    return status;
  }
  if (bytes[kJointCountAt] != kJointCount) return FrameStatus::bad_joint_count;
  CommandFrame frame;
  frame.sequence = header.sequence;
  frame.cycle = header.cycle;
  frame.watchdog_cycles = bytes[kWatchdogAt];
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const std::size_t at = kEntriesAt + i * kCommandEntrySize;
    JointCommand& joint = frame.joints[i];
    joint.joint_id = bytes[at];
    joint.mode = static_cast<JointMode>(bytes[at + kModeAt]);
    joint.flags = wire::load_u16(bytes, at + kFlagsAt);
    joint.torque = wire::load_f64(bytes, at + kTorqueAt);
    joint.position = wire::load_f64(bytes, at + kPositionAt);
  }
  if (const FrameStatus status = check(frame); status != FrameStatus::ok) return status;
  out = frame;
  return FrameStatus::ok;
}

std::size_t encode(const CommandFrame& frame, std::span<std::uint8_t> buffer) noexcept {
  if (buffer.size() < kCommandFrameSize || check(frame) != FrameStatus::ok) return 0;
  const std::span<std::uint8_t> out = buffer.first(kCommandFrameSize);
  wire::store_header(out, FrameType::command, frame.sequence, frame.cycle);
  out[kJointCountAt] = kJointCount;
  out[kWatchdogAt] = frame.watchdog_cycles;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const std::size_t at = kEntriesAt + i * kCommandEntrySize;
    const JointCommand& joint = frame.joints[i];
    out[at] = joint.joint_id;
    out[at + kModeAt] = static_cast<std::uint8_t>(joint.mode);
    wire::store_u16(out, at + kFlagsAt, joint.flags);
    wire::store_f64(out, at + kTorqueAt, joint.torque);
    wire::store_f64(out, at + kPositionAt, joint.position);
  }
  wire::store_crc(out);
  return kCommandFrameSize;
}

}  // namespace selfmotion::ppseco
