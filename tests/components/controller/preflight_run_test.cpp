// Pre-flight before the first torque, through the CLI on the paper's graph (configs/
// solar_panel.yaml, lockstep): every impossible start or task exits 2 with a message naming what
// is wrong, and no torque frame reaches the arm (the simulator counts the command frames with a
// joint in torque mode: sim.torque_frames in the run's summary). Refusals at configure stop the
// graph before any node has run: no summary, nothing sent on the bus at all.
//
// Domain 167, bus ports the kernel picks free (so it can run beside the other tests).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "selfmotion/arm/data.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "support/process.hpp"
#include "support/udp_port.hpp"

namespace {

using nlohmann::json;
using selfmotion::testing::run_process;

const std::string kRoot = SELFMOTION_SOURCE_DIR;
const std::string kCli = std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion";
const std::string kGraph = kRoot + "/configs/solar_panel.yaml";
const std::string kDir = "/tmp/selfmotion_preflight_run_test";

std::string read(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

struct CliRun {
  int exit_code = -1;
  std::string out;
  std::string message;  // the CLI's own line: "selfmotion run: ..."
  json summary;         // null when none was written
};

CliRun run(const std::string& sets, const std::string& graph = kGraph) {
  std::filesystem::create_directories(kDir);
  const std::string summary = kDir + "/summary.json";
  std::filesystem::remove(summary);
  const std::string sim_port = std::to_string(selfmotion::testing::free_udp_port());
  const std::string driver_port = std::to_string(selfmotion::testing::free_udp_port());
  const auto r = run_process(kCli + " run " + graph + " --domain 167 --duration 30 --summary " + summary +
                                 " --set sim.local_port=" + sim_port + " --set sim.peer_port=" + driver_port +
                                 " --set driver.local_port=" + driver_port + " --set driver.peer_port=" + sim_port +
                                 " --set recorder.output_dir=" + kDir + "/rec"
                                 " --set trajectory.urdf=robots/hit_arm.urdf " + sets,
                             180);
  CliRun out;
  out.exit_code = r.exit_code;
  out.out = r.out;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("selfmotion run: ", 0) == 0) out.message = line.substr(16);
  }
  if (std::filesystem::exists(summary)) out.summary = json::parse(read(summary));
  return out;
}

// The experiment's start, and where the elbow is there.
selfmotion::arm::Vector7 q0() {
  const double deg[7] = {100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3};
  selfmotion::arm::Vector7 q;
  for (int i = 0; i < 7; ++i) q[i] = deg[i] * M_PI / 180.0;
  return q;
}

// The solar-panel scene with a ball of `radius` whose surface is `gap` from the elbow's capsules
// (0.04 m), along the normal of the arm plane (perpendicular to both capsules at E); gap < 0: inside.
// `role` names the file: the simulated world, or the fixtures the deployment declares (a file of
// its own: the validator refuses a control-side node that reads the world's).
std::string scene_with_ball(double radius, double gap, const std::string& role = "world") {
  using namespace selfmotion::arm;
  const ArmModel m = ArmModel::from_urdf_file(kRoot + "/configs/robots/hit_arm.urdf");
  ArmData d(m);
  forward_kinematics(m, d, q0());
  const Eigen::Vector3d S = m.srs().p_BS, E = d.X_BL[kBodyOfE] * m.srs().p_LE, W = d.X_BL[kBodyOfW] * m.srs().p_LW;
  const Eigen::Vector3d n = (E - S).cross(W - E).normalized();
  const Eigen::Vector3d c = E + n * (0.04 + radius + gap);
  std::string scene = read(kRoot + "/configs/scenes/solar_panel.yaml");
  scene.replace(scene.find("../robots/hit_arm.urdf"), 22, kRoot + "/configs/robots/hit_arm.urdf");
  std::ostringstream ball;
  ball.precision(9);
  ball << "  - {name: ball, id: 2, type: sphere, radius: " << radius << ", position: [" << c.x() << ", " << c.y()
       << ", " << c.z() << "]}\n";
  const std::string path = kDir + "/ball_" + std::to_string(gap) + "_" + role + ".yaml";
  std::filesystem::create_directories(kDir);
  write(path, scene + ball.str());
  return path;
}

void expect_no_torque(const CliRun& r) {
  ASSERT_FALSE(r.summary.is_null()) << r.out;
  ASSERT_TRUE(r.summary.contains("sim.torque_frames")) << r.summary.dump(2);
  EXPECT_EQ(r.summary["sim.torque_frames"].get<std::int64_t>(), 0) << r.out;
  EXPECT_GT(r.summary["sim.commands"].get<std::int64_t>(), 0) << "the loop ran (hold frames)";
}

TEST(PreflightRun, SimulatorStartOutsideTheJointLimits) {
  const CliRun r = run("--set 'sim.q0_deg=[200, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3]'");
  std::printf("exit %d: %s\n", r.exit_code, r.message.c_str());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(r.message, "node 'sim' failed to configure: q0_deg: joint 1 (joint_1) at 200 deg (3.491 rad) is outside "
                       "[-170, 170] deg ([-2.967, 2.967] rad)");
  EXPECT_TRUE(r.summary.is_null()) << "refused at configure: nothing ran";
}

TEST(PreflightRun, SimulatorStartInContactWithItsWorld) {
  const std::string scene = scene_with_ball(0.1, -0.03);
  const CliRun r = run("--set world.scene=" + scene);
  std::printf("exit %d: %s\n", r.exit_code, r.message.c_str());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(r.message.rfind("node 'sim' failed to configure: q0_deg: the arm starts in contact with the world: capsule "
                            "'arm:",
                            0),
            0u)
      << r.message;
  EXPECT_NE(r.message.find("30.0 mm inside obstacle 'ball'"), std::string::npos) << r.message;
  EXPECT_TRUE(r.summary.is_null());
}

