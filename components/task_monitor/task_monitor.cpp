// task_monitor: watches a task run and judges it; writes its figures into the run's summary;
// stops the run once the task is done, once it has stalled at its end, or after max_duration_s.
// Prints a progress line while the task runs. A looping task (trajectory loop: true) is never
// done: the run lasts max_duration_s or --duration, and each loop (the reference's progress
// falling back to its start) logs and keeps its figures.
//
// The judge measures the tool itself: from the measured joint state (q, q_dot) and the robot's
// URDF it computes the tool pose and its velocity (forward kinematics and the tip Jacobian), and
// compares the pose with the reference of the same cycle (lockstep: paired by stamp cycle, either
// order; realtime: the newest reference). So it needs no word of the controller's to say where the
// tool is, and it knows it whatever the controller does (a safe hold, a braked joint).
//
//   at the goal   the reference is in phase done (its final pose) and the tool is within
//                 done_tolerance_m and done_orientation_tolerance_rad of it
//   at rest       tool-point speed <= rest_speed_m_s and angular speed <= rest_angular_speed_rad_s
//   done          at the goal and at rest without a break for settle_s (task_done; stops the run)
//   progressing   the reference's progress or pose changes (a goal after the task's end moves the
//                 pose at progress 1), or the tool comes closer to the reference than
//                 ever since (by a tenth of a tolerance), or it is at the goal
//   stalled       not done, the task started moving, and no progress for the last stall_s of the
//                 run; in phase done, no progress for stall_s and settle_s stops the run (nothing
//                 will move the tool any more)
//   timed_out     max_duration_s of the run's time passed before the task was done (stops the run)
//   (fault)       a joint state from a faulted driver (driver_state kDriverStateFault): the driver
//                 ends the run; in lockstep, as after each verdict, nothing of a later cycle counts
//
// Ports (in)  status       ControllerStatus    required; triggers the step (dispatch: thread)
//             joint_state  JointState          required; the measured arm: where the tool is
//             truth        SimTruth            optional; the simulator's true distances and contacts
//             reference    CartesianReference  optional; the task (pose, phase, progress); without
//                                              it nothing is judged: never done
// Params      urdf, tip (the tool as the controller's), settle_s, done_tolerance_m,
//             done_orientation_tolerance_rad, rest_speed_m_s, rest_angular_speed_rad_s, stall_s,
//             max_duration_s, progress_period_s, compare_below_m, overstatement_tolerance_m
// Summary     task_done, stalled, timed_out, reference_done, no_progress_s;
//             measured: max_ee_error_m (whole task: every cycle from the first one with a
//             reference to the end, every phase), max_ee_error_moving_m (while the reference
//             moves), ee_error_cycles (cycles those cover), final_ee_error_m,
//             final_ee_orientation_error_rad, final_tool_speed_m_s;
//             the controller's: controller_max_ee_error_m (the error its statuses report, safe
//             holds excepted: a hold status carries none), controller_min_distance_m,
//             controller_final_distance_m (its distance at the last status),
//             arm_angle_change_deg, arm_angle_max_deg, final_repulsion_N, max_repulsion_N,
//             reaction_ms (first true distance below reaction_distance_m to the first status with
//             repulsion or in emergency),
//             emergency_cycles, safe_hold_cycles, fallback_requested_cycles;
//             truth: min_distance_m, final_distance_m, collided; perception_overstatement_max_m,
//             perception_understatement_max_m, perception_overstated_cycles (the controller's
//             d_min against the true distance of the same cycle, wherever the truth is below
//             compare_below_m, from the first cycle the controller sees something below it:
//             before the first map nothing is seen);
//             once a loop completed: loops_completed, loop_min_distance_{first,last}_m,
//             loop_max_ee_error_{first,last}_m (the first and the last completed loop, measured)
// Not real-time: it only reads. Time comes from the samples' stamps (simulated in lockstep).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include "selfmotion/arm/data.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/arm/model.hpp"
#include "selfmotion/runtime/component.hpp"

