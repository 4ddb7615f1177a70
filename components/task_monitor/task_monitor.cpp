// task_monitor: watches a task run and writes its figures into the run's summary; stops the run
// once the task is done and has settled. Prints a progress line while the task runs. A looping
// task (trajectory loop: true) is never done: the run lasts max_duration_s or --duration, and
// each loop (the reference's progress falling back to its start) logs and keeps its figures.
//
// Ports (in)  status     ControllerStatus    required; triggers the step (dispatch: thread)
//             truth      SimTruth            optional; the simulator's true distances and contacts
//             reference  CartesianReference  optional; the task's phase (moving, holding, done)
// Params      settle_s (stop this long after the task is done), max_duration_s, progress_period_s,
//             compare_below_m, overstatement_tolerance_m
// Summary     min_distance_m, final_distance_m, collided (from truth), controller_min_distance_m, max_ee_error_m
//             (while moving), final_ee_error_m, final_ee_orientation_error_rad,
//             arm_angle_change_deg, arm_angle_max_deg, final_repulsion_N, max_repulsion_N,
//             task_done, stalled, emergency_cycles, safe_hold_cycles, fallback_requested_cycles;
//             with truth: perception_overstatement_max_m, perception_understatement_max_m,
//             perception_overstated_cycles (the controller's d_min against the true distance of
//             the same cycle, wherever the truth is below compare_below_m, from the first cycle
//             the controller sees something below it: before the first map nothing is seen);
//             once a loop completed: loops_completed, loop_min_distance_{first,last}_m,
//             loop_max_ee_error_{first,last}_m (the first and the last completed loop)
// Not real-time: it only reads. Time comes from the samples' stamps (simulated in lockstep).
#include <algorithm>
#include <array>
#include <cmath>

#include "selfmotion/runtime/component.hpp"

namespace selfmotion::components {

class TaskMonitor final : public Component {
 public:
  static PluginManifest manifest() {
    return ManifestBuilder("task_monitor", PluginKind::kComponent,
                           "task figures into the run summary; stops the run when the task has settled")
        .input<msg::ControllerStatus>("status", "controller status; triggers the step")
        .input<msg::SimTruth>("truth", "the simulator's ground truth", false)
        .input<msg::CartesianReference>("reference", "the task reference (for its phase)", false)
        .param_double("settle_s", 4.0, 0.0, 1e4, "s", "stop the run this long after the task is done")
        .param_double("max_duration_s", 60.0, 0.1, 1e6, "s", "stop the run after this long whatever happens")
        .param_double("progress_period_s", 1.0, 0.0, 1e4, "s", "a progress line this often (0: none)")
        .param_double("compare_below_m", 0.1, 0.0, 100.0, "m",
                      "the seen distance is compared with the truth where the truth is below this")
        .param_double("overstatement_tolerance_m", 0.001, 0.0, 1.0, "m",
                      "perception_overstated_cycles counts cycles seen farther than the truth by more")
        .build();
  }

  Status configure(Context& ctx) override {
    ctx_ = &ctx;
    status_in_ = ctx.input<msg::ControllerStatus>("status");
    truth_in_ = ctx.input<msg::SimTruth>("truth");
    reference_in_ = ctx.input<msg::CartesianReference>("reference");
    settle_s_ = ctx.params().get_double("settle_s");
    max_duration_s_ = ctx.params().get_double("max_duration_s");
    progress_s_ = ctx.params().get_double("progress_period_s");
    compare_below_ = ctx.params().get_double("compare_below_m");
    overstatement_tolerance_ = ctx.params().get_double("overstatement_tolerance_m");
    truth_ring_.fill({});
    seen_ring_.fill({});
    log_ = ctx.logger();
    return Status::Ok();
  }

  StepResult step(const StepInfo&) override {
    msg::SimTruth truth;
    truth_in_->take_each(truth, [this](const msg::SimTruth& t) {
      have_truth_ = true;
      last_true_distance_ = t.min_distance;
      min_true_distance_ = std::min(min_true_distance_, t.min_distance);
      loop_.min_distance = std::min(loop_.min_distance, t.min_distance);
      collided_ = collided_ || t.in_contact || t.min_distance <= 0.0;
      Slot& slot = truth_ring_[t.stamp.cycle % kRing];
      slot = {t.stamp.cycle, t.min_distance, true};
      compare(t.stamp.cycle);
    });
    msg::CartesianReference ref;
    if (reference_in_->take(ref)) {
      if (moving_seen_ && progress_ > 0.5 && ref.progress < 0.5) end_loop();
      phase_ = ref.phase;
      progress_ = ref.progress;
      if (phase_ == selfmotion_msgs_kPhaseMoving && progress_ > 0) moving_seen_ = true;
    }
    msg::ControllerStatus s;
    status_in_->take_each(s, [this](const msg::ControllerStatus& st) { absorb(st); });
    return StepResult::kOk;
  }

