// arm_simulator: the physical arm on the PPSeCo bus, simulated with MuJoCo (docs/components/
// arm_simulator.md). The joints' controllers answer the driver's UDP frames on 127.0.0.1 (or, in
// lockstep, its frames handed over in the process: transport in_process); the ground truth goes
// out on DDS.
//
// Ports:   truth             (SimTruth)    true distance from the arm's capsules to each scene
//                                          obstacle, least distance, contacts; every truth_every
//                                          physics steps
//          joint_state_truth (JointState)  the simulated joints (q, q_dot, torque, status bits),
//                                          same rate; for tests and recorders, not for control
// Params:  urdf, scene, geometry (relative to the graph file's folder), link_radius, q0_deg, transport, local_port,
//          peer_port, link, timestep,
//          integrator, gravity, mass_scale, inertia_scale, viscous_friction, coulomb_friction,
//          armature, enforce_limits, hold_timeconst, watchdog_cycles, the fault injection
//          (command_/status_ drop, corrupt, delay probabilities, status_delay_cycles,
//          fault_seed, silent_joint, silent_after_cycles, silent_mode), truth_every
// Activity: the bus runs on the component's own thread, started in activate(): in lockstep
//          graphs it blocks on the socket and steps once per host cycle; in realtime graphs it
//          keeps its own 1 kHz clock. With transport in_process (lockstep only) there is no bus
//          thread: the driver's thread runs the joints' side inside its send. The graph's
//          `rate:` (10 Hz is plenty) only drives a supervising step that reports the link
//          counters. The node's `realtime:` priority and CPU apply to the bus thread as well.
// Real-time: the bus thread allocates nothing, takes no locks of its own and never throws;
//          configure() builds the MuJoCo model (not real-time).
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <thread>

#include "bus_simulator.hpp"
#include "selfmotion/arm/limits.hpp"
#include "selfmotion/ppseco/in_process_link.hpp"
#include "selfmotion/ppseco/udp_transport.hpp"
#include "selfmotion/geometry/file_rules.hpp"
#include "selfmotion/runtime/clock.hpp"
#include "selfmotion/runtime/component.hpp"
#include "selfmotion/sim/robot_description.hpp"

