// The perception chain in the simulator, through the real CLI (DDS domain 32): the arm simulator
// (MuJoCo, the paper's solar-panel scene, the arm holding its start pose), the simulated depth
// camera, octomap_fusion and distance_monitor. Checks against the simulator's ground truth:
// the panel is in the distance report within 2 camera frames of the first one, and the
// reported minimum is never more than 1 mm above the true distance nor more than one voxel
// diagonal below it (AVOIDANCE.md §5).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "components/distance_monitor/plugin_harness.hpp"
#include "support/process.hpp"

namespace {

using namespace perception_test;
using selfmotion::testing::run_process;
using selfmotion::testing::write_file;

const std::string kRoot = SELFMOTION_SOURCE_DIR;
const std::string kCli = std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion";
constexpr double kRes = 0.01;

std::string graph_file() {
  const std::string q0 = "[100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3]";
  const std::string scene = kRoot + "/configs/scenes/solar_panel.yaml";
  const std::string geometry = kRoot + "/configs/robots/hit_arm.geometry.yaml";
  const std::string path = "/tmp/selfmotion_perception_e2e_" + std::to_string(getpid()) + ".yaml";
  write_file(path,
             "graph: perception_e2e\nclock: realtime\nnodes:\n"
             "  sim:\n    plugin: arm_simulator\n    rate: 10\n    params:\n"
             "      scene: " + scene + "\n      geometry: " + geometry + "\n      q0_deg: " + q0 + "\n"
             "      local_port: 47532\n      peer_port: 47531\n"
             "  camera:\n    plugin: depth_sensor\n    rate: 10\n    params:\n"
             "      scene: " + scene + "\n      geometry: " + geometry + "\n      q0_deg: " + q0 + "\n"
             "      position: [0.45, -0.55, 0.05]\n      look_at: [-0.12, 0.22, -0.30]\n"
             "      width: 160\n      height: 120\n      fov_deg: 60\n"
             "  fusion:\n    plugin: octomap_fusion\n    trigger: [cloud]\n    params:\n"
             "      resolution: " + std::to_string(kRes) + "\n      geometry: " + geometry + "\n"
             "  monitor:\n    plugin: distance_monitor\n    trigger: [joint_state]\n    params:\n"
             "      geometry: " + geometry + "\n      d_max: 0.2\n      arm_plane: false\n"
             "connections:\n"
             "  - sim.joint_state_truth -> camera.joint_state\n"
             "  - sim.joint_state_truth -> fusion.joint_state\n"
             "  - sim.joint_state_truth -> monitor.joint_state\n"
             "  - camera.points -> fusion.cloud\n"
             "  - fusion.map -> monitor.map\n");
  return path;
}

TEST(PerceptionInTheSimulator, PanelReportedWithinTwoFramesAndNeverOverstated) {
  dds::Participant participant(32, dds::loopback_config_xml());
  Endpoint<msg::PointCloud> clouds(participant, "sm/camera/points", false);
  Endpoint<msg::DistanceReport> reports(participant, "sm/monitor/distance", false);
  Endpoint<msg::SimTruth> truths(participant, "sm/sim/truth", false);
  const std::string graph = graph_file();
  std::atomic<bool> done{false};
  std::thread runner([&] {
    const auto r = run_process("SELFMOTION_DOMAIN=32 " + kCli + " run " + graph + " --duration 8", 90);
    EXPECT_EQ(r.exit_code, 0) << r.out;
    done = true;
  });

  int clouds_seen = 0, clouds_before_panel = -1, compared = 0;
  double truth = NAN, worst_above = -1e9, worst_below = -1e9;
  std::uint64_t reports_seen = 0;
  while (!done) {
    clouds_seen += clouds.take_each([](const msg::PointCloud&) {});
    truths.take_each([&](const msg::SimTruth& t) { truth = t.min_distance; });
    reports.take_each([&](const msg::DistanceReport& r) {
      ++reports_seen;
      if (r.count == 0) return;
      if (clouds_before_panel < 0) clouds_before_panel = clouds_seen;
      // Once the map has settled (three frames), against the simulator's truth.
      if (clouds_seen < 3 || !std::isfinite(truth)) return;
      worst_above = std::max(worst_above, r.min_distance - truth);
      worst_below = std::max(worst_below, truth - r.min_distance);
      ++compared;
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  runner.join();
  std::printf("clouds %d, reports %llu, first panel witness after %d clouds; true distance %.4f m;\n"
              "reported minus true: at most %+.2f mm above, at most %.2f mm below, over %d reports\n",
              clouds_seen, static_cast<unsigned long long>(reports_seen), clouds_before_panel, truth,
              1e3 * worst_above, 1e3 * worst_below, compared);
  ASSERT_GE(clouds_seen, 20);
  ASSERT_GT(compared, 1000);
  EXPECT_GE(clouds_before_panel, 1);
  EXPECT_LE(clouds_before_panel, 2) << "the panel took more than 2 camera frames to reach the report";
  EXPECT_LE(worst_above, 1e-3) << "the monitor overstated the distance";
  EXPECT_LE(worst_below, std::sqrt(3.0) * kRes) << "more than one voxel diagonal below the truth";
  std::remove(graph.c_str());
}

}  // namespace
