// Every frame type built by hand from the layout tables in docs/PPSECO.md, decoded, and
// encoded back to the same bytes. CRC literals were computed outside this code base (Python,
// bitwise CRC-32C) and pin the bitwise oracle as well.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "printers.hpp"
#include "selfmotion/ppseco/codec.hpp"
#include "wire_oracle.hpp"

namespace selfmotion::ppseco {
namespace {

using test::FrameBytes;

std::uint32_t stored_crc(const std::vector<std::uint8_t>& frame) {
  const std::size_t at = frame.size() - 4;
  return frame[at] | (frame[at + 1] << 8) | (frame[at + 2] << 16) |
         (static_cast<std::uint32_t>(frame[at + 3]) << 24);
}

TEST(WireLayout, EnumerationRequestIsTheDocumentedByteString) {
  // docs/PPSECO.md, "Example frames": sequence 0x01020304, cycle 0x1122334455667788.
  const std::vector<std::uint8_t> wire{0x50, 0x50, 0x53, 0x43, 0x01, 0x03, 0x18, 0x00,
                                       0x04, 0x03, 0x02, 0x01, 0x88, 0x77, 0x66, 0x55,
                                       0x44, 0x33, 0x22, 0x11, 0x3A, 0x90, 0x5D, 0xAA};
  EnumerationRequest request;
  ASSERT_EQ(decode(wire, request), FrameStatus::ok);
  EXPECT_EQ(request.sequence, 0x01020304u);
  EXPECT_EQ(request.cycle, 0x1122334455667788u);

  std::array<std::uint8_t, kMaxFrameSize> buffer{};
  ASSERT_EQ(encode(request, buffer), wire.size());
  EXPECT_TRUE(std::equal(wire.begin(), wire.end(), buffer.begin()));
}

TEST(WireLayout, EnumerationResponseIsTheDocumentedByteString) {
  const std::vector<std::uint8_t> wire{0x50, 0x50, 0x53, 0x43, 0x01, 0x04, 0x27, 0x00, 0x07, 0x00,
                                       0x00, 0x00, 0x2A, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
                                       0x07, 0x01, 0x11, 0x02, 0x12, 0x03, 0x13, 0x04, 0x14, 0x05,
                                       0x15, 0x06, 0x16, 0x07, 0x17, 0xBB, 0x21, 0xE1, 0x40};
  EnumerationResponse response;
  ASSERT_EQ(decode(wire, response), FrameStatus::ok);
  EXPECT_EQ(response.sequence, 7u);
  EXPECT_EQ(response.cycle, 42u);
  ASSERT_EQ(response.joint_count, 7);
  for (std::uint8_t i = 0; i < 7; ++i) {
    EXPECT_EQ(response.joints[i].joint_id, i + 1);
    EXPECT_EQ(response.joints[i].firmware_version, 0x11 + i);
  }
  std::array<std::uint8_t, kMaxFrameSize> buffer{};
  ASSERT_EQ(encode(response, buffer), wire.size());
  EXPECT_TRUE(std::equal(wire.begin(), wire.end(), buffer.begin()));
}

// Joints 1..6 in torque mode with kEnable, torque j/2 - 2 N m; joint 7 holding 1.25 rad.
std::vector<std::uint8_t> hand_built_command() {
  FrameBytes bytes;
  bytes.header(1, 166, 1000, 123456789).u8(7).u8(5);
  for (int j = 1; j <= 6; ++j) bytes.u8(j).u8(2).u16(0x0001).f64(j * 0.5 - 2.0).f64(0.0);
  bytes.u8(7).u8(3).u16(0x0004).f64(0.0).f64(1.25);
  return bytes.sealed();
}

TEST(WireLayout, CommandFrameDecodesFieldByField) {
  const std::vector<std::uint8_t> wire = hand_built_command();
  ASSERT_EQ(wire.size(), 166u);
  EXPECT_EQ(stored_crc(wire), 0x3C701276u);
  // Joint 1's torque, -1.5 = 0xBFF8000000000000, little-endian at offset 22 + 4.
  const std::array<std::uint8_t, 8> minus_one_and_a_half{0, 0, 0, 0, 0, 0, 0xF8, 0xBF};
  EXPECT_TRUE(
      std::equal(minus_one_and_a_half.begin(), minus_one_and_a_half.end(), wire.begin() + 26));

  CommandFrame frame;
  ASSERT_EQ(decode(wire, frame), FrameStatus::ok);
  EXPECT_EQ(frame.sequence, 1000u);
  EXPECT_EQ(frame.cycle, 123456789u);
  EXPECT_EQ(frame.watchdog_cycles, 5);
  for (int j = 1; j <= 6; ++j) {
    const JointCommand& joint = frame.joints[j - 1];
    EXPECT_EQ(joint.joint_id, j);
    EXPECT_EQ(joint.mode, JointMode::torque);
    EXPECT_EQ(joint.flags, command_flags::kEnable);
    EXPECT_EQ(joint.torque, j * 0.5 - 2.0);
    EXPECT_EQ(joint.position, 0.0);
  }
  EXPECT_EQ(frame.joints[6].mode, JointMode::position_hold);
  EXPECT_EQ(frame.joints[6].flags, command_flags::kPositionValid);
  EXPECT_EQ(frame.joints[6].position, 1.25);

  std::array<std::uint8_t, kMaxFrameSize> buffer{};
  ASSERT_EQ(encode(frame, buffer), wire.size());
  EXPECT_TRUE(std::equal(wire.begin(), wire.end(), buffer.begin()));
}

// All joints holding with q = j/10 rad, except joint 4: faulted, overtemperature.
std::vector<std::uint8_t> hand_built_status() {
  FrameBytes bytes;
  bytes.header(2, 306, 77, 123456789).u8(7).u8(5);
  for (int j = 1; j <= 7; ++j) {
    const bool faulted = j == 4;
    bytes.u8(j).u8(faulted ? 4 : 3).u16(faulted ? 0x0002 : 0).u32(1000);
    bytes.f64(0.1 * j).f64(-0.25).f64(2.5 * j).f64(40.0 + j);
  }
  return bytes.sealed();
}

TEST(WireLayout, StatusFrameDecodesFieldByField) {
  const std::vector<std::uint8_t> wire = hand_built_status();
  ASSERT_EQ(wire.size(), 306u);
  EXPECT_EQ(stored_crc(wire), 0x720FACA7u);

  StatusFrame frame;
  ASSERT_EQ(decode(wire, frame), FrameStatus::ok);
  EXPECT_EQ(frame.sequence, 77u);
  EXPECT_EQ(frame.cycle, 123456789u);
  EXPECT_EQ(frame.watchdog_cycles, 5);
  for (int j = 1; j <= 7; ++j) {
    const JointStatus& joint = frame.joints[j - 1];
    EXPECT_EQ(joint.joint_id, j);
    EXPECT_EQ(joint.state, j == 4 ? ServoState::fault : ServoState::holding);
    EXPECT_EQ(joint.faults, j == 4 ? fault_bits::kOvertemperature : 0);
    EXPECT_EQ(joint.applied_sequence, 1000u);
    EXPECT_EQ(joint.q, 0.1 * j);
    EXPECT_EQ(joint.q_dot, -0.25);
    EXPECT_EQ(joint.torque, 2.5 * j);
    EXPECT_EQ(joint.temperature, 40.0 + j);
  }
  std::array<std::uint8_t, kMaxFrameSize> buffer{};
  ASSERT_EQ(encode(frame, buffer), wire.size());
  EXPECT_TRUE(std::equal(wire.begin(), wire.end(), buffer.begin()));
}

TEST(WireLayout, HeaderDecodesForDispatch) {
  FrameHeader header;
  ASSERT_EQ(decode_header(hand_built_status(), header), FrameStatus::ok);
  EXPECT_EQ(header.type, FrameType::status);
  EXPECT_EQ(header.length, 306);
  EXPECT_EQ(header.sequence, 77u);
  EXPECT_EQ(header.cycle, 123456789u);
}

TEST(WireLayout, SizesMatchTheDocumentedTables) {
  EXPECT_EQ(kHeaderSize, 20u);
  EXPECT_EQ(kCommandFrameSize, 166u);
  EXPECT_EQ(kStatusFrameSize, 306u);
  EXPECT_EQ(kEnumerationRequestSize, 24u);
  EXPECT_EQ(enumeration_response_size(0), 25u);
  EXPECT_EQ(enumeration_response_size(7), 39u);
}

}  // namespace
}  // namespace selfmotion::ppseco