namespace selfmotion::components {

class TaskMonitor final : public Component {
 public:
  static PluginManifest manifest() {
    return ManifestBuilder("task_monitor", PluginKind::kComponent,
                           "judges the task (done, stalled, timed out) from the measured tool; figures into the "
                           "run summary; stops the run")
        // A judge: it may read the simulator's ground truth (collisions), and feeds no node.
        .observer()
        .input<msg::ControllerStatus>("status", "controller status; triggers the step")
        .input<msg::JointState>("joint_state", "the measured joint state: the tool's pose and velocity")
        .input<msg::SimTruth>("truth", "the simulator's ground truth", false)
        .input<msg::CartesianReference>("reference", "the task reference (pose, phase, progress)", false)
        .param_string("urdf", std::nullopt, {}, "robot description (relative to the graph file), as the controller's")
        .from_section("robot.urdf")
        .param_string("tip", std::string(), {}, "tool frame (empty: the end of the chain), as the controller's")
        .from_section("robot.tip")
        .param_double("settle_s", 4.0, 0.0, 1e4, "s",
                      "done: at the goal and at rest this long without a break; then the run stops")
        .param_double("done_tolerance_m", 0.001, 1e-6, 10.0, "m", "at the goal: tool point this close to the final pose")
        .param_double("done_orientation_tolerance_rad", 0.01, 1e-6, 3.2, "rad",
                      "at the goal: tool orientation this close to the final pose")
        .param_double("rest_speed_m_s", 0.001, 0.0, 100.0, "m/s", "at rest: tool-point speed at most this")
        .param_double("rest_angular_speed_rad_s", 0.1, 0.0, 100.0, "rad/s", "at rest: tool angular speed at most this")
        .param_double("stall_s", 2.0, 0.01, 1e6, "s", "stalled: no progress this long, the task not done")
        .param_double("max_duration_s", 60.0, 0.1, 1e6, "s",
                      "stop the run after this long in any case (the run's time: simulated in lockstep)")
        .param_double("progress_period_s", 1.0, 0.0, 1e4, "s",
                      "a progress line this often (simulated time in lockstep; 0: none)")
        .param_double("reaction_distance_m", 0.05, 0.0, 10.0, "m",
                      "reaction_ms counts from the first cycle the true distance is below this (the law's d_safe)")
        .param_double("compare_below_m", 0.1, 0.0, 100.0, "m",
                      "perception is checked where the true distance is below this: the seen distance is compared "
                      "with the truth")
        .param_double("overstatement_tolerance_m", 0.001, 0.0, 1.0, "m",
                      "a cycle counts as overstated (perception_overstated_cycles) when seen farther than the truth "
                      "by more")
        .build();
  }

  Status configure(Context& ctx) override {
    ctx_ = &ctx;
    status_in_ = ctx.input<msg::ControllerStatus>("status");
    joint_state_in_ = ctx.input<msg::JointState>("joint_state");
    truth_in_ = ctx.input<msg::SimTruth>("truth");
    reference_in_ = ctx.input<msg::CartesianReference>("reference");
    const Parameters& p = ctx.params();
    settle_s_ = p.get_double("settle_s");
    done_tolerance_ = p.get_double("done_tolerance_m");
    done_orientation_tolerance_ = p.get_double("done_orientation_tolerance_rad");
    rest_speed_ = p.get_double("rest_speed_m_s");
    rest_angular_speed_ = p.get_double("rest_angular_speed_rad_s");
    stall_s_ = p.get_double("stall_s");
    max_duration_s_ = p.get_double("max_duration_s");
    progress_s_ = p.get_double("progress_period_s");
    compare_below_ = p.get_double("compare_below_m");
    reaction_distance_ = p.get_double("reaction_distance_m");
    overstatement_tolerance_ = p.get_double("overstatement_tolerance_m");
    lockstep_ = ctx.clock_mode() == ClockMode::kLockstep;
    const std::string urdf = ctx.resolve_path(p.get_string("urdf"));
    try {
      arm::LoadOptions options;
      options.tip_frame = p.get_string("tip");
      model_ = std::make_unique<arm::ArmModel>(arm::ArmModel::from_urdf_file(urdf, options));
      data_ = std::make_unique<arm::ArmData>(*model_);
    } catch (const std::exception& e) {
      return Status::Invalid("parameter 'urdf' (" + urdf + "): " + e.what());
    }
    truth_ring_.fill({});
    seen_ring_.fill({});
    tool_ring_.assign(kRing, {});
    reference_ring_.assign(kRing, {});
    log_ = ctx.logger();
    return Status::Ok();
  }

  StepResult step(const StepInfo&) override {
    msg::SimTruth truth;
    truth_in_->take_each(truth, [this](const msg::SimTruth& t) {
      if (!lockstep_) return absorb_truth(t);
      hold(held_truth_, t);
    });
    msg::CartesianReference ref;
    reference_in_->take_each(ref, [this](const msg::CartesianReference& r) { absorb_reference(r); });
    msg::JointState js;
    joint_state_in_->take_each(js, [this](const msg::JointState& j) { absorb_joint_state(j); });
    msg::ControllerStatus s;
    status_in_->take_each(s, [this](const msg::ControllerStatus& st) {
      if (!lockstep_) return absorb(st);
      hold(held_status_, st);
    });
    return StepResult::kOk;
  }

