// The ppseco_driver plugin through the real loader, configured and stepped in-process, its ports
// on DDS (domain 50), against FakeJoints over UDP on 127.0.0.1 (ephemeral ports). The test plays
// the runtime (it calls step()) and the controller (it answers each JointState).
//
// The oracle is on the joints' side: FakeJoints reports positions that encode the cycle, the
// test controller turns them into torques that carry the cycle back, so every torque frame that
// reaches the joints says which state it was computed from.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <stdlib.h>

#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <thread>

#include "fake_joints.hpp"
#include "selfmotion/ppseco/device_transport.hpp"
#include "selfmotion/runtime/plugin_loader.hpp"
#include "selfmotion/testing/test_context.hpp"
#include "support/udp_port.hpp"

namespace {

using namespace selfmotion;
using namespace selfmotion::testing;
using ppseco::JointMode;

constexpr std::uint32_t kDomain = 50;

const PluginRegistry& registry() {
  static PluginRegistry r({std::string(SELFMOTION_BINARY_DIR) + "/lib/selfmotion/plugins"});
  return r;
}

// The driver's context: input "command" reads sm/ctl/command, outputs write sm/dut/<port> and are
// read by the context's own deep readers; relative paths from the source tree; the log kept.
TestContextOptions driver_options(ClockMode clock) {
  TestContextOptions o;
  o.clock = clock;
  o.input_prefix = "sm/ctl/";
  o.test_depth = 100000;
  o.base_dir = SELFMOTION_SOURCE_DIR;
  o.log_to = LogTo::kCapture;
  o.log_level = spdlog::level::debug;
  return o;
}
constexpr std::uint64_t kK = 3;               // the default max_state_age_cycles
constexpr std::uint64_t kCommandTimeout = 3;  // the default command_timeout_cycles
const std::string kUrdf = "configs/robots/hit_arm.urdf";

enum DriverStateValue : std::uint32_t { kDisconnected = 0, kEnumerating, kEnabled, kOperating, kSafeHold, kFault };

// The controller the tests play: torques that name the state's cycle (FakeJoints::tau_of).
bool cycle_echo(const msg::JointState& s, msg::JointCommand& c) {
  c = {};
  c.stamp = s.stamp;
  c.state_cycle = s.stamp.cycle;
  c.mode = selfmotion_msgs_kCommandModeTorque;
  for (std::size_t i = 0; i < 7; ++i) c.tau[i] = FakeJoints::tau_of(i, s.q[i]);
  return true;
}

struct Rig {
  Rig(const FakeJointsOptions& peer_options, std::map<std::string, ParamValue> params,
      ClockMode clock = ClockMode::kRealtime, std::unique_ptr<ppseco::Transport> peer_transport = nullptr)
      : peer(peer_transport ? std::make_unique<FakeJoints>(peer_options, std::move(peer_transport))
                            : std::make_unique<FakeJoints>(peer_options)),
        library(registry().find("ppseco_driver", PluginKind::kComponent)),
        instance(library, static_cast<Component*>(library->create())) {
    if (params.count("transport") == 0) {
      const std::uint16_t driver_port = free_udp_port();
      peer->connect(driver_port);
      params["local_port"] = static_cast<std::int64_t>(driver_port);
      params["peer_port"] = static_cast<std::int64_t>(peer->port());
    }
    if (params.count("urdf") == 0 && params.count("effort_limits") == 0) params["urdf"] = kUrdf;
    if (params.count("health_rate_hz") == 0) params["health_rate_hz"] = 1000.0;
    ctx = std::make_unique<TestContext>(library->manifest(), params, participant(kDomain), driver_options(clock));
  }
  ~Rig() {
    if (configured) {
      instance->deactivate();
      instance->cleanup();
    }
    peer->stop();
  }
  Status configure() { return instance->configure(*ctx); }
  void start() {
    const Status s = configure();
    ASSERT_TRUE(s.ok()) << s.reason();
    configured = true;
    ASSERT_TRUE(instance->activate().ok());
    peer->start();
  }

