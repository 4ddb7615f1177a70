// CRC-32C (Castagnoli), the checksum closing every PPSeCo frame.
// Parameters (Rocksoft model): width 32, poly 0x1EDC6F41 (reflected 0x82F63B78), init 0xFFFFFFFF,
// refin and refout true, xorout 0xFFFFFFFF, check("123456789") = 0xE3069283.
// Chosen over CRC-32/ISO-HDLC for its larger Hamming distance at PPSeCo's frame lengths.
// SSE 4.2's crc32 instruction where the CPU has it, else a table; thread-safe, real-time safe.
#pragma once

#include <cstdint>
#include <span>

namespace selfmotion::ppseco {

inline constexpr std::uint32_t kCrc32cCheckValue = 0xE3069283u;

std::uint32_t crc32c(std::span<const std::uint8_t> bytes) noexcept;
// The same by the table alone, on any CPU.
std::uint32_t crc32c_portable(std::span<const std::uint8_t> bytes) noexcept;

}  // namespace selfmotion::ppseco
