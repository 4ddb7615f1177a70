// The task_monitor plugin through the real loader, configured and stepped in-process with its
// ports on DDS (domain 174). The test plays the driver, the trajectory and the controller: it
// writes joint states, references and statuses of known cycles, and knows in advance where the
// tool is against the goal, because it places the goal itself: at the tool's pose for known
// joint angles (the arm's forward kinematics), or 2 mm beside it, or turned about the tool's own
// axis (joint 7, which moves no point on that axis: the position error stays 0, the orientation
// error is the angle turned).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "selfmotion/arm/data.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/arm/model.hpp"
#include "selfmotion/runtime/plugin_loader.hpp"
#include "selfmotion/testing/test_context.hpp"

namespace {

using namespace selfmotion;
using selfmotion::testing::Endpoint;
using selfmotion::testing::TestContext;
using selfmotion::testing::TestContextOptions;

const std::string kPluginDir = std::string(SELFMOTION_BINARY_DIR) + "/lib/selfmotion/plugins";
const std::string kUrdf = std::string(SELFMOTION_SOURCE_DIR) + "/configs/robots/hit_arm.urdf";
// The paper's start (configs/solar_panel.yaml q0_deg).
const double kQ0Deg[7] = {100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3};

dds::Participant& participant() {
  static dds::Participant p(174, dds::loopback_config_xml());
  return p;
}

const PluginRegistry& registry() {
  static PluginRegistry r({kPluginDir});
  return r;
}

arm::Vector7 q0() {
  arm::Vector7 q;
  for (int i = 0; i < 7; ++i) q[i] = kQ0Deg[i] * M_PI / 180.0;
  return q;
}

// The tool pose at q: position and orientation (w x y z).
struct Pose {
  Eigen::Vector3d p;
  Eigen::Quaterniond q;
};
Pose tool_at(const arm::Vector7& q) {
  static const arm::ArmModel model = arm::ArmModel::from_urdf_file(kUrdf);
  static arm::ArmData data(model);
  arm::forward_kinematics(model, data, q);
  return {data.X_BT.translation(), Eigen::Quaterniond(data.X_BT.rotation())};
}

double get_double(const std::map<std::string, ParamValue>& r, const std::string& key) {
  return std::get<double>(r.at(key));
}
bool get_bool(const std::map<std::string, ParamValue>& r, const std::string& key) { return std::get<bool>(r.at(key)); }

// The plugin, its context, and the test's writers on its input topics.
struct Dut {
  explicit Dut(std::map<std::string, ParamValue> set, ClockMode clock = ClockMode::kLockstep)
      : library(registry().find("task_monitor", PluginKind::kComponent)),
        instance(library, static_cast<Component*>(library->create())),
        ctx(library->manifest(), with_urdf(std::move(set)), participant(), options(clock)),
        status(participant(), "sm/src/status", true),
        joint_state(participant(), "sm/src/joint_state", true),
        reference(participant(), "sm/src/reference", true) {}
  ~Dut() {
    if (configured && !finished) instance->deactivate();
    if (configured) instance->cleanup();
  }
  static TestContextOptions options(ClockMode clock) {
    TestContextOptions o;
    o.clock = clock;
    o.connected = std::vector<std::string>{"status", "joint_state", "reference"};
    return o;
  }
  static std::map<std::string, ParamValue> with_urdf(std::map<std::string, ParamValue> set) {
    set.emplace("urdf", kUrdf);
    set.emplace("progress_period_s", 0.0);
    return set;
  }
  void start() {
    const Status s = instance->configure(ctx);
    ASSERT_TRUE(s.ok()) << s.reason();
    configured = true;
    ASSERT_TRUE(instance->activate().ok());
  }
  std::map<std::string, ParamValue> finish() {
    EXPECT_TRUE(instance->deactivate().ok());
    finished = true;
    return ctx.reported();
  }