  Status deactivate() override {
    auto& c = *ctx_;
    // What arrived after the last step (the statuses and truth of the verdict's cycle may be
    // among them), then what no judged cycle released.
    step(StepInfo{});
    if (lockstep_) release(std::min(newest_held_, last_held_cycle()));
    if (have_truth_) {
      c.report("min_distance_m", min_true_distance_);
      c.report("final_distance_m", last_true_distance_);
      c.report("collided", collided_);
    }
    const bool stalled = !done_ && moving_seen_ && judged_ && last_judged_t_ - last_progress_t_ >= stall_s_;
    c.report("task_done", done_);
    c.report("stalled", stalled);
    c.report("timed_out", timed_out_ && !done_);
    c.report("reference_done", reference_done_);
    c.report("no_progress_s", moving_seen_ && judged_ ? last_judged_t_ - last_progress_t_ : 0.0);
    c.report("ee_error_cycles", static_cast<std::int64_t>(judged_cycles_));
    if (judged_) {
      // Nothing measured (no cycle had both a joint state and a reference): no figure, rather
      // than a 0 that would read as a perfect run.
      c.report("max_ee_error_m", max_ee_error_);
      c.report("max_ee_error_moving_m", max_ee_error_moving_);
      c.report("final_ee_error_m", final_error_);
      c.report("final_ee_orientation_error_rad", final_orientation_error_);
      c.report("final_tool_speed_m_s", final_speed_);
    }
    c.report("controller_min_distance_m", min_controller_distance_);
    if (have_figures_) {
      c.report("controller_max_ee_error_m", controller_max_ee_error_);
      if (have_psi_) {
        c.report("arm_angle_change_deg", (last_psi_ - psi_start_) * 180.0 / M_PI);
        c.report("arm_angle_max_deg", max_abs_psi_ * 180.0 / M_PI);
      }
      c.report("final_repulsion_N", last_.repulsion);
      // Every diagnostic of the laws, by name: its last value and its largest magnitude.
      for (std::uint32_t k = 0; k < last_.diagnostic_count && k < 8; ++k) {
        if (!diagnostic_seen_[k]) continue;
        const std::string name = last_.diagnostics[k].name;
        c.report("diagnostic_final_" + name, diagnostic_last_[k]);
        c.report("diagnostic_max_abs_" + name, diagnostic_max_abs_[k]);
      }
      if (last_.d_min >= 0) c.report("controller_final_distance_m", last_.d_min);
    }
    c.report("max_repulsion_N", max_repulsion_);
    // From the first cycle the truth is below reaction_distance_m to the first cycle the
    // controller pushes or holds in emergency (negative: it acted first, the map putting the
    // obstacle nearer).
    if (first_below_ns_ != kNever && first_repulsion_ns_ != kNever)
      c.report("reaction_ms", 1e-6 * static_cast<double>(first_repulsion_ns_ - first_below_ns_));
    if (loops_ > 0) {
      c.report("loops_completed", static_cast<std::int64_t>(loops_));
      if (have_truth_) {
        c.report("loop_min_distance_first_m", first_loop_.min_distance);
        c.report("loop_min_distance_last_m", last_loop_.min_distance);
      }
      c.report("loop_max_ee_error_first_m", first_loop_.max_ee_error);
      c.report("loop_max_ee_error_last_m", last_loop_.max_ee_error);
    }
    c.report("emergency_cycles", static_cast<std::int64_t>(emergency_cycles_));
    c.report("safe_hold_cycles", static_cast<std::int64_t>(hold_cycles_));
    c.report("fallback_requested_cycles", static_cast<std::int64_t>(fallback_cycles_));
    // The simulated time the run was judged at (done, stalled or timed out): what a lockstep run
    // repeats; the cycles between the verdict and the graph's stop depend on the machine.
    c.report("simulated_time_s", verdict_t_ >= 0.0 ? verdict_t_ : std::max(t_, last_judged_t_));
    if (have_truth_ && compared_cycles_ > 0) {
      c.report("perception_overstatement_max_m", max_overstatement_);
      c.report("perception_understatement_max_m", max_understatement_);
      c.report("perception_overstated_cycles", static_cast<std::int64_t>(overstated_cycles_));
      c.report("perception_compared_cycles", static_cast<std::int64_t>(compared_cycles_));
      c.report("perception_first_seen_s", first_seen_s_);
    }
    const char* verdict = done_ ? "done" : stalled ? "stalled" : timed_out_ ? "timed out" : "not done";
    log_->info("summary: task {}; d_true_min {:.1f} mm{}, e_max {:.3f} mm, e_final {:.4f} mm ({} cycles), psi {:+.1f} deg, "
               "f {:.1f} N",
               verdict, min_true_distance_ * 1e3, collided_ ? " COLLIDED" : "", max_ee_error_ * 1e3, final_error_ * 1e3,
               judged_cycles_, have_psi_ ? (last_psi_ - psi_start_) * 180.0 / M_PI : 0.0, last_.repulsion);
    return Status::Ok();
  }

