// ppseco_driver: the host end of the PPSeCo bus (docs/PPSECO.md). Wires a transport (UDP on
// loopback to the arm simulator, an in-process link to a simulator in the same process, or the
// joints' device) and the graph's ports to
// ppseco::DriverStateMachine, which makes every decision; this component does the I/O and the
// checks around it. Behaviour in words: docs/components/ppseco_driver.md.
//
// Ports (in)  command       JointCommand  the controller's torques / hold / position targets,
//                                          state_cycle = the JointState cycle they come from
// Ports (out) joint_state   JointState    every cycle once a status frame was accepted: q, q_dot,
//                                          tau_measured, kJointStatus* bits, driver_state;
//                                          stamp.cycle = the status frame's cycle
//             health        Health        at health_rate_hz: crc_errors, dropped (sequence
//                                          gaps), timeouts, rejected (commands), state
// Params      transport (udp | in_process | device), local_port, peer_port, link, device, urdf / effort_limits,
//             max_state_age_cycles (K), command_timeout_cycles, link_loss_cycles,
//             enable_timeout_cycles, fault_clear_cycles, watchdog_cycles, period_us,
//             status_wait_us, lockstep_wait_ms, health_rate_hz, log_throttle_s
//
// Timing, realtime graphs (`clock: realtime`, node `rate: 1000`): each step handles the frames
// that arrived since the last one, takes the newest controller commands, ticks the machine and
// sends its frame, waits at most status_wait_us for that cycle's status, and publishes the
// state (the newest status; kJointStatusStale when none came this cycle). stamp.time_ns is
// CLOCK_MONOTONIC at receipt.
//
// Timing, lockstep graphs (`clock: lockstep`, node `trigger: [command]`, `timeout_ms`, dispatch
// thread): the simulator integrates one cycle per command frame, so the driver runs one cycle
// per answer of the controller. The first step (the runtime's first look after activation)
// enumerates and enables the joints itself, each frame waiting up to lockstep_wait_ms for its
// answer, and publishes the first JointState, which starts the loop. Then a command computed
// from JointState c starts cycle c + 1: the driver sends command frame c + 1, blocks (at most
// lockstep_wait_ms) for status c + 1, publishes JointState c + 1 and returns. A missing status
// is counted as a timeout and JointState c is published again (stale), so the loop goes on and
// the machine ages the command into a safe hold after K cycles. A step timed out by the graph's
// timeout_ms (the controller did not answer) does nothing at first: the simulated plant is paused
// until the next frame, so waiting is safe and keeps a slow run identical to a fast one. After
// command_timeout_cycles such steps in a row, each one runs a cycle with the kept command, which
// ends in a safe hold after K such cycles. stamp.time_ns = status cycle x period_us.
//
// Safety: a torque command goes out only if built on a state at most K cycles old, K =
// min(max_state_age_cycles, command_timeout_cycles), measured on the oldest joint (a joint
// repeating old data, applied_sequence behind, makes the whole state that old), so a silent
// joint leads to a safe hold and is named in the log and by kJointStatusStale. Commands with
// an unknown mode, NaN/Inf, torques above the effort limits (URDF and/or effort_limits, the
// smaller) or hold targets outside the URDF position limits are refused, counted, never sent.
//
// Summary: deactivate() reports "<node>.<counter>" values (cycles per state, bus counters,
// refused commands per reason: rejected_non_finite, rejected_over_effort, ...) to
// the run summary (`selfmotion run --summary`).
//
// Faults: the first time the machine enters `fault` (a joint's fault bits or fault state, a joint
// dropping out, an enable timeout: latched, the joints braked until an operator reset) the driver
// calls ctx.fault() once with the joint, its fault bits by name, the cycle and the time, so the
// run ends faulted (exit 1) and the summary's `fault` says why; <node>.fault_reason, _joint,
// _bits, _cycle and _time_s repeat it key by key. A safe hold is not a fault: it recovers.
//
// Threading: lifecycle hooks and step() on the runtime's node thread; on_request("reset")
// (operator fault reset) on the service thread, handed over through an atomic.
// Real time: step() allocates nothing, takes no lock of its own, throws nothing; logs are
// throttled (log_throttle_s).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "bus_link.hpp"
#include "command_check.hpp"
#include "selfmotion/ppseco/in_process_link.hpp"
#include "selfmotion/runtime/component.hpp"
#include "selfmotion/runtime/duration_histogram.hpp"

namespace selfmotion::components {

// "velocity_limit|watchdog_expired": the names of ppseco::fault_bits set in `bits` ("none").
std::string fault_bit_names(std::uint16_t bits);

class PpsecoDriver final : public Component {
 public:
  static PluginManifest manifest();

  Status configure(Context& ctx) override;
  Status activate() override;
  StepResult step(const StepInfo& info) override;
  Status deactivate() override;
  Status cleanup() override;
  Status on_request(const std::string& verb, const std::string& argument) override;

 private:
  // A published JointState's cycle and the effective (oldest joint's) cycle behind it.
  struct PublishedState {
    std::uint64_t cycle = 0;
    std::uint64_t effective_cycle = 0;
    bool valid = false;
  };
  static constexpr std::size_t kPublishedRing = 128;

