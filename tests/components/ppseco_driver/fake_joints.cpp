#include "fake_joints.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <span>

#include "selfmotion/ppseco/codec.hpp"
#include "selfmotion/ppseco/udp_transport.hpp"

namespace selfmotion::testing {

using namespace selfmotion::ppseco;

FakeJoints::FakeJoints(const FakeJointsOptions& options)
    : FakeJoints(options, std::make_unique<UdpTransport>(UdpTransportConfig{{"127.0.0.1", 0}, {"127.0.0.1", 1}})) {}

FakeJoints::FakeJoints(const FakeJointsOptions& options, std::unique_ptr<Transport> transport)
    : options_(options), transport_(std::move(transport)), rng_(options.seed), command_drop_(options.command_drop), status_drop_(options.status_drop) {
  if (auto* udp = dynamic_cast<UdpTransport*>(transport_.get())) port_ = udp->local_port();
}

FakeJoints::~FakeJoints() { stop(); }

void FakeJoints::connect(std::uint16_t driver_port) {
  static_cast<UdpTransport&>(*transport_).set_peer({"127.0.0.1", driver_port});
}

void FakeJoints::start() {
  running_ = true;
  thread_ = std::thread([this] { run(); });
}

void FakeJoints::stop() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

void FakeJoints::set_silent(int joint) {
  std::lock_guard<std::mutex> lock(mutex_);
  silent_ = joint;
}

void FakeJoints::set_drops(double command_drop, double status_drop) {
  std::lock_guard<std::mutex> lock(mutex_);
  command_drop_ = command_drop;
  status_drop_ = status_drop;
}

void FakeJoints::inject_fault(int joint, std::uint16_t faults) {
  std::lock_guard<std::mutex> lock(mutex_);
  Joint& j = joints_[static_cast<std::size_t>(joint - 1)];
  j.state = ServoState::fault;
  j.faults = faults;
  j.torque = 0.0;
}

std::vector<ReceivedCommand> FakeJoints::commands() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return commands_;
}

bool FakeJoints::chance(double p) { return p > 0 && std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < p; }

void FakeJoints::run() {
  std::array<std::uint8_t, 2 * kMaxFrameSize> buffer{};
  while (running_) {
    const ReceiveResult r = transport_->receive(buffer, std::chrono::milliseconds(20));
    if (r.status == TransportStatus::ok) handle(buffer.data(), r.size);
  }
}

void FakeJoints::handle(const std::uint8_t* bytes, std::size_t size) {
  const std::span<const std::uint8_t> frame(bytes, size);
  FrameHeader header;
  if (decode_header(frame, header) != FrameStatus::ok) return;  // invalid frames are ignored entirely
  std::lock_guard<std::mutex> lock(mutex_);
  if (header.type == FrameType::enumeration_request) {
    EnumerationRequest request;
    if (decode(frame, request) != FrameStatus::ok) return;
    ++enumeration_requests_;
    answer_enumeration(request.cycle);
  } else if (header.type == FrameType::command) {
    CommandFrame command;
    if (decode(frame, command) != FrameStatus::ok) return;
    last_was_power_down_ = std::all_of(command.joints.begin(), command.joints.end(),
                                       [](const JointCommand& j) { return j.mode == JointMode::disable; });
    last_frame_drops_ = 0;
    if (chance(command_drop_)) {
      ++commands_dropped_;
      ++last_frame_drops_;
      return;
    }
    commands_.push_back({command, newest_status_sent_});
    apply(command);
    answer_status(command.cycle);
  }
}

void FakeJoints::apply(const CommandFrame& frame) {
  ++applied_commands_;
  if (options_.silent_joint != 0 && applied_commands_ == options_.silent_after_commands + 1) silent_ = options_.silent_joint;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    if (silent_ == static_cast<int>(i) + 1) continue;  // it no longer hears anything
    Joint& j = joints_[i];
    const JointCommand& c = frame.joints[i];
    j.applied_sequence = frame.sequence;
    j.applied_cycle = frame.cycle;
    if (j.state == ServoState::fault) {
      if (c.flags & command_flags::kClearFault) {
        j.state = ServoState::disabled;
        j.faults = 0;
      }
      continue;
    }
    if (c.mode == JointMode::disable) {
      j.state = ServoState::disabled;
      continue;
    }
    if (j.state == ServoState::disabled && !(c.flags & command_flags::kEnable)) continue;
    j.torque = c.mode == JointMode::torque ? c.torque : 0.0;
    switch (c.mode) {
      case JointMode::brake: j.state = ServoState::braked; break;
      case JointMode::torque: j.state = ServoState::torque; break;
      case JointMode::position_hold: j.state = ServoState::holding; break;
      case JointMode::disable: break;
    }
  }
}

void FakeJoints::answer_status(std::uint64_t cycle) {
  StatusFrame status;
  status.sequence = sequence_++;
  status.cycle = cycle;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const Joint& j = joints_[i];
    JointStatus& e = status.joints[i];
    e.joint_id = static_cast<std::uint8_t>(i + 1);
    e.state = j.state;
    e.faults = j.faults;
    e.applied_sequence = j.applied_sequence;
    e.q = q_of(i, j.applied_cycle);
    e.torque = j.torque;
    e.temperature = 35.0;
  }
  std::array<std::uint8_t, kMaxFrameSize> wire{};
  const std::size_t size = encode(status, wire);
  newest_status_sent_ = cycle;
  ++statuses_sent_;
  if (chance(status_drop_)) {
    ++statuses_dropped_;
    ++last_frame_drops_;
    return;
  }
  if (chance(options_.status_corrupt)) {
    // q of joint 1 (entry 0 at 22, q at +8) replaced, the CRC left as it was.
    const double bad = kCorruptedQ;
    std::uint64_t bits;
    std::memcpy(&bits, &bad, sizeof bits);
    for (int b = 0; b < 8; ++b) wire[30 + b] = static_cast<std::uint8_t>(bits >> (8 * b));
    ++statuses_corrupted_;
  }
  transport_->send(std::span<const std::uint8_t>(wire.data(), size));
}

void FakeJoints::answer_enumeration(std::uint64_t cycle) {
  EnumerationResponse response;
  response.sequence = sequence_++;
  response.cycle = cycle;
  response.joint_count = static_cast<std::uint8_t>(options_.enumerated_joints);
  for (int i = 0; i < options_.enumerated_joints; ++i) {
    response.joints[static_cast<std::size_t>(i)] = {static_cast<std::uint8_t>(i + 1), 0x11};
  }
  std::array<std::uint8_t, kMaxFrameSize> wire{};
  const std::size_t size = encode(response, wire);
  transport_->send(std::span<const std::uint8_t>(wire.data(), size));
}

}  // namespace selfmotion::testing
