// PPSeCo frames as plain values: what the host and the joints' FPGA controllers exchange every
// 1 ms cycle. The byte layout of each frame is specified in docs/PPSECO.md; codec.hpp turns these
// values into bytes and back. All types here are fixed-size (7 joints), allocate nothing and are
// safe to copy in the real-time loop.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace selfmotion::ppseco {

inline constexpr std::size_t kJointCount = 7;

// Header: magic "PPSC", version, type, length, sequence, cycle (docs/PPSECO.md, "Header").
inline constexpr std::array<std::uint8_t, 4> kMagic{0x50, 0x50, 0x53, 0x43};
inline constexpr std::uint8_t kProtocolVersion = 1;
inline constexpr std::size_t kHeaderSize = 20;
inline constexpr std::size_t kCrcSize = 4;

inline constexpr std::size_t kCommandEntrySize = 20;
inline constexpr std::size_t kStatusEntrySize = 40;
inline constexpr std::size_t kEnumerationEntrySize = 2;

inline constexpr std::size_t kCommandFrameSize =
    kHeaderSize + 2 + kJointCount * kCommandEntrySize + kCrcSize;
inline constexpr std::size_t kStatusFrameSize =
    kHeaderSize + 2 + kJointCount * kStatusEntrySize + kCrcSize;
inline constexpr std::size_t kEnumerationRequestSize = kHeaderSize + kCrcSize;
inline constexpr std::size_t enumeration_response_size(std::size_t joint_count) {
  return kHeaderSize + 1 + joint_count * kEnumerationEntrySize + kCrcSize;
}
inline constexpr std::size_t kMinFrameSize = kEnumerationRequestSize;
inline constexpr std::size_t kMaxFrameSize = kStatusFrameSize;

// Joint side brakes after this many cycles without a valid command unless the host says otherwise.
inline constexpr std::uint8_t kDefaultWatchdogCycles = 5;

enum class FrameType : std::uint8_t {
  command = 1,               // host -> joints, every cycle once enabled
  status = 2,                // joints -> host, answers each valid command frame
  enumeration_request = 3,   // host -> joints: who is on the bus?
  enumeration_response = 4,  // joints -> host: joint ids in chain order
};

struct FrameHeader {
  FrameType type = FrameType::command;
  std::uint16_t length = 0;    // whole frame in bytes, header and CRC included
  std::uint32_t sequence = 0;  // sender's frame counter, wraps at 2^32
  std::uint64_t cycle = 0;     // host cycle the frame belongs to (echoed by the joints)
};

// What the host asks a joint to do (command entry, "mode").
enum class JointMode : std::uint8_t {
  disable = 0,        // power stage off, brake engaged
  brake = 1,          // brake engaged, power stage on at zero torque
  torque = 2,         // brake released, follow the torque setpoint
  position_hold = 3,  // brake released, joint-side position loop holds a position
};

// Command entry flag bits.
namespace command_flags {
inline constexpr std::uint16_t kEnable = 1u << 0;         // leave the disabled state
inline constexpr std::uint16_t kClearFault = 1u << 1;     // clear latched faults
inline constexpr std::uint16_t kPositionValid = 1u << 2;  // `position` is the hold target
inline constexpr std::uint16_t kKnown = kEnable | kClearFault | kPositionValid;
}  // namespace command_flags

struct JointCommand {
  std::uint8_t joint_id = 0;  // 1..7 in chain order
  JointMode mode = JointMode::disable;
  std::uint16_t flags = 0;  // command_flags::k*
  double torque = 0.0;      // N m, used in torque mode
  double position = 0.0;    // rad, hold target if kPositionValid, else ignored (send 0)
};

struct CommandFrame {
  std::uint32_t sequence = 0;                             // host's command sequence
  std::uint64_t cycle = 0;                                // host cycle
  std::uint8_t watchdog_cycles = kDefaultWatchdogCycles;  // joint-side watchdog N, >= 1
  std::array<JointCommand, kJointCount> joints{};
};

// What a joint reports it is doing (status entry, "state").
enum class ServoState : std::uint8_t {
  disabled = 0,  // power stage off, brake engaged
  braked = 1,    // enabled, brake engaged
  torque = 2,    // enabled, following a torque setpoint
  holding = 3,   // enabled, holding a position
  fault = 4,     // latched fault: power stage off, brake engaged
};

// Status entry fault bits; any bit set means the joint is (or was, until cleared) faulted.
namespace fault_bits {
inline constexpr std::uint16_t kOvercurrent = 1u << 0;
inline constexpr std::uint16_t kOvertemperature = 1u << 1;
inline constexpr std::uint16_t kPositionLimit = 1u << 2;
inline constexpr std::uint16_t kVelocityLimit = 1u << 3;
inline constexpr std::uint16_t kEncoder = 1u << 4;
inline constexpr std::uint16_t kSupplyVoltage = 1u << 5;
inline constexpr std::uint16_t kWatchdogExpired = 1u << 6;
inline constexpr std::uint16_t kInternal = 1u << 7;
inline constexpr std::uint16_t kKnown = 0x00FF;
}  // namespace fault_bits

struct JointStatus {
  std::uint8_t joint_id = 0;  // 1..7 in chain order
  ServoState state = ServoState::disabled;
  std::uint16_t faults = 0;            // fault_bits::k*
  std::uint32_t applied_sequence = 0;  // sequence of the last command frame this joint applied
  double q = 0.0;                      // rad
  double q_dot = 0.0;                  // rad/s
  double torque = 0.0;                 // measured, N m
  double temperature = 0.0;            // degrees Celsius
};

struct StatusFrame {
  std::uint32_t sequence = 0;                             // joint side's frame counter
  std::uint64_t cycle = 0;                                // cycle of the command frame this answers
  std::uint8_t watchdog_cycles = kDefaultWatchdogCycles;  // watchdog N in effect, >= 1
  std::array<JointStatus, kJointCount> joints{};
};

struct EnumerationRequest {
  std::uint32_t sequence = 0;
  std::uint64_t cycle = 0;
};

struct EnumeratedJoint {
  std::uint8_t joint_id = 0;  // 1..7, unique within a response
  std::uint8_t firmware_version = 0;
};

struct EnumerationResponse {
  std::uint32_t sequence = 0;
  std::uint64_t cycle = 0;       // cycle of the request this answers
  std::uint8_t joint_count = 0;  // 0..7 joints answered, in chain order
  std::array<EnumeratedJoint, kJointCount> joints{};
};

}  // namespace selfmotion::ppseco
