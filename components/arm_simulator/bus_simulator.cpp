#include "bus_simulator.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "selfmotion/ppseco/codec.hpp"
#include "selfmotion/runtime/clock.hpp"

namespace selfmotion::sim {
namespace {

constexpr std::uint8_t kFirmwareVersion = 1;

std::uint64_t load(const std::atomic<std::uint64_t>& a) noexcept { return a.load(std::memory_order_relaxed); }

}  // namespace

BusSimulator::BusSimulator(ArmPlant& plant, JointSide& joints, ppseco::Transport& transport,
                           const FaultInjection& faults, Clocking clocking)
    : plant_(plant), joints_(joints), transport_(transport), faults_(faults), clocking_(clocking), rng_(faults.seed) {}

void BusSimulator::reset(const Vector7& q0) noexcept {
  plant_.reset(q0);
  joints_.reset(plant_);
  joints_.set_silent(faults_.silent_after_cycles == 0 ? faults_.silent_joint : 0, faults_.silent_mode, plant_);
  rng_.seed(faults_.seed);
  sequence_ = 1;
  started_ = false;
  last_cycle_ = 0;
  commanded_ = false;
  silent_at_step_ = 0;
  host_cycle_.store(0, std::memory_order_relaxed);
  steps_.store(0, std::memory_order_relaxed);
  for (auto& d : delayed_) d.size = 0;
  for (auto* a : {&c_.rx_datagrams, &c_.rx_handled, &c_.rx_dropped, &c_.rx_corrupted, &c_.rx_invalid, &c_.rx_commands,
                  &c_.rx_torque_frames,
                  &c_.rx_enumerations, &c_.tx_status, &c_.tx_responses, &c_.tx_dropped, &c_.tx_corrupted,
                  &c_.tx_delayed, &c_.tx_errors, &c_.catch_up_steps, &c_.skipped_cycles, &c_.clock_resyncs,
                  &c_.late_ticks}) {
    a->store(0, std::memory_order_relaxed);
  }
}

BusCounters BusSimulator::counters() const noexcept {
  BusCounters out;
  out.rx_datagrams = load(c_.rx_datagrams);
  out.rx_handled = load(c_.rx_handled);
  out.rx_dropped = load(c_.rx_dropped);
  out.rx_corrupted = load(c_.rx_corrupted);
  out.rx_invalid = load(c_.rx_invalid);
  out.rx_commands = load(c_.rx_commands);
  out.rx_torque_frames = load(c_.rx_torque_frames);
  out.rx_enumerations = load(c_.rx_enumerations);
  out.tx_status = load(c_.tx_status);
  out.tx_responses = load(c_.tx_responses);
  out.tx_dropped = load(c_.tx_dropped);
  out.tx_corrupted = load(c_.tx_corrupted);
  out.tx_delayed = load(c_.tx_delayed);
  out.tx_errors = load(c_.tx_errors);
  out.steps = load(steps_);
  out.catch_up_steps = load(c_.catch_up_steps);
  out.skipped_cycles = load(c_.skipped_cycles);
  out.clock_resyncs = load(c_.clock_resyncs);
  out.late_ticks = load(c_.late_ticks);
  return out;
}

std::int64_t BusSimulator::sim_time_ns() const noexcept {
  return static_cast<std::int64_t>(std::llround(plant_.time() * 1e9));
}

bool BusSimulator::chance(double p) noexcept {
  // Always one draw, so the stream of decisions does not depend on the probabilities' values.
  const double u = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
  return u < p;
}

void BusSimulator::flip_random_bit(std::uint8_t* bytes, std::size_t size) noexcept {
  const std::uint64_t bit = rng_() % (size * 8);
  bytes[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
}

void BusSimulator::physics_step() noexcept {
  Vector7 tau;
  joints_.tick(plant_, tau);
  plant_.step(tau);
  const std::uint64_t steps = steps_.fetch_add(1, std::memory_order_relaxed) + 1;
  if (faults_.silent_joint != 0 && silent_at_step_ != 0 && steps == silent_at_step_) {
    joints_.set_silent(faults_.silent_joint, faults_.silent_mode, plant_);
  }
  send_due_frames();
  if (observer_) observer_->on_step(host_cycle(), sim_time_ns());
}

void BusSimulator::tick() noexcept { physics_step(); }

void BusSimulator::advance_to(std::uint64_t cycle) noexcept {
  if (!started_) {
    started_ = true;
    last_cycle_ = cycle - 1;
  }
  if (cycle + kRestartBacklog < last_cycle_) {
    count(c_.clock_resyncs);  // the host restarted its cycle counter: follow it
    last_cycle_ = cycle - 1;
  }
  if (cycle <= last_cycle_) return;  // an old cycle again: answered from the current state
  if (cycle - last_cycle_ - 1 > kMaxCatchUp) {
    c_.skipped_cycles.fetch_add(cycle - last_cycle_ - 1, std::memory_order_relaxed);
    last_cycle_ = cycle - 1;
  }
  while (last_cycle_ + 1 < cycle) {
    physics_step();
    count(c_.catch_up_steps);
    ++last_cycle_;
  }
}

void BusSimulator::on_datagram(std::span<const std::uint8_t> bytes) noexcept {
  count(c_.rx_datagrams);
  handle(bytes);
  count(c_.rx_handled);
}

void BusSimulator::handle(std::span<const std::uint8_t> bytes) noexcept {
  const bool drop = chance(faults_.command_drop);
  const bool corrupt = chance(faults_.command_corrupt);
  if (drop) {
    count(c_.rx_dropped);
    return;
  }
  const std::size_t size = std::min(bytes.size(), sizeof rx_buffer_);
  std::memcpy(rx_buffer_, bytes.data(), size);
  if (corrupt && size > 0) {
    flip_random_bit(rx_buffer_, size);
    count(c_.rx_corrupted);
  }
  const std::span<const std::uint8_t> frame(rx_buffer_, size);
  ppseco::FrameHeader header;
  if (ppseco::decode_header(frame, header) != ppseco::FrameStatus::ok) {
    count(c_.rx_invalid);
    return;
  }
  if (header.type == ppseco::FrameType::command) {
    ppseco::CommandFrame command;
    if (ppseco::decode(frame, command) != ppseco::FrameStatus::ok) {
      count(c_.rx_invalid);
      return;
    }
    count(c_.rx_commands);
    for (const ppseco::JointCommand& j : command.joints) {
      if (j.mode == ppseco::JointMode::torque) {
        count(c_.rx_torque_frames);
        break;
      }
    }
    host_cycle_.store(command.cycle, std::memory_order_relaxed);
    if (clocking_ == Clocking::kLockstep) advance_to(command.cycle);
    joints_.apply(command, plant_);
    if (!commanded_) {
      commanded_ = true;
      if (faults_.silent_joint != 0 && faults_.silent_after_cycles > 0) {
        silent_at_step_ = load(steps_) + faults_.silent_after_cycles;
      }
    }
    if (clocking_ == Clocking::kLockstep && command.cycle > last_cycle_) {
      physics_step();
      last_cycle_ = command.cycle;
    }
    answer_command(command);
  } else if (header.type == ppseco::FrameType::enumeration_request) {
    ppseco::EnumerationRequest request;
    if (ppseco::decode(frame, request) != ppseco::FrameStatus::ok) {
      count(c_.rx_invalid);
      return;
    }
    count(c_.rx_enumerations);
    host_cycle_.store(request.cycle, std::memory_order_relaxed);
    if (clocking_ == Clocking::kLockstep) {
      advance_to(request.cycle);
      if (request.cycle > last_cycle_) {
        physics_step();
        last_cycle_ = request.cycle;
      }
    }
    answer_enumeration(request);
  } else {
    count(c_.rx_invalid);  // a joint side's frame type coming from the host
  }
}

void BusSimulator::answer_command(const ppseco::CommandFrame& command) noexcept {
  ppseco::StatusFrame status;
  status.sequence = sequence_++;
  status.cycle = command.cycle;
  joints_.status(plant_, status);
  const std::size_t size = ppseco::encode(status, tx_buffer_);
  count(c_.tx_status);
  if (size > 0) transmit(tx_buffer_, size);
}

void BusSimulator::answer_enumeration(const ppseco::EnumerationRequest& request) noexcept {
  ppseco::EnumerationResponse response;
  response.sequence = sequence_++;
  response.cycle = request.cycle;
  for (int j = 1; j <= kArmJoints; ++j) {
    if (j == joints_.silent_joint()) continue;
    response.joints[response.joint_count++] = {static_cast<std::uint8_t>(j), kFirmwareVersion};
  }
  const std::size_t size = ppseco::encode(response, tx_buffer_);
  count(c_.tx_responses);
  if (size > 0) transmit(tx_buffer_, size);
}

void BusSimulator::transmit(std::uint8_t* bytes, std::size_t size) noexcept {
  const bool drop = chance(faults_.status_drop);
  const bool corrupt = chance(faults_.status_corrupt);
  const bool delay = chance(faults_.status_delay);
  if (drop) {
    count(c_.tx_dropped);
    return;
  }
  if (corrupt) {
    flip_random_bit(bytes, size);
    count(c_.tx_corrupted);
  }
  if (delay) {
    for (auto& slot : delayed_) {
      if (slot.size != 0) continue;
      slot.due_step = load(steps_) + static_cast<std::uint64_t>(faults_.status_delay_cycles);
      slot.size = size;
      std::memcpy(slot.bytes, bytes, size);
      count(c_.tx_delayed);
      return;
    }
  }
  send(bytes, size);
}

void BusSimulator::send(const std::uint8_t* bytes, std::size_t size) noexcept {
  if (transport_.send(std::span<const std::uint8_t>(bytes, size)).status != ppseco::TransportStatus::ok) {
    count(c_.tx_errors);
  }
}

void BusSimulator::send_due_frames() noexcept {
  const std::uint64_t now = load(steps_);
  // Oldest first, so two delayed frames keep their order.
  for (;;) {
    Delayed* next = nullptr;
    for (auto& slot : delayed_) {
      if (slot.size != 0 && slot.due_step <= now && (!next || slot.due_step < next->due_step)) next = &slot;
    }
    if (!next) return;
    send(next->bytes, next->size);
    next->size = 0;
  }
}

void BusSimulator::run_lockstep(const std::atomic<bool>& running) noexcept {
  std::uint8_t buffer[ppseco::kMaxFrameSize + 64];
  while (running.load(std::memory_order_relaxed)) {
    const auto r = transport_.receive(buffer, std::chrono::milliseconds(50));
    if (r.status == ppseco::TransportStatus::ok) on_datagram(std::span<const std::uint8_t>(buffer, r.size));
  }
}

void BusSimulator::run_realtime(const std::atomic<bool>& running) noexcept {
  constexpr int kMaxBurst = 10;  // ticks run back to back to catch up before giving up on them
  const std::int64_t period = static_cast<std::int64_t>(std::llround(plant_.model()->opt.timestep * 1e9));
  std::uint8_t buffer[ppseco::kMaxFrameSize + 64];
  std::int64_t next = monotonic_ns() + period;
  while (running.load(std::memory_order_relaxed)) {
    const std::int64_t wait_us = std::max<std::int64_t>(0, (next - monotonic_ns()) / 1000);
    const auto r = transport_.receive(buffer, std::chrono::microseconds(wait_us));
    if (r.status == ppseco::TransportStatus::ok) on_datagram(std::span<const std::uint8_t>(buffer, r.size));
    int burst = 0;
    for (std::int64_t now = monotonic_ns(); now >= next; now = monotonic_ns()) {
      if (now - next > period) count(c_.late_ticks);
      if (++burst > kMaxBurst) {
        next = now + period;  // starved: resynchronise instead of bursting
        break;
      }
      tick();
      next += period;
    }
  }
}

}  // namespace selfmotion::sim