 private:
  // The tool as measured at one joint state, and the reference of one cycle.
  struct ToolSample {
    std::uint64_t cycle = 0;
    double t = 0.0;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    double speed = 0.0, angular_speed = 0.0;
    bool valid = false;
  };
  struct ReferenceSample {
    std::uint64_t cycle = 0;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    double progress = 0.0;
    std::uint8_t phase = selfmotion_msgs_kPhaseMoving;
    bool started = false;  // the task had started moving by this reference
    bool valid = false;
  };

  // Lockstep: truth and controller status wait here until the judge has reached their cycle, so
  // that the figures cover exactly the cycles up to the verdict, in cycle order, however the
  // streams interleave on the machine (a lockstep run's summary repeats).
  template <class T>
  struct Held {
    std::vector<T> samples = std::vector<T>(kRing);
    std::vector<char> valid = std::vector<char>(kRing, 0);
  };
  template <class T>
  void hold(Held<T>& held, const T& sample) {
    const std::uint64_t cycle = sample.stamp.cycle;
    if (cycle > last_held_cycle()) return;  // after the verdict
    if (released_any_ && cycle <= released_) return absorb_held(sample);  // late: the judge is past it
    // A judge far behind (no joint states): release the oldest rather than overwrite them.
    if (cycle >= kRing / 2 && (!released_any_ || cycle - kRing / 2 > released_)) release(cycle - kRing / 2);
    held.samples[cycle % kRing] = sample;
    held.valid[cycle % kRing] = 1;
    newest_held_ = std::max(newest_held_, cycle);
  }
  void absorb_held(const msg::SimTruth& t) { absorb_truth(t); }
  void absorb_held(const msg::ControllerStatus& st) { absorb(st); }
  template <class T>
  void release_one(Held<T>& held, std::uint64_t cycle) {
    const std::size_t i = cycle % kRing;
    if (held.valid[i] && held.samples[i].stamp.cycle == cycle) absorb_held(held.samples[i]);
    held.valid[i] = 0;
  }
  // Absorbs the held samples of every cycle up to `cycle`, in cycle order.
  void release(std::uint64_t cycle) {
    if (released_any_ && cycle <= released_) return;
    std::uint64_t from = released_any_ ? released_ + 1 : first_held_cycle();
    if (cycle >= from + kRing) from = cycle - kRing + 1;
    for (std::uint64_t c = from; c <= cycle; ++c) {
      release_one(held_truth_, c);
      release_one(held_status_, c);
    }
    released_ = cycle;
    released_any_ = true;
  }
  std::uint64_t first_held_cycle() const {
    std::uint64_t first = std::numeric_limits<std::uint64_t>::max();
    for (std::size_t i = 0; i < kRing; ++i) {
      if (held_truth_.valid[i]) first = std::min<std::uint64_t>(first, held_truth_.samples[i].stamp.cycle);
      if (held_status_.valid[i]) first = std::min<std::uint64_t>(first, held_status_.samples[i].stamp.cycle);
    }
    return first == std::numeric_limits<std::uint64_t>::max() ? 0 : first;
  }

  void absorb_truth(const msg::SimTruth& t) {
    have_truth_ = true;
    if (t.stamp.cycle >= last_truth_cycle_) {
      last_truth_cycle_ = t.stamp.cycle;
      last_true_distance_ = t.min_distance;
    }
    min_true_distance_ = std::min(min_true_distance_, t.min_distance);
    loop_.min_distance = std::min(loop_.min_distance, t.min_distance);
    collided_ = collided_ || t.in_contact || t.min_distance <= 0.0;
    if (t.min_distance < reaction_distance_) first_below_ns_ = std::min(first_below_ns_, t.stamp.time_ns);
    Slot& slot = truth_ring_[t.stamp.cycle % kRing];
    slot = {t.stamp.cycle, t.min_distance, true};
    compare(t.stamp.cycle);
  }

