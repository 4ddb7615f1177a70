// The arm_simulator plugin through the real CLI and loader: a lockstep graph with the solar
// panel scene, driven over UDP by a host written here, publishing its ground truth on DDS
// (read back with `selfmotion echo`). DDS domain 40; a realtime graph on domain 42 (UDP 47442/3).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <thread>

#include "selfmotion/ppseco/codec.hpp"
#include "selfmotion/ppseco/udp_transport.hpp"
#include "support/process.hpp"

namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using selfmotion::testing::read_file;
using selfmotion::testing::run_process;
namespace ppseco = selfmotion::ppseco;

const std::string kRoot = SELFMOTION_SOURCE_DIR;
const std::string kCli = std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion";
constexpr std::uint16_t kJointPort = 47440, kHostPort = 47441;

std::string graph_file() {
  const std::string path = "/tmp/selfmotion_sim_component_test.yaml";
  selfmotion::testing::write_file(path, "graph: sim_component_test\nclock: lockstep\nnodes:\n  sim:\n"
                                        "    plugin: arm_simulator\n    rate: 10\n    params:\n"
                                        "      scene: " + kRoot + "/configs/scenes/solar_panel.yaml\n"
                                        "      q0_deg: [100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3]\n"
                                        "      local_port: " + std::to_string(kJointPort) + "\n"
                                        "      peer_port: " + std::to_string(kHostPort) + "\n"
                                        "      truth_every: 10\n");
  return path;
}

TEST(ArmSimulatorPlugin, DescribesItself) {
  const auto r = run_process(kCli + " plugins --describe arm_simulator", 30);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const char* word : {"truth", "joint_state_truth", "mass_scale", "silent_joint", "q0_deg", "integrator",
                           "side: simulation", "from the graph's world.scene", "(ground truth)"}) {
    EXPECT_NE(r.out.find(word), std::string::npos) << word;
  }
}

TEST(ArmSimulatorPlugin, RefusesABadSceneWithItsPlace) {
  const std::string scene = "/tmp/selfmotion_sim_bad_scene.yaml";
  selfmotion::testing::write_file(scene, "obstacles:\n  - {name: a, type: cube}\n");
  // Relative: taken from the graph file's folder, /tmp.
  const auto r = run_process("SELFMOTION_DOMAIN=41 " + kCli + " run " + graph_file() +
                                 " --set sim.scene=selfmotion_sim_bad_scene.yaml --duration 2",
                             30);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find(scene + ":2:21: error: obstacle 'a'.type"), std::string::npos) << r.out;
}

