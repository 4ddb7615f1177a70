#include <algorithm>

#include "selfmotion/ppseco/crc32c.hpp"
#include "wire.hpp"

namespace selfmotion::ppseco {
namespace {

// The only length a frame of this type (and, for enumeration responses, joint count) may have.
FrameStatus expected_length(std::span<const std::uint8_t> frame, std::size_t& length) noexcept {
  switch (static_cast<FrameType>(frame[wire::kTypeAt])) {
    case FrameType::command: length = kCommandFrameSize; return FrameStatus::ok;
    case FrameType::status: length = kStatusFrameSize; return FrameStatus::ok;
    case FrameType::enumeration_request: length = kEnumerationRequestSize; return FrameStatus::ok;
    case FrameType::enumeration_response: {
      if (frame.size() < enumeration_response_size(0)) return FrameStatus::bad_length;
      const std::size_t joint_count = frame[kHeaderSize];
      if (joint_count > kJointCount) return FrameStatus::bad_joint_count;
      length = enumeration_response_size(joint_count);
      return FrameStatus::ok;
    }
  }
  return FrameStatus::bad_frame_type;
}

}  // namespace

const char* to_string(FrameStatus status) noexcept {
  switch (status) {
    case FrameStatus::ok: return "ok";
    case FrameStatus::too_short: return "too_short";
    case FrameStatus::bad_magic: return "bad_magic";
    case FrameStatus::bad_version: return "bad_version";
    case FrameStatus::bad_length: return "bad_length";
    case FrameStatus::bad_crc: return "bad_crc";
    case FrameStatus::bad_frame_type: return "bad_frame_type";
    case FrameStatus::bad_joint_count: return "bad_joint_count";
    case FrameStatus::bad_joint_id: return "bad_joint_id";
    case FrameStatus::bad_mode: return "bad_mode";
    case FrameStatus::bad_servo_state: return "bad_servo_state";
    case FrameStatus::bad_flags: return "bad_flags";
    case FrameStatus::bad_watchdog: return "bad_watchdog";
    case FrameStatus::non_finite_value: return "non_finite_value";
  }
  return "unknown";
}

FrameStatus decode_header(std::span<const std::uint8_t> bytes, FrameHeader& out) noexcept {
  if (bytes.size() < kHeaderSize) return FrameStatus::too_short;
  if (!std::equal(kMagic.begin(), kMagic.end(), bytes.begin())) return FrameStatus::bad_magic;
  if (bytes[wire::kVersionAt] != kProtocolVersion) return FrameStatus::bad_version;
  const std::size_t length = wire::load_u16(bytes, wire::kLengthAt);
  if (length < kMinFrameSize || length > kMaxFrameSize) return FrameStatus::bad_length;
  if (bytes.size() < length) return FrameStatus::too_short;
  if (bytes.size() > length) return FrameStatus::bad_length;
  const std::uint32_t stored_crc = wire::load_u32(bytes, length - kCrcSize);
  if (crc32c(bytes.first(length - kCrcSize)) != stored_crc) return FrameStatus::bad_crc;
  std::size_t type_length = 0;
  if (const FrameStatus status = expected_length(bytes, type_length); status != FrameStatus::ok) {
    return status;
  }
  if (length != type_length) return FrameStatus::bad_length;
  out.type = static_cast<FrameType>(bytes[wire::kTypeAt]);
  out.length = static_cast<std::uint16_t>(length);
  out.sequence = wire::load_u32(bytes, wire::kSequenceAt);
  out.cycle = wire::load_u64(bytes, wire::kCycleAt);
  return FrameStatus::ok;
}

namespace wire {

void store_header(std::span<std::uint8_t> frame, FrameType type, std::uint32_t sequence,
                  std::uint64_t cycle) noexcept {
  std::copy(kMagic.begin(), kMagic.end(), frame.begin());
  frame[kVersionAt] = kProtocolVersion;
  frame[kTypeAt] = static_cast<std::uint8_t>(type);
  store_u16(frame, kLengthAt, static_cast<std::uint16_t>(frame.size()));
  store_u32(frame, kSequenceAt, sequence);
  store_u64(frame, kCycleAt, cycle);
}

void store_crc(std::span<std::uint8_t> frame) noexcept {
  const std::size_t crc_at = frame.size() - kCrcSize;
  store_u32(frame, crc_at, crc32c(frame.first(crc_at)));
}

FrameStatus decode_header_as(std::span<const std::uint8_t> bytes, FrameType expected,
                             FrameHeader& out) noexcept {
  FrameHeader header;
  if (const FrameStatus status = decode_header(bytes, header); status != FrameStatus::ok) {
    return status;
  }
  if (header.type != expected) return FrameStatus::bad_frame_type;
  out = header;
  return FrameStatus::ok;
}

}  // namespace wire
}  // namespace selfmotion::ppseco