  // One cycle k (1 ms each): the arm at q moving at q_dot, the reference at `goal`, a status.
  void write_state(std::uint64_t k, const arm::Vector7& q, const arm::Vector7& q_dot) {
    msg::JointState js{};
    js.stamp = stamp(k);
    for (int i = 0; i < 7; ++i) {
      js.q[i] = q[i];
      js.q_dot[i] = q_dot[i];
    }
    ASSERT_TRUE(joint_state.write(js));
  }
  void write_reference(std::uint64_t k, const Pose& goal, std::uint8_t phase, double progress) {
    msg::CartesianReference r{};
    r.stamp = stamp(k);
    for (int i = 0; i < 3; ++i) r.p_B[i] = goal.p[i];
    r.quat_B[0] = goal.q.w();
    r.quat_B[1] = goal.q.x();
    r.quat_B[2] = goal.q.y();
    r.quat_B[3] = goal.q.z();
    r.phase = phase;
    r.progress = progress;
    ASSERT_TRUE(reference.write(r));
  }
  void write_status(std::uint64_t k, std::uint8_t mode = selfmotion_msgs_kModeNormal, double psi = 0.0,
                    double error = 0.0) {
    msg::ControllerStatus s{};
    s.stamp = stamp(k);
    s.mode = mode;
    s.diagnostic_count = 1;
    copy_bounded(s.diagnostics[0].name, "psi");
    s.diagnostics[0].value = psi;
    s.ee_position_error = error;
    s.d_min = -1.0;
    ASSERT_TRUE(status.write(s));
  }
  void cycle(std::uint64_t k, const arm::Vector7& q, const arm::Vector7& q_dot, const Pose& goal, std::uint8_t phase,
             double progress) {
    write_state(k, q, q_dot);
    write_reference(k, goal, phase, progress);
    write_status(k);
    instance->step(StepInfo{0, k, 0, false});
  }
  static msg::Stamp stamp(std::uint64_t k) {
    msg::Stamp s;
    s.cycle = 1000 + k;
    s.time_ns = static_cast<std::int64_t>(1000 + k) * 1000000;
    return s;
  }

  // The task as the trajectory publishes it, the arm standing at q: 100 ms of start hold, 200 ms
  // of motion (progress to 1), then phase done from cycle 300 on, for `done_cycles`. `each` is
  // told every cycle of the done phase before it is written.
  void task(const arm::Vector7& q, const arm::Vector7& q_dot, const Pose& goal, int done_cycles,
            const std::function<void(int)>& each = {}) {
    for (int k = 0; k < 100; ++k) cycle(k, q, arm::Vector7::Zero(), goal, selfmotion_msgs_kPhaseMoving, 0.0);
    for (int k = 100; k < 300; ++k) cycle(k, q, arm::Vector7::Zero(), goal, selfmotion_msgs_kPhaseMoving, (k - 99) / 200.0);
    for (int k = 300; k < 300 + done_cycles; ++k) {
      if (each) each(k);
      cycle(k, q, q_dot, goal, selfmotion_msgs_kPhaseDone, 1.0);
    }
  }

