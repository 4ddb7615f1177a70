// Every decoder refusal, each provoked by exactly one defect (edits are resealed with the
// test's own CRC so that only the intended field is wrong).
#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <vector>

#include "sample_frames.hpp"
#include "selfmotion/ppseco/codec.hpp"
#include "wire_oracle.hpp"

namespace selfmotion::ppseco {
namespace {

using test::put_f64;
using test::put_u16;
using test::reseal;

template <typename Frame>
std::vector<std::uint8_t> wire_of(const Frame& frame) {
  std::array<std::uint8_t, kMaxFrameSize> buffer{};
  const std::size_t size = encode(frame, buffer);
  return {buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(size)};
}

// One valid frame of each type, and a decoder call by type.
struct Sample {
  FrameType type;
  std::vector<std::uint8_t> wire;
};

std::vector<Sample> samples() {
  test::FrameSampler sampler(99);
  EnumerationResponse response = sampler.enumeration_response();
  response.joint_count = 7;
  for (std::uint8_t i = 0; i < 7; ++i) response.joints[i].joint_id = i + 1;
  return {{FrameType::command, wire_of(sampler.command())},
          {FrameType::status, wire_of(sampler.status())},
          {FrameType::enumeration_request, wire_of(EnumerationRequest{5, 6})},
          {FrameType::enumeration_response, wire_of(response)}};
}

FrameStatus decode_as(FrameType type, std::span<const std::uint8_t> bytes) {
  switch (type) {
    case FrameType::command: {
      CommandFrame f;
      return decode(bytes, f);
    }
    case FrameType::status: {
      StatusFrame f;
      return decode(bytes, f);
    }
    case FrameType::enumeration_request: {
      EnumerationRequest f;
      return decode(bytes, f);
    }
    case FrameType::enumeration_response: {
      EnumerationResponse f;
      return decode(bytes, f);
    }
  }
  return FrameStatus::ok;
}

TEST(DecodeErrors, SamplesAreValid) {
  for (const Sample& s : samples()) {
    ASSERT_FALSE(s.wire.empty());
    EXPECT_EQ(decode_as(s.type, s.wire), FrameStatus::ok);
  }
}

TEST(DecodeErrors, EveryTruncationIsTooShort) {
  for (const Sample& s : samples()) {
    for (std::size_t length = 0; length < s.wire.size(); ++length) {
      EXPECT_EQ(decode_as(s.type, std::span(s.wire).first(length)), FrameStatus::too_short)
          << "type " << int(s.type) << " length " << length;
    }
  }
}

TEST(DecodeErrors, TrailingBytesAreBadLength) {
  for (Sample s : samples()) {
    s.wire.push_back(0);
    EXPECT_EQ(decode_as(s.type, s.wire), FrameStatus::bad_length);
  }
}

// What flipping a bit must give: the magic, version and length are judged before the CRC
// (so a frame of another protocol or version is named as such), everything else by the CRC.
FrameStatus expected_after_flip(const std::vector<std::uint8_t>& flipped, std::size_t byte) {
  if (byte < 4) return FrameStatus::bad_magic;
  if (byte == 4) return FrameStatus::bad_version;
  if (byte == 6 || byte == 7) {
    const std::size_t length = flipped[6] | (flipped[7] << 8);
    if (length < kMinFrameSize || length > kMaxFrameSize) return FrameStatus::bad_length;
    return length > flipped.size() ? FrameStatus::too_short : FrameStatus::bad_length;
  }
  return FrameStatus::bad_crc;
}

TEST(DecodeErrors, EveryFlippedBitIsCaught) {
  for (const Sample& s : samples()) {
    for (std::size_t byte = 0; byte < s.wire.size(); ++byte) {
      for (int bit = 0; bit < 8; ++bit) {
        std::vector<std::uint8_t> flipped = s.wire;
        flipped[byte] ^= static_cast<std::uint8_t>(1u << bit);
        EXPECT_EQ(decode_as(s.type, flipped), expected_after_flip(flipped, byte))
            << "type " << int(s.type) << " byte " << byte << " bit " << bit;
      }
    }
  }
}

TEST(DecodeErrors, WrongMagicVersionAndTypeAreNamed) {
  for (const Sample& s : samples()) {
    std::vector<std::uint8_t> wire = s.wire;
    wire[3] = 'D';
    reseal(wire);
    EXPECT_EQ(decode_as(s.type, wire), FrameStatus::bad_magic);
    for (const std::uint8_t version : {0, 2, 255}) {
      wire = s.wire;
      wire[4] = version;
      reseal(wire);
      EXPECT_EQ(decode_as(s.type, wire), FrameStatus::bad_version);
    }
    for (const std::uint8_t type : {0, 5, 255}) {
      wire = s.wire;
      wire[5] = type;
      reseal(wire);
      EXPECT_EQ(decode_as(s.type, wire), FrameStatus::bad_frame_type);
      FrameHeader header;
      EXPECT_EQ(decode_header(wire, header), FrameStatus::bad_frame_type);
    }
  }
}

TEST(DecodeErrors, AFrameOfAnotherTypeIsRefused) {
  const std::vector<Sample> all = samples();
  for (const Sample& s : all) {
    for (const Sample& other : all) {
      if (other.type != s.type) {
        EXPECT_EQ(decode_as(s.type, other.wire), FrameStatus::bad_frame_type);
      }
    }
  }
}

TEST(DecodeErrors, LengthFieldMustMatchBytesAndType) {
  for (const Sample& s : samples()) {
    for (const std::size_t length :
         {std::size_t{0}, kMinFrameSize - 1, kMaxFrameSize + 1, std::size_t{0xFFFF}}) {
      std::vector<std::uint8_t> wire = s.wire;
      put_u16(wire, 6, static_cast<std::uint16_t>(length));
      reseal(wire);
      EXPECT_EQ(decode_as(s.type, wire), FrameStatus::bad_length) << "length " << length;
    }
    std::vector<std::uint8_t> wire = s.wire;
    put_u16(wire, 6, static_cast<std::uint16_t>(wire.size() + 1));
    reseal(wire);
    const bool beyond_any_frame = wire.size() + 1 > kMaxFrameSize;  // the status frame
    EXPECT_EQ(decode_as(s.type, wire),
              beyond_any_frame ? FrameStatus::bad_length : FrameStatus::too_short);
  }
  // A well-sealed status-sized frame that calls itself a command frame.
  std::vector<std::uint8_t> wire = samples()[1].wire;
  wire[5] = static_cast<std::uint8_t>(FrameType::command);
  reseal(wire);
  EXPECT_EQ(decode_as(FrameType::command, wire), FrameStatus::bad_length);
}

TEST(DecodeErrors, JointCountMustBeSeven) {
  for (const std::size_t index : {0, 1}) {
    const Sample s = samples()[index];
    for (const std::uint8_t count : {0, 6, 8, 255}) {
      std::vector<std::uint8_t> wire = s.wire;
      wire[20] = count;
      reseal(wire);
      EXPECT_EQ(decode_as(s.type, wire), FrameStatus::bad_joint_count);
    }
  }
}

TEST(DecodeErrors, EnumerationResponseCountAndIds) {
  std::vector<std::uint8_t> eight = test::FrameBytes()
                                        .header(4, enumeration_response_size(8), 1, 1)
                                        .u8(8)
                                        .u16(0x0101)
                                        .u16(0x0102)
                                        .u16(0x0103)
                                        .u16(0x0104)
                                        .u16(0x0105)
                                        .u16(0x0106)
                                        .u16(0x0107)
                                        .u16(0x0108)
                                        .sealed();
  EXPECT_EQ(decode_as(FrameType::enumeration_response, eight), FrameStatus::bad_joint_count);

  const std::vector<std::uint8_t> no_count_byte = test::FrameBytes().header(4, 24, 1, 1).sealed();
  EXPECT_EQ(decode_as(FrameType::enumeration_response, no_count_byte), FrameStatus::bad_length);

  const std::vector<std::uint8_t> count_disagrees =
      test::FrameBytes().header(4, 27, 1, 1).u8(2).u16(0x0001).sealed();
  EXPECT_EQ(decode_as(FrameType::enumeration_response, count_disagrees), FrameStatus::bad_length);

  for (const std::uint8_t bad_id : {0, 8, 3}) {  // out of range, out of range, duplicate of 3
    const std::vector<std::uint8_t> wire = test::FrameBytes()
                                               .header(4, enumeration_response_size(2), 1, 1)
                                               .u8(2)
                                               .u8(3)
                                               .u8(0)
                                               .u8(bad_id)
                                               .u8(0)
                                               .sealed();
    EXPECT_EQ(decode_as(FrameType::enumeration_response, wire), FrameStatus::bad_joint_id)
        << "id " << int(bad_id);
  }
  const std::vector<std::uint8_t> empty = test::FrameBytes().header(4, 25, 1, 1).u8(0).sealed();
  EXPECT_EQ(decode_as(FrameType::enumeration_response, empty), FrameStatus::ok);
}

// Offsets from docs/PPSECO.md: entries start at 22; command entries are 20 bytes, status 40.
constexpr std::size_t kEntries = 22;

TEST(DecodeErrors, JointIdsMustBeOneToSevenInOrder) {
  for (const std::size_t index : {0, 1}) {
    const Sample s = samples()[index];
    const std::size_t stride = s.type == FrameType::command ? 20 : 40;
    for (std::size_t joint = 0; joint < kJointCount; ++joint) {
      for (const std::uint8_t id : {0, 8, 255}) {
        std::vector<std::uint8_t> wire = s.wire;
        wire[kEntries + joint * stride] = id;
        reseal(wire);
        EXPECT_EQ(decode_as(s.type, wire), FrameStatus::bad_joint_id);
      }
      std::vector<std::uint8_t> wire = s.wire;
      wire[kEntries + joint * stride] = static_cast<std::uint8_t>(joint == 0 ? 2 : joint);
      reseal(wire);
      EXPECT_EQ(decode_as(s.type, wire), FrameStatus::bad_joint_id);
    }
  }
}

TEST(DecodeErrors, UnknownModeStateFlagsAndWatchdog) {
  const std::vector<Sample> all = samples();
  std::vector<std::uint8_t> wire = all[0].wire;
  wire[kEntries + 2 * 20 + 1] = 4;
  reseal(wire);
  EXPECT_EQ(decode_as(FrameType::command, wire), FrameStatus::bad_mode);

  wire = all[0].wire;
  put_u16(wire, kEntries + 5 * 20 + 2, 0x0008);
  reseal(wire);
  EXPECT_EQ(decode_as(FrameType::command, wire), FrameStatus::bad_flags);

  wire = all[1].wire;
  wire[kEntries + 3 * 40 + 1] = 5;
  reseal(wire);
  EXPECT_EQ(decode_as(FrameType::status, wire), FrameStatus::bad_servo_state);

  wire = all[1].wire;
  put_u16(wire, kEntries + 6 * 40 + 2, 0x0100);
  reseal(wire);
  EXPECT_EQ(decode_as(FrameType::status, wire), FrameStatus::bad_flags);

  for (const std::size_t index : {0, 1}) {
    wire = all[index].wire;
    wire[21] = 0;
    reseal(wire);
    EXPECT_EQ(decode_as(all[index].type, wire), FrameStatus::bad_watchdog);
  }
}

TEST(DecodeErrors, NonFiniteValuesAreRefusedInEveryField) {
  const std::array<double, 4> non_finite{
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::signaling_NaN(),
      std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  const std::vector<Sample> all = samples();
  struct Field {
    std::size_t sample, stride, offset;
  };
  const std::array<Field, 6> fields{{{0, 20, 4},
                                     {0, 20, 12},  // torque, position
                                     {1, 40, 8},
                                     {1, 40, 16},
                                     {1, 40, 24},
                                     {1, 40, 32}}};  // q .. temperature
  for (const Field& field : fields) {
    for (std::size_t joint = 0; joint < kJointCount; ++joint) {
      for (const double value : non_finite) {
        std::vector<std::uint8_t> wire = all[field.sample].wire;
        put_f64(wire, kEntries + joint * field.stride + field.offset, value);
        reseal(wire);
        EXPECT_EQ(decode_as(all[field.sample].type, wire), FrameStatus::non_finite_value)
            << "offset " << field.offset << " joint " << joint;
      }
    }
  }
}

TEST(DecodeErrors, OutputIsUntouchedOnError) {
  std::vector<std::uint8_t> wire = samples()[1].wire;
  wire[100] ^= 1;
  StatusFrame out;
  out.sequence = 0xDEADBEEF;
  out.joints[3].q = 42.0;
  ASSERT_EQ(decode(wire, out), FrameStatus::bad_crc);
  EXPECT_EQ(out.sequence, 0xDEADBEEFu);
  EXPECT_EQ(out.joints[3].q, 42.0);
}

TEST(Encode, RefusesASmallBufferWithoutWriting) {
  test::FrameSampler sampler(5);
  std::array<std::uint8_t, kStatusFrameSize - 1> small{};
  EXPECT_EQ(encode(sampler.status(), small), 0u);
  EXPECT_EQ(encode(sampler.command(), std::span(small).first(kCommandFrameSize - 1)), 0u);
  EXPECT_EQ(encode(EnumerationRequest{}, std::span(small).first(kEnumerationRequestSize - 1)), 0u);
  EnumerationResponse response;
  response.joint_count = 1;
  response.joints[0].joint_id = 1;
  EXPECT_EQ(encode(response, std::span(small).first(enumeration_response_size(1) - 1)), 0u);
  EXPECT_TRUE(std::all_of(small.begin(), small.end(), [](std::uint8_t b) { return b == 0; }));
}

TEST(Encode, RefusesWhatTheDecoderWouldRefuse) {
  test::FrameSampler sampler(6);
  std::array<std::uint8_t, kMaxFrameSize> buffer{};
  CommandFrame command = sampler.command();
  command.joints[2].torque = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(check(command), FrameStatus::non_finite_value);
  EXPECT_EQ(encode(command, buffer), 0u);
  command = sampler.command();
  command.watchdog_cycles = 0;
  EXPECT_EQ(encode(command, buffer), 0u);
  StatusFrame status = sampler.status();
  status.joints[6].joint_id = 6;
  EXPECT_EQ(check(status), FrameStatus::bad_joint_id);
  EXPECT_EQ(encode(status, buffer), 0u);
  EnumerationResponse response;
  response.joint_count = 8;
  EXPECT_EQ(check(response), FrameStatus::bad_joint_count);
  EXPECT_EQ(encode(response, buffer), 0u);
}

TEST(FrameStatusNames, AreDistinct) {
  EXPECT_STREQ(to_string(FrameStatus::bad_crc), "bad_crc");
  EXPECT_STREQ(to_string(FrameStatus::non_finite_value), "non_finite_value");
  EXPECT_STREQ(to_string(static_cast<FrameStatus>(200)), "unknown");
}

}  // namespace
}  // namespace selfmotion::ppseco