  // Time since the run's first sample of any kind, s.
  double time_of(const msg::Stamp& stamp) {
    const double t = static_cast<double>(stamp.time_ns) * 1e-9;
    if (!clock_started_) {
      clock_started_ = true;
      t0_ = t;
    }
    return t - t0_;
  }

  void absorb_reference(const msg::CartesianReference& r) {
    if (moving_seen_ && progress_ > 0.5 && r.progress < 0.5) end_loop();
    phase_ = r.phase;
    progress_ = r.progress;
    if (phase_ == selfmotion_msgs_kPhaseMoving && progress_ > 0) moving_seen_ = true;
    if (phase_ == selfmotion_msgs_kPhaseDone && moving_seen_) reference_done_ = true;
    ReferenceSample s;
    s.cycle = r.stamp.cycle;
    s.p = Eigen::Vector3d(r.p_B[0], r.p_B[1], r.p_B[2]);
    s.q = Eigen::Quaterniond(r.quat_B[0], r.quat_B[1], r.quat_B[2], r.quat_B[3]);
    if (s.q.norm() > 0) s.q.normalize();
    s.progress = r.progress;
    s.phase = r.phase;
    s.started = moving_seen_;
    s.valid = true;
    newest_reference_ = s;
    if (!lockstep_) return;  // realtime: each joint state meets the newest reference
    ReferenceSample& slot = reference_ring_[s.cycle % kRing];
    slot = s;
    pair(s.cycle);
  }

  void absorb_joint_state(const msg::JointState& j) {
    // A fault ends the run (the driver reports it and the run stops, exit 1): in lockstep nothing
    // after the first faulted state counts, so the figures do not depend on how many cycles the
    // braked arm runs before the stop lands.
    if (j.driver_state == selfmotion_msgs_kDriverStateFault && !fault_seen_) {
      fault_seen_ = true;
      end_at(j.stamp.cycle);
    }
    arm::Vector7 q, q_dot;
    for (int i = 0; i < arm::kDof; ++i) {
      q[i] = j.q[i];
      q_dot[i] = j.q_dot[i];
    }
    arm::forward_kinematics(*model_, *data_, q);
    arm::tip_jacobian(*model_, *data_);
    const arm::Vector6 twist = data_->J_BT * q_dot;
    ToolSample s;
    s.cycle = j.stamp.cycle;
    s.t = time_of(j.stamp);
    s.p = data_->X_BT.translation();
    s.q = Eigen::Quaterniond(data_->X_BT.rotation());
    s.speed = twist.head<3>().norm();
    s.angular_speed = twist.tail<3>().norm();
    s.valid = true;
    if (!lockstep_) {
      if (newest_reference_.valid) judge(s, newest_reference_);
      return;
    }
    tool_ring_[s.cycle % kRing] = s;
    pair(s.cycle);
  }

  // The verdict's cycle: nothing after it counts (lockstep).
  void end_at(std::uint64_t cycle) {
    if (lockstep_ && cycle < end_cycle_) end_cycle_ = cycle;
  }

  // Lockstep: the tool and the reference of one cycle, once both have arrived (either order).
  void pair(std::uint64_t cycle) {
    ToolSample& tool = tool_ring_[cycle % kRing];
    ReferenceSample& ref = reference_ring_[cycle % kRing];
    if (!tool.valid || !ref.valid || tool.cycle != cycle || ref.cycle != cycle) return;
    tool.valid = ref.valid = false;  // each cycle once
    if (cycle > end_cycle_) return;
    judge(tool, ref);
    release(std::min(cycle, last_held_cycle()));
  }

  // The last cycle whose truth and status count: the one before the verdict's. The status of
  // the verdict's own cycle may never come (the stop can end the loop before the controller
  // computes it, e.g. while the monitor waits for its map); the one before always came before
  // the joint state the verdict was made on.
  std::uint64_t last_held_cycle() const {
    if (end_cycle_ == std::numeric_limits<std::uint64_t>::max()) return end_cycle_;  // no verdict yet
    return end_cycle_ > 0 ? end_cycle_ - 1 : 0;
  }

