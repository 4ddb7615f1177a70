// Test-side oracle for PPSeCo bytes: frames are built field by field from the tables in
// docs/PPSECO.md and sealed with a bit-at-a-time CRC-32C written from its definition. Nothing
// here shares code with the library, so a library bug cannot hide behind the same bug here.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace selfmotion::ppseco::test {

// CRC-32C by definition: reflected polynomial 0x82F63B78, init and xorout 0xFFFFFFFF.
inline std::uint32_t bitwise_crc32c(std::span<const std::uint8_t> bytes) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (const std::uint8_t byte : bytes) {
    crc ^= byte;
    for (int bit = 0; bit < 8; ++bit) crc = (crc & 1u) != 0 ? (crc >> 1) ^ 0x82F63B78u : crc >> 1;
  }
  return crc ^ 0xFFFFFFFFu;
}

// Little-endian byte builder.
class FrameBytes {
 public:
  FrameBytes& u8(std::uint64_t value) { return put(value, 1); }
  FrameBytes& u16(std::uint64_t value) { return put(value, 2); }
  FrameBytes& u32(std::uint64_t value) { return put(value, 4); }
  FrameBytes& u64(std::uint64_t value) { return put(value, 8); }
  FrameBytes& f64(double value) { return put(std::bit_cast<std::uint64_t>(value), 8); }
  FrameBytes& magic() { return u8('P').u8('P').u8('S').u8('C'); }
  FrameBytes& header(std::uint8_t type, std::size_t length, std::uint32_t sequence,
                     std::uint64_t cycle) {
    return magic().u8(1).u8(type).u16(length).u32(sequence).u64(cycle);
  }
  // The bytes so far followed by their CRC.
  std::vector<std::uint8_t> sealed() const {
    std::vector<std::uint8_t> frame = bytes_;
    const std::uint32_t crc = bitwise_crc32c(frame);
    for (int i = 0; i < 4; ++i) frame.push_back(static_cast<std::uint8_t>(crc >> (8 * i)));
    return frame;
  }

 private:
  FrameBytes& put(std::uint64_t value, int size) {
    for (int i = 0; i < size; ++i) bytes_.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
    return *this;
  }
  std::vector<std::uint8_t> bytes_;
};

// Recomputes the trailing CRC after a test edited a frame, so only the edit is wrong.
inline void reseal(std::vector<std::uint8_t>& frame) {
  const std::size_t at = frame.size() - 4;
  const std::uint32_t crc = bitwise_crc32c(std::span(frame).first(at));
  for (std::size_t i = 0; i < 4; ++i) frame[at + i] = static_cast<std::uint8_t>(crc >> (8 * i));
}

inline void put_u16(std::vector<std::uint8_t>& frame, std::size_t at, std::uint16_t value) {
  frame[at] = static_cast<std::uint8_t>(value);
  frame[at + 1] = static_cast<std::uint8_t>(value >> 8);
}

inline void put_f64(std::vector<std::uint8_t>& frame, std::size_t at, double value) {
  const auto bits = std::bit_cast<std::uint64_t>(value);
  for (std::size_t i = 0; i < 8; ++i) frame[at + i] = static_cast<std::uint8_t>(bits >> (8 * i));
}

}  // namespace selfmotion::ppseco::test
