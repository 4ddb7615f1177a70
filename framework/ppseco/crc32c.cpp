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

std::uint32_t crc32c_table(std::uint32_t reg, const std::uint8_t* p, std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; ++i) reg = kTable[(reg ^ p[i]) & 0xFFu] ^ (reg >> 8);
  return reg;
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
// SSE 4.2's crc32 instruction is this CRC (Castagnoli, reflected): the same register after each
// byte as the table, eight bytes per instruction.
__attribute__((target("sse4.2"))) std::uint32_t crc32c_sse42(std::uint32_t reg, const std::uint8_t* p,
                                                              std::size_t n) noexcept {
  std::uint64_t r = reg;
  for (; n >= 8; n -= 8, p += 8) {
    std::uint64_t word;
    __builtin_memcpy(&word, p, 8);
    r = __builtin_ia32_crc32di(r, word);
  }
  auto r32 = static_cast<std::uint32_t>(r);
  for (; n > 0; --n, ++p) r32 = __builtin_ia32_crc32qi(r32, *p);
  return r32;
}

const bool kHaveSse42 = __builtin_cpu_supports("sse4.2");
#endif

}  // namespace

std::uint32_t crc32c(std::span<const std::uint8_t> bytes) noexcept {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  if (kHaveSse42) return crc32c_sse42(0xFFFFFFFFu, bytes.data(), bytes.size()) ^ 0xFFFFFFFFu;
#endif
  return crc32c_table(0xFFFFFFFFu, bytes.data(), bytes.size()) ^ 0xFFFFFFFFu;
}

// The table, on any machine (the tests compare the two).
std::uint32_t crc32c_portable(std::span<const std::uint8_t> bytes) noexcept {
  return crc32c_table(0xFFFFFFFFu, bytes.data(), bytes.size()) ^ 0xFFFFFFFFu;
}

}  // namespace selfmotion::ppseco
