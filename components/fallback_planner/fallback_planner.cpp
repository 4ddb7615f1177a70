// fallback_planner: a global joint-space plan for when self-motion cannot help (AVOIDANCE.md §5:
// the obstacle in the arm plane, the witness on the S-W side, psi at a local maximum of d(psi)).
//
// Ports:   status      (ControllerStatus) in, required; triggers the step
//          joint_state (JointState)       in, required; the start of a plan
//          map         (MapUpdate)        in, optional; the fused map (full or incremental)
//          path        (JointPath)        out; timed waypoints (q, q_dot), rest to rest per segment
// Triggers: kModeFallbackRequested (on_fallback_request), kModeEmergency lasting emergency_trigger_ms,
//          or the request "plan" (`selfmotion request NODE plan`); none while the controller runs
//          path_law, within cooldown_s of a path's end, after max_plans, or with enabled false.
//          A trigger waits until the arm is nearly at rest (settle_speed, at most settle_timeout_s).
//          goal        (CartesianReference) in, optional; the task's goal pose (trajectory.goal)
// Plan:    the goal configuration reaches the goal (or goal_position / goal_orientation_wxyz), along the
//          goal's self-motion family by clearance; OMPL `planner` from the measured joint state
//          within time_budget_s, every motion certified at `margin` against the map's voxels (as
//          whole cubes) and the declared fixtures (known:); simplified; timed within velocity_ratio x the
//          URDF speed limits and max_acceleration (arm_planner.hpp).
// Reports: every outcome (solved, timeout, failed and why) in the log, and the last one in the
//          run summary (NODE.plans, NODE.last_status, NODE.last_reason, NODE.last_solve_ms, ...).
// Lockstep: planning counts as plan_duration_ms of simulated time. Statuses are taken one by one
//          in cycle order; a plan triggered at the status of time m starts from the joint state of
//          m, uses the map of the clouds taken up to m - map_latency_ms (waiting for fusion as the
//          monitor does), ends after max_iterations planner iterations (OMPL seeded with `seed`,
//          no wall-clock budget), and its path is due at m + plan_duration_ms. Every 10 ms of
//          statuses, and with every path, the planner promises that every path due up to
//          m + plan_duration_ms is out (JointPath.watermark_ns); the trajectory waits for that
//          promise, so two runs plan the same path at the same cycle (docs/ARCHITECTURE.md, "Time").
// Threading: `dispatch: thread`; a plan runs inside the step, off the real-time path. on_request
//          on the service thread (an atomic flag). Not real-time: planning allocates.
#include <ompl/util/RandomNumbers.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "arm_planner.hpp"
#include "selfmotion/geometry/known_obstacles.hpp"
#include "selfmotion/geometry/occupied_map.hpp"
#include "selfmotion/geometry/file_rules.hpp"
#include "selfmotion/runtime/clock.hpp"
#include "selfmotion/runtime/component.hpp"
#include "selfmotion/scene/scene.hpp"

