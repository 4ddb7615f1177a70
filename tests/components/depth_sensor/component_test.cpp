// The depth_sensor plugin through the real CLI: periodic in a realtime graph, and triggered by
// the arm simulator's joint states in a lockstep graph, where it scans once per 1/rate_hz of
// simulated time however fast the machine is. DDS domains 42 and 43.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <thread>

#include "selfmotion/ppseco/codec.hpp"
#include "selfmotion/ppseco/udp_transport.hpp"
#include "support/process.hpp"

namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using selfmotion::testing::read_file;
using selfmotion::testing::run_process;
using selfmotion::testing::write_file;
namespace ppseco = selfmotion::ppseco;

const std::string kRoot = SELFMOTION_SOURCE_DIR;
const std::string kCli = std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion";

std::string wall_scene() {
  const std::string path = "/tmp/selfmotion_depth_wall.yaml";
  write_file(path, "robot: {urdf: " + kRoot + "/configs/robots/hit_arm.urdf}\n"
                   "obstacles:\n  - {name: wall, type: box, size: [0.2, 4, 4], position: [2.0, 0, 0.5]}\n");
  return path;
}

const json* node(const json& summary, const std::string& name) {
  for (const auto& n : summary["nodes"]) {
    if (n["name"] == name) return &n;
  }
  return nullptr;
}

TEST(DepthSensorPlugin, PeriodicScansReachDds) {
  const std::string graph = "/tmp/selfmotion_depth_periodic.yaml";
  write_file(graph, "nodes:\n  cam:\n    plugin: depth_sensor\n    rate: 5\n    params:\n"
                    "      scene: " + wall_scene() + "\n      position: [0, 0, 0.5]\n      look_at: [1, 0, 0.5]\n"
                    "      width: 64\n      height: 48\n");
  // Until two scans are seen (an event), however long a loaded machine takes to start the run.
  selfmotion::testing::Spawned runner = selfmotion::testing::spawn_process("SELFMOTION_DOMAIN=42 " + kCli + " run " + graph);
  const auto echo = run_process("SELFMOTION_DOMAIN=42 " + kCli + " echo sm/cam/points --count 2 --timeout 40", 60);
  const auto r = selfmotion::testing::stop_process(runner);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  ASSERT_EQ(echo.exit_code, 0) << echo.out;
  int lines = 0;
  std::size_t start = 0;
  for (std::size_t nl; (nl = echo.out.find('\n', start)) != std::string::npos; start = nl + 1) {
    const json j = json::parse(echo.out.substr(start, nl - start));
    EXPECT_EQ(j["points"].get<int>(), 64 * 48);  // every pixel sees the wall
    EXPECT_NEAR(j["p_B_sensor"][2].get<double>(), 0.5, 1e-12);
    ++lines;
  }
  EXPECT_EQ(lines, 2);
}

TEST(DepthSensorPlugin, LockstepScansFollowSimulatedTime) {
  // Ports of its own: arm_simulator_component_test (which ctest may run beside it) has 47440-47443.
  constexpr std::uint16_t kJointPort = 47444, kHostPort = 47445;
  const std::string graph = "/tmp/selfmotion_depth_lockstep.yaml";
  write_file(graph, "clock: lockstep\nnodes:\n"
                    "  sim:\n    plugin: arm_simulator\n    rate: 10\n    params:\n"
                    "      scene: " + wall_scene() + "\n"
                    "      local_port: " + std::to_string(kJointPort) + "\n      peer_port: " + std::to_string(kHostPort) + "\n"
                    "  cam:\n    plugin: depth_sensor\n    trigger: [joint_state]\n    params:\n"
                    "      scene: " + wall_scene() + "\n      width: 32\n      height: 24\n      rate_hz: 10\n"
                    "connections:\n"
                    "  - {from: sim.joint_state_truth, to: cam.joint_state, qos: {reliability: reliable, depth: 5000}}\n");
  const std::string summary = "/tmp/selfmotion_depth_lockstep.json";
  std::thread runner([&] {
    const auto r = run_process("SELFMOTION_DOMAIN=43 " + kCli + " run " + graph + " --duration 7 --summary " + summary, 60);
    EXPECT_EQ(r.exit_code, 0) << r.out;
  });
  ppseco::UdpTransport host({{"127.0.0.1", kHostPort}, {"127.0.0.1", kJointPort}});
  std::uint8_t buf[ppseco::kMaxFrameSize];
  std::uint32_t sequence = 1;
  std::uint64_t cycle = 0;
  bool enumerated = false;
  // Enumeration requests until the simulator answers: each advances simulated time one cycle.
  while (!enumerated && cycle < 500) {
    ++cycle;
    host.send({buf, ppseco::encode(ppseco::EnumerationRequest{sequence++, cycle}, buf)});
    const auto r = host.receive(buf, 100ms);
    enumerated = r.status == ppseco::TransportStatus::ok;
  }
  ASSERT_TRUE(enumerated);
  const std::uint64_t first = cycle;  // the simulator's first cycle: it ends at 1 ms
  for (int k = 0; k < 1000; ++k) {
    ++cycle;
    ppseco::CommandFrame f;
    f.sequence = sequence++;
    f.cycle = cycle;
    for (int j = 0; j < 7; ++j) {
      f.joints[j] = {static_cast<std::uint8_t>(j + 1), ppseco::JointMode::position_hold,
                     static_cast<std::uint16_t>(k == 0 ? ppseco::command_flags::kEnable : 0), 0.0, 0.0};
    }
    host.send({buf, ppseco::encode(f, buf)});
    ASSERT_EQ(host.receive(buf, 500ms).status, ppseco::TransportStatus::ok);
  }
  runner.join();
  // Steps at 1, 2, ..., 1001 ms of simulated time: slots 0 (from 1 ms) to 10 (1000 ms) of 100 ms.
  ASSERT_EQ(cycle - first + 1, 1001u);
  const json s = json::parse(read_file(summary));
  const json* cam = node(s, "cam");
  ASSERT_TRUE(cam) << s.dump(2);
  EXPECT_EQ((*cam)["sent"]["points"].get<int>(), 11) << s.dump(2);
  // One joint state per step, and at most one step per frame sent: an enumeration request
  // answered after our patience (a loaded machine) still made its step; one sent before the
  // simulator was up made none.
  EXPECT_GE((*cam)["received"]["joint_state"].get<int>(), 1001) << s.dump(2);
  EXPECT_LE((*cam)["received"]["joint_state"].get<std::uint64_t>(), 1000 + first) << s.dump(2);
}

}  // namespace
