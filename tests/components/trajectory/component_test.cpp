// The trajectory plugin through the real loader (PluginRegistry on the build's plugin folder),
// configured and stepped in-process with its ports on DDS (domain 20): manifest, configuration
// errors, the realtime and lockstep time sources and stamps, hold/resume by request and by the
// controller's status, and a hand-made joint path followed and handed back to the task.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

#include "selfmotion/runtime/plugin_loader.hpp"
#include "selfmotion/testing/malloc_counter.h"
#include "selfmotion/testing/test_context.hpp"
#include "trajectory_test_support.hpp"

namespace {

using namespace selfmotion;
using selfmotion::testing::Endpoint;
using selfmotion::testing::TestContext;
using selfmotion::testing::TestContextOptions;


dds::Participant& participant() { return trajectory_test::participant<20>(); }
using trajectory_test::registry;
using trajectory_test::septic;

// Inputs listed in `connected` read sm/src/<port>; the outputs are read by the context's own
// readers (published()).
TestContextOptions options(ClockMode clock, const std::vector<std::string>& connected) {
  TestContextOptions o;
  o.clock = clock;
  o.connected = connected;
  return o;
}

// The plugin and its context. configure() calls the component's configure() directly, without
// the runtime's rule check first: the component's own check of its rules is under test.
struct Dut {
  Dut(const std::map<std::string, ParamValue>& set, ClockMode clock, const std::vector<std::string>& connected = {})
      : library(registry().find("trajectory", PluginKind::kComponent)),
        ctx(library->manifest(), set, participant(), options(clock, connected)),
        instance(library, static_cast<Component*>(library->create())) {}
  ~Dut() {
    if (configured) {
      instance->deactivate();
      instance->cleanup();
    }
  }
  Status configure() {
    Status s = instance->configure(ctx);
    configured = s.ok();
    if (configured) {
      EXPECT_TRUE(instance->activate().ok());
    }
    return s;
  }
  // A realtime step at time t0 + k ms.
  void step(std::uint64_t k) { instance->step(StepInfo{kT0 + static_cast<std::int64_t>(k) * 1000000, k, 1000000, false}); }

  std::vector<msg::CartesianReference> references() { return ctx.published<msg::CartesianReference>("reference"); }
  std::vector<msg::JointReference> joint_references() { return ctx.published<msg::JointReference>("joint_reference"); }