  // Realtime: `n` cycles at 1 kHz; after each step the controller answers the newest state.
  void run_realtime(int n) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < n; ++k) {
      std::this_thread::sleep_until(t0 + std::chrono::microseconds(1000 * k));
      const auto now = std::chrono::steady_clock::now().time_since_epoch();
      instance->step(StepInfo{std::chrono::duration_cast<std::chrono::nanoseconds>(now).count(), cycle++, 1000000, false});
      answer_newest();
    }
    collect_health();
  }

  // The states the driver published since the last look.
  std::vector<msg::JointState> states() { return ctx->published<msg::JointState>("joint_state"); }

  // Returns how many new states arrived; the controller answered the newest.
  std::size_t answer_newest() {
    const auto fresh = states();
    seen.insert(seen.end(), fresh.begin(), fresh.end());
    if (!fresh.empty()) {
      msg::JointCommand c;
      if (controller(fresh.back(), c)) ctx->push("command", c);
    }
    return fresh.size();
  }

  // Stops the joints, then runs one more step once the health interval has passed for sure: every
  // frame the joints sent is waiting in the driver's socket by then (a loopback send delivers
  // before it returns), so that step takes them all and its health counts them.
  void finish_realtime() {
    peer->stop();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));  // >= 1 ms: health_rate_hz 1000
    const auto now = std::chrono::steady_clock::now().time_since_epoch();
    instance->step(StepInfo{std::chrono::duration_cast<std::chrono::nanoseconds>(now).count(), cycle++, 1000000, false});
    collect_health();
  }

  void collect_health() {
    const auto h = ctx->published<msg::Health>("health");
    healths.insert(healths.end(), h.begin(), h.end());
  }

  // Peer-side check: every joint's torque in every torque frame was computed from a state the
  // joints reported, at most `bound` cycles before the frame. Returns the number of such frames.
  std::size_t expect_torques_within(std::uint64_t bound) const {
    std::size_t frames = 0;
    for (const ReceivedCommand& rc : peer->commands()) {
      for (std::size_t i = 0; i < 7; ++i) {
        const ppseco::JointCommand& j = rc.frame.joints[i];
        if (j.mode != JointMode::torque) continue;
        const std::uint64_t s = FakeJoints::state_cycle_of_torque(j.torque);
        EXPECT_LE(s, rc.newest_status_sent) << "frame " << rc.frame.cycle << " joint " << i + 1;
        EXPECT_LE(rc.frame.cycle - s, bound) << "frame " << rc.frame.cycle << " joint " << i + 1 << " state " << s;
        if (i == 0) ++frames;
      }
    }
    return frames;
  }

  std::size_t count_state(std::uint32_t state) const {
    return static_cast<std::size_t>(std::count_if(seen.begin(), seen.end(), [&](const msg::JointState& s) { return s.driver_state == state; }));
  }

  std::unique_ptr<FakeJoints> peer;
  std::shared_ptr<PluginLibrary> library;
  PluginInstance<Component> instance;
  std::unique_ptr<TestContext> ctx;
  std::function<bool(const msg::JointState&, msg::JointCommand&)> controller = cycle_echo;
  std::vector<msg::JointState> seen;
  std::vector<msg::Health> healths;
  std::uint64_t cycle = 0;
  bool configured = false;
};

TEST(PpsecoDriverPlugin, ManifestDeclaresPortsAndParameters) {
  const PluginManifest& m = registry().find("ppseco_driver", PluginKind::kComponent)->manifest();
  ASSERT_NE(m.find_input("command"), nullptr);
  EXPECT_EQ(m.find_input("command")->type, &MessageTraits<msg::JointCommand>::type());
  EXPECT_EQ(m.find_output("joint_state")->type, &MessageTraits<msg::JointState>::type());
  EXPECT_EQ(m.find_output("health")->type, &MessageTraits<msg::Health>::type());
  for (const char* p : {"transport", "local_port", "peer_port", "device", "urdf", "effort_limits", "max_state_age_cycles",
                        "command_timeout_cycles", "link_loss_cycles", "watchdog_cycles", "status_wait_us",
                        "lockstep_wait_ms", "health_rate_hz"}) {
    EXPECT_NE(m.find_param(p), nullptr) << p;
  }
}

