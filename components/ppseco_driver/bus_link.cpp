#include "bus_link.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <span>

#include "selfmotion/ppseco/codec.hpp"
#include "selfmotion/runtime/clock.hpp"

namespace selfmotion::components::ppseco_driver {
namespace {

}  // namespace

BusLink::BusLink(std::unique_ptr<ppseco::Transport> transport, const ppseco::DriverLimits& limits,
                 std::uint8_t watchdog_cycles)
    : transport_(std::move(transport)), limits_(limits), watchdog_cycles_(watchdog_cycles), machine_(limits) {}

void BusLink::reset() noexcept {
  machine_ = ppseco::DriverStateMachine(limits_);  // limits were checked at construction: no throw
  tracker_.reset();
  link_ = {};
  transport_counters_ = {};
  sent_.fill({});  // the new machine counts cycles from 1 again
  newest_ = {};
  enumeration_ = {};
  last_failure_ = ppseco::FrameStatus::ok;
  answered_cycle_ = 0;
}

ppseco::DriverDecision BusLink::start_cycle(const ppseco::ControllerSetpoint& setpoint) noexcept {
  const ppseco::DriverDecision d = machine_.cycle_tick();
  const std::uint32_t sequence = next_sequence_++;
  std::size_t size = 0;
  if (d.action == ppseco::DriverAction::send_enumeration_request) {
    size = ppseco::encode(ppseco::EnumerationRequest{sequence, d.cycle}, tx_);
  } else {
    ppseco::CommandFrame frame;
    ppseco::build_command_frame(d.action, setpoint, {sequence, d.cycle, watchdog_cycles_}, frame);
    size = ppseco::encode(frame, tx_);
    sent_[sequence % kSentRing] = {sequence, d.cycle};
  }
  send(size);
  return d;
}

void BusLink::send(std::size_t size) noexcept {
  // encode() refuses only frames that would not decode; the setpoint was checked before.
  if (size == 0) {
    ++transport_counters_.send_errors;
    return;
  }
  const ppseco::SendResult r = transport_->send(std::span<const std::uint8_t>(tx_.data(), size));
  if (r.status != ppseco::TransportStatus::ok) {
    ++transport_counters_.send_errors;
    transport_counters_.last_errno = r.errno_value;
  }
}

void BusLink::send_disable() noexcept {
  ppseco::CommandFrame frame;
  frame.sequence = next_sequence_++;
  frame.cycle = machine_.cycle() + 1;
  frame.watchdog_cycles = watchdog_cycles_;
  for (std::size_t i = 0; i < kJoints; ++i) {
    frame.joints[i].joint_id = static_cast<std::uint8_t>(i + 1);
    frame.joints[i].mode = ppseco::JointMode::disable;
  }
  send(ppseco::encode(frame, tx_));
}

bool BusLink::await_answer(std::int64_t deadline_ns) noexcept {
  for (int i = 0; i < kMaxFramesPerCall; ++i) {
    const std::int64_t remaining_ns = std::max<std::int64_t>(0, deadline_ns - monotonic_ns());
    const ppseco::ReceiveResult r = transport_->receive(rx_, std::chrono::microseconds(remaining_ns / 1000));
    if (r.status == ppseco::TransportStatus::timeout || r.status == ppseco::TransportStatus::would_block) break;
    if (r.status == ppseco::TransportStatus::truncated) {
      refuse(ppseco::FrameStatus::bad_length);
      continue;
    }
    if (r.status != ppseco::TransportStatus::ok) {
      ++transport_counters_.receive_errors;
      transport_counters_.last_errno = r.errno_value;
      break;
    }
    if (handle(r.size)) return true;
  }
  link_.count_timeout();
  return false;
}

void BusLink::drain() noexcept {
  for (int i = 0; i < kMaxFramesPerCall; ++i) {
    const ppseco::ReceiveResult r = transport_->receive(rx_, std::chrono::microseconds(0));
    if (r.status == ppseco::TransportStatus::ok) {
      handle(r.size);
    } else if (r.status == ppseco::TransportStatus::truncated) {
      refuse(ppseco::FrameStatus::bad_length);
    } else {
      if (r.status == ppseco::TransportStatus::closed || r.status == ppseco::TransportStatus::io_error) {
        ++transport_counters_.receive_errors;
        transport_counters_.last_errno = r.errno_value;
      }
      return;
    }
  }
}

void BusLink::refuse(ppseco::FrameStatus status) noexcept {
  link_.count_decode(status);
  last_failure_ = status;
  machine_.status_frame_bad();
}

bool BusLink::handle(std::size_t size) noexcept {
  const std::span<const std::uint8_t> bytes(rx_.data(), size);
  ppseco::FrameHeader header;
  if (const ppseco::FrameStatus s = ppseco::decode_header(bytes, header); s != ppseco::FrameStatus::ok) {
    refuse(s);
    return false;
  }
  ppseco::FrameStatus s = ppseco::FrameStatus::bad_frame_type;
  if (header.type == ppseco::FrameType::status) {
    s = ppseco::decode(bytes, status_scratch_);
  } else if (header.type == ppseco::FrameType::enumeration_response) {
    s = ppseco::decode(bytes, response_scratch_);
  } else {
    // A command or request frame can only be our own echo or a misconfigured peer.
    ++transport_counters_.unexpected_frames;
    refuse(s);
    return false;
  }
  if (s != ppseco::FrameStatus::ok) {
    refuse(s);
    return false;
  }
  if (!link_.count_sequence(tracker_.observe(header.sequence))) {
    machine_.status_frame_bad();
    return false;
  }
  return header.type == ppseco::FrameType::status ? handle_status() : handle_enumeration();
}

bool BusLink::handle_status() noexcept {
  const ppseco::StatusFrame& f = status_scratch_;
  // The machine refuses a status that is not newer than the newest or answers a future cycle;
  // its counter is the only place that says so.
  const std::uint64_t refused_before = machine_.counters().refused_status_frames;
  const std::uint64_t bad_before = machine_.counters().bad_frames;
  machine_.status_frame_ok(f);
  if (machine_.counters().refused_status_frames != refused_before || machine_.counters().bad_frames != bad_before) {
    return false;
  }
  std::uint64_t oldest = f.cycle;
  for (std::size_t i = 0; i < kJoints; ++i) {
    const std::uint32_t applied = f.joints[i].applied_sequence;
    std::uint64_t c = cycle_of(applied);
    // A joint silent for longer than the ring remembers keeps the cycle it last had.
    if (c == 0 && newest_.valid && newest_.frame.joints[i].applied_sequence == applied) c = newest_.joint_cycle[i];
    newest_.joint_cycle[i] = std::min(f.cycle, c);
    oldest = std::min(oldest, newest_.joint_cycle[i]);
  }
  newest_.valid = true;
  newest_.frame = f;
  newest_.received_ns = monotonic_ns();
  newest_.host_cycle = machine_.cycle();
  newest_.effective_cycle = oldest;
  if (f.cycle != machine_.cycle()) return false;
  answered_cycle_ = f.cycle;
  return true;
}

bool BusLink::handle_enumeration() noexcept {
  const ppseco::EnumerationResponse& r = response_scratch_;
  const std::uint64_t bad_before = machine_.counters().bad_frames;
  machine_.enumeration_response_ok(r);
  if (machine_.counters().bad_frames != bad_before) return false;
  enumeration_ = r;
  if (r.cycle != machine_.cycle()) return false;
  answered_cycle_ = r.cycle;
  return true;
}

std::uint64_t BusLink::cycle_of(std::uint32_t sequence) const noexcept {
  const SentFrame& s = sent_[sequence % kSentRing];
  return s.sequence == sequence ? s.cycle : 0;  // older than the ring, or never sent: unknown
}

}  // namespace selfmotion::components::ppseco_driver
