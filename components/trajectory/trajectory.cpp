// trajectory: the Cartesian reference of the tool point, and the joint reference of planned paths.
//
// The task: hold at the first waypoint for start_hold_s, then move segment by segment to each
// next waypoint, rest-to-rest along s(u) = 35u^4 - 84u^5 + 70u^6 - 20u^7 (zero velocity,
// acceleration and jerk at both ends of every segment); the orientation turns along the geodesic
// between the waypoints' orientations on the same timing; at the end it holds (phase done).
// With loop it never ends: loop_hold_s at rest, the waypoints back to the first, loop_hold_s at
// rest, and again (progress is the fraction of the current loop).
//
// Ports:   reference        (CartesianReference) out: p_B, quat_B (w x y z), v_B, w_B, a_B,
//                           alpha_B, progress, phase kPhaseMoving | kPhaseHolding | kPhaseDone
//          goal             (CartesianReference) out: the task's goal (last waypoint, phase
//                           kPhaseDone), once at the first step: the planner's goal (a reader
//                           that comes later gets it through durability transient_local)
//          joint_reference  (JointReference) out, once a joint path has arrived: q, q_dot,
//                           q_ddot, the path's phase (kPhaseMoving, then kPhaseDone)
//          joint_state      (JointState) optional in; lockstep graphs: triggers the step, its
//                           stamp is the time and the cycle of the published references
//          status           (ControllerStatus) optional in; kModeEmergency or kModeSafeHold holds
//                           the task, kModeNormal or kModeAvoiding resumes it; with
//                           hold_on_fallback_request, kModeFallbackRequested holds it until a
//                           joint path arrives
//          new_goal         (CartesianReference) optional in; a tool goal received at run time
//                           (p_B, quat_B; e.g. the ros2_bridge's goal): it replaces the rest of
//                           the task. The task comes to rest first (at once where the reference
//                           rests, else along a hold ramp), then the goal is checked from there
//                           (goal_plan.hpp, on a worker thread: reach along the segment, the
//                           shortest feasible duration from the measured q) and followed by one
//                           rest-to-rest segment; a refused goal leaves the task as it was (it
//                           resumes), logged (throttled) and counted; an accepted one is
//                           re-published on `goal`. Needs urdf.
//          joint_path       (JointPath) optional in; a timed joint path, followed by cubic Hermite
//                           interpolation; the Cartesian task holds until the path ends, then
//                           resumes, or with joint_path_end: finish ends where the path took the tool.
//                           Lockstep: a path starts at its due_ns, and the step of time t waits
//                           (up to path_wait_ms of wall clock, then the run faults) until the
//                           publisher has promised every path due by t (watermark_ns >= t), as
//                           the fallback planner does: the loop waits for planning as for the bus
// Requests: "hold", "resume" (a NodeRequest on sm/_request), held apart from the status input.
// Params:  waypoints, durations, orientation_wxyz, start_hold_s, hold_ramp_s, emergency_hold_ramp_s,
//          hold_on_fallback_request, joint_path_end, loop, loop_hold_s; with urdf (and tip) the
//          pre-flight (task_check.hpp): start_tolerance, start_orientation_tolerance_deg,
//          feasibility_margin, joint_acceleration_limit; goals: goal_min_duration_s,
//          goal_max_duration_s (see manifest()).
// Summary (with new_goal connected): <node>.goals_received, .goals_accepted, .goals_refused,
//          .goals_superseded; of the last accepted goal: .goal_position_m, .goal_orientation_wxyz,
//          .goal_duration_s, .goal_shortest_duration_s.
// Pre-flight (with urdf): at configure every waypoint and segment within reach (Status::Invalid);
//          on the first joint state the measured tool at the first waypoint and every segment
//          feasible from the measured q; nothing is published before that has passed, and a
//          refusal (Context::refuse) publishes nothing at all (the controller holds), exit 2.
// Activation:
//   realtime graphs: periodic (`rate: 1000`); time is StepInfo.time_ns since the first step, the
//     references carry that time and the step's cycle.
//   lockstep graphs: `trigger: [joint_state]`; one reference per joint state, time is its
//     stamp.time_ns (simulated time) since the first joint state, and the reference carries the
//     joint state's stamp unchanged, so the controller pairs reference and state of one cycle.
// Holding is time scaling: task time advances at sigma in [0, 1], ramped over hold_ramp_s along
// the same polynomial; the published v and a are the exact derivatives of the published p.
// Threading: step on the node's thread; on_request on the service thread (atomic hand-over);
// with new_goal, a worker thread plans goals (one job at a time, handed over through an atomic;
// a lockstep step waits for its job, so a goal starts at the cycle it was checked in).
// Real-time: the step allocates nothing, locks nothing of its own, throws nothing; logs only on
// events (a completed loop among them), at most ten lines a second of each kind.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

#include "goal_plan.hpp"
#include "selfmotion/geometry/file_rules.hpp"
#include "selfmotion/runtime/component.hpp"
#include "task_check.hpp"
#include "trajectory_generator.hpp"