namespace selfmotion::components {

class FallbackPlanner final : public Component {
 public:
  static PluginManifest manifest() {
    return ManifestBuilder("fallback_planner", PluginKind::kComponent,
                           "global OMPL joint-space plan to the task's goal when self-motion cannot help")
        .input<msg::ControllerStatus>("status", "controller status; triggers the step")
        .input<msg::JointState>("joint_state", "measured joint state (the plan's start)")
        .input<msg::MapUpdate>("map", "fused occupancy map", false)
        .input<msg::CartesianReference>("goal", "the task's goal pose, from the trajectory's goal output", false)
        .output<msg::JointPath>("path", "timed joint path to the goal")
        .param_string("urdf", std::nullopt, {},
                      "robot description (relative to the graph file); validate opens and parses it")
        .from_section("robot.urdf")
        .param_string("tip", std::string(), {}, "tip frame (empty: the end of the chain)")
        .from_section("robot.tip")
        .param_string("geometry", std::nullopt, {},
                      "the arm's capsules (configs/robots/NAME.geometry.yaml), as the distance monitor uses them; "
                      "validate opens and parses it")
        .from_section("robot.geometry")
        .param_string("fixtures", std::string(), {},
                      "the fixtures the deployment declares (a scene file of their own), counted exactly (empty: "
                      "the map only); map voxels within a voxel diagonal of one are dropped, as in the monitor; "
                      "validate opens and parses it; the world: file is refused")
        .from_section("known.fixtures")
        .param_doubles("goal_position", std::vector<double>{}, std::nullopt, -100.0, 100.0, "m",
                       "a fixed goal tool point in B (3 values), for a planner without a trajectory; empty: the "
                       "goal input (connecting both is refused at configure; neither too)")
        .param_doubles("goal_orientation_wxyz", std::vector<double>{0.0, 1.0, 0.0, 0.0}, 4, -1.0, 1.0, "",
                       "the fixed goal's tool orientation in B, unit quaternion w,x,y,z")
        .param_string("planner", std::string("RRTConnect"), planning::planner_names(),
                      "OMPL geometric planner by name")
        .param_double("time_budget_s", 1.0, 1e-3, 600.0, "s", "planning budget (wall clock; realtime graphs)")
        .param_double("simplify_budget_s", 0.05, 0.0, 60.0, "s",
                      "budget of the shortcutting that follows (realtime graphs; lockstep runs its 10 rounds)")
        .param_double("margin", 0.02, 0.0, 1.0, "m", "clearance every state of the path keeps")
        .param_double("min_margin", 0.012, 0.0, 1.0, "m",
                      "a start closer than margin + 2 mm relaxes it to 2 mm below its own clearance, but not below "
                      "this")
        .param_double("d_max", 0.08, 0.01, 10.0, "m",
                      "range of the validity queries (their cost grows with it; a state farther than d_max counts "
                      "as d_max)")
        .param_double("goal_d_max", 0.25, 0.01, 10.0, "m", "range of the goal family's clearance queries")
        .param_double("range", 0.0, 0.0, 100.0, "rad", "planner step in joint space (0: OMPL's default)")
        .param_bool("enabled", true, "false: triggers are logged, nothing is planned")
        .param_bool("on_fallback_request", true, "plan on kModeFallbackRequested")
        .param_double("emergency_trigger_ms", 500.0, 0.0, 1e6, "ms",
                      "plan when kModeEmergency lasts this long (0: never)")
        .param_int("max_plans", 3, 1, 1000, "plans per run at most")
        .param_double("cooldown_s", 1.0, 0.0, 1e4, "s", "no trigger this long after a path's end")
        .param_double("settle_speed", 0.05, 0.0, 100.0, "rad/s",
                      "a trigger plans once every joint is slower than this")
        .param_double("settle_timeout_s", 1.5, 0.0, 100.0, "s", "or once this long has passed since the trigger")
        .param_double("velocity_ratio", 0.5, 1e-3, 1.0, "",
                      "the path's speed limit: this share of the URDF speed limits")
        .param_double("max_acceleration", 2.0, 1e-3, 1e3, "rad/s^2", "the path's acceleration limit")
        .param_double("sample_period_s", 0.05, 1e-3, 10.0, "s",
                      "time between waypoints (doubled until the path fits in 512)")
        .param_string("path_law", std::string("joint_trajectory"), {},
                      "the controller's law that follows paths: no trigger while the status names it")
        .param_double("plan_duration_ms", 500.0, 20.0, 60000.0, "ms",
                      "lockstep: the simulated time a plan counts for; the path is due this long after the status "
                      "it was planned at")
        .param_int("max_iterations", 200000, 1, 100000000,
                   "lockstep: the planner's iterations (calls of its termination condition) a plan may take, "
                   "instead of a wall-clock budget")
        .param_int("seed", 1, 1, 4294967295,
                   "OMPL's random seed, set once per process before its first planner exists")
        .param_double("map_latency_ms", 100.0, 1.0, 10000.0, "ms",
                      "lockstep: a plan at time t uses the map of the clouds taken up to t - L, as the distance "
                      "monitor")
        .param_double("map_wait_ms", 30000.0, 1.0, 600000.0, "ms",
                      "lockstep: how long (wall clock) a plan waits for that map, or for the joint state of its "
                      "status, before the run faults")
        .rule(file_rules::urdf_file_rule("urdf", {.tip_param = "tip", .required = true}))
        .rule(file_rules::geometry_file_rule("geometry", "urdf", true))
        .rule(file_rules::scene_file_rule("fixtures"))
        .build();
  }