TEST(PpsecoDriverPlugin, ConfigurationErrorsNameTheParameter) {
  auto reason = [](std::map<std::string, ParamValue> params) {
    Rig rig({}, std::move(params));
    const Status s = rig.configure();
    EXPECT_FALSE(s.ok());
    return s.reason();
  };
  EXPECT_NE(reason({{"urdf", std::string()}, {"effort_limits", std::vector<double>{}}}).find("expected effort limits"),
            std::string::npos);
  EXPECT_NE(reason({{"effort_limits", std::vector<double>{1, 2, 3}}}).find("'effort_limits': expected 7 values, got 3"),
            std::string::npos);
  EXPECT_NE(reason({{"watchdog_cycles", std::int64_t{20}}}).find("'watchdog_cycles': expected below link_loss_cycles"),
            std::string::npos);
  EXPECT_NE(reason({{"urdf", std::string("/nonexistent/arm.urdf")}}).find("parameter 'urdf' (/nonexistent/arm.urdf)"),
            std::string::npos);
  EXPECT_NE(reason({{"transport", std::string("device")}, {"device", std::string("/nonexistent/ppseco0")},
                    {"urdf", kUrdf}})
                .find("/nonexistent/ppseco0"),
            std::string::npos);
}

TEST(PpsecoDriverPlugin, EnumeratesEnablesThenOperates) {
  // Nothing is lost here, so every status comes: each step waits for its own (an event, bounded
  // at 100 ms) rather than 0.8 ms, which a loaded machine's peer thread can miss.
  Rig rig({}, {{"status_wait_us", 100000.0}});
  rig.start();
  rig.run_realtime(300);
  ASSERT_FALSE(rig.seen.empty());
  // The first state published answers the first enable frame; from then on: enabled, operating.
  EXPECT_EQ(rig.seen.front().driver_state, kEnabled);
  EXPECT_EQ(rig.seen.back().driver_state, kOperating);
  EXPECT_EQ(rig.count_state(kEnabled) + rig.count_state(kOperating), rig.seen.size());
  EXPECT_GE(rig.count_state(kOperating), 250u);
  for (const auto& s : rig.seen) {
    for (int i = 0; i < 7; ++i) EXPECT_TRUE(s.status[i] & selfmotion_msgs_kJointStatusEnabled);
  }
  EXPECT_GE(rig.peer->enumeration_requests(), 1u);
  const auto commands = rig.peer->commands();
  ASSERT_FALSE(commands.empty());
  EXPECT_EQ(commands.front().frame.joints[0].mode, JointMode::position_hold);
  EXPECT_TRUE(commands.front().frame.joints[0].flags & ppseco::command_flags::kEnable);
  EXPECT_GE(rig.expect_torques_within(kK), 250u);
  ASSERT_FALSE(rig.healths.empty());
  EXPECT_EQ(rig.healths.back().state, kOperating);
  EXPECT_STREQ(rig.healths.back().node, "dut");
  EXPECT_EQ(rig.healths.back().crc_errors, 0u);
  EXPECT_EQ(rig.healths.back().rejected, 0u);
  EXPECT_GT(rig.healths.back().step_time_p99_s, 0.0);
  // Stamps: the status frame's cycle, increasing, with CLOCK_MONOTONIC time.
  for (std::size_t i = 1; i < rig.seen.size(); ++i) {
    EXPECT_GE(rig.seen[i].stamp.cycle, rig.seen[i - 1].stamp.cycle);
    EXPECT_GE(rig.seen[i].stamp.time_ns, rig.seen[i - 1].stamp.time_ns);
  }
}