namespace selfmotion::components {

namespace tj = selfmotion::trajectory;

static_assert(static_cast<int>(tj::Phase::kMoving) == selfmotion_msgs_kPhaseMoving &&
              static_cast<int>(tj::Phase::kHolding) == selfmotion_msgs_kPhaseHolding &&
              static_cast<int>(tj::Phase::kDone) == selfmotion_msgs_kPhaseDone);
static_assert(tj::kPathJoints == msg::kJoints);

class Trajectory final : public Component {
 public:
  static PluginManifest manifest() {
    return ManifestBuilder("trajectory", PluginKind::kComponent,
                           "rest-to-rest Cartesian reference through waypoints; hold/resume; joint paths")
        .output<msg::CartesianReference>("reference", "tool-point pose, twist, acceleration, progress, phase")
        .output<msg::CartesianReference>("goal",
                                         "the task's goal: the last waypoint's pose (phase done, no motion), once at "
                                         "the first step (wire it transient_local); the fallback planner's goal")
        .output<msg::JointReference>("joint_reference", "joint path reference: q, q_dot, q_ddot, phase")
        .input<msg::JointState>("joint_state", "lockstep: triggers the step; its stamp gives time and cycle", false)
        .input<msg::ControllerStatus>("status", "emergency or safe hold holds the task, normal/avoiding resumes",
                                      false)
        .input<msg::JointPath>("joint_path", "timed joint path to follow before resuming the task", false)
        .input<msg::CartesianReference>("new_goal",
                                        "a tool goal at run time (p_B, quat_B): replaces the rest of the task after "
                                        "the same checks as a waypoint's; needs urdf",
                                        false)
        .param_doubles("waypoints", std::vector<double>{0.2, 0.0, -0.5, 0.0, 0.0, -0.5}, std::nullopt, -100.0, 100.0,
                       "m", "tool-point waypoints in the base frame, flattened x,y,z triples, at least 2 points")
        .param_doubles("durations", std::vector<double>{6.0}, std::nullopt, 1e-3, 1e6, "s",
                       "duration of each segment: one per pair of consecutive waypoints (waypoints - 1), > 0")
        .param_doubles("orientation_wxyz", std::vector<double>{0.0, 1.0, 0.0, 0.0}, std::nullopt, -1.0, 1.0, "",
                       "tool orientation as a unit quaternion w,x,y,z: 4 values for every waypoint, or 4 per "
                       "waypoint; default: 180 deg about x (tool z along -z of the base, pointing straight down)")
        .param_double("start_hold_s", 2.0, 0.0, 1e6, "s", "time at the first waypoint before the first segment")
        .param_double("emergency_hold_ramp_s", 0.05, 1e-3, 60.0, "s",
                      "the ramp of a hold that an emergency or safe-hold status asks for: the task stops this "
                      "quickly; its resume takes hold_ramp_s")
        .param_double("hold_ramp_s", 0.5, 1e-3, 60.0, "s",
                      "duration of the time-scaling ramp of a hold (to rest) and of a resume")
        .param_bool("hold_on_fallback_request", false,
                    "status kModeFallbackRequested holds the task until a joint path arrives (a planner takes over)")
        .param_double("path_wait_ms", 30000.0, 1.0, 600000.0, "ms",
                      "lockstep, with joint_path connected: how long (wall clock) a step waits for the path "
                      "publisher's promise before the run faults")
        .param_string("joint_path_end", std::string("resume"), {"resume", "finish"},
                      "when a joint path ends: resume the held Cartesian task, or finish it (the path took the tool "
                      "to the task's goal: task time jumps to the end, the reference to the last waypoint, phase "
                      "done)")
        .param_bool("loop", false,
                    "repeat the task forever: after the last waypoint and loop_hold_s, back to the first, hold, "
                    "again; needs joint_path_end: resume")
        .param_double("loop_hold_s", 2.0, 0.0, 1e6, "s",
                      "with loop: time at rest at each end of a loop (0: turn straight round, still rest-to-rest)")
        .param_string("urdf", std::string(), {},
                      "robot description (relative to the graph file); given: the task is checked against the arm "
                      "before the first reference (reach, start, feasibility: docs/PREFLIGHT.md); empty: no checks")
        .from_section("robot.urdf")
        .param_string("tip", std::string(), {}, "with urdf: the tool frame (empty: the end of the chain)")
        .from_section("robot.tip")
        .param_double("start_tolerance", 0.01, 0.0, 10.0, "m",
                      "with urdf: how far the measured tool position may be from the first waypoint, else refused")
        .param_double("start_orientation_tolerance_deg", 5.0, 0.0, 180.0, "deg",
                      "with urdf: the measured tool orientation may be this far from the first waypoint's")
        .param_double("feasibility_margin", 0.9, 0.01, 1.0, "",
                      "with urdf: every segment's peak joint velocity and acceleration within this x the limits")
        .param_double("joint_acceleration_limit", 10.0, 1e-3, 1e4, "rad/s^2",
                      "with urdf: the joints' acceleration limit (URDF has none; velocity limits come from it)")
        .param_double("goal_min_duration_s", 1.0, 1e-3, 1e4, "s",
                      "new_goal: a goal's segment lasts the shortest feasible duration (feasibility_margin x the "
                      "joints' limits), but at least this")
        .param_double("goal_max_duration_s", 60.0, 1e-3, 1e6, "s",
                      "new_goal: a goal whose shortest feasible duration is longer is refused")
        .rule_multiple_of("waypoints", 3, 2, "x,y,z triples, at least 2 points (6 values)")
        .rule_count_matches("durations", "waypoints", 3, -1, "one duration per segment (waypoints / 3 - 1 values)")
        .rule(orientation_rule())
        .rule(loop_rule())
        .rule(file_rules::urdf_file_rule("urdf", {.tip_param = "tip"}))
        .build();
  }