  Status configure(Context& ctx) override {
    ctx_ = &ctx;
    log_ = ctx.logger();
    status_in_ = ctx.input<msg::ControllerStatus>("status");
    state_in_ = ctx.input<msg::JointState>("joint_state");
    map_in_ = ctx.input<msg::MapUpdate>("map");
    path_out_ = ctx.output<msg::JointPath>("path");
    const Parameters& p = ctx.params();
    try {
      arm::LoadOptions options;
      options.tip_frame = p.get_string("tip");
      model_ = std::make_unique<arm::ArmModel>(arm::ArmModel::from_urdf_file(ctx.resolve_path(p.get_string("urdf")), options));
      arm::require_srs(*model_);
    } catch (const std::exception& e) {
      return Status::Error("parameter 'urdf': " + std::string(e.what()));
    }
    try {
      geometry_ = geometry::load_arm_geometry(ctx.resolve_path(p.get_string("geometry")), *model_);
    } catch (const std::exception& e) {
      return Status::Error("parameter 'geometry': " + std::string(e.what()));
    }
    if (const std::string s = p.get_string("fixtures"); !s.empty()) {
      try {
        known_ = geometry::known_obstacles(scene::load_scene_file(ctx.resolve_path(s)));
      } catch (const std::exception& e) {
        return Status::Error("parameter 'fixtures': " + std::string(e.what()));
      }
    }
    goal_in_ = ctx.input<msg::CartesianReference>("goal");
    // The task is declared once, in the trajectory: its goal output gives the goal, unless the
    // graph fixes one here.
    const auto gp = p.get_doubles("goal_position");
    if (!gp.empty() && gp.size() != 3)
      return Status::Error("parameter 'goal_position': expected 3 values (or none: the goal input), got " +
                           std::to_string(gp.size()));
    if (gp.empty() && !goal_in_->connected())
      return Status::Error("no goal: connect the trajectory's goal output to this node's goal input (or set "
                           "goal_position)");
    if (!gp.empty() && goal_in_->connected())
      return Status::Error("parameter 'goal_position': the goal input is connected too; give one goal, not two");
    const auto gq = p.get_doubles("goal_orientation_wxyz");
    const Eigen::Quaterniond quat(gq[0], gq[1], gq[2], gq[3]);
    if (std::abs(quat.norm() - 1.0) > 1e-3) {
      return Status::Error("parameter 'goal_orientation_wxyz': expected a unit quaternion, got norm " +
                           std::to_string(quat.norm()));
    }
    X_goal_.setIdentity();
    have_goal_ = !gp.empty();
    if (have_goal_) {
      X_goal_.linear() = quat.normalized().toRotationMatrix();
      X_goal_.translation() = Eigen::Vector3d(gp[0], gp[1], gp[2]);
    }

    planning::PlannerOptions o;
    o.planner = p.get_string("planner");
    o.margin = p.get_double("margin");
    o.min_margin = p.get_double("min_margin");
    o.d_max = p.get_double("d_max");
    o.goal_d_max = p.get_double("goal_d_max");
    o.range = p.get_double("range");
    o.simplify_s = p.get_double("simplify_budget_s");
    if (o.min_margin > o.margin) {
      return Status::Error("parameter 'min_margin': expected at most margin (" + std::to_string(o.margin) + "), got " +
                           std::to_string(o.min_margin));
    }
    seed_rng(static_cast<std::uint32_t>(p.get_int("seed")));
    try {
      planner_ = std::make_unique<planning::ArmPlanner>(*model_, geometry_, o);
    } catch (const std::exception& e) {
      return Status::Error(e.what());
    }
    budget_s_ = p.get_double("time_budget_s");
    enabled_ = p.get_bool("enabled");
    on_fallback_ = p.get_bool("on_fallback_request");
    emergency_s_ = p.get_double("emergency_trigger_ms") * 1e-3;
    max_plans_ = p.get_int("max_plans");
    cooldown_s_ = p.get_double("cooldown_s");
    settle_speed_ = p.get_double("settle_speed");
    settle_timeout_s_ = p.get_double("settle_timeout_s");
    sample_s_ = p.get_double("sample_period_s");
    path_law_ = p.get_string("path_law");
    lockstep_ = ctx.clock_mode() == ClockMode::kLockstep;
    plan_duration_ns_ = static_cast<std::int64_t>(std::llround(p.get_double("plan_duration_ms") * 1e6));
    max_iterations_ = static_cast<std::uint64_t>(p.get_int("max_iterations"));
    map_latency_ns_ = static_cast<std::int64_t>(std::llround(p.get_double("map_latency_ms") * 1e6));
    map_wait_ns_ = static_cast<std::int64_t>(std::llround(p.get_double("map_wait_ms") * 1e6));
    // The loop runs at most the plan's duration (and a promise period) ahead of the statuses.
    joint_ring_.assign(static_cast<std::size_t>(4 * (plan_duration_ns_ / 1'000'000) + 4096), msg::JointState{});
    const double ratio = p.get_double("velocity_ratio");
    for (int i = 0; i < arm::kDof; ++i) {
      const double v = model_->joints()[static_cast<std::size_t>(i)].velocity;
      v_max_[i] = ratio * (v > 0 ? v : 1.0);
    }
    a_max_.setConstant(p.get_double("max_acceleration"));
    return Status::Ok();
  }

