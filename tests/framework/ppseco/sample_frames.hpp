// Frames for the tests: random valid ones (finite values drawn from all bit patterns, so
// subnormals, -0.0 and extremes are covered) and bit-exact comparison of decoded values.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>

#include "printers.hpp"
#include "selfmotion/ppseco/frames.hpp"

namespace selfmotion::ppseco::test {

class FrameSampler {
 public:
  explicit FrameSampler(std::uint64_t seed) : rng_(seed) {}

  double finite_double() {
    for (;;) {
      const double value = std::bit_cast<double>(rng_());
      if (std::isfinite(value)) return value;
    }
  }
  std::uint64_t bits(int count) { return rng_() >> (64 - count); }

  CommandFrame command() {
    CommandFrame frame;
    frame.sequence = static_cast<std::uint32_t>(bits(32));
    frame.cycle = rng_();
    frame.watchdog_cycles = static_cast<std::uint8_t>(1 + bits(8) % 255);
    for (std::size_t i = 0; i < kJointCount; ++i) {
      JointCommand& joint = frame.joints[i];
      joint.joint_id = static_cast<std::uint8_t>(i + 1);
      joint.mode = static_cast<JointMode>(bits(2));
      joint.flags = static_cast<std::uint16_t>(bits(3));
      joint.torque = finite_double();
      joint.position = finite_double();
    }
    return frame;
  }

  StatusFrame status() {
    StatusFrame frame;
    frame.sequence = static_cast<std::uint32_t>(bits(32));
    frame.cycle = rng_();
    frame.watchdog_cycles = static_cast<std::uint8_t>(1 + bits(8) % 255);
    for (std::size_t i = 0; i < kJointCount; ++i) {
      JointStatus& joint = frame.joints[i];
      joint.joint_id = static_cast<std::uint8_t>(i + 1);
      joint.state = static_cast<ServoState>(bits(8) % 5);
      joint.faults = static_cast<std::uint16_t>(bits(8));
      joint.applied_sequence = static_cast<std::uint32_t>(bits(32));
      joint.q = finite_double();
      joint.q_dot = finite_double();
      joint.torque = finite_double();
      joint.temperature = finite_double();
    }
    return frame;
  }

  EnumerationResponse enumeration_response() {
    EnumerationResponse frame;
    frame.sequence = static_cast<std::uint32_t>(bits(32));
    frame.cycle = rng_();
    frame.joint_count = static_cast<std::uint8_t>(bits(8) % (kJointCount + 1));
    std::array<std::uint8_t, kJointCount> ids{1, 2, 3, 4, 5, 6, 7};
    std::shuffle(ids.begin(), ids.end(), rng_);
    for (std::size_t i = 0; i < frame.joint_count; ++i) {
      frame.joints[i] = {ids[i], static_cast<std::uint8_t>(bits(8))};
    }
    return frame;
  }

 private:
  std::mt19937_64 rng_;
};

inline bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

}  // namespace selfmotion::ppseco::test