  // orientation_wxyz: 4 values, or 4 per waypoint, each a unit quaternion (as CartesianPath::build).
  static ParamRule orientation_rule() {
    ParamRule r;
    r.param = "orientation_wxyz";
    r.reads = {"waypoints"};
    r.message = "4 values (one orientation for every waypoint) or 4 per waypoint, unit quaternions w,x,y,z";
    r.check = [](const Parameters& p, const PathResolver&) -> std::string {
      const auto& q = p.get_doubles("orientation_wxyz");
      const std::size_t n = p.get_doubles("waypoints").size() / 3;
      if (q.size() != 4 && q.size() != 4 * n) {
        return "got " + std::to_string(q.size()) + " values for " + std::to_string(n) + " waypoints";
      }
      for (std::size_t k = 0; k + 3 < q.size(); k += 4) {
        const double norm = std::sqrt(q[k] * q[k] + q[k + 1] * q[k + 1] + q[k + 2] * q[k + 2] + q[k + 3] * q[k + 3]);
        if (!(std::abs(norm - 1.0) <= 1e-3)) {
          return "got norm " + std::to_string(norm) + " for quaternion " + std::to_string(k / 4);
        }
      }
      return {};
    };
    return r;
  }

  // A looping task never finishes, so a joint path cannot finish it.
  static ParamRule loop_rule() {
    ParamRule r;
    r.param = "loop";
    r.reads = {"joint_path_end"};
    r.message = "joint_path_end: resume with loop: true (a looping task never finishes)";
    r.check = [](const Parameters& p, const PathResolver&) -> std::string {
      if (p.get_bool("loop") && p.get_string("joint_path_end") == "finish") return "got joint_path_end: finish";
      return {};
    };
    return r;
  }