  Status activate() override {
    // Lockstep: no status has been seen; the first (at time 0 at the earliest) can lead to a path
    // due at plan_duration_ms, so every path due before that is out.
    if (lockstep_) promise(plan_duration_ns_ - 1);
    return Status::Ok();
  }

  StepResult step(const StepInfo&) override {
    take_goal();
    if (lockstep_) {
      step_lockstep();
      return StepResult::kOk;
    }
    msg::MapUpdate update{};
    map_in_->take_each(update, [&](const msg::MapUpdate& u) {
      const std::string e = map_.apply({u.octree._buffer, u.octree._length}, u.resolution, u.full);
      if (!e.empty()) log_->warn("map {}: {}", u.stamp.cycle, e);
    });
    dds_sample_free(&update, &selfmotion_msgs_MapUpdate_desc, DDS_FREE_CONTENTS);
    msg::JointState js;
    if (state_in_->take(js)) {
      state_ = js;
      have_state_ = true;
    }
    msg::ControllerStatus s;
    status_in_->take_each(s, [this](const msg::ControllerStatus& st) { absorb(st); });
    if (request_.exchange(false)) arm_trigger("requested");
    if (armed_ && have_state_) {
      double speed = 0.0;
      for (double v : state_.q_dot) speed = std::max(speed, std::abs(v));
      if (speed < settle_speed_ || now_s_ - armed_at_ >= settle_timeout_s_) plan_now();
    }
    return StepResult::kOk;
  }

  Status on_request(const std::string& verb, const std::string&) override {
    if (verb != "plan") return Status::Error("fallback_planner: expected request 'plan', got '" + verb + "'");
    request_.store(true);
    return Status::Ok();
  }