TEST(PreflightRun, ControllerStartWithinDLimOfAKnownObstacle) {
  // 4 mm from the elbow's capsules: no contact for the simulator, inside d_lim (10 mm).
  const std::string scene = scene_with_ball(0.1, 0.004);
  const CliRun r = run("--set world.scene=" + scene + " --set known.fixtures=" + scene_with_ball(0.1, 0.004, "known"));
  std::printf("exit %d: %s\n", r.exit_code, r.message.c_str());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(r.message.rfind("node 'controller': the first distance report (cycle ", 0), 0u) << r.message;
  EXPECT_NE(r.message.find("the arm starts within d_lim = 10.0 mm of an obstacle: the "), std::string::npos);
  EXPECT_NE(r.message.find(" is 4.0 mm from known obstacle id 2 at ("), std::string::npos) << r.message;
  expect_no_torque(r);
}

TEST(PreflightRun, ControllerStartInsideAKnownFixtureTheSimulatorDoesNotHave) {
  // The 0.1 m ball on the elbow, declared to the monitor only (a known fixture): the
  // simulated world is clear, the control side's is not.
  const CliRun r = run("--set known.fixtures=" + scene_with_ball(0.1, -0.03, "known"));
  std::printf("exit %d: %s\n", r.exit_code, r.message.c_str());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(r.message.rfind("node 'controller': the first distance report (cycle ", 0), 0u) << r.message;
  EXPECT_NE(r.message.find("the arm starts touching or inside an obstacle: the "), std::string::npos) << r.message;
  EXPECT_NE(r.message.find(" reaches known obstacle id 2 at ("), std::string::npos) << r.message;
  expect_no_torque(r);
}

TEST(PreflightRun, ControllerMeasuredStateOutsideItsModelsLimits) {
  // The controller's model allows joint 1 only [-1.5, 1.5] rad; the arm starts at 1.759 rad.
  std::string urdf = read(kRoot + "/configs/robots/hit_arm.urdf");
  const std::size_t at = urdf.find("lower=\"-2.9671\" upper=\"2.9671\"");
  urdf.replace(at, 30, "lower=\"-1.5\" upper=\"1.5\"");
  std::filesystem::create_directories(kDir);
  const std::string path = kDir + "/hit_arm_narrow.urdf";
  write(path, urdf);
  const CliRun r = run("--set controller.urdf=" + path);
  std::printf("exit %d: %s\n", r.exit_code, r.message.c_str());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(r.message.rfind("node 'controller': the first measured joint state (cycle ", 0), 0u) << r.message;
  EXPECT_NE(r.message.find("joint 1 (joint_1) at 1.759 rad is outside [-1.5, 1.5] rad; as degrees, 1.759 deg "
                           "(0.03071 rad) would fit: was it given in degrees?"),
            std::string::npos)
      << r.message;
  expect_no_torque(r);
}

TEST(PreflightRun, TrajectoryStartingAwayFromTheTool) {
  const CliRun r = run("--set 'trajectory.waypoints=[0.3, 0.0, -0.5, 0.0, 0.0, -0.5]'");
  std::printf("exit %d: %s\n", r.exit_code, r.message.c_str());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(r.message.rfind("node 'trajectory': the task starts 0.1", 0), 0u) << r.message;
  EXPECT_NE(r.message.find(" m from the measured tool position: waypoint 0 is (0.300, 0.000, -0.500) m"),
            std::string::npos);
  expect_no_torque(r);
}

TEST(PreflightRun, RealtimeTrajectoryStartingAwayFromTheTool) {
  // The soak graph runs in real time: the controller waits for the first reference (which never
  // comes) without a torque, then holds.
  const CliRun r = run("--set 'trajectory.waypoints=[0.3, 0.0, -0.5, 0.0, 0.0, -0.5]'",
                       kRoot + "/configs/solar_panel_soak.yaml");
  std::printf("exit %d: %s\n", r.exit_code, r.message.c_str());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(r.message.rfind("node 'trajectory': the task starts 0.1", 0), 0u) << r.message;
  ASSERT_FALSE(r.summary.is_null()) << r.out;
  EXPECT_EQ(r.summary["sim.torque_frames"].get<std::int64_t>(), 0) << r.out;
}

TEST(PreflightRun, TrajectoryWaypointOutOfReach) {
  const CliRun r = run("--set 'trajectory.waypoints=[0.2, 0.0, -0.5, 2.0, 0.0, -0.5]'");
  std::printf("exit %d: %s\n", r.exit_code, r.message.c_str());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(r.message.rfind("node 'trajectory' failed to configure: waypoint 1 at (2.000, 0.000, -0.500) m with "
                            "orientation (w x y z) (0, 1, 0, 0) is out of reach: its wrist centre ",
                            0),
            0u)
      << r.message;
  EXPECT_TRUE(r.summary.is_null());
}

TEST(PreflightRun, TrajectorySegmentTooFast) {
  const CliRun r = run("--set 'trajectory.durations=[0.001]'");
  std::printf("exit %d: %s\n", r.exit_code, r.message.c_str());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(r.message.rfind("node 'trajectory': segment 0 (waypoint 0 -> 1, 0.001 s) is too fast for joint ", 0), 0u)
      << r.message;
  EXPECT_NE(r.message.find("; the shortest duration that would do is "), std::string::npos);
  expect_no_torque(r);
}

}  // namespace