  static constexpr std::int64_t kT0 = 5000000000;
  std::shared_ptr<PluginLibrary> library;
  TestContext ctx;
  PluginInstance<Component> instance;
  bool configured = false;
};

const std::map<std::string, ParamValue> kShort = {
    {"start_hold_s", 0.1}, {"durations", std::vector<double>{0.5}}, {"hold_ramp_s", 0.2}};

TEST(TrajectoryPlugin, ManifestDeclaresPortsAndParameters) {
  const PluginManifest& m = registry().find("trajectory", PluginKind::kComponent)->manifest();
  ASSERT_NE(m.find_output("reference"), nullptr);
  EXPECT_EQ(m.find_output("reference")->type, &MessageTraits<msg::CartesianReference>::type());
  EXPECT_EQ(m.find_output("joint_reference")->type, &MessageTraits<msg::JointReference>::type());
  for (const char* in : {"joint_state", "status", "joint_path"}) {
    ASSERT_NE(m.find_input(in), nullptr) << in;
    EXPECT_FALSE(m.find_input(in)->required) << in;
  }
  EXPECT_EQ(m.find_input("joint_path")->type, &MessageTraits<msg::JointPath>::type());
  for (const char* p : {"waypoints", "durations", "orientation_wxyz", "start_hold_s", "hold_ramp_s"}) {
    const ParamSpec* spec = m.find_param(p);
    ASSERT_NE(spec, nullptr) << p;
    EXPECT_FALSE(spec->description.empty()) << p;
    EXPECT_TRUE(spec->default_value.has_value()) << p;
    EXPECT_TRUE(std::isfinite(spec->min) && std::isfinite(spec->max)) << p;
  }
  EXPECT_EQ(std::get<std::vector<double>>(*m.find_param("orientation_wxyz")->default_value),
            (std::vector<double>{0, 1, 0, 0}));
}

TEST(TrajectoryPlugin, ConfigureRefusesBadParametersByName) {
  {
    Dut d({{"waypoints", std::vector<double>{0, 0, 0, 1, 1, 1, 2}}}, ClockMode::kRealtime);
    const Status s = d.configure();
    EXPECT_FALSE(s.ok());
    EXPECT_TRUE(s.invalid());  // the manifest's rule, as `selfmotion validate` checks it
    EXPECT_NE(s.reason().find("parameter 'waypoints': expected x,y,z triples"), std::string::npos) << s.reason();
  }
  {
    Dut d({{"waypoints", std::vector<double>{0, 0, 0, 1, 1, 1, 2, 2, 2}}}, ClockMode::kRealtime);
    const Status s = d.configure();
    EXPECT_TRUE(s.invalid());
    EXPECT_NE(s.reason().find("parameter 'durations': expected one duration per segment (waypoints / 3 - 1 values), "
                              "got 1 value for 9 values of waypoints (expected 2)"),
              std::string::npos)
        << s.reason();
  }
  {
    Dut d({{"orientation_wxyz", std::vector<double>{1, 0, 0, 0, 1}}}, ClockMode::kRealtime);
    EXPECT_NE(d.configure().reason().find("orientation_wxyz"), std::string::npos);
  }
  {
    Dut d({}, ClockMode::kLockstep);  // joint_state unconnected
    const Status s = d.configure();
    EXPECT_NE(s.reason().find("expected joint_state connected"), std::string::npos) << s.reason();
  }
  Dut d({}, ClockMode::kRealtime);
  ASSERT_TRUE(d.configure().ok());
  EXPECT_NE(d.instance->on_request("jump", "").reason().find("expected request 'hold' or 'resume', got 'jump'"),
            std::string::npos);
}

TEST(TrajectoryPlugin, RealtimeStepsPublishTheTaskAndAnswerHoldRequests) {
  Dut d(kShort, ClockMode::kRealtime);
  ASSERT_TRUE(d.configure().ok()) << d.configure().reason();
  std::vector<msg::CartesianReference> refs;
  for (std::uint64_t k = 0; k <= 1000; ++k) {
    if (k == 300) {
      ASSERT_TRUE(d.instance->on_request("hold", "").ok());
    }
    if (k == 600) {
      ASSERT_TRUE(d.instance->on_request("resume", "").ok());
    }
    d.step(k);
    for (const auto& r : d.references()) refs.push_back(r);
  }
  ASSERT_EQ(refs.size(), 1001u);
  for (std::uint64_t k = 0; k < refs.size(); ++k) {
    ASSERT_EQ(refs[k].stamp.cycle, k);
    ASSERT_EQ(refs[k].stamp.time_ns, Dut::kT0 + static_cast<std::int64_t>(k) * 1000000);
  }
  // Before the hold: the septic from (0.2,0,-0.5) to (0,0,-0.5), time zero at the first step.
  for (std::uint64_t k = 0; k < 300; ++k) {
    const double t = k * 1e-3;
    EXPECT_NEAR(refs[k].p_B[0], 0.2 - 0.2 * septic((t - 0.1) / 0.5), 1e-12) << k;
    EXPECT_EQ(refs[k].p_B[2], -0.5);
    EXPECT_NEAR(refs[k].quat_B[1], 1.0, 1e-15);
  }
  EXPECT_EQ(refs[50].phase, selfmotion_msgs_kPhaseHolding);  // start hold
  EXPECT_EQ(refs[250].phase, selfmotion_msgs_kPhaseMoving);
  EXPECT_EQ(refs[350].phase, selfmotion_msgs_kPhaseHolding);  // requested hold
  EXPECT_EQ(refs[550].v_B[0], 0.0);                           // at rest after the 0.2 s ramp
  EXPECT_EQ(refs[550].p_B[0], refs[520].p_B[0]);
  EXPECT_EQ(refs[650].phase, selfmotion_msgs_kPhaseMoving);
  EXPECT_EQ(refs.back().phase, selfmotion_msgs_kPhaseDone);
  EXPECT_NEAR(refs.back().p_B[0], 0.0, 1e-15);
  EXPECT_NEAR(refs.back().progress, 1.0, 1e-15);
  // Published velocity is the derivative of published position, through the hold and resume.
  // Central differences at 1 ms err by h^2/6 times jerk (p' sigma_ddot = 0.875 x 187 m/s^3 in a
  // 0.2 s ramp): 3e-5 m/s; and times snap (~5500 m/s^4): 1e-3 m/s^2.
  for (std::size_t k = 1; k + 1 < refs.size(); ++k) {
    EXPECT_NEAR(refs[k].v_B[0], (refs[k + 1].p_B[0] - refs[k - 1].p_B[0]) / 2e-3, 1e-4) << k;
    EXPECT_NEAR(refs[k].a_B[0], (refs[k + 1].v_B[0] - refs[k - 1].v_B[0]) / 2e-3, 2e-3) << k;
  }
}

TEST(TrajectoryPlugin, LockstepReferenceCarriesTheJointStateStamp) {
  Dut d(kShort, ClockMode::kLockstep, {"joint_state"});
  ASSERT_TRUE(d.configure().ok());
  Endpoint<msg::JointState> state(participant(), "sm/src/joint_state", true);
  const std::int64_t sim0 = 7000000000;
  std::vector<msg::CartesianReference> refs;
  for (std::uint64_t k = 0; k < 700;) {
    // Every third step finds two states queued: one reference each.
    for (int n = k % 3 == 0 ? 2 : 1; n > 0 && k < 700; --n, ++k) {
      msg::JointState js{};
      js.stamp.time_ns = sim0 + static_cast<std::int64_t>(k) * 1000000;
      js.stamp.cycle = 100 + k;
      ASSERT_TRUE(state.write(js));
    }
    // The step's wall-clock time means nothing in lockstep.
    d.instance->step(StepInfo{123, 0, 0, false});
    for (const auto& r : d.references()) refs.push_back(r);
  }
  d.instance->step(StepInfo{124, 0, 0, false});  // no joint state: nothing published
  EXPECT_TRUE(d.references().empty());
  ASSERT_EQ(refs.size(), 700u);
  for (std::uint64_t k = 0; k < refs.size(); ++k) {
    ASSERT_EQ(refs[k].stamp.cycle, 100 + k);
    ASSERT_EQ(refs[k].stamp.time_ns, sim0 + static_cast<std::int64_t>(k) * 1000000);
    EXPECT_NEAR(refs[k].p_B[0], 0.2 - 0.2 * septic((k * 1e-3 - 0.1) / 0.5), 1e-12) << k;
  }
  EXPECT_EQ(refs.back().phase, selfmotion_msgs_kPhaseDone);
}

TEST(TrajectoryPlugin, EmergencyStatusHoldsAndNormalResumes) {
  Dut d(kShort, ClockMode::kRealtime, {"status"});
  ASSERT_TRUE(d.configure().ok());
  Endpoint<msg::ControllerStatus> status(participant(), "sm/src/status", true);
  auto send = [&](std::uint8_t mode) {
    msg::ControllerStatus s{};
    s.mode = mode;
    ASSERT_TRUE(status.write(s));
  };
  std::vector<msg::CartesianReference> refs;
  for (std::uint64_t k = 0; k <= 1200; ++k) {
    if (k == 250) send(selfmotion_msgs_kModeAvoiding);   // keeps moving
    if (k == 300) send(selfmotion_msgs_kModeEmergency);  // holds
    if (k == 500) send(selfmotion_msgs_kModeDegenerate);  // no change: still held
    if (k == 700) send(selfmotion_msgs_kModeNormal);      // resumes
    d.step(k);
    for (const auto& r : d.references()) refs.push_back(r);
  }
  ASSERT_EQ(refs.size(), 1201u);
  EXPECT_EQ(refs[280].phase, selfmotion_msgs_kPhaseMoving);
  EXPECT_EQ(refs[320].phase, selfmotion_msgs_kPhaseHolding);
  // An emergency stops the task within emergency_hold_ramp_s (0.05 s), not hold_ramp_s (0.2 s).
  EXPECT_LT(refs[340].v_B[0], 0.0);
  EXPECT_EQ(refs[351].v_B[0], 0.0);
  EXPECT_EQ(refs[600].phase, selfmotion_msgs_kPhaseHolding);
  EXPECT_EQ(refs[650].v_B[0], 0.0);
  EXPECT_EQ(refs[650].p_B[0], refs[550].p_B[0]);
  EXPECT_LT(refs[750].v_B[0], 0.0);
  EXPECT_EQ(refs[750].phase, selfmotion_msgs_kPhaseMoving);
  EXPECT_EQ(refs.back().phase, selfmotion_msgs_kPhaseDone);
  double max_dv = 0;
  for (std::size_t k = 1; k < refs.size(); ++k) max_dv = std::max(max_dv, std::abs(refs[k].v_B[0] - refs[k - 1].v_B[0]));
  // Per 1 ms the velocity changes by at most |a| h <= (max p'' + max p' x max sigma_dot) h, the
  // steepest ramp being the emergency's 0.05 s.
  EXPECT_LT(max_dv, (0.2 * 7.6 / 0.25 + 0.2 * 2.19 / 0.5 * 2.19 / 0.05) * 1e-3);
}

msg::JointPath make_path(std::vector<selfmotion_msgs_JointWaypoint>& storage, std::uint32_t id) {
  msg::JointPath p{};
  p.id = id;
  p.waypoints._buffer = storage.data();
  p.waypoints._length = p.waypoints._maximum = static_cast<std::uint32_t>(storage.size());
  p.waypoints._release = false;
  return p;
}

TEST(TrajectoryPlugin, JointPathIsFollowedThenTheTaskResumes) {
  Dut d(kShort, ClockMode::kRealtime, {"joint_path"});
  ASSERT_TRUE(d.configure().ok());
  Endpoint<msg::JointPath> paths(participant(), "sm/src/joint_path", true);
  // Hand-made: three waypoints 0.2 s apart, at rest at both ends, moving in the middle.
  std::vector<selfmotion_msgs_JointWaypoint> wp(3);
  for (int i = 0; i < 3; ++i) {
    wp[i].time_from_start = 0.2 * i;
    for (int j = 0; j < 7; ++j) {
      wp[i].q[j] = 0.1 * j + 0.3 * i;
      wp[i].q_dot[j] = i == 1 ? 1.5 : 0.0;
    }
  }
  std::vector<msg::CartesianReference> refs;
  std::vector<msg::JointReference> jrefs;
  for (std::uint64_t k = 0; k <= 1200; ++k) {
    if (k == 200) {
      const msg::JointPath p = make_path(wp, 7);
      ASSERT_TRUE(paths.write(p));
    }
    d.step(k);
    for (const auto& r : d.references()) refs.push_back(r);
    for (const auto& r : d.joint_references()) jrefs.push_back(r);
  }
  ASSERT_EQ(refs.size(), 1201u);
  ASSERT_EQ(jrefs.size(), 1001u);  // from the path's arrival on
  for (int i = 0; i < 3; ++i) {
    const msg::JointReference& j = jrefs[200 * i];  // the path started at step 200
    EXPECT_EQ(j.stamp.cycle, 200u + 200 * i);
    for (int n = 0; n < 7; ++n) {
      EXPECT_NEAR(j.q[n], wp[i].q[n], 1e-12) << i;
      EXPECT_NEAR(j.q_dot[n], wp[i].q_dot[n], i == 2 ? 0.0 : 1e-9) << i;
    }
    EXPECT_EQ(j.phase, i == 2 ? selfmotion_msgs_kPhaseDone : selfmotion_msgs_kPhaseMoving) << i;
  }
  // Joint accelerations are the derivative of q_dot inside the path.
  for (std::size_t k = 1; k + 1 < 400; ++k) {
    if (k == 200) continue;  // the knot: acceleration of a cubic Hermite jumps there
    EXPECT_NEAR(jrefs[k].q_ddot[3], (jrefs[k + 1].q_dot[3] - jrefs[k - 1].q_dot[3]) / 2e-3, 1e-6) << k;
  }
  EXPECT_EQ(refs[300].phase, selfmotion_msgs_kPhaseHolding);  // task held while the path runs
  EXPECT_EQ(refs[700].phase, selfmotion_msgs_kPhaseMoving);   // resumed after the path
  EXPECT_EQ(jrefs.back().phase, selfmotion_msgs_kPhaseDone);

  // A path longer than the component holds is refused without disturbing the finished one;
  // one of exactly the capacity is taken.
  std::vector<selfmotion_msgs_JointWaypoint> too_long(600), longest(512);
  for (std::size_t i = 0; i < too_long.size(); ++i) too_long[i].time_from_start = 0.001 * i;
  for (std::size_t i = 0; i < longest.size(); ++i) {
    longest[i].time_from_start = 0.001 * i;
    longest[i].q[0] = -1.0;
  }
  ASSERT_TRUE(paths.write(make_path(too_long, 8)));
  d.step(1201);
  auto j = d.joint_references();
  ASSERT_EQ(j.size(), 1u);
  EXPECT_NEAR(j[0].q[6], wp[2].q[6], 1e-15);
  ASSERT_TRUE(paths.write(make_path(longest, 9)));
  d.step(1202);
  j = d.joint_references();
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0].q[0], -1.0);
  EXPECT_EQ(j[0].phase, selfmotion_msgs_kPhaseMoving);
}