  // One cycle of the task: the measured tool against its reference.
  void judge(const ToolSample& tool, const ReferenceSample& ref) {
    const double error = (ref.p - tool.p).norm();
    const double orientation_error = ref.q.angularDistance(tool.q);
    const double t = tool.t;
    judged_ = true;
    ++judged_cycles_;
    last_judged_t_ = t;
    max_ee_error_ = std::max(max_ee_error_, error);
    if (ref.phase == selfmotion_msgs_kPhaseMoving && ref.started) {
      max_ee_error_moving_ = std::max(max_ee_error_moving_, error);
      loop_.max_ee_error = std::max(loop_.max_ee_error, error);
    }
    final_error_ = error;
    final_orientation_error_ = orientation_error;
    final_speed_ = tool.speed;

    const bool at_rest = tool.speed <= rest_speed_ && tool.angular_speed <= rest_angular_speed_;
    const bool final_phase = ref.phase == selfmotion_msgs_kPhaseDone && ref.started;
    const bool at_goal = final_phase && error <= done_tolerance_ && orientation_error <= done_orientation_tolerance_;
    if (at_goal && at_rest) {
      if (!settling_) settle_from_ = t;
      settling_ = true;
    } else {
      settling_ = false;
    }
    // Progress: the reference moved on, or the tool came closer to it than ever since (by a tenth
    // of a tolerance: a tool that vibrates in place makes none), or it is at the goal.
    bool progressed = at_goal;
    // The reference moved on: its progress changed, or its pose (a goal received at run time, after
    // the task's end, moves the pose at progress 1).
    const bool moved = ref.p != judged_p_ || ref.q.coeffs() != judged_q_.coeffs();
    if (!ref.started || ref.progress != judged_progress_ || moved) {
      progressed = true;
      best_error_ = error;
      best_orientation_error_ = orientation_error;
    } else if (error < best_error_ - 0.1 * done_tolerance_ ||
               orientation_error < best_orientation_error_ - 0.1 * done_orientation_tolerance_) {
      progressed = true;
      best_error_ = std::min(best_error_, error);
      best_orientation_error_ = std::min(best_orientation_error_, orientation_error);
    }
    if (progressed) last_progress_t_ = t;
    judged_progress_ = ref.progress;
    judged_p_ = ref.p;
    judged_q_ = ref.q;

    if (!done_ && settling_ && t - settle_from_ >= settle_s_) {
      done_ = true;
      verdict_t_ = t;
      end_at(tool.cycle);
      log_->info("task done at t = {:.2f} s: the tool {:.3f} mm and {:.4f} rad from the goal, at rest ({:.2f} mm/s) "
                 "for {:.1f} s",
                 t, error * 1e3, orientation_error, tool.speed * 1e3, settle_s_);
      stop();
    }
    // A tool resting away from the goal gets the time a done one settles for, then the run ends.
    if (!done_ && final_phase && t - last_progress_t_ >= std::max(stall_s_, settle_s_) && !stall_logged_) {
      stall_logged_ = true;
      if (verdict_t_ < 0.0) verdict_t_ = t;
      end_at(tool.cycle);
      log_->warn("task stalled at t = {:.2f} s: the reference is done, the tool rests {:.1f} mm and {:.3f} rad from "
                 "the goal (tolerance {:.1f} mm, {:.3f} rad)",
                 t, error * 1e3, orientation_error, done_tolerance_ * 1e3, done_orientation_tolerance_);
      stop();
    }
  }

  // The laws' diagnostics (the controller keeps their slots for the run); NaN, a value the
  // active law does not compute (a path law's arm angle), leaves the last one standing.
  void absorb_diagnostics(const msg::ControllerStatus& st) {
    for (std::uint32_t k = 0; k < st.diagnostic_count && k < 8; ++k) {
      const double v = st.diagnostics[k].value;
      if (!std::isfinite(v)) continue;
      diagnostic_seen_[k] = true;
      diagnostic_last_[k] = v;
      diagnostic_max_abs_[k] = std::max(diagnostic_max_abs_[k], std::abs(v));
    }
    // The arm angle's change from its first value: the paper's figure (AVOIDANCE.md).
    if (psi_slot_ < 0 || psi_slot_ >= static_cast<int>(st.diagnostic_count) ||
        std::strncmp(st.diagnostics[psi_slot_].name, "psi", sizeof(st.diagnostics[0].name)) != 0)
      psi_slot_ = find_diagnostic(st, "psi");
    if (psi_slot_ < 0) return;
    const double psi = st.diagnostics[psi_slot_].value;
    if (!std::isfinite(psi)) return;
    if (!have_psi_) psi_start_ = psi;
    have_psi_ = true;
    last_psi_ = psi;
    max_abs_psi_ = std::max(max_abs_psi_, std::abs(psi - psi_start_));
  }