  std::shared_ptr<PluginLibrary> library;
  PluginInstance<Component> instance;
  TestContext ctx;
  Endpoint<msg::ControllerStatus> status;
  Endpoint<msg::JointState> joint_state;
  Endpoint<msg::CartesianReference> reference;
  bool configured = false, finished = false;
};

TEST(TaskMonitorPlugin, ManifestAsksForTheArmAndItsMeasuredState) {
  const auto lib = registry().find("task_monitor", PluginKind::kComponent);
  ASSERT_NE(lib, nullptr);
  const PluginManifest& m = lib->manifest();
  const PortSpec* js = nullptr;
  for (const auto& p : m.inputs) {
    if (p.name == "joint_state") js = &p;
  }
  ASSERT_NE(js, nullptr);
  EXPECT_TRUE(js->required);
  ASSERT_NE(m.find_param("urdf"), nullptr);
  EXPECT_FALSE(m.find_param("urdf")->default_value.has_value());
}

TEST(TaskMonitorPlugin, ABadUrdfIsBadInput) {
  Dut d({{"urdf", std::string("/no/such/robot.urdf")}});
  const Status s = d.instance->configure(d.ctx);
  EXPECT_FALSE(s.ok());
  EXPECT_TRUE(s.invalid());
  EXPECT_NE(s.reason().find("/no/such/robot.urdf"), std::string::npos) << s.reason();
}

// At the goal and at rest: done after settle_s (0.5 s here), not a cycle before.
void expect_done_after_settling(ClockMode clock) {
  Dut d({{"settle_s", 0.5}}, clock);
  d.start();
  const arm::Vector7 q = q0();
  bool stop_before = false;
  d.task(q, arm::Vector7::Zero(), tool_at(q), 520, [&](int k) {
    if (k < 300 + 499) stop_before = stop_before || d.ctx.stop_requested();
  });
  EXPECT_FALSE(stop_before);
  EXPECT_TRUE(d.ctx.stop_requested());
  const auto r = d.finish();
  EXPECT_TRUE(get_bool(r, "task_done"));
  EXPECT_FALSE(get_bool(r, "stalled"));
  EXPECT_FALSE(get_bool(r, "timed_out"));
  EXPECT_TRUE(get_bool(r, "reference_done"));
  EXPECT_NEAR(get_double(r, "final_ee_error_m"), 0.0, 1e-12);
  EXPECT_NEAR(get_double(r, "final_ee_orientation_error_rad"), 0.0, 1e-6);
  // Lockstep counts the cycles up to the verdict (300 + 500 + the verdict's own), so that its
  // figures repeat however long the graph takes to stop; realtime every cycle it was sent.
  EXPECT_EQ(std::get<std::int64_t>(r.at("ee_error_cycles")), clock == ClockMode::kLockstep ? 801 : 820);
}

TEST(TaskMonitorPlugin, DoneAfterSettleAtTheGoalAndAtRestLockstep) { expect_done_after_settling(ClockMode::kLockstep); }
TEST(TaskMonitorPlugin, DoneAfterSettleAtTheGoalAndAtRestRealtime) { expect_done_after_settling(ClockMode::kRealtime); }

// Lockstep: the controller's statuses run ahead of the joint states the judge needs (here all
// of them arrive first); the figures still end at the verdict's cycle, so that a run repeats
// whatever the machine interleaved. Realtime counts whatever arrived.
void feed_statuses_ahead(Dut& d) {
  d.start();
  const arm::Vector7 q = q0();
  const Pose goal = tool_at(q);
  // From cycle 801 on (after the verdict at 300 + 500), an error of 1 cm and an arm angle of 0.5 rad.
  for (int k = 0; k < 820; ++k) d.write_status(k, selfmotion_msgs_kModeNormal, k > 800 ? 0.5 : 0.0, k > 800 ? 0.01 : 0.0);
  for (int k = 0; k < 820; ++k) {
    const std::uint8_t phase = k < 300 ? selfmotion_msgs_kPhaseMoving : selfmotion_msgs_kPhaseDone;
    d.write_state(k, q, arm::Vector7::Zero());
    d.write_reference(k, goal, phase, k < 100 ? 0.0 : std::min(1.0, (k - 99) / 200.0));
    d.instance->step(StepInfo{0, static_cast<std::uint64_t>(k), 0, false});
  }
}

TEST(TaskMonitorPlugin, LockstepFiguresEndAtTheVerdictWhateverArrivedAhead) {
  Dut d({{"settle_s", 0.5}}, ClockMode::kLockstep);
  feed_statuses_ahead(d);
  const auto r = d.finish();
  EXPECT_TRUE(get_bool(r, "task_done"));
  EXPECT_EQ(std::get<std::int64_t>(r.at("ee_error_cycles")), 801);
  EXPECT_DOUBLE_EQ(get_double(r, "controller_max_ee_error_m"), 0.0);
  EXPECT_DOUBLE_EQ(get_double(r, "arm_angle_change_deg"), 0.0);
  EXPECT_DOUBLE_EQ(get_double(r, "simulated_time_s"), 0.8);
}

TEST(TaskMonitorPlugin, RealtimeFiguresTakeWhateverArrived) {
  Dut d({{"settle_s", 0.5}}, ClockMode::kRealtime);
  feed_statuses_ahead(d);
  const auto r = d.finish();
  EXPECT_TRUE(get_bool(r, "task_done"));
  EXPECT_DOUBLE_EQ(get_double(r, "controller_max_ee_error_m"), 0.01);
  EXPECT_NEAR(get_double(r, "arm_angle_change_deg"), 0.5 * 180.0 / M_PI, 1e-9);
}

TEST(TaskMonitorPlugin, AtRestTwoMillimetresAwayIsNotDoneButStalled) {
  // The reference finished 2 mm beside the tool, which rests: no progress for stall_s (0.3 s)
  // and settle_s (0.3 s) stops the run as stalled; the error is the 2 mm placed.
  Dut d({{"settle_s", 0.3}, {"stall_s", 0.3}});
  d.start();
  const arm::Vector7 q = q0();
  Pose goal = tool_at(q);
  goal.p += Eigen::Vector3d(0.0, 0.002, 0.0);
  bool stop_early = false;
  d.task(q, arm::Vector7::Zero(), goal, 400, [&](int k) { stop_early = stop_early || (k < 300 + 299 && d.ctx.stop_requested()); });
  EXPECT_FALSE(stop_early);
  EXPECT_TRUE(d.ctx.stop_requested());
  const auto r = d.finish();
  EXPECT_FALSE(get_bool(r, "task_done"));
  EXPECT_TRUE(get_bool(r, "stalled"));
  EXPECT_TRUE(get_bool(r, "reference_done"));
  EXPECT_NEAR(get_double(r, "final_ee_error_m"), 0.002, 1e-12);
  EXPECT_NEAR(get_double(r, "max_ee_error_m"), 0.002, 1e-12);
  EXPECT_GE(get_double(r, "no_progress_s"), 0.3);
}

TEST(TaskMonitorPlugin, TurnedAboutTheToolAxisIsNotAtTheGoal) {
  // Joint 7 turned by 0.02 rad: the tool point stays (error 0), the orientation is 0.02 rad off,
  // twice the tolerance. Then it turns back: done settle_s later.
  Dut d({{"settle_s", 0.2}, {"stall_s", 10.0}});
  d.start();
  const arm::Vector7 q = q0();
  arm::Vector7 turned = q;
  turned[6] += 0.02;
  const Pose goal = tool_at(q);
  EXPECT_NEAR((tool_at(turned).p - goal.p).norm(), 0.0, 1e-9);  // the tool point is on axis 7
  d.task(turned, arm::Vector7::Zero(), goal, 500);
  EXPECT_FALSE(d.ctx.stop_requested());
  for (int k = 800; k < 1010; ++k) d.cycle(k, q, arm::Vector7::Zero(), goal, selfmotion_msgs_kPhaseDone, 1.0);
  EXPECT_TRUE(d.ctx.stop_requested());
  const auto r = d.finish();
  EXPECT_TRUE(get_bool(r, "task_done"));
}

TEST(TaskMonitorPlugin, MovingThroughTheGoalIsNotAtRest) {
  // At the goal pose but with joint 1 turning at 0.02 rad/s: the tool point moves at the radius
  // times that (millimetres per second), above rest_speed_m_s. Not done, and not stalled either:
  // a tool at the goal is progress.
  Dut d({{"settle_s", 0.2}, {"stall_s", 0.2}});
  d.start();
  const arm::Vector7 q = q0();
  arm::Vector7 q_dot = arm::Vector7::Zero();
  q_dot[0] = 0.02;
  const Pose tool = tool_at(q);
  const double radius = std::hypot(tool.p.x(), tool.p.y());  // joint 1 is the base's z axis
  ASSERT_GT(radius * 0.02, 0.001);
  d.task(q, q_dot, tool, 600);
  EXPECT_FALSE(d.ctx.stop_requested());
  const auto r = d.finish();
  EXPECT_FALSE(get_bool(r, "task_done"));
  EXPECT_FALSE(get_bool(r, "stalled"));
  EXPECT_NEAR(get_double(r, "final_tool_speed_m_s"), radius * 0.02, 1e-9);
}

TEST(TaskMonitorPlugin, VibratingAwayFromTheGoalIsAStallAndConvergingIsNot) {
  // The reference is done 5 mm beside the tool. First the tool vibrates there (fast, but no
  // closer): stalled after stall_s. Then, in a second run, it closes in by 0.01 mm a cycle:
  // progress all along, never stalled.
  const arm::Vector7 q = q0();
  arm::Vector7 q_dot = arm::Vector7::Zero();
  q_dot[0] = 0.05;  // speed only: the pose written stays the same
  Pose goal = tool_at(q);
  goal.p.x() += 0.005;
  {
    Dut d({{"settle_s", 0.2}, {"stall_s", 0.2}});
    d.start();
    d.task(q, q_dot, goal, 400);
    EXPECT_TRUE(d.ctx.stop_requested());
    const auto r = d.finish();
    EXPECT_TRUE(get_bool(r, "stalled"));
    EXPECT_GT(get_double(r, "final_tool_speed_m_s"), 0.001);
  }
  {
    Dut d({{"settle_s", 0.2}, {"stall_s", 0.2}});
    d.start();
    for (int k = 0; k < 100; ++k) d.cycle(k, q, arm::Vector7::Zero(), goal, selfmotion_msgs_kPhaseMoving, 0.0);
    for (int k = 100; k < 300; ++k) d.cycle(k, q, arm::Vector7::Zero(), goal, selfmotion_msgs_kPhaseMoving, (k - 99) / 200.0);
    for (int k = 300; k < 700; ++k) {
      Pose closer = goal;
      closer.p.x() -= 0.00001 * (k - 300);  // 4 mm in 400 cycles, still 1 mm off at the end
      d.cycle(k, q, arm::Vector7::Zero(), closer, selfmotion_msgs_kPhaseDone, 1.0);
    }
    EXPECT_FALSE(d.ctx.stop_requested());
    const auto r = d.finish();
    EXPECT_FALSE(get_bool(r, "stalled"));
    EXPECT_FALSE(get_bool(r, "task_done"));
    EXPECT_NEAR(get_double(r, "final_ee_error_m"), 0.005 - 0.00001 * 399, 1e-9);
  }
}

TEST(TaskMonitorPlugin, MaxDurationMidMotionTimesOut) {
  Dut d({{"max_duration_s", 0.2}});
  d.start();
  const arm::Vector7 q = q0();
  for (int k = 0; k < 250; ++k) {
    d.cycle(k, q, arm::Vector7::Zero(), tool_at(q), selfmotion_msgs_kPhaseMoving, k / 1000.0);
    if (k < 199) {
      EXPECT_FALSE(d.ctx.stop_requested()) << k;
    }
  }
  EXPECT_TRUE(d.ctx.stop_requested());
  const auto r = d.finish();
  EXPECT_TRUE(get_bool(r, "timed_out"));
  EXPECT_FALSE(get_bool(r, "task_done"));
  EXPECT_FALSE(get_bool(r, "stalled"));
}

TEST(TaskMonitorPlugin, PairsToolAndReferenceByCycleInEitherOrder) {
  // Lockstep: the references of 50 cycles first, then their joint states, then the other way:
  // every cycle judged once, against its own reference (each 1 mm farther than the last).
  Dut d({});
  d.start();
  const arm::Vector7 q = q0();
  const Pose tool = tool_at(q);
  auto goal = [&](int k) {
    Pose g = tool;
    g.p.z() += 0.001 * k;
    return g;
  };
  for (int k = 0; k < 50; ++k) d.write_reference(k, goal(k), selfmotion_msgs_kPhaseMoving, 0.0);
  d.instance->step(StepInfo{});
  for (int k = 0; k < 50; ++k) d.write_state(k, q, arm::Vector7::Zero());
  d.instance->step(StepInfo{});
  for (int k = 50; k < 100; ++k) d.write_state(k, q, arm::Vector7::Zero());
  d.instance->step(StepInfo{});
  for (int k = 50; k < 100; ++k) d.write_reference(k, goal(k), selfmotion_msgs_kPhaseMoving, 0.0);
  d.instance->step(StepInfo{});
  const auto r = d.finish();
  EXPECT_EQ(std::get<std::int64_t>(r.at("ee_error_cycles")), 100);
  EXPECT_NEAR(get_double(r, "max_ee_error_m"), 0.099, 1e-9);
  EXPECT_NEAR(get_double(r, "final_ee_error_m"), 0.099, 1e-9);
}

TEST(TaskMonitorPlugin, NothingJudgedMeansNoErrorFigure) {
  // Statuses only: no joint state, no reference. No error is claimed, least of all 0.
  Dut d({});
  d.start();
  for (int k = 0; k < 100; ++k) {
    d.write_status(k);
    d.instance->step(StepInfo{});
  }
  const auto r = d.finish();
  EXPECT_EQ(r.count("max_ee_error_m"), 0u);
  EXPECT_EQ(r.count("final_ee_error_m"), 0u);
  EXPECT_EQ(std::get<std::int64_t>(r.at("ee_error_cycles")), 0);
  EXPECT_FALSE(get_bool(r, "task_done"));
}

TEST(TaskMonitorPlugin, ASafeHoldStatusCarriesNoFigures) {
  // The controller's hold status has psi = 0 and error = 0: neither is the arm's.
  Dut d({});
  d.start();
  for (int k = 0; k < 100; ++k) {
    d.write_status(k, selfmotion_msgs_kModeNormal, 0.3 + 0.001 * k, 0.0005);
    d.instance->step(StepInfo{});
  }
  for (int k = 100; k < 200; ++k) {
    d.write_status(k, selfmotion_msgs_kModeSafeHold, 0.0, 0.0);
    d.instance->step(StepInfo{});
  }
  const auto r = d.finish();
  EXPECT_NEAR(get_double(r, "arm_angle_change_deg"), 0.099 * 180.0 / M_PI, 1e-9);
  EXPECT_NEAR(get_double(r, "controller_max_ee_error_m"), 0.0005, 1e-12);
  EXPECT_EQ(std::get<std::int64_t>(r.at("safe_hold_cycles")), 100);
}

}  // namespace
