// ppseco_driver: what it tells the world besides the joint state: the Health message, the
// throttled log lines, the run summary (ports and parameters in ppseco_driver.hpp).
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "ppseco_driver.hpp"
#include "selfmotion/runtime/clock.hpp"

namespace selfmotion::components {

namespace {

using ppseco::DriverState;
using ppseco::ServoState;

const char* servo_state_name(ServoState s) noexcept {
  switch (s) {
    case ServoState::disabled: return "disabled";
    case ServoState::braked: return "braked";
    case ServoState::torque: return "torque";
    case ServoState::holding: return "holding";
    case ServoState::fault: return "fault";
  }
  return "unknown";
}

}  // namespace

std::string fault_bit_names(std::uint16_t bits) {
  static constexpr std::pair<std::uint16_t, const char*> kNames[] = {
      {ppseco::fault_bits::kOvercurrent, "overcurrent"},
      {ppseco::fault_bits::kOvertemperature, "overtemperature"},
      {ppseco::fault_bits::kPositionLimit, "position_limit"},
      {ppseco::fault_bits::kVelocityLimit, "velocity_limit"},
      {ppseco::fault_bits::kEncoder, "encoder"},
      {ppseco::fault_bits::kSupplyVoltage, "supply_voltage"},
      {ppseco::fault_bits::kWatchdogExpired, "watchdog_expired"},
      {ppseco::fault_bits::kInternal, "internal"},
  };
  std::string names;
  auto add = [&names](const char* name) {
    if (!names.empty()) names += '|';
    names += name;
  };
  for (const auto& [bit, name] : kNames) {
    if (bits & bit) add(name);
  }
  if (bits & ~ppseco::fault_bits::kKnown) {  // the codec refuses them; named should one come
    char unknown[32];
    std::snprintf(unknown, sizeof unknown, "unknown 0x%04x", static_cast<unsigned>(bits & ~ppseco::fault_bits::kKnown));
    add(unknown);
  }
  return names.empty() ? std::string("none") : names;
}

bool PpsecoDriver::Throttle::allow(std::int64_t now_ns, std::int64_t interval_ns) noexcept {
  if (now_ns - window_start_ns >= interval_ns) {
    window_start_ns = now_ns;
    used = 0;
  }
  if (used >= burst) return false;
  ++used;
  return true;
}

void PpsecoDriver::note_fault() {
  const DriverState s = link_->machine().state();
  if (s == DriverState::fault && cycle_state_ != DriverState::fault) {
    // Name the joint now, before brake frames change what the joints report.
    fault_joint_ = 0;
    fault_bits_ = 0;
    const ppseco_driver::NewestStatus& n = link_->newest();
    for (int pass = 0; pass < 2 && n.valid && fault_joint_ == 0; ++pass) {
      for (std::size_t i = 0; i < ppseco_driver::kJoints && fault_joint_ == 0; ++i) {
        const ppseco::JointStatus& j = n.frame.joints[i];
        const bool faulted = j.state == ServoState::fault || j.faults != 0;
        const bool dropped_out = j.state != ServoState::holding && j.state != ServoState::torque;
        if (pass == 0 ? faulted : dropped_out) {
          fault_joint_ = static_cast<int>(i) + 1;
          fault_bits_ = j.faults;
          fault_servo_state_ = j.state;
        }
      }
    }
    // The first fault of the run ends it (Context::fault: the summary's `fault`, exit 1): the
    // fault is latched, the joints brake until an operator reset, so the task cannot go on. A
    // safe hold (stale commands, a lost report) is not a fault and recovers by itself. Once per
    // run, on the transition: the reason is a string, built here and nowhere in the loop.
    if (!fault_reported_) {
      fault_reported_ = true;
      first_fault_reason_ = link_->machine().fault();
      first_fault_joint_ = fault_joint_;
      first_fault_bits_ = fault_bits_;
      fault_cycle_ = link_->machine().cycle();
      fault_time_s_ = lockstep_ ? static_cast<double>(fault_cycle_) * static_cast<double>(period_ns_) * 1e-9
                                : static_cast<double>(monotonic_ns() - activated_ns_) * 1e-9;
      ctx_->fault(fault_description());
    }
  }
  cycle_state_ = s;
}

std::string PpsecoDriver::fault_description() const {
  const ppseco::DriverFault why = link_->machine().fault();
  std::string what;
  const std::string joint = fault_joint_ > 0 ? "joint " + std::to_string(fault_joint_) : std::string("a joint (none named)");
  char bits[8];
  std::snprintf(bits, sizeof bits, "0x%02x", static_cast<unsigned>(fault_bits_));
  switch (why) {
    case ppseco::DriverFault::joint_fault:
      what = joint + " faulted: " + fault_bit_names(fault_bits_) + " (fault bits " + bits + ")";
      break;
    case ppseco::DriverFault::joint_dropped_out:
      what = joint + " dropped out: servo state " + servo_state_name(fault_servo_state_) + " (fault bits " + bits + ")";
      break;
    case ppseco::DriverFault::enable_timeout:
      what = "the joints did not all report holding after enabling; " + joint + " in servo state " +
             servo_state_name(fault_servo_state_) + " (fault bits " + bits + ")";
      break;
    case ppseco::DriverFault::none:
      what = joint + " faulted (fault bits " + std::string(bits) + ")";
      break;
  }
  char when[96];
  std::snprintf(when, sizeof when, " at cycle %llu, t = %.3f s%s; the joints are braked",
                static_cast<unsigned long long>(fault_cycle_), fault_time_s_,
                lockstep_ ? " (simulated)" : " after activation");
  return what + when;
}

double PpsecoDriver::step_time_quantile_s(double q) const {
  return static_cast<double>(step_times_.quantile_ns(q)) * 1e-9;
}

void PpsecoDriver::publish_health(std::int64_t stamp_ns) {
  const ppseco::LinkCounters& lc = link_->link_counters();
  msg::Health h{};
  h.stamp.time_ns = stamp_ns;
  h.stamp.cycle = link_->machine().cycle();
  copy_bounded(h.node, node_name_);
  h.state = static_cast<std::uint8_t>(link_->machine().state());
  h.steps = cycles_;
  h.deadline_misses = overruns_;
  h.dropped = lc.lost_frames;
  h.rejected = rejected_;
  h.crc_errors = lc.crc_errors;
  h.timeouts = lc.timeouts;
  h.step_time_p99_s = step_time_quantile_s(0.99);
  health_out_->write(h);
}

void PpsecoDriver::log_changes(std::int64_t now_ns) {
  const ppseco::LinkCounters& lc = link_->link_counters();
  const ppseco_driver::TransportCounters& tc = link_->transport_counters();
  const std::uint64_t transport_errors = tc.send_errors + tc.receive_errors + tc.unexpected_frames;
  const bool link_changed = lc.crc_errors != logged_crc_ || lc.malformed_frames != logged_malformed_ ||
                            lc.lost_frames != logged_lost_ || lc.stale_frames != logged_stale_ ||
                            lc.timeouts != logged_timeouts_ || transport_errors != logged_transport_;
  if (link_changed && link_log_.allow(now_ns, log_interval_ns_)) {
    log_->warn("bus: +{} CRC errors, +{} malformed (last: {}), +{} lost, +{} stale frames, +{} status timeouts, "
               "+{} transport errors (errno {}) in state {}",
               lc.crc_errors - logged_crc_, lc.malformed_frames - logged_malformed_,
               ppseco::to_string(link_->last_decode_failure()), lc.lost_frames - logged_lost_,
               lc.stale_frames - logged_stale_, lc.timeouts - logged_timeouts_, transport_errors - logged_transport_,
               tc.last_errno, ppseco::to_string(link_->machine().state()));
    logged_crc_ = lc.crc_errors;
    logged_malformed_ = lc.malformed_frames;
    logged_lost_ = lc.lost_frames;
    logged_stale_ = lc.stale_frames;
    logged_timeouts_ = lc.timeouts;
    logged_transport_ = transport_errors;
  }
  if (rejected_ != logged_rejected_ && command_log_.allow(now_ns, log_interval_ns_)) {
    log_->warn("refused {} controller command(s); last: {} (joint {}, value {}, state cycle {})",
               rejected_ - logged_rejected_, ppseco_driver::to_string(last_rejection_.verdict), last_rejection_.joint,
               last_rejection_.value, last_rejected_state_cycle_);
    logged_rejected_ = rejected_;
  }
  const std::uint64_t mismatches = link_->machine().counters().enumeration_mismatches;
  if (mismatches != logged_mismatch_ && link_log_.allow(now_ns, log_interval_ns_)) {
    const ppseco::EnumerationResponse& r = link_->last_enumeration();
    char ids[2 * ppseco_driver::kJoints + 1] = {};
    for (std::size_t i = 0; i < r.joint_count && i < ppseco_driver::kJoints; ++i) {
      ids[2 * i] = static_cast<char>('0' + std::min<int>(r.joints[i].joint_id, 9));
      ids[2 * i + 1] = ' ';
    }
    log_->warn("enumeration: {} joint(s) answered [{}], expected 1 2 3 4 5 6 7; still enumerating", r.joint_count, ids);
    logged_mismatch_ = mismatches;
  }
  log_joints(now_ns);
  log_state_change(now_ns);
}

void PpsecoDriver::log_joints(std::int64_t now_ns) {
  const ppseco_driver::NewestStatus& n = link_->newest();
  if (!n.valid) return;
  for (std::size_t i = 0; i < ppseco_driver::kJoints; ++i) {
    const std::uint64_t age = n.frame.cycle - n.joint_cycle[i];
    if (age > max_age_cycles_ && joint_log_.allow(now_ns, log_interval_ns_)) {
      log_->warn("joint {} silent: its data is {} cycles old (bound {}); torque commands stop, the arm is held",
                 i + 1, age, max_age_cycles_);
    }
  }
}

void PpsecoDriver::log_state_change(std::int64_t now_ns) {
  const DriverState s = link_->machine().state();
  if (s == logged_state_ || !state_log_.allow(now_ns, log_interval_ns_)) return;
  if (s == DriverState::fault) {
    log_->error("state {} -> fault ({}; joint {}, fault bits 0x{:02x}) at cycle {}; waiting for an operator reset",
                ppseco::to_string(logged_state_), ppseco::to_string(link_->machine().fault()), fault_joint_, fault_bits_,
                link_->machine().cycle());
  } else if (s == DriverState::safe_hold || s == DriverState::disconnected) {
    log_->warn("state {} -> {} (cycle {})", ppseco::to_string(logged_state_), ppseco::to_string(s),
               link_->machine().cycle());
  } else {
    log_->info("state {} -> {} (cycle {})", ppseco::to_string(logged_state_), ppseco::to_string(s),
               link_->machine().cycle());
  }
  logged_state_ = s;
}

void PpsecoDriver::report_summary() {
  const ppseco::LinkCounters& lc = link_->link_counters();
  const ppseco::DriverCounters& mc = link_->machine().counters();
  auto report = [&](const char* key, std::uint64_t value) {
    ctx_->report(node_name_ + "." + key, static_cast<std::int64_t>(value));
  };
  const char* names[] = {"disconnected", "enumerating", "enabled", "operating", "safe_hold", "fault"};
  for (std::size_t s = 0; s < state_cycles_.size(); ++s) report((std::string(names[s]) + "_cycles").c_str(), state_cycles_[s]);
  report("cycles", cycles_);
  report("frames_accepted", lc.frames_accepted);
  report("crc_errors", lc.crc_errors);
  report("malformed_frames", lc.malformed_frames);
  report("lost_frames", lc.lost_frames);
  report("stale_frames", lc.stale_frames);
  report("status_timeouts", lc.timeouts);
  report("late_status_frames", mc.late_status_frames);
  report("link_losses", mc.link_losses);
  report("rejected_commands", rejected_);
  report("command_timeouts", command_timeouts_);
  report("step_overruns", overruns_);
  report("late_commands", late_commands_);
  ctx_->report(node_name_ + ".final_state", std::string(ppseco::to_string(link_->machine().state())));
  if (fault_reported_) {
    // The first fault of the run, as in the summary's `fault` line, key by key.
    ctx_->report(node_name_ + ".fault_reason", std::string(ppseco::to_string(first_fault_reason_)));
    ctx_->report(node_name_ + ".fault_joint", static_cast<std::int64_t>(first_fault_joint_));
    ctx_->report(node_name_ + ".fault_bits", fault_bit_names(first_fault_bits_));
    ctx_->report(node_name_ + ".fault_cycle", static_cast<std::int64_t>(fault_cycle_));
    ctx_->report(node_name_ + ".fault_time_s", fault_time_s_);
  }
  ctx_->report(node_name_ + ".step_time_p50_s", step_time_quantile_s(0.50));
  ctx_->report(node_name_ + ".step_time_p99_s", step_time_quantile_s(0.99));
  ctx_->report(node_name_ + ".step_time_max_s", static_cast<double>(step_times_.max_ns()) * 1e-9);
  log_->info("stopped after {} cycles ({} operating, {} safe hold, {} fault): {} CRC errors, {} lost, {} timeouts, "
             "{} refused commands",
             cycles_, state_cycles_[3], state_cycles_[4], state_cycles_[5], lc.crc_errors, lc.lost_frames, lc.timeouts,
             rejected_);
}

}  // namespace selfmotion::components