  // At most `burst` lines per interval.
  struct Throttle {
    int burst = 1;
    int used = 0;
    std::int64_t window_start_ns = INT64_MIN / 2;
    bool allow(std::int64_t now_ns, std::int64_t interval_ns) noexcept;
  };

  StepResult step_realtime(const StepInfo& info, std::int64_t start_ns);
  StepResult step_lockstep(const StepInfo& info, std::int64_t start_ns);
  // Enumerates and enables until the first status; false when the joints stopped answering.
  bool lockstep_startup();
  // Takes every waiting command, oldest first; returns whether one answers `answering_cycle`.
  bool take_commands(std::uint64_t answering_cycle);
  void accept_command(const msg::JointCommand& command);
  void run_cycle(std::int64_t deadline_ns);
  // After each cycle: names the joint of a new fault; the first of the run goes to ctx.fault().
  void note_fault();
  std::string fault_description() const;  // the first fault: joint, bits by name, cycle, time
  void publish_state();
  void finish_step(std::int64_t start_ns, std::int64_t now_ns, std::int64_t period_ns);
  double step_time_quantile_s(double q) const;  // from the histogram: the bin's upper edge (at most the max)
  void publish_health(std::int64_t stamp_ns);
  void log_changes(std::int64_t now_ns);
  void log_joints(std::int64_t now_ns);
  void log_state_change(std::int64_t now_ns);
  void report_summary();
  void report_rejections();  // "<node>.rejected_<verdict>" per kind (driver_rejections.cpp)
  StepResult result() const;

  // Ports and context.
  InputPort<msg::JointCommand>* command_in_ = nullptr;
  OutputPort<msg::JointState>* state_out_ = nullptr;
  OutputPort<msg::Health>* health_out_ = nullptr;
  Context* ctx_ = nullptr;
  std::shared_ptr<spdlog::logger> log_;
  std::string node_name_;

  // Configuration.
  bool lockstep_ = false;
  std::int64_t period_ns_ = 1000000;
  std::int64_t status_wait_ns_ = 800000;
  std::int64_t lockstep_wait_ns_ = 1000000000;
  std::int64_t log_interval_ns_ = 1000000000;
  std::int64_t health_interval_ns_ = 100000000;
  std::uint32_t max_age_cycles_ = 3;
  std::uint32_t startup_cycles_ = 264;
  ppseco_driver::CommandLimits limits_;
  std::unique_ptr<ppseco_driver::BusLink> link_;
  std::shared_ptr<ppseco::InProcessLink> in_process_;  // transport in_process: to check its joints are there

  // Loop state (step thread only).
  ppseco::ControllerSetpoint kept_;
  msg::JointCommand command_scratch_{};
  std::array<PublishedState, kPublishedRing> published_{};
  std::uint64_t last_published_cycle_ = 0;
  bool state_published_ = false;
  bool warned_timing_ = false;
  std::uint64_t cycles_ = 0;
  std::uint64_t rejected_ = 0;            // commands refused by our checks or by the machine
  std::uint64_t command_timeouts_ = 0;    // lockstep: steps timed out waiting for the controller
  std::uint32_t silent_steps_ = 0;        // lockstep: of those, in a row
  std::uint32_t command_timeout_steps_ = 3;
  std::uint64_t overruns_ = 0;            // realtime: steps longer than the period
  std::uint64_t late_commands_ = 0;       // realtime, operating: cycles whose previous state had no command yet
  std::array<std::uint64_t, 6> state_cycles_{};  // cycles spent in each DriverState
  ppseco_driver::CommandCheck last_rejection_;
  std::uint64_t last_rejected_state_cycle_ = 0;
  std::array<std::uint64_t, 7> rejected_by_verdict_{};  // indexed by CommandVerdict
  DurationHistogram<1000> step_times_{5000};  // 5 us bins up to 5 ms
  std::int64_t next_health_ns_ = 0;

  // Logging (throttled), with the counter values last reported.
  Throttle link_log_, command_log_, joint_log_;
  Throttle state_log_{8};
  ppseco::DriverState cycle_state_ = ppseco::DriverState::disconnected;  // after the last cycle
  int fault_joint_ = 0;  // 1..7: the joint that caused the newest fault, 0: none named
  std::uint16_t fault_bits_ = 0;
  ppseco::ServoState fault_servo_state_ = ppseco::ServoState::disabled;
  // The run's first fault, reported once (ctx.fault and the summary's <node>.fault_* keys).
  bool fault_reported_ = false;
  ppseco::DriverFault first_fault_reason_ = ppseco::DriverFault::none;
  int first_fault_joint_ = 0;
  std::uint16_t first_fault_bits_ = 0;
  std::uint64_t fault_cycle_ = 0;
  double fault_time_s_ = 0.0;  // lockstep: cycle x period (simulated); realtime: since activate()
  std::int64_t activated_ns_ = 0;
  ppseco::DriverState logged_state_ = ppseco::DriverState::disconnected;
  std::uint64_t logged_crc_ = 0, logged_malformed_ = 0, logged_lost_ = 0, logged_stale_ = 0,
                logged_timeouts_ = 0, logged_rejected_ = 0, logged_transport_ = 0, logged_mismatch_ = 0;

  std::atomic<bool> reset_requested_{false};
};

}  // namespace selfmotion::components