namespace selfmotion::components {

namespace {

std::uint32_t status_bits(ppseco::ServoState state, std::uint16_t faults) {
  using ppseco::ServoState;
  std::uint32_t bits = 0;
  if (state == ServoState::braked || state == ServoState::torque || state == ServoState::holding) {
    bits |= selfmotion_msgs_kJointStatusEnabled;
  }
  if (state == ServoState::disabled || state == ServoState::braked || state == ServoState::fault) {
    bits |= selfmotion_msgs_kJointStatusBrake;
  }
  if (state == ServoState::fault || faults != 0) bits |= selfmotion_msgs_kJointStatusFault;
  if (faults & (ppseco::fault_bits::kPositionLimit | ppseco::fault_bits::kVelocityLimit)) {
    bits |= selfmotion_msgs_kJointStatusLimit;
  }
  return bits;
}

// A path parameter relative to the graph file's folder; empty stays empty.
std::string path_param(const Context& ctx, const char* name) {
  const std::string& v = ctx.params().get_string(name);
  return v.empty() ? v : ctx.resolve_path(v);
}

}  // namespace

class ArmSimulator final : public Component, private sim::StepObserver, private ppseco::FrameHandler {
 public:
  static PluginManifest manifest() {
    return ManifestBuilder("arm_simulator", PluginKind::kComponent,
                           "the arm on the PPSeCo bus, simulated with MuJoCo; ground truth on DDS")
        .simulation()
        .output<msg::SimTruth>("truth", "true arm-obstacle distances and contacts")
        .ground_truth()
        .output<msg::JointState>("joint_state_truth", "the simulated joints, for tests and recorders")
        .param_string("urdf", "", {},
                      "robot description, 7 revolute joints (relative: to the graph's folder); empty: the scene's "
                      "robot.urdf (relative: to the scene file's folder); validate opens and parses it")
        .from_section("robot.urdf")
        .param_string("scene", "", {},
                      "scene file, docs/SCENES.md (relative: to the graph's folder); empty: no obstacles, base at "
                      "the origin; validate opens and parses it")
        .from_section("world.scene")
        .param_string("geometry", "", {},
                      "link capsules file, docs/PERCEPTION.md schema (relative: to the graph's folder); empty: "
                      "<urdf folder>/<robot>.geometry.yaml if it exists; 'none': never")
        .from_section("robot.geometry")
        .param_double("link_radius", 0.04, 0.001, 1.0, "m",
                      "capsule radius when there is no geometry file (one capsule per moving link, from its origin "
                      "to each child link's origin)")
        .param_doubles("q0_deg", std::vector<double>(7, 0.0), 7, -360, 360, "deg", "initial joint positions")
        .from_section("robot.q0_deg")
        .param_string("transport", "udp", {"udp", "in_process"},
                      "udp: the driver's frames as datagrams on 127.0.0.1, answered on the bus thread; in_process "
                      "(lockstep only): a driver in this process hands its frames over on its own thread "
                      "(docs/PPSECO.md, Transports)")
        .param_int("local_port", ppseco::kDefaultJointPort, 1, 65535, "udp: port of the joints on 127.0.0.1")
        .param_int("peer_port", ppseco::kDefaultHostPort, 1, 65535, "udp: port of the driver on 127.0.0.1")
        .param_string("link", "ppseco", {}, "in_process: the link's name, the driver's `link`")
        .param_double("timestep", 0.001, 1e-4, 0.01, "s", "integration step = one bus cycle = one joint tick")
        .param_string("integrator", "rk4", {"euler", "rk4", "implicit"},
                      "MuJoCo integrator: euler (MuJoCo's semi-implicit, damping implicit), rk4, implicit")
        .param_bool("gravity", true, "simulate gravity")
        .param_double("mass_scale", 1.0, 0.1, 10.0, "", "model mismatch: factor on every link's mass")
        .param_double("inertia_scale", 1.0, 0.1, 10.0, "",
                      "model mismatch: factor on every link's inertia about its centre of mass")
        .param_double("viscous_friction", 0.0, 0.0, 100.0, "N m s/rad", "joint damping (viscous friction)")
        .param_double("coulomb_friction", 0.0, 0.0, 100.0, "N m", "joint friction loss (Coulomb friction)")
        .param_double("armature", 0.0, 0.0, 10.0, "kg m^2", "rotor inertia added to every joint")
        .param_bool("enforce_limits", true, "position and velocity limits raise joint faults")
        .param_double("hold_timeconst", 0.01, 0.002, 1.0, "s",
                      "time constant of the joint-side position loop (mode position_hold)")
        .param_int("watchdog_cycles", ppseco::kDefaultWatchdogCycles, 1, 255,
                   "watchdog N until the first command frame brings its own")
        .unit("ticks")
        .param_double("command_drop_probability", 0.0, 0.0, 1.0, "", "host frames lost before the joints read them")
        .param_double("command_corrupt_probability", 0.0, 0.0, 1.0, "",
                      "host frames with one bit flipped before the joints read them")
        .param_double("status_drop_probability", 0.0, 0.0, 1.0, "", "answers lost")
        .param_double("status_corrupt_probability", 0.0, 0.0, 1.0, "", "answers with one bit flipped")
        .param_double("status_delay_probability", 0.0, 0.0, 1.0, "", "answers held back (for status_delay_cycles)")
        .param_int("status_delay_cycles", 2, 1, 30, "how long a delayed answer is held back")
        .unit("ticks")
        .param_int("fault_seed", 1, 0, std::numeric_limits<std::int64_t>::max(), "seed of all fault decisions")
        .param_int("silent_joint", 0, 0, 7, "joint 1..7 that stops answering; 0: none")
        .param_int("silent_after_cycles", 0, 0, std::numeric_limits<std::int64_t>::max(),
                   "ticks after the first command frame until it falls silent; 0: silent from power-up (then also "
                   "missing from enumeration)")
        .unit("ticks")
        .param_string("silent_mode", "frozen", {"frozen", "internal_fault"},
                      "frozen: its status entry repeats what it last said, applied_sequence stops advancing; "
                      "internal_fault: the entry is also marked state fault, fault bit internal")
        .param_int("truth_every", 1, 1, 100000, "publish truth and joint_state_truth every N physics steps")
        .rule(file_rules::urdf_file_rule("urdf"))
        .rule(file_rules::scene_file_rule("scene"))
        .build();
  }