  void absorb(const msg::ControllerStatus& st) {
    t_ = time_of(st.stamp);
    // A safe-hold status carries no figures (the controller holds, its law does not run): its
    // zeros are not an error of 0 nor an arm angle of 0.
    const bool figures = st.mode != selfmotion_msgs_kModeSafeHold;
    if (figures) {
      have_figures_ = true;
      if (st.stamp.cycle >= last_.stamp.cycle) last_ = st;
      absorb_diagnostics(st);
      max_repulsion_ = std::max(max_repulsion_, st.repulsion);
      controller_max_ee_error_ = std::max(controller_max_ee_error_, st.ee_position_error);
    }
    // The controller acts: it pushes the elbow away, or (for a part self-motion cannot move) holds.
    if (st.repulsion > 0 || st.mode == selfmotion_msgs_kModeEmergency)
      first_repulsion_ns_ = std::min(first_repulsion_ns_, st.stamp.time_ns);
    if (st.d_min >= 0) {
      min_controller_distance_ = std::min(min_controller_distance_, st.d_min);
      seen_ring_[st.stamp.cycle % kRing] = {st.stamp.cycle, st.d_min, true};
      compare(st.stamp.cycle);
    }
    if (st.mode == selfmotion_msgs_kModeEmergency) ++emergency_cycles_;
    if (st.mode == selfmotion_msgs_kModeSafeHold) ++hold_cycles_;
    if (st.mode == selfmotion_msgs_kModeFallbackRequested) ++fallback_cycles_;
    if (progress_s_ > 0 && t_ >= next_progress_) {
      next_progress_ = t_ + progress_s_;
      log_->info("t={:6.2f} s  {:7s} {:3.0f}%  d_true={:6.1f} mm  d_seen={:6.1f} mm  psi={:+6.1f} deg  f={:6.1f} N  e={:.3f} mm",
                 t_, phase_name(), progress_ * 100, have_truth_ ? last_true_distance_ * 1e3 : -1.0, st.d_min * 1e3,
                 have_psi_ ? (last_psi_ - psi_start_) * 180.0 / M_PI : 0.0, st.repulsion, final_error_ * 1e3);
    }
    if (t_ >= max_duration_s_ && !done_ && !timed_out_) {
      timed_out_ = true;
      if (verdict_t_ < 0.0) verdict_t_ = t_;
      end_at(st.stamp.cycle);
      log_->warn("task not done after max_duration_s = {:.1f} s: the run stops", max_duration_s_);
      stop();
    }
  }

  void stop() {
    if (!stop_sent_) ctx_->request_stop();
    stop_sent_ = true;
  }

  void end_loop() {
    ++loops_;
    if (loops_ == 1) first_loop_ = loop_;
    last_loop_ = loop_;
    log_->info("loop {} done at t = {:.2f} s: d_true_min {:.1f} mm, e_max {:.3f} mm", loops_, t_,
               loop_.min_distance * 1e3, loop_.max_ee_error * 1e3);
    loop_ = {};
  }

  // The seen and the true distance of one cycle, once both have arrived (either order).
  void compare(std::uint64_t cycle) {
    Slot& truth = truth_ring_[cycle % kRing];
    Slot& seen = seen_ring_[cycle % kRing];
    if (!truth.valid || !seen.valid || truth.cycle != cycle || seen.cycle != cycle) return;
    truth.valid = seen.valid = false;  // each cycle once
    if (seen.distance < compare_below_ && !seeing_) {
      seeing_ = true;
      first_seen_s_ = t_;
    }
    if (!seeing_ || !(truth.distance < compare_below_)) return;
    const double error = seen.distance - truth.distance;
    ++compared_cycles_;
    max_overstatement_ = std::max(max_overstatement_, error);
    max_understatement_ = std::max(max_understatement_, -error);
    if (error > overstatement_tolerance_) ++overstated_cycles_;
  }

  const char* phase_name() const {
    switch (phase_) {
      case selfmotion_msgs_kPhaseMoving: return moving_seen_ ? "moving" : "waiting";
      case selfmotion_msgs_kPhaseHolding: return "holding";
      case selfmotion_msgs_kPhaseDone: return "done";
      default: return "?";
    }
  }

