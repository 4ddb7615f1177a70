#include "selfmotion/ppseco/crc32c.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string_view>
#include <vector>

#include "wire_oracle.hpp"

namespace selfmotion::ppseco {
namespace {

std::span<const std::uint8_t> as_bytes(std::string_view text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}

TEST(Crc32c, MatchesThePublishedCheckValue) {
  // The CRC catalogue's check value for CRC-32C (also RFC 3720, iSCSI).
  EXPECT_EQ(crc32c(as_bytes("123456789")), 0xE3069283u);
  EXPECT_EQ(kCrc32cCheckValue, 0xE3069283u);
}

TEST(Crc32c, MatchesRfc3720TestVectors) {
  // RFC 3720, appendix B.4: 32 bytes of zeros, of 0xFF, and ascending 0..31.
  std::vector<std::uint8_t> bytes(32, 0x00);
  EXPECT_EQ(crc32c(bytes), 0x8A9136AAu);
  bytes.assign(32, 0xFF);
  EXPECT_EQ(crc32c(bytes), 0x62A8AB43u);
  for (std::uint8_t i = 0; i < 32; ++i) bytes[i] = i;
  EXPECT_EQ(crc32c(bytes), 0x46DD794Eu);
}

TEST(Crc32c, OfNothingIsZero) {
  EXPECT_EQ(crc32c({}), 0u);
}

TEST(Crc32c, AgreesWithTheBitwiseDefinitionOnRandomData) {
  ASSERT_EQ(test::bitwise_crc32c(as_bytes("123456789")), 0xE3069283u);
  std::mt19937 rng(20240611);
  for (std::size_t length = 0; length < 400; length += 7) {
    std::vector<std::uint8_t> bytes(length);
    for (auto& byte : bytes) byte = static_cast<std::uint8_t>(rng());
    EXPECT_EQ(crc32c(bytes), test::bitwise_crc32c(bytes)) << "length " << length;
    EXPECT_EQ(crc32c_portable(bytes), test::bitwise_crc32c(bytes)) << "length " << length;
  }
  // Unaligned starts, for the eight-byte steps.
  std::vector<std::uint8_t> bytes(300);
  for (auto& byte : bytes) byte = static_cast<std::uint8_t>(rng());
  for (std::size_t start = 0; start < 9; ++start) {
    const std::span<const std::uint8_t> part(bytes.data() + start, bytes.size() - start);
    EXPECT_EQ(crc32c(part), test::bitwise_crc32c(part)) << "start " << start;
  }
}

}  // namespace
}  // namespace selfmotion::ppseco
