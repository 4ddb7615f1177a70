#include "wire.hpp"

namespace selfmotion::ppseco {
namespace {

// Enumeration response body offsets (docs/PPSECO.md, "Enumeration response").
constexpr std::size_t kJointCountAt = kHeaderSize;
constexpr std::size_t kEntriesAt = kHeaderSize + 1;
constexpr std::size_t kFirmwareAt = 1;

}  // namespace

FrameStatus check(const EnumerationResponse& frame) noexcept {
  if (frame.joint_count > kJointCount) return FrameStatus::bad_joint_count;
  std::uint8_t seen_ids = 0;  // bit (id - 1) set once joint id `id` has been listed
  for (std::size_t i = 0; i < frame.joint_count; ++i) {
    const std::uint8_t id = frame.joints[i].joint_id;
    if (id < 1 || id > kJointCount) return FrameStatus::bad_joint_id;
    const auto bit = static_cast<std::uint8_t>(1u << (id - 1));
    if ((seen_ids & bit) != 0) return FrameStatus::bad_joint_id;
    seen_ids |= bit;
  }
  return FrameStatus::ok;
}

FrameStatus decode(std::span<const std::uint8_t> bytes, EnumerationRequest& out) noexcept {
  FrameHeader header;
  if (const FrameStatus status =
          wire::decode_header_as(bytes, FrameType::enumeration_request, header);
      status != FrameStatus::ok) {
    return status;
  }
  out.sequence = header.sequence;
  out.cycle = header.cycle;
  return FrameStatus::ok;
}

FrameStatus decode(std::span<const std::uint8_t> bytes, EnumerationResponse& out) noexcept {
  FrameHeader header;
  if (const FrameStatus status =
          wire::decode_header_as(bytes, FrameType::enumeration_response, header);
      status != FrameStatus::ok) {
    return status;
  }
  EnumerationResponse frame;
  frame.sequence = header.sequence;
  frame.cycle = header.cycle;
  frame.joint_count = bytes[kJointCountAt];  // decode_header_as checked it against the length
  for (std::size_t i = 0; i < frame.joint_count; ++i) {
    const std::size_t at = kEntriesAt + i * kEnumerationEntrySize;
    frame.joints[i].joint_id = bytes[at];
    frame.joints[i].firmware_version = bytes[at + kFirmwareAt];
  }
  if (const FrameStatus status = check(frame); status != FrameStatus::ok) return status;
  out = frame;
  return FrameStatus::ok;
}

std::size_t encode(const EnumerationRequest& frame, std::span<std::uint8_t> buffer) noexcept {
  if (buffer.size() < kEnumerationRequestSize) return 0;
  const std::span<std::uint8_t> out = buffer.first(kEnumerationRequestSize);
  wire::store_header(out, FrameType::enumeration_request, frame.sequence, frame.cycle);
  wire::store_crc(out);
  return kEnumerationRequestSize;
}

std::size_t encode(const EnumerationResponse& frame, std::span<std::uint8_t> buffer) noexcept {
  if (check(frame) != FrameStatus::ok) return 0;
  const std::size_t size = enumeration_response_size(frame.joint_count);
  if (buffer.size() < size) return 0;
  const std::span<std::uint8_t> out = buffer.first(size);
  wire::store_header(out, FrameType::enumeration_response, frame.sequence, frame.cycle);
  out[kJointCountAt] = frame.joint_count;
  for (std::size_t i = 0; i < frame.joint_count; ++i) {
    const std::size_t at = kEntriesAt + i * kEnumerationEntrySize;
    out[at] = frame.joints[i].joint_id;
    out[at + kFirmwareAt] = frame.joints[i].firmware_version;
  }
  wire::store_crc(out);
  return size;
}

}  // namespace selfmotion::ppseco