  Status configure(Context& ctx) override {
    const Parameters& p = ctx.params();
    // The runtime checked the rules before configure; a test's Context may not have.
    if (Status s = check_param_rules(manifest(), p, [&ctx](const std::string& f) { return ctx.resolve_path(f); }); !s) {
      return s;
    }
    tj::TrajectoryConfig c;
    c.waypoints = p.get_doubles("waypoints");
    c.durations = p.get_doubles("durations");
    c.orientation_wxyz = p.get_doubles("orientation_wxyz");
    c.start_hold_s = p.get_double("start_hold_s");
    c.hold_ramp_s = p.get_double("hold_ramp_s");
    c.emergency_hold_ramp_s = p.get_double("emergency_hold_ramp_s");
    c.path_finishes_task = p.get_string("joint_path_end") == "finish";
    c.loop = p.get_bool("loop");
    c.loop_hold_s = p.get_double("loop_hold_s");
    hold_on_fallback_ = p.get_bool("hold_on_fallback_request");
    path_wait_ns_ = static_cast<std::int64_t>(std::llround(p.get_double("path_wait_ms") * 1e6));
    if (std::string e = generator_.configure(c); !e.empty()) return Status::Invalid(e);
    segments_ = c.durations.size();
    check_.reset();
    if (const std::string& urdf = p.get_string("urdf"); !urdf.empty()) {
      const std::string path = ctx.resolve_path(urdf);
      try {
        arm::LoadOptions o;
        o.tip_frame = p.get_string("tip");
        auto model = std::make_shared<const arm::ArmModel>(arm::ArmModel::from_urdf_file(path, o));
        check_ = std::make_unique<tj::TaskCheck>(model);
        goal_check_ = std::make_unique<tj::TaskCheck>(model);  // the worker's own workspace
      } catch (const std::exception& e) {
        return Status::Invalid("parameter 'urdf' (" + path + "): " + e.what());
      }
      // Pre-flight at configure: every waypoint with its orientation, and the segments between
      // them, within the arm's reach.
      if (std::string e = check_->check_reach(generator_.path(), segments_); !e.empty()) return Status::Invalid(e);
      start_tolerance_ = p.get_double("start_tolerance");
      start_tolerance_rad_ = p.get_double("start_orientation_tolerance_deg") * M_PI / 180.0;
      margin_ = p.get_double("feasibility_margin");
      a_max_ = arm::Vector7::Constant(p.get_double("joint_acceleration_limit"));
    }
    goal_limits_.margin = margin_;
    goal_limits_.a_max = a_max_;
    goal_limits_.min_duration_s = p.get_double("goal_min_duration_s");
    goal_limits_.max_duration_s = p.get_double("goal_max_duration_s");
    ctx_ = &ctx;

    reference_ = ctx.output<msg::CartesianReference>("reference");
    goal_out_ = ctx.output<msg::CartesianReference>("goal");
    // The task's goal: the last waypoint, with the last orientation (4 values, or 4 per waypoint).
    goal_ = msg::CartesianReference{};
    for (int i = 0; i < 3; ++i) goal_.p_B[i] = c.waypoints[c.waypoints.size() - 3 + static_cast<std::size_t>(i)];
    for (int i = 0; i < 4; ++i) {
      goal_.quat_B[i] = c.orientation_wxyz[c.orientation_wxyz.size() - 4 + static_cast<std::size_t>(i)];
    }
    goal_.progress = 1.0;
    goal_.phase = selfmotion_msgs_kPhaseDone;
    joint_reference_ = ctx.output<msg::JointReference>("joint_reference");
    joint_state_ = ctx.input<msg::JointState>("joint_state");
    status_ = ctx.input<msg::ControllerStatus>("status");
    joint_path_ = ctx.input<msg::JointPath>("joint_path");
    new_goal_ = ctx.input<msg::CartesianReference>("new_goal");
    goals_on_ = new_goal_->connected();
    lockstep_ = ctx.clock_mode() == ClockMode::kLockstep;
    if (goals_on_ && !check_) {
      return Status::Invalid("input 'new_goal' connected: expected parameter 'urdf' set (a goal from outside is "
                             "checked against the arm before the reference goes there), got it empty");
    }
    if (check_ && !joint_state_->connected()) {
      return Status::Invalid("parameter 'urdf': expected joint_state connected (the start and feasibility checks need "
                             "the measured state), got it unconnected");
    }
    if (lockstep_ && !joint_state_->connected()) {
      return Status::Error("clock: lockstep: expected joint_state connected (it gives the simulated time and "
                           "triggers the step), got it unconnected");
    }
    // Cyclone reads paths into this preallocated buffer, so a path that fits allocates nothing.
    // The buffer is Cyclone's (dds_alloc, _release): 0.10.2 writes every element of a struct
    // sequence even past _maximum, so only a buffer it may grow is safe; a longer path makes it
    // grow once and is refused.
    free_path_buffer();
    for (msg::JointPath* b : {&path_sample_, &pending_path_}) {
      b->waypoints._buffer = dds_sequence_selfmotion_msgs_JointWaypoint_allocbuf(tj::kMaxPathWaypoints);
      b->waypoints._maximum = tj::kMaxPathWaypoints;
      b->waypoints._length = 0;
      b->waypoints._release = true;
    }
    path_lockstep_ = lockstep_ && joint_path_->connected();
    logger_ = ctx.logger();
    return Status::Ok();
  }

  Status activate() override {
    started_ = false;
    goal_published_ = false;
    pending_ = false;
    path_watermark_ns_ = 0;
    path_wait_max_ns_ = 0;
    path_wait_faulted_ = false;
    preflight_passed_ = !check_;
    refused_ = false;
    done_logged_ = false;
    loops_logged_ = 0;
    goal_pending_ = false;
    goals_received_ = goals_accepted_ = goals_refused_ = goals_superseded_ = goal_logs_skipped_ = 0;
    last_goal_log_ = -1e9;
    have_q_ = false;
    if (goals_on_) start_worker();
    return Status::Ok();
  }

  StepResult step(const StepInfo& info) override {
    if (lockstep_) {
      joint_state_->take_each(state_sample_, [this](const msg::JointState& s) {
        if (!preflight(s)) return;
        if (goals_on_) note_state(s);
        tick(s.stamp);
      });
    } else {
      if (!preflight_passed_ && joint_state_->take(state_sample_)) {
        if (preflight(state_sample_)) note_state(state_sample_);
      } else if (goals_on_ && joint_state_->take(state_sample_)) {
        note_state(state_sample_);
      }
      if (preflight_passed_) tick(msg::Stamp{info.time_ns, info.cycle});
    }
    return StepResult::kOk;
  }

  Status on_request(const std::string& verb, const std::string&) override {
    if (verb == "hold") request_.store(kRequestHold, std::memory_order_release);
    else if (verb == "resume") request_.store(kRequestResume, std::memory_order_release);
    else return Status::Error("trajectory: expected request 'hold' or 'resume', got '" + verb + "'");
    return Status::Ok();
  }

  Status deactivate() override {
    stop_worker();
    if (goals_on_) {
      const std::string n = ctx_->node_name() + ".";
      ctx_->report(n + "goals_received", static_cast<std::int64_t>(goals_received_));
      ctx_->report(n + "goals_accepted", static_cast<std::int64_t>(goals_accepted_));
      ctx_->report(n + "goals_refused", static_cast<std::int64_t>(goals_refused_));
      ctx_->report(n + "goals_superseded", static_cast<std::int64_t>(goals_superseded_));
      if (goals_accepted_ > 0) {
        ctx_->report(n + "goal_position_m", std::vector<double>(goal_.p_B, goal_.p_B + 3));
        ctx_->report(n + "goal_orientation_wxyz", std::vector<double>(goal_.quat_B, goal_.quat_B + 4));
        ctx_->report(n + "goal_duration_s", last_goal_duration_);
        ctx_->report(n + "goal_shortest_duration_s", last_goal_shortest_);
      }
    }
    if (path_lockstep_) ctx_->report(ctx_->node_name() + ".path_wait_max_ms", 1e-6 * static_cast<double>(path_wait_max_ns_));
    return Status::Ok();
  }

