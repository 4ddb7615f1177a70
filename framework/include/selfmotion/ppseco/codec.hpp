// Encoding and decoding of PPSeCo frames (layout: docs/PPSECO.md).
//
// Decoders treat their input as hostile: they never read outside `bytes`, never allocate, never
// throw, and leave `out` untouched unless they return FrameStatus::ok. Encoders write into the
// caller's buffer and return the frame size, or 0 when the buffer is too small or the frame
// would not decode (check() says why). Every function here is thread-safe and real-time safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "selfmotion/ppseco/frames.hpp"

namespace selfmotion::ppseco {

// Why a frame was refused, in the order the decoder checks (docs/PPSECO.md, "Validation").
enum class FrameStatus : std::uint8_t {
  ok = 0,
  too_short,  // fewer bytes than a header, or than the header's length field says
  bad_magic,
  bad_version,
  bad_length,  // length field out of range, not the size of the bytes, or wrong for the type
  bad_crc,
  bad_frame_type,  // unknown type, or not the type the caller asked for
  bad_joint_count,
  bad_joint_id,  // not 1..7 in chain order (command, status) or duplicated (enumeration)
  bad_mode,
  bad_servo_state,
  bad_flags,         // unknown command flag or fault bit
  bad_watchdog,      // watchdog cycles of 0
  non_finite_value,  // NaN or infinity in a physical value
};

const char* to_string(FrameStatus status) noexcept;

// Validates everything up to and including the CRC, the type and the type's length, so a
// receiver can dispatch on header.type before calling the matching decoder.
FrameStatus decode_header(std::span<const std::uint8_t> bytes, FrameHeader& out) noexcept;

FrameStatus decode(std::span<const std::uint8_t> bytes, CommandFrame& out) noexcept;
FrameStatus decode(std::span<const std::uint8_t> bytes, StatusFrame& out) noexcept;
FrameStatus decode(std::span<const std::uint8_t> bytes, EnumerationRequest& out) noexcept;
FrameStatus decode(std::span<const std::uint8_t> bytes, EnumerationResponse& out) noexcept;

// The content checks a decoder applies after the CRC, for a frame about to be encoded.
FrameStatus check(const CommandFrame& frame) noexcept;
FrameStatus check(const StatusFrame& frame) noexcept;
FrameStatus check(const EnumerationResponse& frame) noexcept;

std::size_t encode(const CommandFrame& frame, std::span<std::uint8_t> buffer) noexcept;
std::size_t encode(const StatusFrame& frame, std::span<std::uint8_t> buffer) noexcept;
std::size_t encode(const EnumerationRequest& frame, std::span<std::uint8_t> buffer) noexcept;
std::size_t encode(const EnumerationResponse& frame, std::span<std::uint8_t> buffer) noexcept;

}  // namespace selfmotion::ppseco