  Context* ctx_ = nullptr;
  InputPort<msg::ControllerStatus>* status_in_ = nullptr;
  InputPort<msg::JointState>* joint_state_in_ = nullptr;
  InputPort<msg::SimTruth>* truth_in_ = nullptr;
  InputPort<msg::CartesianReference>* reference_in_ = nullptr;
  std::shared_ptr<spdlog::logger> log_;
  std::unique_ptr<arm::ArmModel> model_;
  std::unique_ptr<arm::ArmData> data_;
  bool lockstep_ = true;
  double settle_s_ = 4.0, max_duration_s_ = 60.0, progress_s_ = 1.0, stall_s_ = 2.0;
  double done_tolerance_ = 0.001, done_orientation_tolerance_ = 0.01, rest_speed_ = 0.001, rest_angular_speed_ = 0.1;

  // The task (from the reference).
  bool moving_seen_ = false, reference_done_ = false;
  std::uint8_t phase_ = selfmotion_msgs_kPhaseMoving;
  double progress_ = 0.0;
  // The judge (from tool and reference of one cycle).
  static constexpr std::size_t kRing = 4096;  // cycles a sample may wait for its partner, or back
  std::vector<ToolSample> tool_ring_;
  std::vector<ReferenceSample> reference_ring_;
  ReferenceSample newest_reference_;
  bool judged_ = false, settling_ = false, done_ = false, timed_out_ = false, stall_logged_ = false;
  bool fault_seen_ = false;  // a joint state of a faulted driver arrived
  bool stop_sent_ = false;
  std::uint64_t judged_cycles_ = 0;
  double settle_from_ = 0.0, last_progress_t_ = 0.0, last_judged_t_ = 0.0, judged_progress_ = -1.0;
  double best_error_ = 0.0, best_orientation_error_ = 0.0;  // since the reference last moved on
  Eigen::Vector3d judged_p_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond judged_q_ = Eigen::Quaterniond::Identity();
  double max_ee_error_ = 0.0, max_ee_error_moving_ = 0.0, final_error_ = 0.0, final_orientation_error_ = 0.0;
  double final_speed_ = 0.0;
  // Time.
  bool clock_started_ = false;
  double t0_ = 0.0, t_ = 0.0, next_progress_ = 0.0;
  double verdict_t_ = -1.0;  // when the task was judged done, stalled or timed out
  // Lockstep: the verdict's cycle, the truth and statuses waiting for the judge.
  std::uint64_t end_cycle_ = std::numeric_limits<std::uint64_t>::max();
  std::uint64_t released_ = 0, newest_held_ = 0, last_truth_cycle_ = 0;
  bool released_any_ = false;
  Held<msg::SimTruth> held_truth_;
  Held<msg::ControllerStatus> held_status_;
  // The controller's figures (statuses that carry them: every mode but safe hold).
  bool have_truth_ = false, collided_ = false, have_figures_ = false;
  double psi_start_ = 0.0, last_psi_ = 0.0;
  bool have_psi_ = false;
  int psi_slot_ = -1;
  std::array<bool, 8> diagnostic_seen_{};
  std::array<double, 8> diagnostic_last_{}, diagnostic_max_abs_{};
  static constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();
  std::int64_t first_below_ns_ = kNever, first_repulsion_ns_ = kNever;
  double reaction_distance_ = 0.05;
  double min_true_distance_ = 1e9, last_true_distance_ = 1e9, min_controller_distance_ = 1e9;
  double controller_max_ee_error_ = 0.0, max_abs_psi_ = 0.0, max_repulsion_ = 0.0;
  std::uint64_t emergency_cycles_ = 0, hold_cycles_ = 0, fallback_cycles_ = 0;
  msg::ControllerStatus last_{};
  struct LoopFigures {
    double min_distance = 1e9, max_ee_error = 0.0;
  };
  LoopFigures loop_, first_loop_, last_loop_;
  std::uint64_t loops_ = 0;

  struct Slot {
    std::uint64_t cycle = 0;
    double distance = 0.0;
    bool valid = false;
  };
  std::array<Slot, kRing> truth_ring_{}, seen_ring_{};
  double compare_below_ = 0.1, overstatement_tolerance_ = 0.001;
  double max_overstatement_ = -1e9, max_understatement_ = -1e9;
  std::uint64_t compared_cycles_ = 0, overstated_cycles_ = 0;
  bool seeing_ = false;
  double first_seen_s_ = -1.0;
};

}  // namespace selfmotion::components

SELFMOTION_COMPONENT(selfmotion::components::TaskMonitor);