TEST(PpsecoDriverPlugin, OnePercentFrameDropsKeepOperatingWithinTheStateBound) {
  FakeJointsOptions o;
  o.command_drop = 0.01;
  o.status_drop = 0.01;
  o.seed = 11;
  Rig rig(o, {});
  rig.start();
  rig.run_realtime(3000);
  rig.peer->set_drops(0, 0);
  rig.run_realtime(200);  // a clean tail, so every gap has been seen
  EXPECT_GT(rig.peer->commands_dropped() + rig.peer->statuses_dropped(), 20u);
  EXPECT_GE(rig.expect_torques_within(kK), 2800u);
  EXPECT_EQ(rig.seen.back().driver_state, kOperating);
  EXPECT_GT(rig.count_state(kOperating), rig.seen.size() * 95 / 100);
  ASSERT_FALSE(rig.healths.empty());
  const msg::Health& h = rig.healths.back();
  EXPECT_EQ(h.dropped, rig.peer->statuses_dropped());  // sequence gaps: exactly the lost statuses
  EXPECT_GE(h.timeouts, rig.peer->statuses_dropped() + rig.peer->commands_dropped());
  EXPECT_EQ(h.crc_errors, 0u);
  // A cycle without a status republishes the newest state, marked stale.
  std::size_t stale = 0;
  for (const auto& s : rig.seen) stale += (s.status[0] & selfmotion_msgs_kJointStatusStale) ? 1 : 0;
  EXPECT_GT(stale, 0u);
}

TEST(PpsecoDriverPlugin, ASilentJointLeadsToSafeHoldAndIsNamed) {
  FakeJointsOptions o;
  o.silent_joint = 3;
  o.silent_after_commands = 200;
  Rig rig(o, {});
  rig.start();
  rig.run_realtime(600);
  rig.expect_torques_within(kK);
  ASSERT_GT(rig.seen.size(), 100u);
  EXPECT_EQ(rig.seen.back().driver_state, kSafeHold);
  // Joint 3 is marked stale in every late state; the others only when a status came late.
  std::array<int, 7> stale{};
  for (std::size_t k = rig.seen.size() - 50; k < rig.seen.size(); ++k) {
    for (int i = 0; i < 7; ++i) stale[i] += (rig.seen[k].status[i] & selfmotion_msgs_kJointStatusStale) ? 1 : 0;
  }
  EXPECT_EQ(stale[2], 50);
  for (int i : {0, 1, 3, 4, 5, 6}) EXPECT_LT(stale[i], 10) << "joint " << i + 1;
  // Once joint 3 went silent, torque frames stop within K cycles and holds follow.
  const auto commands = rig.peer->commands();
  std::uint64_t silent_cycle = commands[o.silent_after_commands].frame.cycle;
  std::size_t late_torques = 0, holds = 0;
  for (const auto& rc : commands) {
    if (rc.frame.cycle <= silent_cycle + kK) continue;
    late_torques += rc.frame.joints[0].mode == JointMode::torque ? 1 : 0;
    holds += rc.frame.joints[0].mode == JointMode::position_hold ? 1 : 0;
  }
  EXPECT_EQ(late_torques, 0u);
  EXPECT_GT(holds, 300u);
  EXPECT_EQ(rig.healths.back().state, kSafeHold);
  // Commands built on the stale state are kept (they age into the hold), not refused, even once
  // the silence outlasts the driver's memory of sent frames (256).
  EXPECT_EQ(rig.healths.back().rejected, 0u);
  EXPECT_NE(rig.ctx->log().find("joint 3 silent"), std::string::npos) << rig.ctx->log();

  // Joint 3 answers again: a state with every joint fresh brings torque control back.
  rig.peer->set_silent(0);
  rig.run_realtime(100);
  EXPECT_EQ(rig.seen.back().driver_state, kOperating);
  rig.expect_torques_within(kK);
}