  Status configure(Context& ctx) override {
    const Parameters& p = ctx.params();
    ctx_ = &ctx;
    logger_ = ctx.logger();
    lockstep_ = ctx.clock_mode() == ClockMode::kLockstep;
    truth_out_ = ctx.output<msg::SimTruth>("truth");
    joints_out_ = ctx.output<msg::JointState>("joint_state_truth");
    truth_every_ = static_cast<std::uint64_t>(p.get_int("truth_every"));
    try {
      const scene::Scene scene = sim::load_scene_or_empty(path_param(ctx, "scene"));
      const std::string geometry = p.get_string("geometry") == "none" ? "none" : path_param(ctx, "geometry");
      const sim::RobotDescription robot = sim::load_robot(path_param(ctx, "urdf"), scene, geometry);
      // Pre-flight: the start within the joint limits (before any model is built).
      const auto& q0_deg = p.get_doubles("q0_deg");
      for (int j = 0; j < sim::kArmJoints; ++j) q0_[j] = q0_deg[j] * M_PI / 180.0;
      if (const std::string e = arm::joint_limit_violation(*robot.arm, Eigen::Map<const arm::Vector7>(q0_deg.data()),
                                                           arm::AngleUnit::kDegrees);
          !e.empty()) {
        return Status::Invalid("q0_deg: " + e);
      }
      sim::ModelOptions mo;
      mo.timestep = p.get_double("timestep");
      mo.integrator = p.get_string("integrator");
      mo.gravity = p.get_bool("gravity");
      mo.mass_scale = p.get_double("mass_scale");
      mo.inertia_scale = p.get_double("inertia_scale");
      mo.viscous_friction = p.get_double("viscous_friction");
      mo.coulomb_friction = p.get_double("coulomb_friction");
      mo.armature = p.get_double("armature");
      mo.link_radius = p.get_double("link_radius");
      plant_ = std::make_unique<sim::ArmPlant>(sim::build_model(robot, scene, mo));

      sim::JointSideConfig jc;
      jc.limits = robot.limits;
      jc.enforce_limits = p.get_bool("enforce_limits");
      jc.hold_timeconst = p.get_double("hold_timeconst");
      jc.watchdog_cycles = static_cast<std::uint8_t>(p.get_int("watchdog_cycles"));
      joints_ = std::make_unique<sim::JointSide>(jc);

      sim::FaultInjection f;
      f.command_drop = p.get_double("command_drop_probability");
      f.command_corrupt = p.get_double("command_corrupt_probability");
      f.status_drop = p.get_double("status_drop_probability");
      f.status_corrupt = p.get_double("status_corrupt_probability");
      f.status_delay = p.get_double("status_delay_probability");
      f.status_delay_cycles = static_cast<int>(p.get_int("status_delay_cycles"));
      f.seed = static_cast<std::uint64_t>(p.get_int("fault_seed"));
      f.silent_joint = static_cast<int>(p.get_int("silent_joint"));
      f.silent_after_cycles = static_cast<std::uint64_t>(p.get_int("silent_after_cycles"));
      f.silent_mode = p.get_string("silent_mode") == "frozen" ? sim::SilentMode::kFrozen : sim::SilentMode::kInternalFault;

      std::string joints_on;
      if (p.get_string("transport") == "in_process") {
        // The joints' side would run on the driver's thread and on the 1 kHz clock's at once.
        if (!lockstep_) return Status::Invalid("parameter 'transport' (in_process): needs clock: lockstep");
        link_ = ppseco::InProcessLink::named(p.get_string("link"));
        transport_ = link_->joint_end();
        joints_on = "in-process link '" + link_->name() + "'";
      } else {
        ppseco::UdpTransportConfig uc;
        uc.local = {"127.0.0.1", static_cast<std::uint16_t>(p.get_int("local_port"))};
        uc.peer = {"127.0.0.1", static_cast<std::uint16_t>(p.get_int("peer_port"))};
        auto udp = std::make_unique<ppseco::UdpTransport>(uc);
        joints_on = "127.0.0.1:" + std::to_string(udp->local_port());
        transport_ = std::move(udp);
      }
      bus_ = std::make_unique<sim::BusSimulator>(*plant_, *joints_, *transport_, f,
                                                 lockstep_ ? sim::Clocking::kLockstep : sim::Clocking::kRealtime);
      bus_->reset(q0_);
      if (const std::string e = contact_at_start(); !e.empty()) return Status::Invalid("q0_deg: " + e);
      bus_->set_observer(this);
      // Claimed at configure, so that a driver's activate finds its joints whatever the nodes' order.
      if (link_ && !link_->attach(this)) {
        return Status::Invalid("parameter 'link' (" + link_->name() +
                               "): another arm_simulator in this process serves that link");
      }
      logger_->info("{} in scene '{}' ({} obstacles), {} capsules{}, {} clock, joints on {}", robot.arm->name(),
                    scene.name, scene.obstacles.size(), plant_->sim_model().capsules().size(),
                    robot.geometry_path.empty() ? "" : " from " + robot.geometry_path,
                    lockstep_ ? "lockstep" : "realtime", joints_on);
    } catch (const std::exception& e) {
      return Status::Error(e.what());
    }
    return Status::Ok();
  }

