// Goals received at run time (the trajectory's new_goal input), through the real loader with the
// in-process testing Context on DDS (domain 193), in lockstep (the step waits for the goal's check,
// so every run repeats cycle for cycle) and once in real time (the check's answer polled).
//
// Oracles: the goal itself (the reference ends on it exactly, the `goal` output re-publishes it),
// the septic written out (rest_to_rest.hpp) over the duration the node reports, finite differences
// of the published path for its velocity and acceleration, and a run without the goal for "the
// task goes on unchanged".
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

#include <Eigen/Geometry>

#include "selfmotion/runtime/plugin_loader.hpp"
#include "selfmotion/testing/malloc_counter.h"
#include "selfmotion/testing/test_context.hpp"
#include "trajectory_test_support.hpp"

namespace {

using namespace selfmotion;
using selfmotion::testing::LogTo;
using selfmotion::testing::TestContext;
using selfmotion::testing::TestContextOptions;

const std::string kUrdf = std::string(SELFMOTION_SOURCE_DIR) + "/configs/robots/hit_arm.urdf";

dds::Participant& participant() { return trajectory_test::participant<193>(); }
using trajectory_test::registry;
using trajectory_test::septic;

// The experiment's start: the tool at (0.2, 0, -0.5), pointing down.
msg::JointState start_state() {
  const double deg[7] = {100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3};
  msg::JointState js{};
  for (int i = 0; i < 7; ++i) js.q[i] = deg[i] * M_PI / 180.0;
  return js;
}

msg::CartesianReference goal_at(double x, double y, double z, std::array<double, 4> wxyz = {0, 1, 0, 0}) {
  msg::CartesianReference g{};
  g.p_B[0] = x;
  g.p_B[1] = y;
  g.p_B[2] = z;
  for (int i = 0; i < 4; ++i) g.quat_B[i] = wxyz[static_cast<std::size_t>(i)];
  g.progress = 1.0;
  g.phase = selfmotion_msgs_kPhaseDone;
  return g;
}

struct Dut {
  explicit Dut(std::map<std::string, ParamValue> set, ClockMode clock = ClockMode::kLockstep,
               std::vector<std::string> connected = {"joint_state", "new_goal"})
      : library(registry().find("trajectory", PluginKind::kComponent)),
        ctx(library->manifest(), with_defaults(std::move(set)), participant(), options(clock, std::move(connected))),
        instance(library, static_cast<Component*>(library->create())) {}
  ~Dut() {
    if (configured) {
      instance->deactivate();
      instance->cleanup();
    }
  }
  static std::map<std::string, ParamValue> with_defaults(std::map<std::string, ParamValue> set) {
    set.emplace("urdf", kUrdf);
    set.emplace("start_hold_s", 0.5);
    set.emplace("hold_ramp_s", 0.2);
    return set;
  }
  static TestContextOptions options(ClockMode clock, std::vector<std::string> connected) {
    TestContextOptions o;
    o.clock = clock;
    o.connected = std::move(connected);
    o.log_to = LogTo::kCapture;
    return o;
  }
  Status configure() {
    Status s = instance->configure(ctx);
    configured = s.ok();
    if (configured) {
      EXPECT_TRUE(instance->activate().ok());
    }
    return s;
  }
  // Lockstep: one joint state of cycle k (1 ms apart), one step; the references it published.
  void step(std::uint64_t k) {
    msg::JointState js = start_state();
    js.stamp.time_ns = kT0 + static_cast<std::int64_t>(k) * 1000000;
    js.stamp.cycle = k;
    ASSERT_TRUE(ctx.push("joint_state", js));
    instance->step(StepInfo{0, 0, 0, false});
    for (const auto& r : ctx.published<msg::CartesianReference>("reference")) refs.push_back(r);
  }
  void finish() {
    instance->deactivate();
    instance->cleanup();
    configured = false;
  }
  double reported_double(const std::string& key) {
    const auto r = ctx.reported();
    const auto it = r.find(key);
    return it == r.end() ? std::nan("") : std::get<double>(it->second);
  }
  std::int64_t reported_int(const std::string& key) {
    const auto r = ctx.reported();
    const auto it = r.find(key);
    return it == r.end() ? -1 : std::get<std::int64_t>(it->second);
  }