// Lockstep: a path waits for its due time, and a step waits until the publisher has promised
// every path due by then (JointPath.watermark_ns), as the fallback planner does; with no promise
// the step gives up after path_wait_ms and the run faults.
TEST(TrajectoryPlugin, LockstepPathStartsWhenDueAndTheStepWaitsForThePromise) {
  std::map<std::string, ParamValue> set = kShort;
  set["path_wait_ms"] = 200.0;
  Dut d(set, ClockMode::kLockstep, {"joint_state", "joint_path"});
  ASSERT_TRUE(d.configure().ok());
  Endpoint<msg::JointState> state(participant(), "sm/src/joint_state", true);
  Endpoint<msg::JointPath> paths(participant(), "sm/src/joint_path", true);
  const std::int64_t sim0 = 3000000000;
  auto at = [&](std::int64_t ms) { return sim0 + ms * 1000000; };
  std::vector<selfmotion_msgs_JointWaypoint> wp(2);
  for (int i = 0; i < 2; ++i) {
    wp[i].time_from_start = 0.1 * i;
    for (int j = 0; j < 7; ++j) wp[i].q[j] = 0.2 * i + 0.01 * j;
  }
  msg::JointPath path = make_path(wp, 1);
  path.due_ns = at(250);
  path.watermark_ns = at(300);  // every path due up to cycle 300 is out
  ASSERT_TRUE(paths.write(path));
  auto step_cycle = [&](std::int64_t k) {
    msg::JointState js{};
    js.stamp.time_ns = at(k);
    js.stamp.cycle = static_cast<std::uint64_t>(k);
    ASSERT_TRUE(state.write(js));
    d.instance->step(StepInfo{0, 0, 0, false});
  };
  std::vector<msg::JointReference> jrefs;
  for (std::int64_t k = 0; k <= 300; ++k) {
    step_cycle(k);
    for (const auto& r : d.joint_references()) jrefs.push_back(r);
    ASSERT_EQ(jrefs.empty(), k < 250) << "cycle " << k;
  }
  ASSERT_EQ(jrefs.size(), 51u);
  EXPECT_EQ(jrefs.front().stamp.cycle, 250u);
  EXPECT_NEAR(jrefs.front().q[3], wp[0].q[3], 1e-12);
  EXPECT_NEAR(jrefs[100 - 50].q[3], 0.5 * (wp[0].q[3] + wp[1].q[3]), 0.05);
  EXPECT_FALSE(d.ctx.stop_requested());

  // Cycle 301 is past the promise: the step waits for the next one, which a promise-only
  // message (no waypoints) brings.
  std::thread promiser([&] {
    msg::JointPath promise{};
    promise.watermark_ns = at(400);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_TRUE(paths.write(promise));
  });
  step_cycle(301);
  promiser.join();
  EXPECT_EQ(d.references().back().stamp.cycle, 301u);
  EXPECT_FALSE(d.ctx.stop_requested());
  for (std::int64_t k = 302; k <= 400; ++k) step_cycle(k);
  EXPECT_FALSE(d.ctx.stop_requested());
  // No promise past 400: the step gives up after path_wait_ms, faults, and still publishes.
  step_cycle(401);
  EXPECT_TRUE(d.ctx.stop_requested());
  EXPECT_EQ(d.references().back().stamp.cycle, 401u);
}

TEST(TrajectoryPlugin, StepAllocatesNothingBeyondCycloneWrite) {
  Dut d(kShort, ClockMode::kRealtime, {"status", "joint_path"});
  ASSERT_TRUE(d.configure().ok());
  // Moving (150-550 ms) and done (700-1300 ms): no event, so no log line, in either stretch.
  long steps = 0;
  for (std::uint64_t k = 0; k < 1300; ++k) {
    if (k == 150 || k == 700) malloc_counter_start();
    d.step(k);
    if (k == 549 || k == 1299) steps += malloc_counter_stop();
  }
  // Baseline in the same run: what Cyclone's dds_write of one reference costs on this topic.
  Endpoint<msg::CartesianReference> writer(participant(), "sm/dut/reference", true);
  msg::CartesianReference ref{};
  for (int k = 0; k < 100; ++k) writer.write(ref);
  malloc_counter_start();
  for (int k = 0; k < 1000; ++k) writer.write(ref);
  const long writes = malloc_counter_stop();
  d.references();
  std::printf("1000 steps: %ld allocations; 1000 dds_write: %ld\n", steps, writes);
  EXPECT_LE(steps, writes);
}

}  // namespace
