// Private to selfmotion_ppseco: little-endian field access and the header/CRC steps every frame
// codec shares. Callers guarantee offsets are inside the span (the decoders check sizes first).
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "selfmotion/ppseco/codec.hpp"

namespace selfmotion::ppseco::wire {

static_assert(std::numeric_limits<double>::is_iec559, "PPSeCo carries IEEE-754 binary64 values");

inline std::uint16_t load_u16(std::span<const std::uint8_t> b, std::size_t at) noexcept {
  return static_cast<std::uint16_t>(b[at] | (b[at + 1] << 8));
}

inline std::uint32_t load_u32(std::span<const std::uint8_t> b, std::size_t at) noexcept {
  std::uint32_t value = 0;
  for (std::size_t i = 0; i < 4; ++i) value |= static_cast<std::uint32_t>(b[at + i]) << (8 * i);
  return value;
}

inline std::uint64_t load_u64(std::span<const std::uint8_t> b, std::size_t at) noexcept {
  std::uint64_t value = 0;
  for (std::size_t i = 0; i < 8; ++i) value |= static_cast<std::uint64_t>(b[at + i]) << (8 * i);
  return value;
}

inline double load_f64(std::span<const std::uint8_t> b, std::size_t at) noexcept {
  return std::bit_cast<double>(load_u64(b, at));
}

inline void store_u16(std::span<std::uint8_t> b, std::size_t at, std::uint16_t value) noexcept {
  b[at] = static_cast<std::uint8_t>(value);
  b[at + 1] = static_cast<std::uint8_t>(value >> 8);
}

inline void store_u32(std::span<std::uint8_t> b, std::size_t at, std::uint32_t value) noexcept {
  for (std::size_t i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(value >> (8 * i));
}

inline void store_u64(std::span<std::uint8_t> b, std::size_t at, std::uint64_t value) noexcept {
  for (std::size_t i = 0; i < 8; ++i) b[at + i] = static_cast<std::uint8_t>(value >> (8 * i));
}

inline void store_f64(std::span<std::uint8_t> b, std::size_t at, double value) noexcept {
  store_u64(b, at, std::bit_cast<std::uint64_t>(value));
}

// Header field offsets (docs/PPSECO.md, "Header").
inline constexpr std::size_t kVersionAt = 4;
inline constexpr std::size_t kTypeAt = 5;
inline constexpr std::size_t kLengthAt = 6;
inline constexpr std::size_t kSequenceAt = 8;
inline constexpr std::size_t kCycleAt = 12;

// Writes the header of a frame spanning all of `frame`.
void store_header(std::span<std::uint8_t> frame, FrameType type, std::uint32_t sequence,
                  std::uint64_t cycle) noexcept;

// Writes the CRC of everything before the last four bytes into the last four bytes.
void store_crc(std::span<std::uint8_t> frame) noexcept;

// decode_header, then refuses any type but `expected`.
FrameStatus decode_header_as(std::span<const std::uint8_t> bytes, FrameType expected,
                             FrameHeader& out) noexcept;

}  // namespace selfmotion::ppseco::wire