  static constexpr std::int64_t kT0 = 4000000000;
  std::shared_ptr<PluginLibrary> library;
  TestContext ctx;
  PluginInstance<Component> instance;
  bool configured = false;
  std::vector<msg::CartesianReference> refs;
};

Eigen::Vector3d p_of(const msg::CartesianReference& r) { return {r.p_B[0], r.p_B[1], r.p_B[2]}; }

// Velocity and acceleration are the derivatives of the published position (central differences
// at 1 ms: h^2/6 x jerk, snap of a 0.05 m segment in ~1 s stay far below the bounds).
void expect_derivatives_match(const std::vector<msg::CartesianReference>& refs, std::size_t from, std::size_t to) {
  for (std::size_t k = std::max<std::size_t>(from, 1); k + 1 < std::min(to, refs.size()); ++k) {
    for (int i = 0; i < 3; ++i) {
      ASSERT_NEAR(refs[k].v_B[i], (refs[k + 1].p_B[i] - refs[k - 1].p_B[i]) / 2e-3, 2e-5) << k << " axis " << i;
      ASSERT_NEAR(refs[k].a_B[i], (refs[k + 1].v_B[i] - refs[k - 1].v_B[i]) / 2e-3, 2e-3) << k << " axis " << i;
    }
  }
}

TEST(TrajectoryGoal, NewGoalNeedsTheArm) {
  Dut d({{"urdf", std::string()}}, ClockMode::kLockstep);
  const Status s = d.configure();
  EXPECT_TRUE(s.invalid());
  EXPECT_NE(s.reason().find("input 'new_goal' connected: expected parameter 'urdf' set"), std::string::npos)
      << s.reason();
}

// A goal during the start hold (the reference at rest): the segment starts in the cycle the goal
// is taken, from waypoint 0, and ends exactly on the goal after the reported duration.
TEST(TrajectoryGoal, AcceptedGoalIsOneRestToRestSegmentEndingOnIt) {
  Dut d({{"waypoints", std::vector<double>{0.2, 0.0, -0.5, 0.0, 0.0, -0.5}}, {"durations", std::vector<double>{6.0}}});
  ASSERT_TRUE(d.configure().ok());
  const Eigen::Vector3d p0(0.2, 0.0, -0.5), g(0.17, 0.04, -0.47);
  // The tool turns 20 deg about the base's z on the way (still pointing down).
  const Eigen::Quaterniond q0(0, 1, 0, 0);
  const Eigen::Quaterniond qg = Eigen::Quaterniond(Eigen::AngleAxisd(20 * M_PI / 180, Eigen::Vector3d::UnitZ())) * q0;
  constexpr std::uint64_t kGoalCycle = 200;
  for (std::uint64_t k = 0; k < 4000; ++k) {
    if (k == kGoalCycle) {
      ASSERT_TRUE(d.ctx.push("new_goal", goal_at(g.x(), g.y(), g.z(), {qg.w(), qg.x(), qg.y(), qg.z()})));
    }
    d.step(k);
  }
  // The goal output: once at the first step (the last waypoint), once more for the new goal.
  const auto goals = d.ctx.published<msg::CartesianReference>("goal");
  ASSERT_EQ(goals.size(), 2u);
  EXPECT_EQ(goals[0].p_B[0], 0.0);
  EXPECT_EQ(goals[1].stamp.cycle, kGoalCycle);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(goals[1].p_B[i], g[i], 1e-15);
  EXPECT_NEAR(std::abs(Eigen::Quaterniond(goals[1].quat_B[0], goals[1].quat_B[1], goals[1].quat_B[2],
                                          goals[1].quat_B[3]).dot(qg)), 1.0, 1e-12);
  EXPECT_EQ(goals[1].phase, selfmotion_msgs_kPhaseDone);

  d.finish();
  EXPECT_EQ(d.reported_int("dut.goals_received"), 1);
  EXPECT_EQ(d.reported_int("dut.goals_accepted"), 1);
  EXPECT_EQ(d.reported_int("dut.goals_refused"), 0);
  const double D = d.reported_double("dut.goal_duration_s");
  const double shortest = d.reported_double("dut.goal_shortest_duration_s");
  std::printf("goal segment: %.4f s (shortest feasible %.4f s)\n", D, shortest);
  EXPECT_GE(D, 1.0);  // goal_min_duration_s
  EXPECT_GE(D, shortest);
  EXPECT_GT(shortest, 0.0);

  const auto& refs = d.refs;
  ASSERT_EQ(refs.size(), 4000u);
  const double t_goal = kGoalCycle * 1e-3;
  for (std::size_t k = 0; k < refs.size(); ++k) {
    const double t = k * 1e-3;
    // Before the goal: waypoint 0; from it on: the straight line along the septic.
    const double s = k < kGoalCycle ? 0.0 : septic((t - t_goal) / D);
    const Eigen::Vector3d want = p0 + (g - p0) * s;
    ASSERT_LT((p_of(refs[k]) - want).norm(), 1e-12) << k;
    const Eigen::Quaterniond q(refs[k].quat_B[0], refs[k].quat_B[1], refs[k].quat_B[2], refs[k].quat_B[3]);
    ASSERT_LT(q.angularDistance(q0.slerp(s, qg)), 1e-9) << k;
  }
  EXPECT_EQ(refs[kGoalCycle - 1].phase, selfmotion_msgs_kPhaseHolding);
  EXPECT_EQ(refs[kGoalCycle + 10].phase, selfmotion_msgs_kPhaseMoving);
  // The end: on the goal exactly, at rest, done; the old task (to (0, 0, -0.5)) never resumes.
  const std::size_t end = kGoalCycle + static_cast<std::size_t>(std::ceil(D * 1000)) + 1;
  ASSERT_LT(end, refs.size());
  for (std::size_t k = end; k < refs.size(); ++k) {
    ASSERT_LT((p_of(refs[k]) - g).norm(), 1e-15) << k;
    ASSERT_EQ(refs[k].phase, selfmotion_msgs_kPhaseDone) << k;
    ASSERT_EQ(refs[k].v_B[0], 0.0);
    ASSERT_EQ(refs[k].progress, 1.0);
  }
  EXPECT_EQ(refs[end - 3].phase, selfmotion_msgs_kPhaseMoving);
  expect_derivatives_match(refs, 1, refs.size());
  // Progress runs from its value at rest (0: the start hold) to 1, never back.
  for (std::size_t k = 1; k < refs.size(); ++k) ASSERT_GE(refs[k].progress, refs[k - 1].progress) << k;
  EXPECT_NE(d.ctx.log().find("accepted at t = 0.200 s"), std::string::npos) << d.ctx.log();
}

// A goal while the task moves: it comes to rest along the hold ramp, then the segment starts
// from there; position, velocity and acceleration continuous throughout.
TEST(TrajectoryGoal, GoalWhileMovingBringsTheTaskToRestFirst) {
  Dut d({{"waypoints", std::vector<double>{0.2, 0.0, -0.5, 0.0, 0.0, -0.5}}, {"durations", std::vector<double>{6.0}}});
  ASSERT_TRUE(d.configure().ok());
  const Eigen::Vector3d g(0.05, 0.03, -0.48);
  constexpr std::uint64_t kGoalCycle = 3000;  // mid-segment, at speed
  for (std::uint64_t k = 0; k < 8000; ++k) {
    if (k == kGoalCycle) {
      ASSERT_TRUE(d.ctx.push("new_goal", goal_at(g.x(), g.y(), g.z())));
    }
    d.step(k);
  }
  const auto& refs = d.refs;
  ASSERT_EQ(refs.size(), 8000u);
  EXPECT_GT(std::abs(refs[kGoalCycle].v_B[0]), 0.02);
  // At rest after the 0.2 s ramp (it travels half a ramp of task time), then the segment.
  const auto goals = d.ctx.published<msg::CartesianReference>("goal");
  ASSERT_EQ(goals.size(), 2u);
  const std::uint64_t start = goals[1].stamp.cycle;
  // The ramp's end (200 cycles; one more where rounding leaves sigma_dot a hair above 0).
  EXPECT_GE(start, kGoalCycle + 200) << "the segment starts when the ramp has ended";
  EXPECT_LE(start, kGoalCycle + 201);
  EXPECT_EQ(refs[start - 1].phase, selfmotion_msgs_kPhaseHolding);
  EXPECT_NEAR(refs[start - 1].v_B[0], 0.0, 1e-6);  // the ramp's last cycle
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(goals[1].p_B[i], g[i], 1e-15);
  d.finish();
  const double D = d.reported_double("dut.goal_duration_s");
  const Eigen::Vector3d p_rest = p_of(refs[start]);  // s(0) = 0: the pose at rest
  for (std::size_t k = start; k < refs.size(); ++k) {
    const Eigen::Vector3d want = p_rest + (g - p_rest) * septic((k - start) * 1e-3 / D);
    ASSERT_LT((p_of(refs[k]) - want).norm(), 1e-12) << k;
  }
  EXPECT_LT((p_of(refs.back()) - g).norm(), 1e-15);
  EXPECT_EQ(refs.back().phase, selfmotion_msgs_kPhaseDone);
  expect_derivatives_match(refs, 1, refs.size());
  for (std::size_t k = 1; k < refs.size(); ++k) ASSERT_GE(refs[k].progress, refs[k - 1].progress) << k;
  EXPECT_EQ(d.reported_int("dut.goals_accepted"), 1);
}

// The same task without goals, for "the task goes on unchanged".
std::vector<msg::CartesianReference> run_without_goals(std::map<std::string, ParamValue> set, std::uint64_t cycles) {
  Dut d(std::move(set));
  EXPECT_TRUE(d.configure().ok());
  for (std::uint64_t k = 0; k < cycles; ++k) d.step(k);
  return d.refs;
}

// Goals the screen refuses (out of reach, not a rotation, not finite) never touch the task: the
// references are those of a run without them, bit for bit; each is counted and logged.
TEST(TrajectoryGoal, UnreachableAndMalformedGoalsAreRefusedAndTheTaskGoesOn) {
  const std::map<std::string, ParamValue> set = {{"waypoints", std::vector<double>{0.2, 0.0, -0.5, 0.0, 0.0, -0.5}},
                                                 {"durations", std::vector<double>{1.5}}};
  const auto expected = run_without_goals(set, 2500);
  Dut d(set);
  ASSERT_TRUE(d.configure().ok());
  for (std::uint64_t k = 0; k < 2500; ++k) {
    if (k == 100) {  // beyond the reach
      ASSERT_TRUE(d.ctx.push("new_goal", goal_at(1.5, 0.0, -0.5)));
    }
    if (k == 300) {  // the wrist centre next to the shoulder
      ASSERT_TRUE(d.ctx.push("new_goal", goal_at(0.0, 0.0, -0.25)));
    }
    if (k == 900) {  // no rotation
      ASSERT_TRUE(d.ctx.push("new_goal", goal_at(0.1, 0.0, -0.5, {0, 0, 0, 0})));
    }
    if (k == 901) {  // within 0.1 s: not logged
      ASSERT_TRUE(d.ctx.push("new_goal", goal_at(std::nan(""), 0.0, -0.5)));
    }
    if (k == 2400) {  // not unit
      ASSERT_TRUE(d.ctx.push("new_goal", goal_at(0.1, 0.0, -0.5, {0, 1, 0, 0.2})));
    }
    d.step(k);
  }
  ASSERT_EQ(d.refs.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    const auto& a = d.refs[k];
    const auto& b = expected[k];
    ASSERT_EQ(a.stamp.cycle, b.stamp.cycle) << k;
    ASSERT_EQ(a.phase, b.phase) << k;
    ASSERT_EQ(a.progress, b.progress) << k;
    for (int i = 0; i < 3; ++i) {
      ASSERT_EQ(a.p_B[i], b.p_B[i]) << k;
      ASSERT_EQ(a.v_B[i], b.v_B[i]) << k;
      ASSERT_EQ(a.a_B[i], b.a_B[i]) << k;
      ASSERT_EQ(a.w_B[i], b.w_B[i]) << k;
    }
    for (int i = 0; i < 4; ++i) ASSERT_EQ(a.quat_B[i], b.quat_B[i]) << k;
  }
  EXPECT_EQ(d.ctx.published<msg::CartesianReference>("goal").size(), 1u) << "no goal re-published";
  d.finish();
  EXPECT_EQ(d.reported_int("dut.goals_received"), 5);
  EXPECT_EQ(d.reported_int("dut.goals_refused"), 5);
  EXPECT_EQ(d.reported_int("dut.goals_accepted"), 0);
  const std::string log = d.ctx.log();
  EXPECT_NE(log.find("goal (1.5000, 0.0000, -0.5000) m refused at t = 0.100 s: the goal at (1.500, 0.000, -0.500) m "
                     "with orientation (w x y z) (0, 1, 0, 0) is out of reach: its wrist centre"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("m beyond the arm's reach of"), std::string::npos) << log;
  EXPECT_NE(log.find("closer than the elbow's limits allow"), std::string::npos) << log;
  EXPECT_NE(log.find("refused at t = 0.900 s: the goal's orientation is not a unit quaternion (w x y z): norm 0"),
            std::string::npos)
      << log;
  EXPECT_EQ(log.find("refused at t = 0.901 s"), std::string::npos) << "throttled";
  EXPECT_NE(log.find("norm 1.0198; the task goes on (1 more refused, not logged)"), std::string::npos) << log;
}

// A goal the worker refuses has held the task to check it from rest: the task then resumes (a
// resume ramp) and ends where it always did. Refused here: one that would need longer than
// goal_max_duration_s, and one whose pose is in reach but whose straight line to it is not.
TEST(TrajectoryGoal, GoalRefusedAtRestLetsTheTaskResume) {
  struct Case {
    double max_duration_s;
    Eigen::Vector3d goal;
    const char* message;
  };
  for (const Case& c : {Case{0.01, {0.05, 0.03, -0.48}, "more than goal_max_duration_s = 0.01 s; the task goes on"},
                        Case{60.0, {0.0, 0.0, -0.1}, "to the goal at (0.000, 0.000, -0.100) m leaves the arm's reach"}}) {
    Dut d({{"waypoints", std::vector<double>{0.2, 0.0, -0.5, 0.0, 0.0, -0.5}},
           {"durations", std::vector<double>{6.0}},
           {"goal_max_duration_s", c.max_duration_s}});
    ASSERT_TRUE(d.configure().ok());
    for (std::uint64_t k = 0; k < 9000; ++k) {
      if (k == 3000) {
        ASSERT_TRUE(d.ctx.push("new_goal", goal_at(c.goal.x(), c.goal.y(), c.goal.z())));
      }
      d.step(k);
    }
    const auto& refs = d.refs;
    EXPECT_EQ(refs[3150].phase, selfmotion_msgs_kPhaseHolding) << "coming to rest for the check";
    EXPECT_EQ(refs[3300].phase, selfmotion_msgs_kPhaseMoving) << "resumed";
    EXPECT_EQ(refs.back().phase, selfmotion_msgs_kPhaseDone);
    EXPECT_LT((p_of(refs.back()) - Eigen::Vector3d(0, 0, -0.5)).norm(), 1e-15);
    expect_derivatives_match(refs, 1, refs.size());
    EXPECT_EQ(d.ctx.published<msg::CartesianReference>("goal").size(), 1u);
    d.finish();
    EXPECT_EQ(d.reported_int("dut.goals_refused"), 1);
    EXPECT_NE(d.ctx.log().find(c.message), std::string::npos) << d.ctx.log();
  }
}

// After the task's end (phase done) a goal holds the phase off done until it is checked, then
// runs; a second goal during that segment brings it to rest and replaces it.
TEST(TrajectoryGoal, GoalsAfterTheEndAndOneReplacingAnother) {
  Dut d({{"waypoints", std::vector<double>{0.2, 0.0, -0.5, 0.0, 0.0, -0.5}}, {"durations", std::vector<double>{6.0}}});
  ASSERT_TRUE(d.configure().ok());
  const Eigen::Vector3d g1(0.0, 0.04, -0.5), g2(0.02, -0.03, -0.47);
  for (std::uint64_t k = 0; k < 12000; ++k) {
    if (k == 7000) {
      ASSERT_TRUE(d.ctx.push("new_goal", goal_at(g1.x(), g1.y(), g1.z())));
    }
    if (k == 7300) {
      ASSERT_TRUE(d.ctx.push("new_goal", goal_at(g2.x(), g2.y(), g2.z())));
    }
    d.step(k);
  }
  const auto& refs = d.refs;
  EXPECT_EQ(refs[6999].phase, selfmotion_msgs_kPhaseDone);
  EXPECT_EQ(refs[7000].phase, selfmotion_msgs_kPhaseMoving);
  EXPECT_EQ(refs[6999].progress, 1.0);
  EXPECT_GT(refs[7100].p_B[1], 0.0);
  const auto goals = d.ctx.published<msg::CartesianReference>("goal");
  ASSERT_EQ(goals.size(), 3u);
  EXPECT_EQ(goals[1].stamp.cycle, 7000u);
  EXPECT_GE(goals[2].stamp.cycle, 7500u);  // after the 0.2 s ramp
  EXPECT_LE(goals[2].stamp.cycle, 7501u);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(goals[2].p_B[i], g2[i], 1e-15);
  EXPECT_LT((p_of(refs.back()) - g2).norm(), 1e-15);
  EXPECT_EQ(refs.back().phase, selfmotion_msgs_kPhaseDone);
  expect_derivatives_match(refs, 1, refs.size());
  d.finish();
  EXPECT_EQ(d.reported_int("dut.goals_accepted"), 2);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::get<std::vector<double>>(d.ctx.reported()["dut.goal_position_m"])[static_cast<std::size_t>(i)], g2[i], 1e-15);
}

// Real time: the worker's answer is polled; the reference holds at rest until it comes.
TEST(TrajectoryGoal, RealtimeGoalIsFollowedOnceChecked) {
  Dut d({{"waypoints", std::vector<double>{0.2, 0.0, -0.5, 0.0, 0.0, -0.5}}, {"durations", std::vector<double>{6.0}}},
        ClockMode::kRealtime);
  ASSERT_TRUE(d.configure().ok());
  msg::JointState js = start_state();
  ASSERT_TRUE(d.ctx.push("joint_state", js));
  const Eigen::Vector3d g(0.2, 0.03, -0.49);
  std::vector<msg::CartesianReference> refs;
  std::uint64_t k = 0;
  auto step = [&] {
    d.instance->step(StepInfo{Dut::kT0 + static_cast<std::int64_t>(k) * 1000000, k, 1000000, false});
    ++k;
    for (const auto& r : d.ctx.published<msg::CartesianReference>("reference")) refs.push_back(r);
  };
  for (int i = 0; i < 100; ++i) step();
  ASSERT_TRUE(d.ctx.push("new_goal", goal_at(g.x(), g.y(), g.z())));
  // Steps until the goal is re-published (the worker has answered), a failure bound only.
  std::vector<msg::CartesianReference> goals;
  const auto t0 = std::chrono::steady_clock::now();
  while (goals.size() < 2 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
    step();
    for (const auto& g2 : d.ctx.published<msg::CartesianReference>("goal")) goals.push_back(g2);
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  ASSERT_EQ(goals.size(), 2u);
  const std::uint64_t start = goals[1].stamp.cycle;
  for (std::uint64_t i = 100; i < start; ++i) {
    ASSERT_EQ(refs[i].phase, selfmotion_msgs_kPhaseHolding) << i;
    ASSERT_EQ(refs[i].p_B[0], 0.2) << i;
  }
  for (int i = 0; i < 3000; ++i) step();
  EXPECT_LT((p_of(refs.back()) - g).norm(), 1e-15);
  EXPECT_EQ(refs.back().phase, selfmotion_msgs_kPhaseDone);
  expect_derivatives_match(refs, 1, refs.size());
}

// With new_goal connected and no goal coming, a real-time step allocates nothing beyond the
// reference's dds_write (a baseline in the same run), as without it.
TEST(TrajectoryGoal, IdleGoalInputAllocatesNothing) {
  Dut d({{"waypoints", std::vector<double>{0.2, 0.0, -0.5, 0.0, 0.0, -0.5}}, {"durations", std::vector<double>{1.0}}},
        ClockMode::kRealtime);
  ASSERT_TRUE(d.configure().ok());
  ASSERT_TRUE(d.ctx.push("joint_state", start_state()));
  long steps = 0;
  for (std::uint64_t k = 0; k < 1300; ++k) {
    if (k == 600) malloc_counter_start();  // moving, no event (no log line)
    d.instance->step(StepInfo{Dut::kT0 + static_cast<std::int64_t>(k) * 1000000, k, 1000000, false});
    if (k == 1099) steps = malloc_counter_stop();
  }
  d.ctx.published<msg::CartesianReference>("reference");
  selfmotion::testing::Endpoint<msg::CartesianReference> writer(participant(), "sm/dut/reference", true);
  msg::CartesianReference ref{};
  for (int k = 0; k < 100; ++k) writer.write(ref);
  malloc_counter_start();
  for (int k = 0; k < 500; ++k) writer.write(ref);
  const long writes = malloc_counter_stop();
  std::printf("500 steps with new_goal connected: %ld allocations; 500 dds_write: %ld\n", steps, writes);
  EXPECT_LE(steps, writes);
}

}  // namespace
