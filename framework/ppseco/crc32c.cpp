#include "selfmotion/ppseco/crc32c.hpp"

#include <array>

namespace selfmotion::ppseco {
namespace {

constexpr std::uint32_t kReflectedPolynomial = 0x82F63B78u;

// One entry per byte value: the register after shifting that byte through bit by bit.
constexpr std::array<std::uint32_t, 256> make_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t byte = 0; byte < 256; ++byte) {
    std::uint32_t reg = byte;
    for (int bit = 0; bit < 8; ++bit) {
      reg = (reg & 1u) != 0 ? (reg >> 1) ^ kReflectedPolynomial : reg >> 1;
    }
    table[byte] = reg;
  }
  return table;
}

constexpr std::array<std::uint32_t, 256> kTable = make_table();

}  // namespace

std::uint32_t crc32c(std::span<const std::uint8_t> bytes) noexcept {
  std::uint32_t reg = 0xFFFFFFFFu;
  for (const std::uint8_t byte : bytes) {
    reg = kTable[(reg ^ byte) & 0xFFu] ^ (reg >> 8);
  }
  return reg ^ 0xFFFFFFFFu;
}

}  // namespace selfmotion::ppseco
