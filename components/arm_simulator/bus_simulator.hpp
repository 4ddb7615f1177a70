// BusSimulator: the joint side's end of the PPSeCo link. Decodes the host's frames, lets the
// JointSide apply them, steps the ArmPlant, answers with status frames and enumeration
// responses, and injects link faults (drop, corrupt, delay; a joint that stops answering) from
// a seeded random generator, so a faulty run can be repeated exactly.
//
// Clocking:
//   lockstep  the host's cycle counter is the clock. A valid frame (command or enumeration
//             request) of cycle c first integrates the cycles whose frames never arrived, with
//             the joints' last setpoints (their watchdog counting), then applies the frame,
//             integrates cycle c and answers: the status of cycle c is the state at the end of
//             cycle c. Simulated time advances one timestep per host cycle. A frame far
//             older than the newest (a host that restarted its counter) resets the clock to it.
//   realtime  the joints have their own 1 ms clock (tick()); a frame is applied and answered
//             on receipt with the state of the last tick, as the FPGA controllers do.
//
// on_datagram(), tick() and the run loops are real-time safe: no allocation, no locks, no
// exceptions. One thread drives an instance; counters() may be read from any thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <random>
#include <span>

#include "arm_plant.hpp"
#include "joint_side.hpp"
#include "selfmotion/ppseco/transport.hpp"

namespace selfmotion::sim {

enum class Clocking { kLockstep, kRealtime };

struct FaultInjection {
  double command_drop = 0.0;     // probability a host frame is lost before the joints see it
  double command_corrupt = 0.0;  // ... arrives with one bit flipped (the CRC refuses it)
  double status_drop = 0.0;      // probability an answer is lost on its way to the host
  double status_corrupt = 0.0;   // ... arrives with one bit flipped
  double status_delay = 0.0;     // ... is held back status_delay_cycles ticks
  int status_delay_cycles = 2;
  std::uint64_t seed = 1;
  int silent_joint = 0;  // 1..7: this joint stops answering; 0: none
  SilentMode silent_mode = SilentMode::kFrozen;
  // Ticks after the first valid command frame at which it falls silent; 0: from power-up (it is
  // then missing from enumeration responses too).
  std::uint64_t silent_after_cycles = 0;
};

struct BusCounters {
  std::uint64_t rx_datagrams = 0;
  std::uint64_t rx_handled = 0;     // datagrams fully processed (answer sent, dropped or held)
  std::uint64_t rx_dropped = 0;     // injected
  std::uint64_t rx_corrupted = 0;   // injected
  std::uint64_t rx_invalid = 0;     // refused by the decoder (injected corruption included)
  std::uint64_t rx_commands = 0;    // valid command frames applied
  std::uint64_t rx_torque_frames = 0;  // of those, frames with a joint in torque mode (a torque reached the arm)
  std::uint64_t rx_enumerations = 0;
  std::uint64_t tx_status = 0;      // status frames built (dropped ones included)
  std::uint64_t tx_responses = 0;   // enumeration responses built
  std::uint64_t tx_dropped = 0;     // injected
  std::uint64_t tx_corrupted = 0;   // injected
  std::uint64_t tx_delayed = 0;     // injected
  std::uint64_t tx_errors = 0;      // the transport refused a send
  std::uint64_t steps = 0;          // physics steps
  std::uint64_t catch_up_steps = 0; // lockstep: steps of cycles whose frame never arrived
  std::uint64_t skipped_cycles = 0; // lockstep: gaps too long to integrate, jumped over
  std::uint64_t clock_resyncs = 0;  // lockstep: the host's cycle counter went far back (a restart)
  std::uint64_t late_ticks = 0;     // realtime: ticks that ran behind their deadline
};

// Called by the bus thread after every physics step (e.g. to publish the ground truth).
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  virtual void on_step(std::uint64_t host_cycle, std::int64_t sim_time_ns) noexcept = 0;
};

class BusSimulator {
 public:
  BusSimulator(ArmPlant& plant, JointSide& joints, ppseco::Transport& transport, const FaultInjection& faults,
               Clocking clocking);

  // Power-up at q0: time 0, every joint disabled and braked, counters and generator reset.
  void reset(const Vector7& q0) noexcept;
  // One datagram from the host.
  void on_datagram(std::span<const std::uint8_t> bytes) noexcept;
  // Realtime clocking: one tick of the joints' clock.
  void tick() noexcept;

  // Receive loops until `running` turns false (checked at least every 50 ms).
  void run_lockstep(const std::atomic<bool>& running) noexcept;
  void run_realtime(const std::atomic<bool>& running) noexcept;

  void set_observer(StepObserver* observer) noexcept { observer_ = observer; }
  BusCounters counters() const noexcept;
  std::uint64_t host_cycle() const noexcept { return host_cycle_.load(std::memory_order_relaxed); }
  std::int64_t sim_time_ns() const noexcept;
  Clocking clocking() const noexcept { return clocking_; }

 private:
  static constexpr int kDelaySlots = 32;
  static constexpr std::uint64_t kMaxCatchUp = 10000;      // 10 s of missing frames
  static constexpr std::uint64_t kRestartBacklog = 100;    // further back than any delayed frame

  struct Delayed {
    std::uint64_t due_step = 0;
    std::size_t size = 0;
    std::uint8_t bytes[ppseco::kMaxFrameSize] = {};
  };

  void handle(std::span<const std::uint8_t> bytes) noexcept;
  bool chance(double p) noexcept;
  void flip_random_bit(std::uint8_t* bytes, std::size_t size) noexcept;
  void physics_step() noexcept;
  void advance_to(std::uint64_t cycle) noexcept;
  void answer_command(const ppseco::CommandFrame& frame) noexcept;
  void answer_enumeration(const ppseco::EnumerationRequest& request) noexcept;
  void transmit(std::uint8_t* bytes, std::size_t size) noexcept;
  void send(const std::uint8_t* bytes, std::size_t size) noexcept;
  void send_due_frames() noexcept;
  void count(std::atomic<std::uint64_t>& c) noexcept { c.fetch_add(1, std::memory_order_relaxed); }

  ArmPlant& plant_;
  JointSide& joints_;
  ppseco::Transport& transport_;
  FaultInjection faults_;
  Clocking clocking_;
  StepObserver* observer_ = nullptr;
  std::mt19937_64 rng_;
  std::uint32_t sequence_ = 0;
  bool started_ = false;             // lockstep: a frame has set the clock
  std::uint64_t last_cycle_ = 0;     // lockstep: the newest integrated cycle
  bool commanded_ = false;           // a valid command frame arrived since power-up
  std::uint64_t silent_at_step_ = 0; // step at which the silent joint falls silent
  std::atomic<std::uint64_t> host_cycle_{0};
  std::atomic<std::uint64_t> steps_{0};
  Delayed delayed_[kDelaySlots];
  std::uint8_t rx_buffer_[ppseco::kMaxFrameSize + 64] = {};
  std::uint8_t tx_buffer_[ppseco::kMaxFrameSize] = {};

  struct AtomicCounters {
    std::atomic<std::uint64_t> rx_datagrams{0}, rx_handled{0}, rx_dropped{0}, rx_corrupted{0}, rx_invalid{0}, rx_commands{0}, rx_torque_frames{0},
        rx_enumerations{0}, tx_status{0}, tx_responses{0}, tx_dropped{0}, tx_corrupted{0}, tx_delayed{0},
        tx_errors{0}, catch_up_steps{0}, skipped_cycles{0}, clock_resyncs{0}, late_ticks{0};
  } c_;
};

}  // namespace selfmotion::sim
