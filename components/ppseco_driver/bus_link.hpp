// BusLink: the host end of one PPSeCo link, without ports or parameters. It owns the transport
// and the DriverStateMachine and does the I/O half of docs/PPSECO.md, "The driver loop": each
// cycle it ticks the machine, builds and sends the frame the decision names, and feeds every
// received frame (decode, sequence check, LinkCounters) back to the machine.
//
// Per joint it also tracks how old the joint's data is: a status entry's applied_sequence names
// the command frame that joint last applied, and a ring of sent frames turns it into a cycle.
// A joint whose entry answers an older frame than the one the status answers is repeating old
// data (it stopped listening); `effective_cycle` is the oldest joint's cycle, and the driver
// hands that to the machine as a command's state cycle, so the machine's bound K holds for the
// oldest joint too.
//
// Real-time safe: no allocation, no locks, no exceptions after construction. One thread.
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "selfmotion/ppseco/command_builder.hpp"
#include "selfmotion/ppseco/driver_state_machine.hpp"
#include "selfmotion/ppseco/frames.hpp"
#include "selfmotion/ppseco/link_counters.hpp"
#include "selfmotion/ppseco/transport.hpp"

namespace selfmotion::components::ppseco_driver {

inline constexpr std::size_t kJoints = ppseco::kJointCount;

// The newest accepted status frame, with what the driver derived from it.
struct NewestStatus {
  bool valid = false;
  ppseco::StatusFrame frame;
  std::int64_t received_ns = 0;                // CLOCK_MONOTONIC at receipt
  std::uint64_t host_cycle = 0;                // driver cycle during which it was accepted
  std::array<std::uint64_t, kJoints> joint_cycle{};  // cycle each joint's data is from (0: unknown)
  std::uint64_t effective_cycle = 0;           // the oldest joint_cycle
};

// Transport-level trouble the LinkCounters do not cover.
struct TransportCounters {
  std::uint64_t send_errors = 0;     // send() did not return ok
  std::uint64_t receive_errors = 0;  // closed or io_error
  std::uint64_t unexpected_frames = 0;  // valid frames of a host-side type (command, request)
  int last_errno = 0;
};

class BusLink {
 public:
  BusLink(std::unique_ptr<ppseco::Transport> transport, const ppseco::DriverLimits& limits,
          std::uint8_t watchdog_cycles);

  // Power-on state: a fresh machine, no sequence history, no status (the transport stays open).
  void reset() noexcept;

  // Starts the next cycle: tick, build the frame the action names (`setpoint` is read for a
  // torque command), send it.
  ppseco::DriverDecision start_cycle(const ppseco::ControllerSetpoint& setpoint) noexcept;

  // Receives and handles frames until the answer to the current cycle has been accepted or
  // CLOCK_MONOTONIC passes `deadline_ns`; frames already waiting are always handled. Returns
  // whether the answer arrived. Without an answer the cycle counts as a timeout.
  bool await_answer(std::int64_t deadline_ns) noexcept;
  // Handles the frames already waiting, without waiting (at most kMaxFramesPerCall).
  void drain() noexcept;

  // Sends one frame putting every joint in `disable` (power off, brake engaged) outside the
  // machine's cycle: for a clean stop, so the joints' watchdog does not latch a fault.
  void send_disable() noexcept;

  ppseco::DriverStateMachine& machine() noexcept { return machine_; }
  const ppseco::DriverStateMachine& machine() const noexcept { return machine_; }
  const ppseco::LinkCounters& link_counters() const noexcept { return link_; }
  const TransportCounters& transport_counters() const noexcept { return transport_counters_; }
  const NewestStatus& newest() const noexcept { return newest_; }
  // Joints the last enumeration response listed, and how many.
  const ppseco::EnumerationResponse& last_enumeration() const noexcept { return enumeration_; }
  bool answered_this_cycle() const noexcept { return answered_cycle_ == machine_.cycle(); }
  ppseco::FrameStatus last_decode_failure() const noexcept { return last_failure_; }

  static constexpr int kMaxFramesPerCall = 32;  // a flooding peer cannot hold the loop longer

 private:
  struct SentFrame {
    std::uint32_t sequence = 0;
    std::uint64_t cycle = 0;
  };
  static constexpr std::size_t kSentRing = 256;

  // Returns true when the frame was the accepted answer to the current cycle.
  bool handle(std::size_t size) noexcept;
  bool handle_status() noexcept;
  bool handle_enumeration() noexcept;
  void refuse(ppseco::FrameStatus status) noexcept;
  std::uint64_t cycle_of(std::uint32_t sequence) const noexcept;
  void send(std::size_t size) noexcept;

  std::unique_ptr<ppseco::Transport> transport_;
  ppseco::DriverLimits limits_;
  std::uint8_t watchdog_cycles_;
  ppseco::DriverStateMachine machine_;
  ppseco::SequenceTracker tracker_;
  ppseco::LinkCounters link_;
  TransportCounters transport_counters_;
  std::uint32_t next_sequence_ = 1;
  std::array<SentFrame, kSentRing> sent_{};
  NewestStatus newest_;
  ppseco::EnumerationResponse enumeration_;
  ppseco::FrameStatus last_failure_ = ppseco::FrameStatus::ok;
  std::uint64_t answered_cycle_ = 0;
  std::array<std::uint8_t, 2 * ppseco::kMaxFrameSize> rx_{};
  std::array<std::uint8_t, ppseco::kMaxFrameSize> tx_{};
  ppseco::StatusFrame status_scratch_;
  ppseco::EnumerationResponse response_scratch_;
};

}  // namespace selfmotion::components::ppseco_driver
