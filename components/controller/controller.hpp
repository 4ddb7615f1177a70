// controller: hosts one control-law plugin at a time and closes the arm's torque loop.
//
// Ports (in)  joint_state      JointState          required; the measured state, triggers the step
//             reference        CartesianReference  optional; the tool's task reference
//             joint_reference  JointReference      optional; q, q_dot, q_ddot, phase of a plan
//             distance         DistanceReport      optional; witness pairs of the distance monitor
// Ports (out) command          JointCommand        torques (mode torque) or a safe hold
//             status           ControllerStatus    mode, law, d_min, repulsion, pose errors, and
//                                                  the laws' diagnostics by name (psi, x_N, ...)
// Params      urdf, tip, law (the law active at start), path_law, stale_*_ms, switch_blend_ms,
//             torque_limit_ratio; the hosted laws and their parameters come from the node's
//             `laws:` section.
// Activation  trigger: [joint_state] (realtime), or [joint_state, reference, distance] in
//             lockstep graphs, where a cycle is computed once every connected input has caught
//             up with the joint state's cycle.
// Threading   step() on the runtime's trigger thread; on_request("switch", LAW) on the service
//             thread hands the new law over through an atomic, applied between two cycles.
// Real time   step() allocates nothing, locks nothing of its own, throws nothing.
//
// Pre-flight: the first cycle with every input in is checked before any torque goes out: the
// measured joint state within the URDF limits, and every distance witness farther than d_lim
// (the largest d_lim among the hosted laws). A refusal (Context::refuse: exit 2) commands a
// hold instead, and keeps holding until the graph has stopped.
// Safety: a stale joint state, reference or distance report (older than its stale_*_ms, or in
// lockstep more than `lockstep_wait_ms` without the matching sample) sends a hold command and
// reports kModeSafeHold; non-finite inputs are rejected and counted; commanded torques are
// clamped to torque_limit_ratio x the URDF effort limits, and a non-finite law output is a hold.
// Deadline and liveliness QoS (graph qos deadline_ms / liveliness_ms on an input, realtime):
// a requested deadline shorter than stale_*_ms becomes that input's limit, and an input whose
// writers all lost liveliness holds at once. deactivate() reports "<node>.rejected_*",
// "<node>.safe_holds", "<node>.hold_detection_*_ms" (hold entry after the stale input's
// deadline) and "<node>.deadline_missed_*" (DDS requested-deadline-missed counts).
// Frame latency: for every map the distance reports name (map_stamp_ns), the time from the capture
// of its newest frame to the first cycle that had it ("<node>.frame_latency_p50_ms / _p99_ms /
// _max_ms", "<node>.frames_used"): realtime in CLOCK_MONOTONIC, lockstep in simulated time.
// A switch is bumpless: the new law starts from the current state and command, and the torque
// cross-fades from the old law's to the new law's over switch_blend_ms.
// Hand-over to a plan: with path_law set, a joint reference whose phase (driver_state) is
// kPhaseMoving switches to path_law, and its kPhaseDone switches back to the law that ran
// before, both through the same bumpless switch.
#pragma once

#include <array>
#include <atomic>
#include <memory>
#include <vector>

#include "selfmotion/control/control_law.hpp"
#include "selfmotion/runtime/component.hpp"
#include "selfmotion/runtime/duration_histogram.hpp"

namespace selfmotion::components {

class Controller final : public Component {
 public:
  static PluginManifest manifest();

  Status configure(Context& ctx) override;
  Status activate() override;
  StepResult step(const StepInfo& info) override;
  Status deactivate() override;
  Status on_request(const std::string& verb, const std::string& argument) override;

 private:
  struct Law {
    std::string name;
    PluginInstance<control::ControlLaw> instance;
    // The status slot of each of the law's diagnostics (ControlOutput::diagnostics order).
    std::array<std::uint8_t, kMaxDiagnostics> diagnostic_slot{};
    std::size_t diagnostic_count = 0;
  };