TEST(ArmSimulatorPlugin, AnswersTheBusAndPublishesTheTruth) {
  const std::string summary = "/tmp/selfmotion_sim_component_summary.json";
  const std::string graph = graph_file();
  std::thread runner([&] {
    const auto r = run_process("SELFMOTION_DOMAIN=40 " + kCli + " run " + graph + " --duration 6 --summary " + summary, 60);
    EXPECT_EQ(r.exit_code, 0) << r.out;
  });
  selfmotion::testing::ProcessResult echo;
  std::thread echoer([&] {
    echo = run_process("SELFMOTION_DOMAIN=40 " + kCli + " echo sm/sim/truth --count 3 --timeout 5.5", 60);
  });
  ppseco::UdpTransport host({{"127.0.0.1", kHostPort}, {"127.0.0.1", kJointPort}});
  std::uint8_t buf[ppseco::kMaxFrameSize];
  std::uint32_t sequence = 1;
  std::uint64_t cycle = 1;
  // Enumerate until the simulator has started.
  bool enumerated = false;
  for (int attempt = 0; attempt < 400 && !enumerated; ++attempt, ++cycle) {
    host.send({buf, ppseco::encode(ppseco::EnumerationRequest{sequence++, cycle}, buf)});
    const auto r = host.receive(buf, 10ms);
    ppseco::EnumerationResponse response;
    enumerated = r.status == ppseco::TransportStatus::ok &&
                 ppseco::decode({buf, r.size}, response) == ppseco::FrameStatus::ok && response.joint_count == 7;
  }
  ASSERT_TRUE(enumerated);
  // Enable and hold for 2 s of simulated time: the truth flows while the frames do.
  int answered = 0;
  double q2 = 0;
  for (int k = 0; k < 2000; ++k, ++cycle) {
    ppseco::CommandFrame f;
    f.sequence = sequence++;
    f.cycle = cycle;
    for (int j = 0; j < 7; ++j) {
      f.joints[j] = {static_cast<std::uint8_t>(j + 1), ppseco::JointMode::position_hold,
                     static_cast<std::uint16_t>(k == 0 ? ppseco::command_flags::kEnable : 0), 0.0, 0.0};
    }
    host.send({buf, ppseco::encode(f, buf)});
    const auto r = host.receive(buf, 500ms);
    ppseco::StatusFrame s;
    if (r.status == ppseco::TransportStatus::ok && ppseco::decode({buf, r.size}, s) == ppseco::FrameStatus::ok) {
      ++answered;
      q2 = s.joints[1].q;
    }
  }
  EXPECT_EQ(answered, 2000);
  EXPECT_NEAR(q2, 34.0 * M_PI / 180.0, 1e-3);  // q0_deg reached the plant
  echoer.join();
  runner.join();
  ASSERT_EQ(echo.exit_code, 0) << echo.out;
  int lines = 0;
  std::size_t start = 0;
  for (std::size_t nl; (nl = echo.out.find('\n', start)) != std::string::npos; start = nl + 1) {
    const json j = json::parse(echo.out.substr(start, nl - start));
    EXPECT_NEAR(j["min_distance"].get<double>(), 0.075, 2e-3);  // the elbow, AVOIDANCE.md section 7
    EXPECT_EQ(j["obstacle_distance"].size(), 1u);
    EXPECT_FALSE(j["in_contact"].get<bool>());
    ++lines;
  }
  EXPECT_EQ(lines, 3) << echo.out;
  const json s = json::parse(read_file(summary));
  EXPECT_EQ(s["fault"], "");
  EXPECT_GT(s["nodes"][0]["sent"]["truth"].get<int>(), 100);
}

// The joints are hardware of their own: the node's realtime: priority reaches the bus thread
// (its scheduling as the kernel reports it), and without realtime: the thread stays normal.
TEST(ArmSimulatorPlugin, BusThreadTakesTheNodesRealtimePriority) {
  const auto run = [](const std::string& realtime) {
    const std::string path = "/tmp/selfmotion_sim_component_rt.yaml", summary = "/tmp/selfmotion_sim_component_rt.json";
    selfmotion::testing::write_file(path, "graph: sim_component_rt\nclock: realtime\nnodes:\n  sim:\n"
                                          "    plugin: arm_simulator\n    rate: 10\n" + realtime + "    params:\n"
                                          "      scene: " + kRoot + "/configs/scenes/solar_panel.yaml\n"
                                          "      local_port: 47442\n      peer_port: 47443\n      truth_every: 100\n");
    std::filesystem::remove(summary);
    const auto r = run_process("SELFMOTION_DOMAIN=42 " + kCli + " run " + path + " --duration 1 --summary " + summary, 60);
    EXPECT_EQ(r.exit_code, 0) << r.out;
    const bool refused = r.out.find("cannot set SCHED_FIFO") != std::string::npos;
    return std::pair<json, bool>(json::parse(read_file(summary)), refused);
  };
  const auto [normal, unused] = run("");
  EXPECT_EQ(normal["sim.bus_thread_fifo_priority"].get<int>(), 0);
  const auto [fifo, refused] = run("    realtime: {priority: 41}\n");
  if (refused) GTEST_SKIP() << "this user may not set SCHED_FIFO (needs root or CAP_SYS_NICE)";
  EXPECT_EQ(fifo["sim.bus_thread_fifo_priority"].get<int>(), 41);
  EXPECT_GT(fifo["sim.steps"].get<int>(), 500);
}

}  // namespace