TEST(PpsecoDriverPlugin, CorruptedStatusFramesAreCountedAndIgnored) {
  FakeJointsOptions o;
  o.status_corrupt = 0.05;
  o.seed = 5;
  Rig rig(o, {});
  rig.start();
  rig.run_realtime(1000);
  // The joints' last answers may still be on their way when the steps end (a loaded machine):
  // the count is compared once the driver has taken every frame they sent.
  rig.finish_realtime();
  EXPECT_GT(rig.peer->statuses_corrupted(), 20u);
  ASSERT_FALSE(rig.healths.empty());
  EXPECT_EQ(rig.healths.back().crc_errors, rig.peer->statuses_corrupted());
  for (const auto& s : rig.seen) ASSERT_NE(s.q[0], FakeJoints::kCorruptedQ);
  EXPECT_EQ(rig.seen.back().driver_state, kOperating);
  rig.expect_torques_within(kK);
  EXPECT_NE(rig.ctx->log().find("CRC errors"), std::string::npos);
}

TEST(PpsecoDriverPlugin, RefusesNanOverLimitAndUnknownModeCommandsAndNeverSendsThem) {
  Rig rig({}, {});
  int answered = 0;  // answers since torque control started
  rig.controller = [&](const msg::JointState& s, msg::JointCommand& c) {
    cycle_echo(s, c);
    if (s.driver_state == kOperating || answered > 0) ++answered;
    if (answered == 100) c.tau[2] = std::numeric_limits<double>::quiet_NaN();
    if (answered == 101) c.tau[0] = 151.0;  // joint 1's URDF effort limit is 150 N m
    if (answered == 102) c.mode = 7;
    if (answered == 103) c.q[5] = std::numeric_limits<double>::infinity();
    return true;
  };
  rig.start();
  rig.run_realtime(400);
  ASSERT_FALSE(rig.healths.empty());
  EXPECT_EQ(rig.healths.back().rejected, 4u);
  for (const auto& rc : rig.peer->commands()) {
    for (const auto& j : rc.frame.joints) {
      EXPECT_TRUE(std::isfinite(j.torque));
      EXPECT_LT(std::fabs(j.torque), 150.0);
    }
  }
  // The refused commands aged the kept one: the torques the joints got are still within K, and
  // four refusals in a row (more than K) held the arm until valid commands came back.
  rig.expect_torques_within(kK);
  EXPECT_GT(rig.count_state(kSafeHold), 0u);
  EXPECT_EQ(rig.seen.back().driver_state, kOperating);
  const std::string log = rig.ctx->log();
  EXPECT_NE(log.find("refused"), std::string::npos) << log;
}

TEST(PpsecoDriverPlugin, AJointFaultBrakesUntilAnOperatorReset) {
  Rig rig({}, {});
  rig.start();
  rig.run_realtime(100);
  ASSERT_EQ(rig.seen.back().driver_state, kOperating);
  rig.peer->inject_fault(5, ppseco::fault_bits::kOvertemperature);
  rig.run_realtime(50);
  EXPECT_EQ(rig.seen.back().driver_state, kFault);
  EXPECT_TRUE(rig.seen.back().status[4] & selfmotion_msgs_kJointStatusFault);
  EXPECT_FALSE(rig.seen.back().status[3] & selfmotion_msgs_kJointStatusFault);
  const auto brakes = rig.peer->commands();
  EXPECT_EQ(brakes.back().frame.joints[0].mode, JointMode::brake);
  EXPECT_NE(rig.ctx->log().find("joint 5"), std::string::npos) << rig.ctx->log();
  // The run is told, once: the joint, its fault bits by name, the cycle, the time.
  ASSERT_EQ(rig.ctx->faults().size(), 1u);
  const std::string fault = rig.ctx->faults().front();
  EXPECT_EQ(fault.rfind("joint 5 faulted: overtemperature (fault bits 0x02) at cycle ", 0), 0u) << fault;
  EXPECT_NE(fault.find(" s after activation; the joints are braked"), std::string::npos) << fault;
  EXPECT_FALSE(rig.instance->on_request("switch", "x").ok());
  ASSERT_TRUE(rig.instance->on_request("reset", "").ok());
  rig.run_realtime(100);
  EXPECT_EQ(rig.seen.back().driver_state, kOperating);
  rig.expect_torques_within(kK);
  // A second fault after the reset is logged and braked for, but the run heard of the first.
  rig.peer->inject_fault(2, ppseco::fault_bits::kVelocityLimit | ppseco::fault_bits::kPositionLimit);
  rig.run_realtime(50);
  EXPECT_EQ(rig.seen.back().driver_state, kFault);
  EXPECT_EQ(rig.ctx->faults().size(), 1u);
  ASSERT_TRUE(rig.instance->deactivate().ok());
  rig.configured = false;
  rig.instance->cleanup();
  EXPECT_EQ(std::get<std::string>(rig.ctx->reported().at("dut.fault_reason")), "joint_fault");
  EXPECT_EQ(std::get<std::int64_t>(rig.ctx->reported().at("dut.fault_joint")), 5);
  EXPECT_EQ(std::get<std::string>(rig.ctx->reported().at("dut.fault_bits")), "overtemperature");
  const std::int64_t cycle = std::get<std::int64_t>(rig.ctx->reported().at("dut.fault_cycle"));
  EXPECT_GE(cycle, 100);
  EXPECT_LE(cycle, 150);
  EXPECT_NE(fault.find("at cycle " + std::to_string(cycle) + ","), std::string::npos) << fault;
}