  Status cleanup() override {
    stop_worker();
    free_path_buffer();
    return Status::Ok();
  }

  ~Trajectory() override {
    stop_worker();
    free_path_buffer();
  }

 private:
  enum : int { kRequestNone = 0, kRequestHold = 1, kRequestResume = 2 };

  void free_path_buffer() noexcept {
    for (msg::JointPath* b : {&path_sample_, &pending_path_}) {
      if (b->waypoints._buffer) dds_free(b->waypoints._buffer);
      b->waypoints = {};
    }
  }

  // The first measured state, before any reference goes out: the task must start at the tool
  // and every segment must be feasible from there. Until it has passed nothing is published, so
  // the controller holds (it has no reference); a refusal ends the run (exit 2). Runs once: it
  // allocates (the check's workspace), but only before the loop has started.
  bool preflight(const msg::JointState& s) {
    if (preflight_passed_) return true;
    if (refused_) return false;
    const auto t0 = std::chrono::steady_clock::now();
    arm::Vector7 q;
    for (int i = 0; i < arm::kDof; ++i) q[i] = s.q[i];
    std::string e = q.allFinite() ? check_->check_start(generator_.path(), q, start_tolerance_, start_tolerance_rad_)
                                  : "the first measured joint state is not finite";
    if (e.empty()) e = check_->check_feasibility(generator_.path(), segments_, q, margin_, a_max_);
    if (!e.empty()) {
      refused_ = true;
      ctx_->refuse(e);
      return false;
    }
    preflight_passed_ = true;
    logger_->info("pre-flight passed in {:.1f} ms: the task starts at the tool, every waypoint in reach, every segment "
                  "feasible",
                  std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    return true;
  }

  void tick(const msg::Stamp& stamp) noexcept {
    if (!started_) {
      t0_ns_ = stamp.time_ns;
      generator_.start(0.0);
      started_ = true;
    }
    const double t = static_cast<double>(stamp.time_ns - t0_ns_) * 1e-9;
    if (!goal_published_) {
      goal_.stamp = stamp;
      goal_out_->write(goal_);
      goal_published_ = true;
    }
    const unsigned holds_before = generator_.hold_sources();
    take_inputs(t, stamp.time_ns);
    if (goals_on_) service_goals(t, stamp);
    tj::Phase phase;
    generator_.update(t, cartesian_, phase);
    log_hold_change(holds_before, t);
    msg::CartesianReference ref{};
    ref.stamp = stamp;
    for (int i = 0; i < 3; ++i) {
      ref.p_B[i] = cartesian_.p_B[i];
      ref.v_B[i] = cartesian_.v_B[i];
      ref.w_B[i] = cartesian_.w_B[i];
      ref.a_B[i] = cartesian_.a_B[i];
      ref.alpha_B[i] = cartesian_.alpha_B[i];
    }
    ref.quat_B[0] = cartesian_.quat_B.w();
    ref.quat_B[1] = cartesian_.quat_B.x();
    ref.quat_B[2] = cartesian_.quat_B.y();
    ref.quat_B[3] = cartesian_.quat_B.z();
    ref.progress = cartesian_.progress;
    ref.phase = static_cast<std::uint8_t>(phase);
    reference_->write(ref);
    if (phase == tj::Phase::kDone && !done_logged_) {
      done_logged_ = true;
      logger_->info("task done at t = {:.3f} s", t);
    }
    if (const std::uint64_t loops = generator_.loops(t); loops != loops_logged_) {
      loops_logged_ = loops;
      logger_->info("loop {} done at t = {:.3f} s", loops, t);
    }

    if (generator_.joint_reference(t, joint_)) {
      msg::JointReference jr{};
      jr.stamp = stamp;
      for (int i = 0; i < msg::kJoints; ++i) {
        jr.q[i] = joint_.q[i];
        jr.q_dot[i] = joint_.q_dot[i];
        jr.q_ddot[i] = joint_.q_ddot[i];
      }
      jr.phase = joint_.done ? selfmotion_msgs_kPhaseDone : selfmotion_msgs_kPhaseMoving;
      joint_reference_->write(jr);
    }
  }

  void take_inputs(double t, std::int64_t now_ns) noexcept {
    switch (request_.exchange(kRequestNone, std::memory_order_acq_rel)) {
      case kRequestHold: generator_.set_hold(tj::kHoldRequest, true, t); break;
      case kRequestResume: generator_.set_hold(tj::kHoldRequest, false, t); break;
      default: break;
    }
    status_->take_each(status_sample_, [this, t](const msg::ControllerStatus& s) {
      if (hold_on_fallback_ && s.mode == selfmotion_msgs_kModeFallbackRequested) {
        generator_.set_hold(tj::kHoldFallback, true, t);
      } else if (s.mode == selfmotion_msgs_kModeEmergency || s.mode == selfmotion_msgs_kModeSafeHold) {
        generator_.set_hold(tj::kHoldStatus, true, t);
      } else if (s.mode == selfmotion_msgs_kModeNormal || s.mode == selfmotion_msgs_kModeAvoiding) {
        generator_.set_hold(tj::kHoldStatus, false, t);
      }
    });
    if (path_lockstep_) {
      take_paths_lockstep(now_ns);
      if (pending_ && pending_path_.due_ns <= now_ns) {
        pending_ = false;
        start_path(pending_path_, t);
      }
    } else if (joint_path_->take(path_sample_)) {
      start_path(path_sample_, t);
    }
  }

  // Lockstep: takes every path and promise that has come, keeping a path until it is due, and
  // waits until the publisher has promised every path due by `now_ns`. Allocates nothing.
  void take_paths_lockstep(std::int64_t now_ns) noexcept {
    const auto t0 = std::chrono::steady_clock::now();
    for (;;) {
      while (joint_path_->take_oldest(path_sample_)) {
        path_watermark_ns_ = std::max(path_watermark_ns_, path_sample_.watermark_ns);
        if (path_sample_.waypoints._length == 0) continue;  // a promise only
        if (pending_) logger_->warn("joint path {} replaces path {}, not yet due", path_sample_.id, pending_path_.id);
        std::swap(path_sample_, pending_path_);
        pending_ = true;
      }
      if (path_watermark_ns_ >= now_ns || path_wait_faulted_ || ctx_->stopping()) break;
      if (std::chrono::steady_clock::now() - t0 > std::chrono::nanoseconds(path_wait_ns_)) {
        path_wait_faulted_ = true;
        ctx_->fault("lockstep: the joint_path publisher promised no path up to t = " +
                    std::to_string(1e-9 * static_cast<double>(now_ns)) + " s after waiting " +
                    std::to_string(1e-6 * static_cast<double>(path_wait_ns_)) +
                    " ms (it must send JointPath.watermark_ns, as the fallback planner does in lockstep)");
        break;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
    path_wait_max_ns_ = std::max<std::int64_t>(
        path_wait_max_ns_,
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count());
  }

  void start_path(const msg::JointPath& path, double t) noexcept {
    const auto& seq = path.waypoints;
    const tj::PathError e =
        seq._length > tj::kMaxPathWaypoints
            ? tj::PathError::kTooMany
            : generator_.start_joint_path(t, seq._length, [&seq](std::uint32_t i, tj::JointWaypoint& w) {
                w.time_from_start = seq._buffer[i].time_from_start;
                for (int j = 0; j < msg::kJoints; ++j) {
                  w.q[j] = seq._buffer[i].q[j];
                  w.q_dot[j] = seq._buffer[i].q_dot[j];
                }
              });
    if (e == tj::PathError::kOk) {
      logger_->info("joint path {} ({} waypoints, {:.3f} s) started at t = {:.3f} s", path.id, seq._length,
                    seq._buffer[seq._length - 1].time_from_start, t);
    } else if (t - last_path_log_ >= 0.1) {
      last_path_log_ = t;
      logger_->warn("joint path {} refused: {}", path.id, tj::to_string(e));
    }
  }

  // ---- Goals at run time (new_goal) ----
  // The loop hands one job at a time to the worker: kJobIdle -> (loop) kJobSubmitted -> (worker)
  // kJobDone -> (loop, having read it) kJobIdle. kJobStop ends the worker.
  enum : int { kJobIdle = 0, kJobSubmitted = 1, kJobDone = 2, kJobStop = 3 };
  struct GoalJob {
    // Written by the loop before kJobSubmitted.
    Eigen::Vector3d p_start = Eigen::Vector3d::Zero(), p_goal = Eigen::Vector3d::Zero();
    Eigen::Quaterniond quat_start = Eigen::Quaterniond::Identity();
    double quat_goal[4] = {1, 0, 0, 0};
    arm::Vector7 q = arm::Vector7::Zero();
    // Written by the worker before kJobDone.
    tj::GoalPlan plan;
  };

  void start_worker() {
    stop_worker();
    job_state_.store(kJobIdle, std::memory_order_release);
    worker_ = std::thread([this] { run_worker(); });
  }

  void stop_worker() noexcept {
    if (!worker_.joinable()) return;
    job_state_.store(kJobStop, std::memory_order_release);
    job_state_.notify_all();
    worker_.join();
  }

  void run_worker() {
    for (;;) {
      int s = job_state_.load(std::memory_order_acquire);
      while (s != kJobSubmitted && s != kJobStop) {
        job_state_.wait(s, std::memory_order_acquire);
        s = job_state_.load(std::memory_order_acquire);
      }
      if (s == kJobStop) return;
      try {
        job_.plan = tj::plan_goal(*goal_check_, job_.p_start, job_.quat_start, job_.q, job_.p_goal, job_.quat_goal,
                                  goal_limits_);
      } catch (const std::exception& e) {
        job_.plan = tj::GoalPlan{};
        job_.plan.error = std::string("the goal's check failed: ") + e.what();
      }
      int expected = kJobSubmitted;  // a stop meanwhile wins
      job_state_.compare_exchange_strong(expected, kJobDone, std::memory_order_acq_rel);
    }
  }

  void note_state(const msg::JointState& s) noexcept {
    for (int i = 0; i < arm::kDof; ++i) q_measured_[i] = s.q[i];
    have_q_ = true;
  }

  // One step's goal work, before the reference is computed: new goals (screened at once), the
  // worker's answer, and a goal waiting for the task to come to rest.
  void service_goals(double t, const msg::Stamp& stamp) noexcept {
    new_goal_->take_each(goal_sample_, [this, t](const msg::CartesianReference& g) { take_goal(g, t); });
    if (job_state_.load(std::memory_order_acquire) == kJobDone) apply_plan(t, stamp);
    if (!goal_pending_ || job_state_.load(std::memory_order_acquire) != kJobIdle) return;
    if ((generator_.hold_sources() & tj::kHoldGoal) == 0) generator_.hold_for_goal(t);
    if (!generator_.at_rest_for_goal(t) || !have_q_) return;
    // At rest: the goal is checked from here, the reference's pose and the measured arm.
    tj::CartesianSample rest;
    generator_.sample(t, rest);
    job_.p_start = rest.p_B;
    job_.quat_start = rest.quat_B;
    job_.q = q_measured_;
    for (int i = 0; i < 3; ++i) job_.p_goal[i] = pending_goal_.p_B[i];
    for (int i = 0; i < 4; ++i) job_.quat_goal[i] = pending_goal_.quat_B[i];
    goal_pending_ = false;
    job_state_.store(kJobSubmitted, std::memory_order_release);
    job_state_.notify_one();
    if (lockstep_ && wait_for_plan()) apply_plan(t, stamp);
  }

  // Lockstep: the loop waits for the check, as it waits for the bus (wall-clock bound: a fault).
  bool wait_for_plan() noexcept {
    const auto t0 = std::chrono::steady_clock::now();
    while (job_state_.load(std::memory_order_acquire) != kJobDone) {
      if (ctx_->stopping()) return false;
      if (std::chrono::steady_clock::now() - t0 > std::chrono::nanoseconds(path_wait_ns_)) {
        ctx_->fault("lockstep: a goal's check took longer than path_wait_ms = " +
                    std::to_string(1e-6 * static_cast<double>(path_wait_ns_)) + " ms");
        return false;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
    return true;
  }

  void take_goal(const msg::CartesianReference& g, double t) noexcept {
    ++goals_received_;
    const Eigen::Vector3d p(g.p_B[0], g.p_B[1], g.p_B[2]);
    const tj::GoalScreen screen = tj::screen_goal(*check_, p, g.quat_B);
    if (screen != tj::GoalScreen::kOk) {
      refuse_goal(t, p, tj::describe_screen(screen, *check_, p, g.quat_B));
      return;
    }
    if (generator_.joint_path_active()) {
      refuse_goal(t, p, "a planned joint path is being followed (the goal would start from where it left the task)");
      return;
    }
    if (goal_pending_) {
      ++goals_superseded_;
      logger_->info("goal ({:.4f}, {:.4f}, {:.4f}) m replaced by a newer one before it was checked",
                    pending_goal_.p_B[0], pending_goal_.p_B[1], pending_goal_.p_B[2]);
    }
    pending_goal_ = g;
    goal_pending_ = true;
  }

  // A refused goal: counted, logged at most ten times a second (the skipped ones counted in the
  // next line); the task goes on as it was.
  void refuse_goal(double t, const Eigen::Vector3d& p, const std::string& why) noexcept {
    ++goals_refused_;
    if (t - last_goal_log_ < 0.1) {
      ++goal_logs_skipped_;
      return;
    }
    last_goal_log_ = t;
    logger_->warn("goal ({:.4f}, {:.4f}, {:.4f}) m refused at t = {:.3f} s: {}; the task goes on{}", p.x(), p.y(),
                  p.z(), t, why,
                  goal_logs_skipped_ ? " (" + std::to_string(goal_logs_skipped_) + " more refused, not logged)" : "");
    goal_logs_skipped_ = 0;
  }

  // The worker's answer: a newer goal waiting makes it moot (the task stays held for that one).
  void apply_plan(double t, const msg::Stamp& stamp) noexcept {
    tj::GoalPlan& plan = job_.plan;
    const Eigen::Vector3d p_goal = job_.p_goal;
    job_state_.store(kJobIdle, std::memory_order_release);
    if (goal_pending_) {
      ++goals_superseded_;
      logger_->info("goal ({:.4f}, {:.4f}, {:.4f}) m replaced by a newer one while it was checked", p_goal.x(),
                    p_goal.y(), p_goal.z());
      return;
    }
    if (!plan.error.empty()) {
      refuse_goal(t, p_goal, plan.error);
      generator_.release_goal_hold(t);
      return;
    }
    generator_.start_goal(t, plan.path);
    ++goals_accepted_;
    last_goal_duration_ = plan.duration;
    last_goal_shortest_ = plan.shortest;
    const tj::CartesianPath::Segment& seg = generator_goal_segment();
    // The task's goal is now this one: the fallback planner's follows.
    for (int i = 0; i < 3; ++i) goal_.p_B[i] = p_goal[i];
    const Eigen::Quaterniond q_end = seg.quat_a * Eigen::Quaterniond(Eigen::AngleAxisd(seg.angle, seg.axis_body));
    goal_.quat_B[0] = q_end.w();
    goal_.quat_B[1] = q_end.x();
    goal_.quat_B[2] = q_end.y();
    goal_.quat_B[3] = q_end.z();
    goal_.stamp = stamp;
    goal_out_->write(goal_);
    logger_->info("goal ({:.4f}, {:.4f}, {:.4f}) m accepted at t = {:.3f} s: from ({:.4f}, {:.4f}, {:.4f}) m in "
                  "{:.3f} s (shortest feasible {:.3f} s, joint {})",
                  p_goal.x(), p_goal.y(), p_goal.z(), t, seg.p_a.x(), seg.p_a.y(), seg.p_a.z(), plan.duration,
                  plan.shortest, plan.joint + 1);
  }

  const tj::CartesianPath::Segment& generator_goal_segment() const noexcept {
    return generator_.goal_path().segments().front();
  }

  void log_hold_change(unsigned before, double t) noexcept {
    const unsigned after = generator_.hold_sources();
    if ((before != 0) != (after != 0) && t - last_hold_log_ >= 0.1) {
      last_hold_log_ = t;
      logger_->info("{} at t = {:.3f} s (sources: request {}, status {}, joint path {}, fallback {})",
                    after ? "holding" : "resuming", t, (after & tj::kHoldRequest) != 0,
                    (after & tj::kHoldStatus) != 0, (after & tj::kHoldJointPath) != 0,
                    (after & tj::kHoldFallback) != 0);
    }
  }

  tj::TrajectoryGenerator generator_;
  std::unique_ptr<tj::TaskCheck> check_;  // with urdf: the pre-flight
  std::unique_ptr<tj::TaskCheck> goal_check_;  // with urdf: the goal worker's
  Context* ctx_ = nullptr;
  std::size_t segments_ = 0;  // the user's segments (a loop's path has more)
  double start_tolerance_ = 0.01, start_tolerance_rad_ = 0.1, margin_ = 0.9;
  arm::Vector7 a_max_ = arm::Vector7::Constant(10.0);
  bool preflight_passed_ = true, refused_ = false;
  tj::CartesianSample cartesian_;
  tj::JointSample joint_;
  OutputPort<msg::CartesianReference>* reference_ = nullptr;
  OutputPort<msg::CartesianReference>* goal_out_ = nullptr;
  msg::CartesianReference goal_{};
  bool goal_published_ = false;
  OutputPort<msg::JointReference>* joint_reference_ = nullptr;
  InputPort<msg::JointState>* joint_state_ = nullptr;
  InputPort<msg::ControllerStatus>* status_ = nullptr;
  InputPort<msg::JointPath>* joint_path_ = nullptr;
  InputPort<msg::CartesianReference>* new_goal_ = nullptr;
  msg::JointState state_sample_{};
  msg::ControllerStatus status_sample_{};
  msg::JointPath path_sample_{};
  msg::JointPath pending_path_{};  // lockstep: a path not yet due
  bool path_lockstep_ = false, pending_ = false, path_wait_faulted_ = false;
  std::int64_t path_watermark_ns_ = 0, path_wait_ns_ = 30'000'000'000, path_wait_max_ns_ = 0;
  std::atomic<int> request_{kRequestNone};
  // Goals (new_goal connected).
  bool goals_on_ = false, goal_pending_ = false, have_q_ = false;
  msg::CartesianReference goal_sample_{}, pending_goal_{};
  arm::Vector7 q_measured_ = arm::Vector7::Zero();
  tj::GoalLimits goal_limits_;
  GoalJob job_;
  std::atomic<int> job_state_{kJobIdle};
  std::thread worker_;
  std::uint64_t goals_received_ = 0, goals_accepted_ = 0, goals_refused_ = 0, goals_superseded_ = 0;
  std::uint64_t goal_logs_skipped_ = 0;
  double last_goal_log_ = -1e9, last_goal_duration_ = 0, last_goal_shortest_ = 0;
  std::shared_ptr<spdlog::logger> logger_;
  std::int64_t t0_ns_ = 0;
  std::uint64_t loops_logged_ = 0;
  double last_hold_log_ = -1e9, last_path_log_ = -1e9;
  bool lockstep_ = false, started_ = false, done_logged_ = false, hold_on_fallback_ = false;
};

}  // namespace selfmotion::components

SELFMOTION_COMPONENT(selfmotion::components::Trajectory);