  unsigned take_inputs(std::int64_t now_ns);  // returns ControllerStatus.errors bits
  bool inputs_ready() const;
  bool inputs_stale(std::int64_t now_ns) const;
  void fill_input();
  // Pre-flight on the first cycle with every input in (before the first torque): the measured
  // state within the joint limits, and no witness of the distance report within d_lim. Empty
  // when it passes, else the reason (controller_preflight.cpp).
  std::string preflight() const;
  void hand_over();
  void publish_hold(const msg::Stamp& state_stamp, unsigned errors);
  void publish(const control::ControlOutput& out, unsigned errors);
  // The status's diagnostics: the union of the hosted laws' names, slots fixed at configure;
  // `out` fills the active law's slots (nullptr: all NaN, a hold).
  Status assign_diagnostic_slots(Law& law, const PluginManifest& manifest);
  void fill_diagnostics(msg::ControllerStatus& st, const control::ControlOutput* out) const noexcept;
  // Deadline and liveliness QoS of the inputs (controller_qos.cpp).
  void read_input_qos();
  bool input_writer_lost() const;
  void note_hold_entry();
  void report_input_faults();
  void note_map(const msg::DistanceReport& d, std::int64_t now_ns);

  // Ports.
  InputPort<msg::JointState>* joint_state_in_ = nullptr;
  InputPort<msg::CartesianReference>* reference_in_ = nullptr;
  InputPort<msg::JointReference>* joint_reference_in_ = nullptr;
  InputPort<msg::DistanceReport>* distance_in_ = nullptr;
  OutputPort<msg::JointCommand>* command_out_ = nullptr;
  OutputPort<msg::ControllerStatus>* status_out_ = nullptr;
  std::shared_ptr<spdlog::logger> log_;

  // Model and laws (built in configure).
  std::unique_ptr<arm::ArmModel> model_;
  std::vector<Law> laws_;
  msg::Diagnostic diagnostics_[8] = {};  // names of the status's diagnostic slots (values unused)
  std::uint32_t diagnostic_count_ = 0;
  int active_ = 0;
  int blending_from_ = -1;        // law fading out during a switch, -1: none
  double blend_elapsed_s_ = 0.0;
  std::atomic<int> pending_switch_{-1};
  int path_law_ = -1;    // follows joint paths (-1: no automatic hand-over)
  int return_law_ = -1;  // the law to go back to when the path ends
  bool following_path_ = false;

  // Configuration.
  bool lockstep_ = false;
  double dt_ = 1e-3;
  double stale_state_s_ = 0.005, stale_reference_s_ = 0.05, stale_distance_s_ = 0.05;
  double lockstep_wait_s_ = 1.0;
  double switch_blend_s_ = 0.02;
  arm::Vector7 tau_limit_ = arm::Vector7::Constant(100.0);

  // Latest inputs and when they arrived (CLOCK_MONOTONIC).
  msg::JointState state_{};
  msg::CartesianReference reference_{};
  msg::JointReference joint_reference_{};
  msg::DistanceReport distance_{};
  bool have_state_ = false, have_reference_ = false, have_joint_reference_ = false, have_distance_ = false;
  bool new_state_ = false;
  std::int64_t state_at_ = 0, reference_at_ = 0, distance_at_ = 0, waiting_since_ = 0;
  std::int64_t first_state_at_ = 0;  // realtime: inputs never received are stale counted from here
  std::uint64_t rejected_ = 0;
  std::uint64_t rejected_state_ = 0, rejected_reference_ = 0, rejected_distance_ = 0;
  // From a map's newest frame to the first cycle with it: 0.1 ms bins up to 2 s.
  DurationHistogram<20000> frame_latency_{100'000};
  std::int64_t last_map_stamp_ns_ = 0;

  // Input QoS and hold bookkeeping (controller_qos.cpp).
  Context* ctx_ = nullptr;
  std::string node_name_;
  bool holding_ = false;
  std::uint64_t holds_entered_ = 0;
  double detection_max_ms_ = -1e9, detection_last_ms_ = 0.0;
  mutable bool seen_alive_[3] = {false, false, false};  // joint_state, reference, distance

  // Per-cycle scratch.
  control::ControlInput input_{};
  control::ControlOutput output_{}, blend_output_{};
  arm::Vector7 tau_applied_ = arm::Vector7::Zero();
  bool started_ = false;
  double t0_ = 0.0;

  // Pre-flight (controller_preflight.cpp): d_lim is the largest of the hosted laws' d_lim
  // parameters (0 when none has one: only touching is refused).
  double d_lim_ = 0.0;
  bool preflight_passed_ = false, refused_ = false;
};

}  // namespace selfmotion::components