TEST(PpsecoDriverPlugin, AFaultOfSeveralBitsNamesThemAll) {
  Rig rig({}, {});
  rig.start();
  rig.run_realtime(100);
  ASSERT_EQ(rig.seen.back().driver_state, kOperating);
  rig.peer->inject_fault(2, ppseco::fault_bits::kVelocityLimit | ppseco::fault_bits::kPositionLimit);
  rig.run_realtime(50);
  EXPECT_EQ(rig.seen.back().driver_state, kFault);
  ASSERT_EQ(rig.ctx->faults().size(), 1u);
  const std::string fault = rig.ctx->faults().front();
  EXPECT_EQ(fault.rfind("joint 2 faulted: position_limit|velocity_limit (fault bits 0x0c) at cycle ", 0), 0u)
      << fault;
}

// Lockstep: the test plays the runtime of a `trigger: [command]` node.
struct LockstepRig : Rig {
  explicit LockstepRig(const FakeJointsOptions& o, std::map<std::string, ParamValue> params = {})
      : Rig(o, with_wait(std::move(params)), ClockMode::kLockstep) {}
  static std::map<std::string, ParamValue> with_wait(std::map<std::string, ParamValue> p) {
    if (p.count("lockstep_wait_ms") == 0) p["lockstep_wait_ms"] = 200.0;
    return p;
  }
  void step(bool timed_out) { instance->step(StepInfo{0, cycle++, 0, timed_out}); }
};

