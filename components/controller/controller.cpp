#include "controller.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "selfmotion/geometry/file_rules.hpp"
#include "selfmotion/runtime/clock.hpp"

namespace selfmotion::components {

namespace {

// ControllerStatus.errors bits.
constexpr unsigned kErrorRejectedState = 1u << 0;
constexpr unsigned kErrorRejectedReference = 1u << 1;
constexpr unsigned kErrorRejectedDistance = 1u << 2;
constexpr unsigned kErrorStale = 1u << 3;
constexpr unsigned kErrorNonFiniteTorque = 1u << 4;
constexpr unsigned kErrorTorqueClamped = 1u << 5;

template <std::size_t N>
bool all_finite(const double (&a)[N]) {
  for (double v : a) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

bool finite(const msg::JointState& s) { return all_finite(s.q) && all_finite(s.q_dot); }
bool finite(const msg::JointReference& r) { return all_finite(r.q) && all_finite(r.q_dot) && all_finite(r.q_ddot); }
bool finite(const msg::CartesianReference& r) {
  return all_finite(r.p_B) && all_finite(r.quat_B) && all_finite(r.v_B) && all_finite(r.w_B) &&
         all_finite(r.a_B) && all_finite(r.alpha_B);
}
bool finite(const msg::DistanceReport& d) {
  if (!std::isfinite(d.min_distance) || d.count > control::kMaxWitnesses) return false;
  for (std::uint32_t i = 0; i < d.count; ++i) {
    const auto& w = d.witnesses[i];
    if (!all_finite(w.p_B_arm) || !all_finite(w.p_B_obstacle) || !std::isfinite(w.distance)) return false;
  }
  return true;
}

// C^2 smoothstep on [0, 1], for the torque cross-fade of a switch.
double fade(double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  return x * x * x * (10 - 15 * x + 6 * x * x);
}

}  // namespace

PluginManifest Controller::manifest() {
  return ManifestBuilder("controller", PluginKind::kComponent,
                         "hosts a control-law plugin and closes the torque loop at the joint-state rate")
      .input<msg::JointState>("joint_state", "measured joint state; triggers the step")
      .input<msg::CartesianReference>("reference", "task reference of the tool point", false)
      .input<msg::JointReference>("joint_reference", "joint reference of a planned path (q, q_dot, q_ddot, phase)", false)
      .input<msg::DistanceReport>("distance", "distance witnesses", false)
      .output<msg::JointCommand>("command", "joint torques, or a safe hold")
      .output<msg::ControllerStatus>("status", "mode and diagnostics, every cycle")
      .param_string("urdf", std::nullopt, {},
                    "robot description (relative to the graph file); validate loads it: an S-R-S chain, the tip, "
                    "revolute joints with lower < upper")
      .from_section("robot.urdf")
      .param_string("tip", std::string(), {}, "tip frame (empty: the end of the chain)")
      .from_section("robot.tip")
      .param_string("law", std::nullopt, {}, "the control law active at start: one of the node's laws:")
      .param_string("path_law", std::string(), {},
                    "the law that follows joint paths (e.g. joint_trajectory): switched to when a joint reference "
                    "in phase moving arrives, back to the previous law at its phase done (empty: no automatic "
                    "hand-over)")
      .param_double("period_s", 1e-3, 1e-5, 1.0, "s", "control period the laws integrate with")
      .param_double("stale_state_ms", 5.0, 0.1, 1e4, "ms",
                    "realtime: a joint state older than this gives a safe hold")
      .param_double("stale_reference_ms", 50.0, 0.1, 1e5, "ms",
                    "realtime: a reference older than this gives a safe hold")
      .param_double("stale_distance_ms", 50.0, 0.1, 1e5, "ms",
                    "realtime: a distance report older than this gives a safe hold")
      .param_double("lockstep_wait_ms", 1000.0, 1.0, 1e5, "ms",
                    "lockstep: how long a cycle waits for its matching reference and distance report")
      .param_double("switch_blend_ms", 20.0, 0.0, 1000.0, "ms", "torque cross-fade of a law switch")
      .param_double("torque_limit_ratio", 1.0, 0.0, 10.0, "",
                    "commands are clamped to this times the URDF effort limits")
      .rule(file_rules::urdf_file_rule("urdf", {.tip_param = "tip", .srs = true, .required = true}))
      .build();
}

Status Controller::configure(Context& ctx) {
  log_ = ctx.logger();
  joint_state_in_ = ctx.input<msg::JointState>("joint_state");
  reference_in_ = ctx.input<msg::CartesianReference>("reference");
  joint_reference_in_ = ctx.input<msg::JointReference>("joint_reference");
  distance_in_ = ctx.input<msg::DistanceReport>("distance");
  command_out_ = ctx.output<msg::JointCommand>("command");
  status_out_ = ctx.output<msg::ControllerStatus>("status");
  const auto& p = ctx.params();
  lockstep_ = ctx.clock_mode() == ClockMode::kLockstep;
  dt_ = p.get_double("period_s");
  stale_state_s_ = p.get_double("stale_state_ms") * 1e-3;
  stale_reference_s_ = p.get_double("stale_reference_ms") * 1e-3;
  stale_distance_s_ = p.get_double("stale_distance_ms") * 1e-3;
  lockstep_wait_s_ = p.get_double("lockstep_wait_ms") * 1e-3;
  switch_blend_s_ = p.get_double("switch_blend_ms") * 1e-3;
  ctx_ = &ctx;
  node_name_ = ctx.node_name();
  read_input_qos();

  const std::string urdf = ctx.resolve_path(p.get_string("urdf"));
  try {
    arm::LoadOptions options;
    options.tip_frame = p.get_string("tip");
    model_ = std::make_unique<arm::ArmModel>(arm::ArmModel::from_urdf_file(urdf, options));
    arm::require_srs(*model_);
  } catch (const std::exception& e) {
    return Status::Error("parameter 'urdf' (" + urdf + "): " + e.what());
  }
  const double ratio = p.get_double("torque_limit_ratio");
  for (int i = 0; i < arm::kDof; ++i) tau_limit_[i] = ratio * model_->joints()[static_cast<std::size_t>(i)].effort;

  const auto hosted = ctx.hosted_laws();
  if (hosted.empty()) return Status::Error("the node has no laws: section; list the control laws it may run");
  for (const auto& h : hosted) {
    Law law{h.name, PluginInstance<control::ControlLaw>(
                        h.library, static_cast<control::ControlLaw*>(h.library->create()))};
    if (Status s = law.instance->configure(*model_, *h.params, *log_); !s) {
      const std::string reason = "law '" + h.name + "': " + s.reason();
      return s.invalid() ? Status::Invalid(reason) : Status::Error(reason);  // bad input stays exit 2
    }
    if (h.params->has("d_lim")) d_lim_ = std::max(d_lim_, h.params->get_double("d_lim"));
    if (Status s = assign_diagnostic_slots(law, h.library->manifest()); !s) return s;
    laws_.push_back(std::move(law));
  }
  const std::string initial = p.get_string("law");
  active_ = -1;
  std::string names;
  for (std::size_t i = 0; i < laws_.size(); ++i) {
    if (laws_[i].name == initial) active_ = static_cast<int>(i);
    names += (names.empty() ? "" : ", ") + laws_[i].name;
  }
  if (active_ < 0) return Status::Error("parameter 'law': expected one of the node's laws (" + names + "), got '" + initial + "'");
  path_law_ = -1;
  if (const std::string path_law = p.get_string("path_law"); !path_law.empty()) {
    for (std::size_t i = 0; i < laws_.size(); ++i)
      if (laws_[i].name == path_law) path_law_ = static_cast<int>(i);
    if (path_law_ < 0) {
      return Status::Error("parameter 'path_law': expected one of the node's laws (" + names + "), got '" + path_law + "'");
    }
  }
  return Status::Ok();
}

// The law's diagnostics into the status's slots: a name another hosted law declared already
// shares its slot, a new one takes the next (the status has 8).
Status Controller::assign_diagnostic_slots(Law& law, const PluginManifest& manifest) {
  constexpr std::size_t kSlots = sizeof(diagnostics_) / sizeof(diagnostics_[0]);
  static_assert(kSlots == kMaxDiagnostics, "ControllerStatus.diagnostics and kMaxDiagnostics disagree");
  static_assert(sizeof(diagnostics_[0].name) == kMaxDiagnosticName + 1, "Diagnostic.name and kMaxDiagnosticName disagree");
  law.diagnostic_count = manifest.diagnostics.size();
  for (std::size_t i = 0; i < manifest.diagnostics.size(); ++i) {
    const std::string& name = manifest.diagnostics[i].name;
    std::size_t slot = 0;
    while (slot < diagnostic_count_ && name != diagnostics_[slot].name) ++slot;
    if (slot == diagnostic_count_) {
      if (slot == kSlots) {
        return Status::Invalid("law '" + law.name + "': its diagnostic '" + name + "' would be the " +
                               std::to_string(kSlots + 1) + "th of the node's laws; a status carries " +
                               std::to_string(kSlots) + " (host fewer laws on this node)");
      }
      copy_bounded(diagnostics_[slot].name, name);
      ++diagnostic_count_;
    }
    law.diagnostic_slot[i] = static_cast<std::uint8_t>(slot);
  }
  return Status::Ok();
}

void Controller::fill_diagnostics(msg::ControllerStatus& st, const control::ControlOutput* out) const noexcept {
  st.diagnostic_count = diagnostic_count_;
  for (std::uint32_t k = 0; k < diagnostic_count_; ++k) {
    st.diagnostics[k] = diagnostics_[k];
    st.diagnostics[k].value = std::numeric_limits<double>::quiet_NaN();
  }
  if (!out) return;
  const Law& law = laws_[static_cast<std::size_t>(active_)];
  for (std::size_t i = 0; i < law.diagnostic_count; ++i) st.diagnostics[law.diagnostic_slot[i]].value = out->diagnostics[i];
}

Status Controller::activate() {
  started_ = false;
  have_state_ = have_reference_ = have_joint_reference_ = have_distance_ = false;
  frame_latency_.clear();
  last_map_stamp_ns_ = 0;
  following_path_ = false;
  tau_applied_.setZero();
  preflight_passed_ = refused_ = false;
  return Status::Ok();
}

Status Controller::on_request(const std::string& verb, const std::string& argument) {
  if (verb != "switch") return Status::Error("the controller takes 'switch LAW', not '" + verb + "'");
  std::string names;
  for (std::size_t i = 0; i < laws_.size(); ++i) {
    if (laws_[i].name == argument) {
      pending_switch_.store(static_cast<int>(i), std::memory_order_release);
      return Status::Ok();
    }
    names += (names.empty() ? "" : ", ") + laws_[i].name;
  }
  return Status::Error("no law '" + argument + "' in this controller (it hosts: " + names + ")");
}

unsigned Controller::take_inputs(std::int64_t now) {
  unsigned errors = 0;
  msg::JointState js;
  if (joint_state_in_->take(js)) {
    if (finite(js)) {
      if (!have_state_) first_state_at_ = now;
      state_ = js;
      have_state_ = true;
      new_state_ = true;
      state_at_ = now;
    } else {
      ++rejected_;
      ++rejected_state_;
      errors |= kErrorRejectedState;
    }
  }
  msg::CartesianReference ref;
  if (reference_in_->take(ref)) {
    if (finite(ref)) {
      reference_ = ref;
      have_reference_ = true;
      reference_at_ = now;
    } else {
      ++rejected_;
      ++rejected_reference_;
      errors |= kErrorRejectedReference;
    }
  }
  msg::JointReference jr;
  if (joint_reference_in_->take(jr)) {
    if (finite(jr)) {
      joint_reference_ = jr;
      have_joint_reference_ = true;
    } else {
      ++rejected_;
      errors |= kErrorRejectedReference;
    }
  }
  msg::DistanceReport dist;
  if (distance_in_->take(dist)) {
    if (finite(dist)) {
      distance_ = dist;
      have_distance_ = true;
      distance_at_ = now;
      note_map(dist, now);
    } else {
      ++rejected_;
      ++rejected_distance_;
      errors |= kErrorRejectedDistance;
    }
  }
  return errors;
}

// A map not seen before: the latency from its newest frame to this cycle. In lockstep the
// report's stamp is its joint state's simulated time, the cycle that uses it.
void Controller::note_map(const msg::DistanceReport& d, std::int64_t now_ns) {
  if (d.map_stamp_ns <= last_map_stamp_ns_) return;
  last_map_stamp_ns_ = d.map_stamp_ns;
  frame_latency_.add((lockstep_ ? d.stamp.time_ns : now_ns) - d.map_stamp_ns);
}

bool Controller::inputs_ready() const {
  if (!have_state_ || !new_state_) return false;
  if (!lockstep_) {
    // A connected input that has never arrived is waited for, commanding nothing (the driver
    // keeps the joints holding), until it is stale counted from the first state: the first
    // reference follows the trajectory's pre-flight on that state, and no torque may come first.
    if (reference_in_->connected() && !have_reference_) return false;
    if (distance_in_->connected() && !have_distance_) return false;
    return true;
  }
  // Lockstep: compute cycle k only with the reference and distance report of cycle k.
  const std::uint64_t k = state_.stamp.cycle;
  if (reference_in_->connected() && (!have_reference_ || reference_.stamp.cycle < k)) return false;
  if (distance_in_->connected() && (!have_distance_ || distance_.state_cycle < k)) return false;
  return true;
}

bool Controller::inputs_stale(std::int64_t now) const {
  if (lockstep_) return false;  // lockstep waits instead (lockstep_wait_ms)
  auto older = [&](std::int64_t at, double limit) { return static_cast<double>(now - at) * 1e-9 > limit; };
  if (older(state_at_, stale_state_s_)) return true;
  if (reference_in_->connected() && older(have_reference_ ? reference_at_ : first_state_at_, stale_reference_s_)) {
    return true;
  }
  if (distance_in_->connected() && older(have_distance_ ? distance_at_ : first_state_at_, stale_distance_s_)) {
    return true;
  }
  return input_writer_lost();
}

void Controller::fill_input() {
  auto& in = input_;
  const double t = static_cast<double>(state_.stamp.time_ns) * 1e-9;
  if (!started_) t0_ = t;
  in.t = t - t0_;
  in.cycle = state_.stamp.cycle;
  in.dt = dt_;
  for (int i = 0; i < arm::kDof; ++i) {
    in.q[i] = state_.q[i];
    in.q_dot[i] = state_.q_dot[i];
  }
  in.has_reference = have_reference_;
  if (have_reference_) {
    const auto& r = reference_;
    in.p_ref_B = Eigen::Vector3d(r.p_B[0], r.p_B[1], r.p_B[2]);
    in.R_ref_B = Eigen::Quaterniond(r.quat_B[0], r.quat_B[1], r.quat_B[2], r.quat_B[3]).normalized().toRotationMatrix();
    in.v_ref << r.v_B[0], r.v_B[1], r.v_B[2], r.w_B[0], r.w_B[1], r.w_B[2];
    in.a_ref << r.a_B[0], r.a_B[1], r.a_B[2], r.alpha_B[0], r.alpha_B[1], r.alpha_B[2];
    in.reference_done = r.phase == selfmotion_msgs_kPhaseDone;
  }
  in.has_joint_reference = have_joint_reference_;
  if (have_joint_reference_) {
    for (int i = 0; i < arm::kDof; ++i) {
      in.q_ref[i] = joint_reference_.q[i];
      in.q_dot_ref[i] = joint_reference_.q_dot[i];
      in.q_ddot_ref[i] = joint_reference_.q_ddot[i];
    }
  }
  in.has_distance = have_distance_;
  in.witness_count = have_distance_ ? static_cast<int>(distance_.count) : 0;
  in.d_min = have_distance_ ? distance_.min_distance : 1e9;
  for (int i = 0; i < in.witness_count; ++i) {
    const auto& w = distance_.witnesses[i];
    auto& o = in.witnesses[static_cast<std::size_t>(i)];
    o.p_B_arm = Eigen::Vector3d(w.p_B_arm[0], w.p_B_arm[1], w.p_B_arm[2]);
    o.p_B_obstacle = Eigen::Vector3d(w.p_B_obstacle[0], w.p_B_obstacle[1], w.p_B_obstacle[2]);
    o.distance = w.distance;
    o.part = static_cast<control::ArmPart>(w.arm_part <= 4 ? w.arm_part : 4);
  }
}

void Controller::hand_over() {
  if (path_law_ < 0 || !have_joint_reference_) return;
  const bool moving = joint_reference_.phase == selfmotion_msgs_kPhaseMoving;
  if (moving && !following_path_) {
    following_path_ = true;
    return_law_ = active_;
    pending_switch_.store(path_law_, std::memory_order_release);
  } else if (!moving && following_path_) {
    following_path_ = false;
    pending_switch_.store(return_law_, std::memory_order_release);
  }
}

void Controller::publish_hold(const msg::Stamp& state_stamp, unsigned errors) {
  msg::JointCommand cmd{};
  cmd.stamp = state_stamp;
  cmd.state_cycle = state_stamp.cycle;
  cmd.mode = selfmotion_msgs_kCommandModeHold;
  for (int i = 0; i < arm::kDof; ++i) cmd.q[i] = state_.q[i];
  command_out_->write(cmd);
  msg::ControllerStatus st{};
  st.stamp = state_stamp;
  st.mode = selfmotion_msgs_kModeSafeHold;
  copy_bounded(st.law, laws_[static_cast<std::size_t>(active_)].name);
  st.d_min = have_distance_ ? distance_.min_distance : -1.0;
  st.errors = errors;
  fill_diagnostics(st, nullptr);
  status_out_->write(st);
  note_hold_entry();
  started_ = false;  // the law starts afresh (bumpless) once the inputs are back
}

void Controller::publish(const control::ControlOutput& out, unsigned errors) {
  msg::JointCommand cmd{};
  cmd.stamp = state_.stamp;
  cmd.state_cycle = state_.stamp.cycle;
  cmd.mode = selfmotion_msgs_kCommandModeTorque;
  for (int i = 0; i < arm::kDof; ++i) cmd.tau[i] = tau_applied_[i];
  command_out_->write(cmd);
  msg::ControllerStatus st{};
  st.stamp = state_.stamp;
  st.mode = static_cast<std::uint8_t>(out.mode);
  copy_bounded(st.law, laws_[static_cast<std::size_t>(active_)].name);
  st.repulsion = out.repulsion;
  st.d_min = have_distance_ ? distance_.min_distance : -1.0;
  st.ee_position_error = out.ee_position_error;
  st.ee_orientation_error = out.ee_orientation_error;
  st.errors = errors;
  fill_diagnostics(st, &out);
  status_out_->write(st);
  holding_ = false;
}

StepResult Controller::step(const StepInfo& info) {
  const std::int64_t now = monotonic_ns();
  unsigned errors = take_inputs(now);
  if (!have_state_) return StepResult::kOk;

  if (!inputs_ready()) {
    // Lockstep: wait for the matching inputs, but not for ever.
    if (lockstep_ && new_state_) {
      if (waiting_since_ == 0) waiting_since_ = now;
      if (static_cast<double>(now - waiting_since_) * 1e-9 > lockstep_wait_s_) {
        publish_hold(state_.stamp, errors | kErrorStale);
        new_state_ = false;
        waiting_since_ = 0;
        return StepResult::kHold;
      }
    } else if (!lockstep_ && (info.timed_out || new_state_) && inputs_stale(now)) {
      publish_hold(state_.stamp, errors | kErrorStale);
      return StepResult::kHold;
    }
    return StepResult::kOk;
  }
  waiting_since_ = 0;
  new_state_ = false;
  if (inputs_stale(now)) {
    publish_hold(state_.stamp, errors | kErrorStale);
    return StepResult::kHold;
  }

  if (!preflight_passed_) {
    // Before the first torque, once: a refusal holds the arm and ends the run as bad input.
    if (!refused_) {
      if (const std::string e = preflight(); !e.empty()) {
        refused_ = true;
        ctx_->refuse(e);
      } else {
        preflight_passed_ = true;
      }
    }
    if (refused_) {
      publish_hold(state_.stamp, errors);
      return StepResult::kHold;
    }
  }
  fill_input();
  hand_over();
  if (!started_) {
    laws_[static_cast<std::size_t>(active_)].instance->start(input_, tau_applied_);
    started_ = true;
  }
  if (const int next = pending_switch_.exchange(-1, std::memory_order_acq_rel); next >= 0 && next != active_) {
    laws_[static_cast<std::size_t>(next)].instance->start(input_, tau_applied_);
    blending_from_ = switch_blend_s_ > 0 ? active_ : -1;
    blend_elapsed_s_ = 0.0;
    active_ = next;
    log_->info("switched to law '{}'", laws_[static_cast<std::size_t>(next)].name);
  }
  output_.diagnostics.fill(std::numeric_limits<double>::quiet_NaN());  // what the law leaves unset
  laws_[static_cast<std::size_t>(active_)].instance->update(input_, output_);
  arm::Vector7 tau = output_.tau;
  if (blending_from_ >= 0) {
    laws_[static_cast<std::size_t>(blending_from_)].instance->update(input_, blend_output_);
    blend_elapsed_s_ += dt_;
    const double a = fade(blend_elapsed_s_ / switch_blend_s_);
    tau = (1.0 - a) * blend_output_.tau + a * output_.tau;
    if (a >= 1.0) blending_from_ = -1;
  }
  if (!tau.allFinite()) {
    publish_hold(state_.stamp, errors | kErrorNonFiniteTorque);
    return StepResult::kHold;
  }
  const arm::Vector7 clamped = tau.cwiseMax(-tau_limit_).cwiseMin(tau_limit_);
  if (clamped != tau) errors |= kErrorTorqueClamped;
  tau_applied_ = clamped;
  publish(output_, errors);
  return StepResult::kOk;
}

}  // namespace selfmotion::components

SELFMOTION_COMPONENT(selfmotion::components::Controller);