  Status deactivate() override {
    const std::string n = ctx_->node_name() + ".";
    ctx_->report(n + "triggers", static_cast<std::int64_t>(triggers_));
    ctx_->report(n + "plans", static_cast<std::int64_t>(plans_));
    ctx_->report(n + "solved", static_cast<std::int64_t>(solved_));
    ctx_->report(n + "last_trigger", last_trigger_);
    ctx_->report(n + "last_status", last_status_);
    ctx_->report(n + "last_reason", last_reason_);
    ctx_->report(n + "last_solve_ms", last_solve_ms_);
    ctx_->report(n + "last_path_duration_s", last_duration_s_);
    ctx_->report(n + "last_waypoints", static_cast<std::int64_t>(last_waypoints_));
    ctx_->report(n + "last_goal_clearance_m", last_goal_clearance_);
    ctx_->report(n + "last_margin_m", last_margin_);
    if (lockstep_) {
      ctx_->report(n + "last_iterations", static_cast<std::int64_t>(last_iterations_));
      ctx_->report(n + "statuses_lost", static_cast<std::int64_t>(statuses_lost_));
      ctx_->report(n + "map_wait_max_ms", 1e-6 * static_cast<double>(wait_max_ns_));
    }
    return Status::Ok();
  }

 private:
  void absorb(const msg::ControllerStatus& st) {
    now_s_ = static_cast<double>(st.stamp.time_ns) * 1e-9;
    following_ = path_law_ == st.law;
    if (st.mode == selfmotion_msgs_kModeEmergency) {
      if (emergency_since_ < 0) emergency_since_ = now_s_;
      if (emergency_s_ > 0 && now_s_ - emergency_since_ >= emergency_s_) arm_trigger("emergency");
    } else {
      emergency_since_ = -1.0;
    }
    if (on_fallback_ && st.mode == selfmotion_msgs_kModeFallbackRequested) arm_trigger("fallback requested");
  }

  // OMPL draws every RNG's seed from one process-wide generator: seeded before the first RNG
  // exists, the planners' samplers and simplifiers get the same seeds in every run.
  static void seed_rng(std::uint32_t seed) {
    static std::once_flag once;
    std::call_once(once, [seed] { ompl::RNG::setSeed(seed); });
  }

  // A map update as it came, kept until the statuses reach its time plus the map latency.
  struct QueuedMap {
    std::int64_t stamp_ns = 0;
    double resolution = 0.0;
    bool full = false;
    std::vector<std::uint8_t> bytes;
  };

  void step_lockstep() {
    take_maps();
    take_joint_states();
    statuses_.clear();
    msg::ControllerStatus s;
    status_in_->take_each(s, [this](const msg::ControllerStatus& st) { statuses_.push_back(st); });
    for (const msg::ControllerStatus& st : statuses_) {
      if (ctx_->stopping()) return;
      if (last_status_cycle_ && st.stamp.cycle > *last_status_cycle_ + 1)
        statuses_lost_ += st.stamp.cycle - *last_status_cycle_ - 1;
      last_status_cycle_ = st.stamp.cycle;
      absorb(st);
      apply_maps_until(st.stamp.time_ns - map_latency_ns_);
      if (request_.exchange(false)) arm_trigger("requested");
      if (armed_) {
        const msg::JointState* js = joint_state_of(st.stamp);
        if (!js) return;  // faulted
        double speed = 0.0;
        for (double v : js->q_dot) speed = std::max(speed, std::abs(v));
        if (speed < settle_speed_ || now_s_ - armed_at_ >= settle_timeout_s_) {
          state_ = *js;
          have_state_ = true;
          if (!map_complete_until(st.stamp.time_ns - map_latency_ns_)) return;
          plan_now(st.stamp.time_ns + plan_duration_ns_);
        }
      }
      // Every path this status could lead to is due after now + the plan's duration.
      const std::int64_t reach_ns = st.stamp.time_ns + plan_duration_ns_;
      if (reach_ns - watermark_ns_ >= kPromisePeriodNs) promise(reach_ns);
    }
  }

  void promise(std::int64_t watermark_ns) {
    msg::JointPath path{};
    path.stamp = state_.stamp;
    path.watermark_ns = watermark_ns;
    path_out_->write(path);
    watermark_ns_ = watermark_ns;
  }

