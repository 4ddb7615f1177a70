// ppseco_driver: lifecycle and the realtime and lockstep loops (ports, parameters and timing
// are described in ppseco_driver.hpp).
#include "ppseco_driver.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "selfmotion/arm/model.hpp"
#include "selfmotion/geometry/file_rules.hpp"
#include "selfmotion/ppseco/device_transport.hpp"
#include "selfmotion/ppseco/in_process_link.hpp"
#include "selfmotion/ppseco/udp_transport.hpp"
#include "selfmotion/runtime/clock.hpp"

namespace selfmotion::components {

namespace {

using ppseco::DriverState;
using ppseco::ServoState;
using ppseco_driver::CommandVerdict;

std::uint32_t status_bits(const ppseco::JointStatus& j, bool stale) noexcept {
  std::uint32_t bits = 0;
  if (j.state == ServoState::braked || j.state == ServoState::torque || j.state == ServoState::holding) {
    bits |= selfmotion_msgs_kJointStatusEnabled;
  }
  if (j.state == ServoState::disabled || j.state == ServoState::braked || j.state == ServoState::fault) {
    bits |= selfmotion_msgs_kJointStatusBrake;
  }
  if (j.state == ServoState::fault || j.faults != 0) bits |= selfmotion_msgs_kJointStatusFault;
  if (j.faults & (ppseco::fault_bits::kPositionLimit | ppseco::fault_bits::kVelocityLimit)) {
    bits |= selfmotion_msgs_kJointStatusLimit;
  }
  if (stale) bits |= selfmotion_msgs_kJointStatusStale;
  return bits;
}

constexpr std::uint32_t kStartupExtraCycles = 64;  // lockstep startup: enumeration beyond E
constexpr int kStartupPatience = 3;               // lockstep startup: unanswered frames in a row

}  // namespace

PluginManifest PpsecoDriver::manifest() {
  return ManifestBuilder("ppseco_driver", PluginKind::kComponent,
                         "host end of the PPSeCo bus: joint states out, controller commands to the joints")
      .input<msg::JointCommand>("command", "controller command; state_cycle = cycle of the JointState it comes from",
                                false)
      .output<msg::JointState>("joint_state", "q, q_dot, measured torque, status bits, driver state; every cycle")
      .output<msg::Health>("health", "bus counters and the driver state, at health_rate_hz")
      .param_string("transport", std::string("udp"), {"udp", "in_process", "device"},
                    "udp: the simulator on 127.0.0.1; in_process (lockstep only): a simulator in this process, "
                    "run on this node's thread (docs/PPSECO.md, Transports); device: the joints' device (hardware)")
      .param_int("local_port", 47101, 0, 65535, "udp: the driver's port on 127.0.0.1 (0: any free port)")
      .param_int("peer_port", 47102, 1, 65535, "udp: the joints' (simulator's) port on 127.0.0.1")
      .param_string("link", std::string("ppseco"), {}, "in_process: the link's name, the simulator's `link`")
      .param_string("device", std::string("/dev/ppseco0"), {},
                    "device: path of the joints' device (a packet device, or a byte stream such as a pty)")
      .param_string("urdf", std::string(), {},
                    "robot description giving effort and position limits (relative to the graph file; validate "
                    "opens and parses it); empty: effort_limits only")
      .from_section("robot.urdf")
      .param_doubles("effort_limits", std::vector<double>{}, std::nullopt, 0.0, 1e6, "N m",
                     "7 torque limits; with urdf the smaller of the two applies. With neither, configure fails")
      .param_int("max_state_age_cycles", 3, 1, 1000,
                 "K: a torque command is sent only if built on a state at most K cycles old")
      .unit("cycles")
      .param_int("command_timeout_cycles", 3, 1, 1000,
                 "no valid command for this many cycles: safe hold. The machine has one bound: min(K, this). "
                 "Lockstep: also the timed-out steps waited before cycles run without the controller")
      .unit("cycles")
      .param_int("link_loss_cycles", 20, 2, 100000, "L: cycles without any accepted frame before the link is lost")
      .unit("cycles")
      .param_int("enable_timeout_cycles", 200, 1, 100000, "E: enable frames before all joints must report holding")
      .unit("frames")
      .param_int("fault_clear_cycles", 50, 1, 100000, "clear-fault frames one operator reset sends at most")
      .unit("frames")
      .param_int("watchdog_cycles", 5, 1, 255,
                 "N, sent in every command frame: the joints brake after this many cycles without a valid command; "
                 "must be below L")
      .unit("cycles")
      .param_double("period_us", 1000.0, 10.0, 1e6, "us", "the bus cycle, for lockstep time stamps (cycle x period)")
      .param_double("status_wait_us", 800.0, 0.0, 1e6, "us", "realtime: how long a step waits for its cycle's status")
      .param_double("lockstep_wait_ms", 1000.0, 1.0, 60000.0, "ms", "lockstep: how long each frame waits for its answer")
      .param_double("health_rate_hz", 10.0, 0.01, 1000.0, "Hz", "how often the health counters are published")
      .param_double("log_throttle_s", 1.0, 0.0, 3600.0, "s", "at most one log line per kind of trouble this often")
      .rule(file_rules::urdf_file_rule("urdf"))
      .build();
}

Status PpsecoDriver::configure(Context& ctx) {
  ctx_ = &ctx;
  log_ = ctx.logger();
  node_name_ = ctx.node_name();
  command_in_ = ctx.input<msg::JointCommand>("command");
  state_out_ = ctx.output<msg::JointState>("joint_state");
  health_out_ = ctx.output<msg::Health>("health");
  const Parameters& p = ctx.params();
  lockstep_ = ctx.clock_mode() == ClockMode::kLockstep;
  period_ns_ = static_cast<std::int64_t>(std::llround(p.get_double("period_us") * 1e3));
  status_wait_ns_ = static_cast<std::int64_t>(std::llround(p.get_double("status_wait_us") * 1e3));
  lockstep_wait_ns_ = static_cast<std::int64_t>(std::llround(p.get_double("lockstep_wait_ms") * 1e6));
  log_interval_ns_ = static_cast<std::int64_t>(std::llround(p.get_double("log_throttle_s") * 1e9));
  health_interval_ns_ = static_cast<std::int64_t>(std::llround(1e9 / p.get_double("health_rate_hz")));

  // Limits: the URDF's and the parameter's, the smaller wins; no limits at all is refused.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  limits_.effort.fill(kInf);
  limits_.lower.fill(-kInf);
  limits_.upper.fill(kInf);
  const std::vector<double>& effort = p.get_doubles("effort_limits");
  if (!effort.empty() && effort.size() != ppseco_driver::kJoints) {
    return Status::Error("parameter 'effort_limits': expected 7 values, got " + std::to_string(effort.size()));
  }
  for (std::size_t i = 0; i < effort.size(); ++i) limits_.effort[i] = effort[i];
  const std::string urdf = p.get_string("urdf").empty() ? std::string() : ctx.resolve_path(p.get_string("urdf"));
  if (!urdf.empty()) {
    try {
      const arm::ArmModel model = arm::ArmModel::from_urdf_file(urdf);
      if (model.dof() != static_cast<int>(ppseco_driver::kJoints)) {
        return Status::Error("parameter 'urdf' (" + urdf + "): expected 7 joints, got " + std::to_string(model.dof()));
      }
      for (std::size_t i = 0; i < ppseco_driver::kJoints; ++i) {
        const arm::JointInfo& j = model.joints()[i];
        if (j.effort > 0) limits_.effort[i] = std::min(limits_.effort[i], j.effort);
        limits_.lower[i] = j.lower;
        limits_.upper[i] = j.upper;
      }
    } catch (const std::exception& e) {
      return Status::Error("parameter 'urdf' (" + urdf + "): " + e.what());
    }
  }
  if (std::isinf(*std::max_element(limits_.effort.begin(), limits_.effort.end()))) {
    return Status::Error("parameters 'urdf' and 'effort_limits': expected effort limits for all 7 joints, got none "
                         "(the driver sends no torque without a limit)");
  }

  ppseco::DriverLimits limits;
  max_age_cycles_ = static_cast<std::uint32_t>(
      std::min(p.get_int("max_state_age_cycles"), p.get_int("command_timeout_cycles")));
  limits.max_command_age_cycles = max_age_cycles_;
  limits.link_loss_cycles = static_cast<std::uint32_t>(p.get_int("link_loss_cycles"));
  limits.enable_timeout_cycles = static_cast<std::uint32_t>(p.get_int("enable_timeout_cycles"));
  limits.fault_clear_cycles = static_cast<std::uint32_t>(p.get_int("fault_clear_cycles"));
  startup_cycles_ = limits.enable_timeout_cycles + kStartupExtraCycles;
  command_timeout_steps_ = static_cast<std::uint32_t>(p.get_int("command_timeout_cycles"));
  const auto watchdog = p.get_int("watchdog_cycles");
  if (watchdog >= p.get_int("link_loss_cycles")) {
    return Status::Error("parameter 'watchdog_cycles': expected below link_loss_cycles (" +
                         std::to_string(p.get_int("link_loss_cycles")) + "), got " + std::to_string(watchdog) +
                         " (the joints must brake before the driver gives the link up)");
  }

  std::unique_ptr<ppseco::Transport> transport;
  const std::string& kind = p.get_string("transport");
  try {
    if (kind == "udp") {
      ppseco::UdpTransportConfig udp;
      udp.local = {"127.0.0.1", static_cast<std::uint16_t>(p.get_int("local_port"))};
      udp.peer = {"127.0.0.1", static_cast<std::uint16_t>(p.get_int("peer_port"))};
      auto t = std::make_unique<ppseco::UdpTransport>(udp);
      log_->info("PPSeCo over UDP: 127.0.0.1:{} <-> 127.0.0.1:{}", t->local_port(), udp.peer.port);
      transport = std::move(t);
    } else if (kind == "in_process") {
      // The realtime loop's timing (status_wait_us) means nothing when the joints answer inside send.
      if (!lockstep_) return Status::Invalid("parameter 'transport' (in_process): needs clock: lockstep");
      in_process_ = ppseco::InProcessLink::named(p.get_string("link"));
      transport = in_process_->host_end();
      log_->info("PPSeCo over the in-process link '{}'", in_process_->name());
    } else {
      transport = std::make_unique<ppseco::DeviceTransport>(p.get_string("device"));
      log_->info("PPSeCo over device {}", p.get_string("device"));
    }
  } catch (const std::exception& e) {
    return Status::Error("parameter 'transport' (" + kind + "): " + e.what());
  }
  link_ = std::make_unique<ppseco_driver::BusLink>(std::move(transport), limits, static_cast<std::uint8_t>(watchdog));
  return Status::Ok();
}

Status PpsecoDriver::activate() {
  // Every node is configured before any is activated: a simulator of this process has claimed
  // the link by now, or none will.
  if (in_process_ && !in_process_->attached()) {
    return Status::Invalid("parameter 'link' (" + in_process_->name() +
                           "): no arm_simulator in this process serves that link (transport in_process needs the "
                           "simulator on the driver's host, with the same link)");
  }
  link_->reset();
  kept_ = {};
  published_.fill({});
  last_published_cycle_ = 0;
  state_published_ = false;
  warned_timing_ = false;
  cycles_ = rejected_ = command_timeouts_ = overruns_ = late_commands_ = 0;
  silent_steps_ = 0;
  state_cycles_.fill(0);
  last_rejection_ = {};
  rejected_by_verdict_.fill(0);
  step_times_.clear();
  next_health_ns_ = 0;
  logged_state_ = DriverState::disconnected;
  logged_crc_ = logged_malformed_ = logged_lost_ = logged_stale_ = logged_timeouts_ = 0;
  logged_rejected_ = logged_transport_ = logged_mismatch_ = 0;
  cycle_state_ = DriverState::disconnected;
  fault_joint_ = 0;
  fault_bits_ = 0;
  fault_servo_state_ = ServoState::disabled;
  fault_reported_ = false;
  first_fault_reason_ = ppseco::DriverFault::none;
  first_fault_joint_ = 0;
  first_fault_bits_ = 0;
  fault_cycle_ = 0;
  fault_time_s_ = 0.0;
  activated_ns_ = monotonic_ns();
  return Status::Ok();
}

Status PpsecoDriver::deactivate() {
  // Power the joints down braked, rather than letting their watchdog latch a fault.
  if (!link_) return Status::Ok();
  link_->send_disable();
  report_summary();
  report_rejections();
  return Status::Ok();
}

Status PpsecoDriver::cleanup() {
  link_.reset();
  in_process_.reset();
  return Status::Ok();
}

Status PpsecoDriver::on_request(const std::string& verb, const std::string& argument) {
  if (verb != "reset") {
    return Status::Error("the ppseco driver takes 'reset' (operator fault reset), not '" + verb + "'");
  }
  reset_requested_.store(true, std::memory_order_release);
  return Status::Ok();
}

StepResult PpsecoDriver::step(const StepInfo& info) {
  const std::int64_t start = monotonic_ns();
  if (reset_requested_.exchange(false, std::memory_order_acq_rel)) {
    link_->machine().fault_reset_requested();
    log_->info("operator fault reset requested in state {}", ppseco::to_string(link_->machine().state()));
  }
  return lockstep_ ? step_lockstep(info, start) : step_realtime(info, start);
}

StepResult PpsecoDriver::step_realtime(const StepInfo& info, std::int64_t start_ns) {
  if (info.period_ns == 0 && !warned_timing_) {
    log_->warn("clock realtime: this node should be periodic (rate: 1000), it is triggered");
    warned_timing_ = true;
  }
  link_->drain();  // late answers of earlier cycles
  // The controller's deadline as the bus sees it: operating, the state published last cycle
  // must have its command before this cycle starts.
  const bool answered = take_commands(last_published_cycle_);
  if (state_published_ && !answered && link_->machine().state() == ppseco::DriverState::operating) ++late_commands_;
  run_cycle(start_ns + status_wait_ns_);
  publish_state();
  finish_step(start_ns, monotonic_ns(), info.period_ns > 0 ? info.period_ns : period_ns_);
  return result();
}

StepResult PpsecoDriver::step_lockstep(const StepInfo& info, std::int64_t start_ns) {
  if (info.period_ns > 0 && !warned_timing_) {
    log_->warn("clock lockstep: this node should be triggered by [command] with timeout_ms, it is periodic");
    warned_timing_ = true;
  }
  if (!state_published_) {
    lockstep_startup();
    finish_step(start_ns, monotonic_ns(), 0);
    return result();
  }
  const bool answered = take_commands(last_published_cycle_);
  if (answered) {
    silent_steps_ = 0;
  } else {
    if (!info.timed_out) return StepResult::kOk;  // not an answer to the newest state
    ++command_timeouts_;
    // The plant is paused until our next frame: waiting a little longer costs nothing and keeps
    // a slow controller's run identical to a fast one's.
    if (++silent_steps_ < command_timeout_steps_) return StepResult::kOk;
  }
  run_cycle(monotonic_ns() + lockstep_wait_ns_);
  publish_state();
  finish_step(start_ns, monotonic_ns(), 0);
  return result();
}

bool PpsecoDriver::lockstep_startup() {
  int unanswered = 0;
  for (std::uint32_t i = 0; i < startup_cycles_; ++i) {
    run_cycle(monotonic_ns() + lockstep_wait_ns_);
    if (link_->newest().valid) {
      publish_state();
      return true;
    }
    // A lost frame costs one cycle; joints that stay silent are tried again by the next step.
    unanswered = link_->answered_this_cycle() ? 0 : unanswered + 1;
    if (unanswered >= kStartupPatience) return false;
  }
  return false;
}

void PpsecoDriver::run_cycle(std::int64_t deadline_ns) {
  const ppseco::DriverDecision d = link_->start_cycle(kept_);
  ++cycles_;
  ++state_cycles_[static_cast<std::size_t>(d.state)];
  link_->await_answer(deadline_ns);
  note_fault();
}

bool PpsecoDriver::take_commands(std::uint64_t answering_cycle) {
  bool answered = false;
  command_in_->take_each(command_scratch_, [&](const msg::JointCommand& c) {
    accept_command(c);
    answered = answered || c.state_cycle >= answering_cycle;
  });
  return answered;
}

void PpsecoDriver::accept_command(const msg::JointCommand& command) {
  ppseco::ControllerSetpoint setpoint;
  ppseco_driver::CommandCheck check = ppseco_driver::to_setpoint(command, limits_, setpoint);
  if (check.verdict == CommandVerdict::ok) {
    const PublishedState& p = published_[command.state_cycle % kPublishedRing];
    if (!p.valid || p.cycle != command.state_cycle) {
      check = {CommandVerdict::unknown_state, 0, static_cast<double>(command.state_cycle)};
    } else if (!link_->machine().command_received(p.effective_cycle)) {
      check = {CommandVerdict::out_of_order, 0, static_cast<double>(command.state_cycle)};
    }
  }
  if (check.verdict != CommandVerdict::ok) {
    ++rejected_;
    ++rejected_by_verdict_[static_cast<std::size_t>(check.verdict)];
    last_rejection_ = check;
    last_rejected_state_cycle_ = command.state_cycle;
    return;
  }
  kept_ = setpoint;
}

void PpsecoDriver::publish_state() {
  const ppseco_driver::NewestStatus& n = link_->newest();
  if (!n.valid) return;  // no joint has reported yet: nothing true to publish
  const ppseco::StatusFrame& f = n.frame;
  const bool frame_stale = n.host_cycle != link_->machine().cycle();
  msg::JointState js{};
  js.stamp.cycle = f.cycle;
  js.stamp.time_ns = lockstep_ ? static_cast<std::int64_t>(f.cycle) * period_ns_ : n.received_ns;
  static_assert(selfmotion_msgs_kDriverStateFault == static_cast<std::uint32_t>(DriverState::fault));
  js.driver_state = static_cast<std::uint32_t>(link_->machine().state());
  for (std::size_t i = 0; i < ppseco_driver::kJoints; ++i) {
    const ppseco::JointStatus& j = f.joints[i];
    js.q[i] = j.q;
    js.q_dot[i] = j.q_dot;
    js.tau_measured[i] = j.torque;
    js.status[i] = status_bits(j, frame_stale || n.joint_cycle[i] < f.cycle);
  }
  state_out_->write(js);
  published_[f.cycle % kPublishedRing] = {f.cycle, n.effective_cycle, true};
  last_published_cycle_ = f.cycle;
  state_published_ = true;
}

void PpsecoDriver::finish_step(std::int64_t start_ns, std::int64_t now_ns, std::int64_t period_ns) {
  const std::int64_t took = now_ns - start_ns;
  step_times_.add(took);
  if (period_ns > 0 && took > period_ns) ++overruns_;
  // Lockstep health follows simulated time, so a run gives the same samples on any machine.
  const std::int64_t t = lockstep_ ? static_cast<std::int64_t>(link_->machine().cycle()) * period_ns_ : now_ns;
  if (t >= next_health_ns_) {
    publish_health(t);
    next_health_ns_ = t + health_interval_ns_;
  }
  log_changes(now_ns);
}

StepResult PpsecoDriver::result() const {
  const DriverState s = link_->machine().state();
  return s == DriverState::safe_hold || s == DriverState::fault ? StepResult::kHold : StepResult::kOk;
}

}  // namespace selfmotion::components

SELFMOTION_COMPONENT(selfmotion::components::PpsecoDriver);