  Status activate() override {
    running_.store(true);
    if (link_) {
      // The driver's thread runs the joints' side; after a deactivate they listen again.
      if (!link_->attach(this)) {
        return Status::Error("parameter 'link' (" + link_->name() + "): another arm_simulator in this process serves that link");
      }
      return Status::Ok();
    }
    thread_ = std::thread([this] {
      // The joints are hardware of their own: a node's `realtime:` settings go to the bus
      // thread too, so that the host's load does not delay the arm's answers.
      pthread_setname_np(pthread_self(), (ctx_->node_name() + "-bus").substr(0, 15).c_str());
      if (const std::string w = ctx_->apply_realtime_to_calling_thread(); !w.empty()) logger_->warn("bus thread: {}", w);
      int policy = 0;
      sched_param sp{};
      if (pthread_getschedparam(pthread_self(), &policy, &sp) == 0) bus_fifo_priority_ = policy == SCHED_FIFO ? sp.sched_priority : 0;
      if (lockstep_) {
        bus_->run_lockstep(running_);
      } else {
        bus_->run_realtime(running_);
      }
    });
    return Status::Ok();
  }

  StepResult step(const StepInfo& info) override {
    constexpr std::int64_t kReportEvery = 10'000'000'000;  // ns
    if (info.time_ns - last_report_ns_ >= kReportEvery) {
      last_report_ns_ = info.time_ns;
      const sim::BusCounters c = bus_->counters();
      logger_->debug("steps {} commands {} enumerations {} invalid {} late ticks {}", c.steps, c.rx_commands,
                     c.rx_enumerations, c.rx_invalid, c.late_ticks);
    }
    return StepResult::kOk;
  }

  Status deactivate() override {
    running_.store(false);
    if (thread_.joinable()) thread_.join();
    if (link_) link_->detach(this);  // the joints stop listening, as the bus thread's end does
    if (!bus_) return Status::Ok();
    const sim::BusCounters c = bus_->counters();
    const std::string n = ctx_->node_name() + ".";
    for (const auto& [key, value] : {std::pair<const char*, std::uint64_t>{"steps", c.steps},
                                     {"commands", c.rx_commands},
                                     {"torque_frames", c.rx_torque_frames},
                                     {"enumerations", c.rx_enumerations},
                                     {"refused_frames", c.rx_invalid},
                                     {"injected_drops", c.rx_dropped + c.tx_dropped},
                                     {"injected_corruptions", c.rx_corrupted + c.tx_corrupted},
                                     {"injected_delays", c.tx_delayed},
                                     {"late_ticks", c.late_ticks}}) {
      ctx_->report(n + key, static_cast<std::int64_t>(value));
    }
    ctx_->report(n + "bus_thread_fifo_priority", static_cast<std::int64_t>(bus_fifo_priority_.load()));
    return Status::Ok();
  }

  Status cleanup() override {
    if (bus_) {
      const sim::BusCounters c = bus_->counters();
      logger_->info("simulated {:.3f} s in {} steps; {} commands, {} enumeration requests, {} refused frames; "
                    "injected: {} + {} dropped, {} + {} corrupted, {} delayed",
                    plant_->time(), c.steps, c.rx_commands, c.rx_enumerations, c.rx_invalid, c.rx_dropped,
                    c.tx_dropped, c.rx_corrupted, c.tx_corrupted, c.tx_delayed);
    }
    if (link_) link_->detach(this);
    bus_.reset();
    transport_.reset();
    link_.reset();
    joints_.reset();
    plant_.reset();
    return Status::Ok();
  }