  void take_maps() {
    msg::MapUpdate update{};
    map_in_->take_each(update, [&](const msg::MapUpdate& u) {
      QueuedMap q;
      q.stamp_ns = u.stamp.time_ns;
      q.resolution = u.resolution;
      q.full = u.full;
      q.bytes.assign(u.octree._buffer, u.octree._buffer + u.octree._length);
      map_queue_.push_back(std::move(q));
      map_watermark_ns_ = std::max(map_watermark_ns_, u.watermark_ns);
    });
    dds_sample_free(&update, &selfmotion_msgs_MapUpdate_desc, DDS_FREE_CONTENTS);
  }

  // Applies, in order, the queued maps of the clouds taken at or before `until_ns`.
  void apply_maps_until(std::int64_t until_ns) {
    while (!map_queue_.empty() && map_queue_.front().stamp_ns <= until_ns) {
      const QueuedMap& q = map_queue_.front();
      const std::string e = map_.apply({q.bytes.data(), q.bytes.size()}, q.resolution, q.full);
      if (!e.empty()) log_->warn("map at t = {:.3f} s: {}", 1e-9 * static_cast<double>(q.stamp_ns), e);
      map_queue_.pop_front();
    }
  }

  // Lockstep: waits until every cloud taken up to `until_ns` is in the applied map (the maps'
  // watermark is past it, or a later map has come), as the distance monitor does. False when the
  // graph stops or the wait faults.
  bool map_complete_until(std::int64_t until_ns) {
    if (!map_in_->connected() || until_ns < 0) return true;
    const std::int64_t t0 = monotonic_ns();
    for (;;) {
      take_maps();
      apply_maps_until(until_ns);
      if (map_watermark_ns_ > until_ns || !map_queue_.empty()) break;
      if (ctx_->stopping()) return false;
      if (monotonic_ns() - t0 > map_wait_ns_) {
        ctx_->fault("lockstep: no map with the clouds taken up to t = " + std::to_string(1e-9 * static_cast<double>(until_ns)) +
                    " s for the plan after waiting " + std::to_string(1e-6 * static_cast<double>(map_wait_ns_)) + " ms");
        return false;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    wait_max_ns_ = std::max(wait_max_ns_, monotonic_ns() - t0);
    return true;
  }

  void take_joint_states() {
    msg::JointState js;
    state_in_->take_each(js, [this](const msg::JointState& j) { joint_ring_[j.stamp.cycle % joint_ring_.size()] = j; });
  }

  // The joint state of the status's cycle (published before the status), waited for if it has
  // not come yet; null when the graph stops or the wait faults.
  const msg::JointState* joint_state_of(const msg::Stamp& stamp) {
    const std::int64_t t0 = monotonic_ns();
    for (;;) {
      const msg::JointState& j = joint_ring_[stamp.cycle % joint_ring_.size()];
      if (j.stamp.cycle == stamp.cycle && j.stamp.time_ns == stamp.time_ns) return &j;
      if (ctx_->stopping()) return nullptr;
      if (monotonic_ns() - t0 > map_wait_ns_) {
        ctx_->fault("lockstep: no joint state of cycle " + std::to_string(stamp.cycle) + " for the plan after waiting " +
                    std::to_string(1e-6 * static_cast<double>(map_wait_ns_)) + " ms (deepen its connection's queue)");
        return nullptr;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
      take_joint_states();
    }
  }

  void arm_trigger(const char* why) {
    if (armed_ || following_ || now_s_ < quiet_until_) return;
    if (!enabled_ || plans_ >= max_plans_) {
      if (!refused_logged_) log_->info("trigger '{}' at t = {:.3f} s: not planning ({})", why, now_s_,
                                       enabled_ ? "max_plans reached" : "disabled");
      refused_logged_ = true;
      return;
    }
    ++triggers_;
    armed_ = true;
    armed_at_ = now_s_;
    last_trigger_ = why;
    log_->info("trigger '{}' at t = {:.3f} s; planning once the arm is at rest", why, now_s_);
  }

  // The newest task goal from the trajectory (a pose; the rest of the sample is unused).
  void take_goal() {
    msg::CartesianReference g;
    if (!goal_in_->connected() || !goal_in_->take(g)) return;
    const Eigen::Quaterniond quat(g.quat_B[0], g.quat_B[1], g.quat_B[2], g.quat_B[3]);
    if (!(std::abs(quat.norm() - 1.0) <= 1e-3) || !std::isfinite(g.p_B[0] + g.p_B[1] + g.p_B[2])) {
      log_->warn("goal {}: not a pose (quaternion norm {:.4f}); keeping the previous goal", g.stamp.cycle, quat.norm());
      return;
    }
    X_goal_.linear() = quat.normalized().toRotationMatrix();
    X_goal_.translation() = Eigen::Vector3d(g.p_B[0], g.p_B[1], g.p_B[2]);
    have_goal_ = true;
  }

  // due_ns: lockstep, the simulated time the path takes effect; 0 on arrival (realtime).
  void plan_now(std::int64_t due_ns = 0) {
    armed_ = false;
    ++plans_;
    if (!have_goal_) return finish("failed", "goal: no task goal received from the trajectory yet");
    Vector7 q;
    for (int i = 0; i < arm::kDof; ++i) q[i] = state_.q[i];
    const auto t0 = std::chrono::steady_clock::now();
    planner_->set_obstacles(map_voxels(), known_);
    const planning::GoalChoice goal = planner_->select_goal(q, X_goal_);
    if (!goal.ok) return finish("failed", "goal: " + goal.reason);
    last_goal_clearance_ = goal.clearance;
    planning::PlanResult r;
    if (lockstep_) {
      // As many iterations in every run, whatever the machine: the same path.
      std::uint64_t iterations = 0;
      const std::uint64_t limit = max_iterations_;
      r = planner_->plan(q, goal.q, ompl::base::PlannerTerminationCondition([&iterations, limit] {
                           return ++iterations > limit;
                         }),
                         /*untimed_simplification=*/true);
      last_iterations_ = iterations;
    } else {
      r = planner_->plan(q, goal.q, budget_s_);
    }
    last_solve_ms_ = r.solve_s * 1e3;
    last_margin_ = r.margin;
    if (r.status != planning::PlanStatus::kSolved) return finish(planning::to_string(r.status), r.reason);
    std::vector<planning::TimedWaypoint> w;
    for (double sample = sample_s_;; sample *= 2) {
      w = planning::time_parameterise(r.path, v_max_, a_max_, sample);
      if (w.size() <= kMaxWaypoints) break;
    }
    publish(w, due_ns);
    const double total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    last_duration_s_ = w.back().t;
    last_waypoints_ = w.size();
    quiet_until_ = now_s_ + last_duration_s_ + cooldown_s_;
    ++solved_;
    log_->info("path {}: {} vertices, {} waypoints, {:.2f} s; goal at arm angle {:+.0f} deg, clearance {:.1f} mm "
               "(of {} candidates); margin {:.1f} mm; start clearance {:.1f} mm; solved in {:.1f} ms ({} total)",
               plans_, r.path.size(), w.size(), last_duration_s_, goal.arm_angle_deg, goal.clearance * 1e3,
               goal.candidates, r.margin * 1e3, r.start_clearance * 1e3, r.solve_s * 1e3, total_ms);
    finish("solved", "");
  }

  void finish(const std::string& status, const std::string& reason) {
    last_status_ = status;
    last_reason_ = reason;
    if (status != "solved") log_->warn("plan {} {}: {}", plans_, status, reason);
  }

  std::shared_ptr<const geometry::VoxelObstacles> map_voxels() {
    if (!map_.has_map()) return nullptr;
    std::vector<geometry::VoxelKey> keys;
    map_.keys(keys);
    const double res = map_.resolution();
    geometry::drop_voxels_of_known(keys, res, known_);
    if (keys.empty()) return nullptr;
    return std::make_shared<const geometry::VoxelObstacles>(res, keys);
  }

  void publish(const std::vector<planning::TimedWaypoint>& w, std::int64_t due_ns) {
    msg::JointPath path{};
    path.stamp = state_.stamp;
    path.id = static_cast<std::uint32_t>(plans_);
    path.due_ns = due_ns;
    path.watermark_ns = lockstep_ ? std::max(watermark_ns_, due_ns) : 0;
    if (lockstep_) watermark_ns_ = path.watermark_ns;
    path.waypoints._buffer = dds_sequence_selfmotion_msgs_JointWaypoint_allocbuf(static_cast<std::uint32_t>(w.size()));
    path.waypoints._maximum = path.waypoints._length = static_cast<std::uint32_t>(w.size());
    path.waypoints._release = true;
    for (std::size_t i = 0; i < w.size(); ++i) {
      auto& o = path.waypoints._buffer[i];
      o.time_from_start = w[i].t;
      for (int j = 0; j < arm::kDof; ++j) {
        o.q[j] = w[i].q[j];
        o.q_dot[j] = w[i].q_dot[j];
      }
    }
    path_out_->write(path);
    dds_sample_free(&path, &selfmotion_msgs_JointPath_desc, DDS_FREE_CONTENTS);
  }

  using Vector7 = arm::Vector7;
  static constexpr std::size_t kMaxWaypoints = 512;  // what the trajectory component holds

  Context* ctx_ = nullptr;
  std::shared_ptr<spdlog::logger> log_;
  InputPort<msg::ControllerStatus>* status_in_ = nullptr;
  InputPort<msg::JointState>* state_in_ = nullptr;
  InputPort<msg::MapUpdate>* map_in_ = nullptr;
  OutputPort<msg::JointPath>* path_out_ = nullptr;

  std::unique_ptr<arm::ArmModel> model_;
  geometry::ArmGeometry geometry_;
  std::vector<geometry::KnownObstacle> known_;
  std::unique_ptr<planning::ArmPlanner> planner_;
  geometry::OccupiedMap map_;  // the map's occupied voxels, read from its stream without an OcTree
  Eigen::Isometry3d X_goal_ = Eigen::Isometry3d::Identity();
  InputPort<msg::CartesianReference>* goal_in_ = nullptr;
  bool have_goal_ = false;
  Vector7 v_max_ = Vector7::Ones(), a_max_ = Vector7::Ones();

  double budget_s_ = 1.0, emergency_s_ = 0.5, cooldown_s_ = 1.0, settle_speed_ = 0.05, settle_timeout_s_ = 1.5;
  double sample_s_ = 0.05;
  std::int64_t max_plans_ = 3;
  bool enabled_ = true, on_fallback_ = true;
  std::string path_law_;

  msg::JointState state_{};
  bool have_state_ = false, following_ = false, armed_ = false, refused_logged_ = false;
  double now_s_ = 0.0, emergency_since_ = -1.0, armed_at_ = 0.0, quiet_until_ = -1e9;
  std::atomic<bool> request_{false};

  std::uint64_t triggers_ = 0, solved_ = 0;
  std::int64_t plans_ = 0;
  std::string last_trigger_, last_status_ = "none", last_reason_;
  double last_solve_ms_ = 0.0, last_duration_s_ = 0.0, last_goal_clearance_ = 0.0, last_margin_ = 0.0;
  std::size_t last_waypoints_ = 0;

  // Lockstep.
  static constexpr std::int64_t kPromisePeriodNs = 10'000'000;  // a promise per 10 ms of statuses
  bool lockstep_ = false;
  std::int64_t plan_duration_ns_ = 500'000'000, map_latency_ns_ = 100'000'000, map_wait_ns_ = 30'000'000'000;
  std::uint64_t max_iterations_ = 200000, last_iterations_ = 0, statuses_lost_ = 0;
  std::int64_t watermark_ns_ = 0;  // the newest promise: every path due up to it is out
  std::int64_t map_watermark_ns_ = 0, wait_max_ns_ = 0;
  std::optional<std::uint64_t> last_status_cycle_;
  std::vector<msg::ControllerStatus> statuses_;
  std::deque<QueuedMap> map_queue_;
  std::vector<msg::JointState> joint_ring_;  // by cycle; spans the plan's duration and more
};

}  // namespace selfmotion::components

SELFMOTION_COMPONENT(selfmotion::components::FallbackPlanner);