TEST(PpsecoDriverPlugin, LockstepRunsExactlyOneCyclePerCommand) {
  LockstepRig rig({});
  rig.start();
  rig.step(false);  // the runtime's first look: enumeration and enable, then the first state
  ASSERT_EQ(rig.answer_newest(), 1u);
  EXPECT_EQ(rig.seen.back().driver_state, kEnabled);
  for (int k = 0; k < 300; ++k) {
    const std::uint64_t before = rig.seen.back().stamp.cycle;
    rig.step(false);
    ASSERT_EQ(rig.answer_newest(), 1u) << "cycle " << k;
    EXPECT_EQ(rig.seen.back().stamp.cycle, before + 1);
    EXPECT_EQ(rig.seen.back().stamp.time_ns, static_cast<std::int64_t>(rig.seen.back().stamp.cycle) * 1000000);
  }
  EXPECT_EQ(rig.seen.back().driver_state, kOperating);
  // Command frames in consecutive cycles, each torque computed from the state one cycle before.
  const auto commands = rig.peer->commands();
  std::size_t torque_frames = 0;
  for (std::size_t i = 1; i < commands.size(); ++i) {
    EXPECT_EQ(commands[i].frame.cycle, commands[i - 1].frame.cycle + 1);
    if (commands[i].frame.joints[0].mode != JointMode::torque) continue;
    ++torque_frames;
    for (std::size_t j = 0; j < 7; ++j) {
      EXPECT_EQ(FakeJoints::state_cycle_of_torque(commands[i].frame.joints[j].torque), commands[i].frame.cycle - 1);
    }
  }
  EXPECT_GE(torque_frames, 295u);
  // The controller falls silent: a step without a command does nothing; so do the first
  // command_timeout_cycles - 1 timed-out steps (the plant waits, paused); then each timed-out
  // step runs a cycle with the kept command, which ages into a safe hold after K cycles.
  rig.step(false);  // consumes the last answer
  rig.states();
  const std::size_t frames = rig.peer->commands().size();
  rig.step(false);
  for (std::uint64_t k = 0; k + 1 < kCommandTimeout; ++k) rig.step(true);
  EXPECT_EQ(rig.peer->commands().size(), frames);
  EXPECT_TRUE(rig.states().empty());
  std::vector<msg::JointState> held;
  for (std::uint64_t k = 0; k < kK; ++k) {
    rig.step(true);
    const auto s = rig.states();
    held.insert(held.end(), s.begin(), s.end());
  }
  ASSERT_EQ(held.size(), kK);
  EXPECT_EQ(held[kK - 2].driver_state, kOperating);
  EXPECT_EQ(held[kK - 1].driver_state, kSafeHold);
  rig.collect_health();
  EXPECT_EQ(rig.healths.back().state, kSafeHold);
  // The controller answers again: torque control resumes from a state taken during the hold.
  rig.seen.push_back(held.back());
  rig.answer_newest();
  msg::JointCommand c;
  cycle_echo(held.back(), c);
  rig.ctx->push("command", c);
  for (int k = 0; k < 5; ++k) {
    rig.step(false);
    ASSERT_EQ(rig.answer_newest(), 1u);
  }
  EXPECT_EQ(rig.seen.back().driver_state, kOperating);
  rig.expect_torques_within(kK);
}

TEST(PpsecoDriverPlugin, LockstepSurvivesLostFramesWithinTheStateBound) {
  FakeJointsOptions o;
  o.command_drop = 0.02;
  o.status_drop = 0.02;
  o.seed = 3;
  LockstepRig rig(o, {{"lockstep_wait_ms", 20.0}});
  rig.start();
  rig.step(false);
  ASSERT_EQ(rig.answer_newest(), 1u);
  for (int k = 0; k < 400; ++k) {
    rig.step(false);
    ASSERT_EQ(rig.answer_newest(), 1u) << "every cycle publishes a state, stale or not";
  }
  EXPECT_GT(rig.peer->commands_dropped() + rig.peer->statuses_dropped(), 5u);
  EXPECT_GE(rig.expect_torques_within(kK), 300u);
  rig.collect_health();
  EXPECT_EQ(rig.healths.back().timeouts, rig.peer->commands_dropped() + rig.peer->statuses_dropped());
}

TEST(PpsecoDriverPlugin, WorksOverTheDeviceTransportOnAPty) {
  const int master = posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(grantpt(master), 0);
  ASSERT_EQ(unlockpt(master), 0);
  const std::string slave = ptsname(master);
  // A loaded CI machine stalls the realtime loop now and then: this test is about the transport,
  // so neither the link is declared lost nor the controller silent on a stall (under TSan the
  // test's controller answered more than 3 cycles late and the driver went to safe hold).
  Rig rig({}, {{"transport", std::string("device")}, {"device", slave}, {"link_loss_cycles", std::int64_t{100000}},
               {"command_timeout_cycles", std::int64_t{1000}}},
          ClockMode::kRealtime, std::make_unique<ppseco::DeviceTransport>(master, "pty master"));
  rig.start();
  rig.run_realtime(300);
  ASSERT_FALSE(rig.seen.empty());
  EXPECT_EQ(rig.seen.back().driver_state, kOperating);
  EXPECT_GE(rig.expect_torques_within(kK), 100u);
}

}  // namespace