  Status deactivate() override {
    auto& c = *ctx_;
    if (have_truth_) {
      c.report("min_distance_m", min_true_distance_);
      c.report("final_distance_m", last_true_distance_);
      c.report("collided", collided_);
    }
    c.report("controller_min_distance_m", min_controller_distance_);
    c.report("max_ee_error_m", max_ee_error_);
    c.report("final_ee_error_m", last_.ee_position_error);
    c.report("final_ee_orientation_error_rad", last_.ee_orientation_error);
    c.report("arm_angle_change_deg", (last_.psi - psi_start_) * 180.0 / M_PI);
    c.report("arm_angle_max_deg", max_abs_psi_ * 180.0 / M_PI);
    c.report("final_repulsion_N", last_.repulsion);
    c.report("max_repulsion_N", max_repulsion_);
    c.report("task_done", done_seen_);
    c.report("stalled", !done_seen_ && loops_ == 0);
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
    c.report("simulated_time_s", t_);
    if (have_truth_ && compared_cycles_ > 0) {
      c.report("perception_overstatement_max_m", max_overstatement_);
      c.report("perception_understatement_max_m", max_understatement_);
      c.report("perception_overstated_cycles", static_cast<std::int64_t>(overstated_cycles_));
      c.report("perception_compared_cycles", static_cast<std::int64_t>(compared_cycles_));
      c.report("perception_first_seen_s", first_seen_s_);
    }
    log_->info("summary: d_true_min {:.1f} mm{}, e_max {:.3f} mm, e_final {:.4f} mm, psi {:+.1f} deg, f {:.1f} N",
               min_true_distance_ * 1e3, collided_ ? " COLLIDED" : "", max_ee_error_ * 1e3,
               last_.ee_position_error * 1e3, (last_.psi - psi_start_) * 180.0 / M_PI, last_.repulsion);
    return Status::Ok();
  }

 private:
  void absorb(const msg::ControllerStatus& st) {
    const double stamp = static_cast<double>(st.stamp.time_ns) * 1e-9;
    if (!started_) {
      started_ = true;
      t0_ = stamp;
      psi_start_ = st.psi;
    }
    t_ = stamp - t0_;
    last_ = st;
    max_abs_psi_ = std::max(max_abs_psi_, std::abs(st.psi - psi_start_));
    max_repulsion_ = std::max(max_repulsion_, st.repulsion);
    if (st.d_min >= 0) {
      min_controller_distance_ = std::min(min_controller_distance_, st.d_min);
      seen_ring_[st.stamp.cycle % kRing] = {st.stamp.cycle, st.d_min, true};
      compare(st.stamp.cycle);
    }
    if (phase_ == selfmotion_msgs_kPhaseMoving && moving_seen_) {
      max_ee_error_ = std::max(max_ee_error_, st.ee_position_error);
      loop_.max_ee_error = std::max(loop_.max_ee_error, st.ee_position_error);
    }
    if (st.mode == selfmotion_msgs_kModeEmergency) ++emergency_cycles_;
    if (st.mode == selfmotion_msgs_kModeSafeHold) ++hold_cycles_;
    if (st.mode == selfmotion_msgs_kModeFallbackRequested) ++fallback_cycles_;
    if (phase_ == selfmotion_msgs_kPhaseDone && moving_seen_) {
      if (!done_seen_) done_at_ = t_;
      done_seen_ = true;
    }
    if (progress_s_ > 0 && t_ >= next_progress_) {
      next_progress_ = t_ + progress_s_;
      log_->info("t={:6.2f} s  {:7s} {:3.0f}%  d_true={:6.1f} mm  d_seen={:6.1f} mm  psi={:+6.1f} deg  f={:6.1f} N  e={:.3f} mm",
                 t_, phase_name(), progress_ * 100, have_truth_ ? last_true_distance_ * 1e3 : -1.0, st.d_min * 1e3,
                 (st.psi - psi_start_) * 180.0 / M_PI, st.repulsion, st.ee_position_error * 1e3);
    }
    if ((done_seen_ && t_ - done_at_ >= settle_s_) || t_ >= max_duration_s_) {
      if (!stop_sent_) ctx_->request_stop();
      stop_sent_ = true;
    }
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
  InputPort<msg::SimTruth>* truth_in_ = nullptr;
  InputPort<msg::CartesianReference>* reference_in_ = nullptr;
  std::shared_ptr<spdlog::logger> log_;
  double settle_s_ = 4.0, max_duration_s_ = 60.0, progress_s_ = 1.0;

  bool started_ = false, have_truth_ = false, collided_ = false, moving_seen_ = false, done_seen_ = false;
  bool stop_sent_ = false;
  std::uint8_t phase_ = selfmotion_msgs_kPhaseMoving;
  double progress_ = 0.0;
  double t0_ = 0.0, t_ = 0.0, done_at_ = 0.0, next_progress_ = 0.0, psi_start_ = 0.0;
  double min_true_distance_ = 1e9, last_true_distance_ = 1e9, min_controller_distance_ = 1e9;
  double max_ee_error_ = 0.0, max_abs_psi_ = 0.0, max_repulsion_ = 0.0;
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
  static constexpr std::size_t kRing = 4096;  // cycles a truth may wait for its status, or back
  std::array<Slot, kRing> truth_ring_{}, seen_ring_{};
  double compare_below_ = 0.1, overstatement_tolerance_ = 0.001;
  double max_overstatement_ = -1e9, max_understatement_ = -1e9;
  std::uint64_t compared_cycles_ = 0, overstated_cycles_ = 0;
  bool seeing_ = false;
  double first_seen_s_ = -1.0;
};

}  // namespace selfmotion::components

SELFMOTION_COMPONENT(selfmotion::components::TaskMonitor);
