// Random valid frames of every type survive encode -> decode bit for bit, and re-encoding the
// decoded frame reproduces the exact bytes.
#include <gtest/gtest.h>

#include <array>

#include "sample_frames.hpp"
#include "selfmotion/ppseco/codec.hpp"

namespace selfmotion::ppseco {
namespace {

using test::same_bits;

constexpr int kSamples = 2000;

template <typename Frame>
void expect_reencodes_to(const Frame& decoded, std::span<const std::uint8_t> wire) {
  std::array<std::uint8_t, kMaxFrameSize> again{};
  ASSERT_EQ(encode(decoded, again), wire.size());
  EXPECT_TRUE(std::equal(wire.begin(), wire.end(), again.begin()));
}

TEST(RoundTrip, CommandFramesAreBitExact) {
  test::FrameSampler sampler(1);
  for (int n = 0; n < kSamples; ++n) {
    const CommandFrame sent = sampler.command();
    std::array<std::uint8_t, kMaxFrameSize> buffer{};
    const std::size_t size = encode(sent, buffer);
    ASSERT_EQ(size, kCommandFrameSize);
    CommandFrame received;
    ASSERT_EQ(decode(std::span(buffer).first(size), received), FrameStatus::ok);
    EXPECT_EQ(received.sequence, sent.sequence);
    EXPECT_EQ(received.cycle, sent.cycle);
    EXPECT_EQ(received.watchdog_cycles, sent.watchdog_cycles);
    for (std::size_t i = 0; i < kJointCount; ++i) {
      EXPECT_EQ(received.joints[i].joint_id, sent.joints[i].joint_id);
      EXPECT_EQ(received.joints[i].mode, sent.joints[i].mode);
      EXPECT_EQ(received.joints[i].flags, sent.joints[i].flags);
      EXPECT_TRUE(same_bits(received.joints[i].torque, sent.joints[i].torque));
      EXPECT_TRUE(same_bits(received.joints[i].position, sent.joints[i].position));
    }
    expect_reencodes_to(received, std::span(buffer).first(size));
  }
}

TEST(RoundTrip, StatusFramesAreBitExact) {
  test::FrameSampler sampler(2);
  for (int n = 0; n < kSamples; ++n) {
    const StatusFrame sent = sampler.status();
    std::array<std::uint8_t, kMaxFrameSize> buffer{};
    const std::size_t size = encode(sent, buffer);
    ASSERT_EQ(size, kStatusFrameSize);
    StatusFrame received;
    ASSERT_EQ(decode(std::span(buffer).first(size), received), FrameStatus::ok);
    EXPECT_EQ(received.sequence, sent.sequence);
    EXPECT_EQ(received.cycle, sent.cycle);
    EXPECT_EQ(received.watchdog_cycles, sent.watchdog_cycles);
    for (std::size_t i = 0; i < kJointCount; ++i) {
      const JointStatus& a = received.joints[i];
      const JointStatus& b = sent.joints[i];
      EXPECT_EQ(a.joint_id, b.joint_id);
      EXPECT_EQ(a.state, b.state);
      EXPECT_EQ(a.faults, b.faults);
      EXPECT_EQ(a.applied_sequence, b.applied_sequence);
      EXPECT_TRUE(same_bits(a.q, b.q));
      EXPECT_TRUE(same_bits(a.q_dot, b.q_dot));
      EXPECT_TRUE(same_bits(a.torque, b.torque));
      EXPECT_TRUE(same_bits(a.temperature, b.temperature));
    }
    expect_reencodes_to(received, std::span(buffer).first(size));
  }
}

TEST(RoundTrip, EnumerationRequestsAreBitExact) {
  test::FrameSampler sampler(3);
  for (int n = 0; n < kSamples; ++n) {
    const EnumerationRequest sent{static_cast<std::uint32_t>(sampler.bits(32)), sampler.bits(64)};
    std::array<std::uint8_t, kMaxFrameSize> buffer{};
    const std::size_t size = encode(sent, buffer);
    ASSERT_EQ(size, kEnumerationRequestSize);
    EnumerationRequest received;
    ASSERT_EQ(decode(std::span(buffer).first(size), received), FrameStatus::ok);
    EXPECT_EQ(received.sequence, sent.sequence);
    EXPECT_EQ(received.cycle, sent.cycle);
    expect_reencodes_to(received, std::span(buffer).first(size));
  }
}

TEST(RoundTrip, EnumerationResponsesAreBitExact) {
  test::FrameSampler sampler(4);
  for (int n = 0; n < kSamples; ++n) {
    const EnumerationResponse sent = sampler.enumeration_response();
    std::array<std::uint8_t, kMaxFrameSize> buffer{};
    const std::size_t size = encode(sent, buffer);
    ASSERT_EQ(size, enumeration_response_size(sent.joint_count));
    EnumerationResponse received;
    ASSERT_EQ(decode(std::span(buffer).first(size), received), FrameStatus::ok);
    EXPECT_EQ(received.sequence, sent.sequence);
    EXPECT_EQ(received.cycle, sent.cycle);
    ASSERT_EQ(received.joint_count, sent.joint_count);
    for (std::size_t i = 0; i < sent.joint_count; ++i) {
      EXPECT_EQ(received.joints[i].joint_id, sent.joints[i].joint_id);
      EXPECT_EQ(received.joints[i].firmware_version, sent.joints[i].firmware_version);
    }
    expect_reencodes_to(received, std::span(buffer).first(size));
  }
}

}  // namespace
}  // namespace selfmotion::ppseco