 private:
  // Pre-flight: the arm at q0 (the plant just reset there) must not touch the world. The
  // ground-truth distance of every capsule to every obstacle (distance.hpp) and MuJoCo's own
  // contacts at q0; empty when clear, else the capsule, the obstacle and the depth.
  std::string contact_at_start() {
    plant_->forward(sim::Vector7::Zero());  // positions, and the contacts at q0
    const mjModel* m = plant_->model();
    const mjData* d = plant_->data();
    const sim::SimModel& sm = plant_->sim_model();
    double worst = 0.0;
    std::string what;
    for (const sim::ObstacleGeom& o : sm.obstacles()) {
      if (!scene::present_at(o.obstacle, 0.0)) continue;
      sim::Primitive prim = sim::Primitive::from(o.obstacle);
      prim.X_OW = scene::pose_at(o.obstacle, 0.0).inverse();
      for (const sim::ArmCapsule& c : sm.capsules()) {
        const mjtNum* x = d->geom_xpos + 3 * c.geom;
        const mjtNum* R = d->geom_xmat + 9 * c.geom;
        const Eigen::Vector3d centre(x[0], x[1], x[2]), axis(R[2], R[5], R[8]);
        const double s =
            sim::segment_signed_distance(prim, centre - c.half_length * axis, centre + c.half_length * axis) - c.radius;
        if (s < worst) {
          worst = s;
          const char* geom = mj_id2name(m, mjOBJ_GEOM, c.geom);
          what = fmt::format("the arm starts in contact with the world: capsule '{}' is {:.1f} mm inside obstacle "
                             "'{}'",
                             geom ? geom : "?", -s * 1e3, o.obstacle.name);
        }
      }
    }
    if (!what.empty()) return what;
    for (int k = 0; k < d->ncon; ++k) {
      const mjContact& con = d->contact[k];
      if (sm.is_arm_body(m->geom_bodyid[con.geom1]) == sm.is_arm_body(m->geom_bodyid[con.geom2]) || con.dist >= 0) {
        continue;
      }
      const char* g1 = mj_id2name(m, mjOBJ_GEOM, con.geom1);
      const char* g2 = mj_id2name(m, mjOBJ_GEOM, con.geom2);
      return fmt::format("the arm starts in contact with the world: MuJoCo contact between '{}' and '{}', {:.1f} mm "
                         "deep",
                         g1 ? g1 : "?", g2 ? g2 : "?", -con.dist * 1e3);
    }
    return {};
  }

  // In-process link: a frame from the driver, on the driver's thread.
  void on_frame(std::span<const std::uint8_t> frame) noexcept override { bus_->on_datagram(frame); }

  // Bus thread (in-process: the driver's), after every physics step.
  void on_step(std::uint64_t host_cycle, std::int64_t sim_time_ns) noexcept override {
    if (++steps_since_truth_ < truth_every_) return;
    steps_since_truth_ = 0;
    const std::int64_t stamp = lockstep_ ? sim_time_ns : monotonic_ns();
    plant_->compute_truth(truth_);
    msg::SimTruth t{};
    t.stamp.time_ns = stamp;
    t.stamp.cycle = host_cycle;
    t.min_distance = truth_.min_distance;  // +infinity in a scene without obstacles
    t.count = static_cast<std::uint32_t>(truth_.count);
    for (int i = 0; i < truth_.count; ++i) t.obstacle_distance[i] = truth_.obstacle_distance[i];
    t.in_contact = truth_.in_contact;
    truth_out_->write(t);

    msg::JointState js{};
    js.stamp.time_ns = stamp;
    js.stamp.cycle = host_cycle;
    const sim::Vector7& tau = joints_->applied_torque();
    for (int j = 0; j < sim::kArmJoints; ++j) {
      js.q[j] = plant_->joint_q(j);
      js.q_dot[j] = plant_->joint_q_dot(j);
      js.tau_measured[j] = tau[j] + plant_->lock_torque(j);
      js.status[j] = status_bits(joints_->state(j), joints_->faults(j));
    }
    joints_out_->write(js);
  }

  Context* ctx_ = nullptr;
  std::shared_ptr<spdlog::logger> logger_;
  bool lockstep_ = false;
  OutputPort<msg::SimTruth>* truth_out_ = nullptr;
  OutputPort<msg::JointState>* joints_out_ = nullptr;
  std::unique_ptr<sim::ArmPlant> plant_;
  std::unique_ptr<sim::JointSide> joints_;
  std::shared_ptr<ppseco::InProcessLink> link_;  // transport in_process
  std::unique_ptr<ppseco::Transport> transport_;
  std::unique_ptr<sim::BusSimulator> bus_;
  sim::Vector7 q0_ = sim::Vector7::Zero();
  sim::Truth truth_;
  std::uint64_t truth_every_ = 1;
  std::uint64_t steps_since_truth_ = 0;
  std::atomic<bool> running_{false};
  std::atomic<int> bus_fifo_priority_{0};  // the bus thread's SCHED_FIFO priority as the kernel has it (0: none)
  std::thread thread_;
  std::int64_t last_report_ns_ = 0;
};

}  // namespace selfmotion::components

SELFMOTION_COMPONENT(selfmotion::components::ArmSimulator);
