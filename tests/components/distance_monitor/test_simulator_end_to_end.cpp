// The perception chain in the simulator, through the real CLI (DDS domain 32): the arm simulator
// (MuJoCo, the paper's solar-panel scene, the arm holding its start pose), the simulated depth
// camera, octomap_fusion and distance_monitor; the paper's panel, and the panel with a ball by
// the wrist. Checks against the simulator's ground truth: the obstacles are in the distance
// report once the first or second map has come (counted in maps, not in camera frames: how many
// frames a loaded machine's fusion lags is a real-time figure, for a benchmark), every witness
// lies on a real obstacle, and the
// reported minimum is never more than 1 mm above the true distance nor more than one voxel
// diagonal below it (AVOIDANCE.md §5).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "selfmotion/runtime/dds.hpp"
#include "selfmotion/runtime/messages.hpp"
#include "selfmotion/testing/test_context.hpp"
#include "selfmotion/scene/scene.hpp"
#include "support/process.hpp"

namespace {

using namespace selfmotion;

// The test's readers of the graph's topics, as deep as this test always had them.
template <class T>
struct Endpoint : selfmotion::testing::Endpoint<T> {
  Endpoint(dds::Participant& p, const std::string& topic, bool writer)
      : selfmotion::testing::Endpoint<T>(p, topic, writer, 1000) {}
};
using selfmotion::testing::run_process;
using selfmotion::testing::write_file;

const std::string kRoot = SELFMOTION_SOURCE_DIR;
const std::string kCli = std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion";
constexpr double kRes = 0.01;

// Distance from p to the surface of a scene box or sphere (0 inside).
double to_obstacle(const selfmotion::scene::Obstacle& o, const Eigen::Vector3d& p) {
  const Eigen::Vector3d local = o.X_WO.inverse() * p;
  if (o.shape == selfmotion::scene::Shape::kSphere) return std::max(0.0, local.norm() - o.radius);
  const Eigen::Vector3d h = 0.5 * o.box_size;
  return (local.cwiseAbs() - h).cwiseMax(0.0).norm();
}

// The paper's panel and a ball 6 cm beside the wrist, on the camera's side.
std::string panel_and_ball_scene() {
  const std::string path = "/tmp/selfmotion_perception_ball_" + std::to_string(getpid()) + ".yaml";
  write_file(path, "scene: panel_and_ball\nrobot: {urdf: " + kRoot + "/configs/robots/hit_arm.urdf}\nobstacles:\n"
                   "  - {name: panel, id: 1, type: box, size: [0.40, 0.40, 0.01], position: [-0.1425, 0.2468, -0.200],"
                   " normal: [-0.5, 0.866, 0]}\n"
                   "  - {name: ball, id: 2, type: sphere, radius: 0.05, position: [0.336, 0.062, -0.43]}\n");
  return path;
}

std::string graph_file(const std::string& scene) {
  const std::string q0 = "[100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3]";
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
             // The self-filter looks up the pose at each cloud's stamp: keep every 1 kHz state
             // between two 10 Hz clouds, as configs/solar_panel.yaml does.
             "  - {from: sim.joint_state_truth, to: fusion.joint_state, qos: {depth: 2000}}\n"
             "  - sim.joint_state_truth -> monitor.joint_state\n"
             "  - camera.points -> fusion.cloud\n"
             "  - fusion.map -> monitor.map\n");
  return path;
}

class PerceptionInTheSimulator : public ::testing::TestWithParam<std::string> {};

TEST_P(PerceptionInTheSimulator, ObstacleReportedWithTheFirstMapsAndNeverOverstated) {
  static dds::Participant participant(32, dds::loopback_config_xml());
  Endpoint<msg::PointCloud> clouds(participant, "sm/camera/points", false);
  Endpoint<msg::MapUpdate> maps(participant, "sm/fusion/map", false);
  Endpoint<msg::DistanceReport> reports(participant, "sm/monitor/distance", false);
  Endpoint<msg::SimTruth> truths(participant, "sm/sim/truth", false);
  const std::string scene = GetParam() == "panel" ? kRoot + "/configs/scenes/solar_panel.yaml" : panel_and_ball_scene();
  const std::string graph = graph_file(scene);
  const selfmotion::scene::Scene world = selfmotion::scene::load_scene_file(scene);  // base frame = world here
  std::atomic<bool> done{false};
  std::string run_output;
  std::thread runner([&] {
    const auto r = run_process("SELFMOTION_DOMAIN=32 " + kCli + " run " + graph + " --duration 8", 90);
    EXPECT_EQ(r.exit_code, 0) << r.out;
    run_output = r.out;
    done = true;
  });

  int clouds_seen = 0, clouds_before_witness = -1, compared = 0, most_witnesses = 0;
  int maps_seen = 0, maps_before_witness = -1;
  double farthest_off = 0.0;                        // a witness's obstacle point from every real obstacle
  std::vector<int> witnessed(world.obstacles.size(), 0);
  double truth = NAN, worst_above = -1e9, worst_below = -1e9;
  std::uint64_t reports_seen = 0;
  while (!done) {
    clouds_seen += clouds.take_each([](const msg::PointCloud&) {});
    maps_seen += maps.take_each([](const msg::MapUpdate&) {});
    truths.take_each([&](const msg::SimTruth& t) { truth = t.min_distance; });
    reports.take_each([&](const msg::DistanceReport& r) {
      ++reports_seen;
      if (r.count == 0) return;
      most_witnesses = std::max(most_witnesses, static_cast<int>(r.count));
      for (std::uint32_t i = 0; i < r.count; ++i) {
        const Eigen::Vector3d p(r.witnesses[i].p_B_obstacle);
        double nearest = 1e9;
        for (std::size_t k = 0; k < world.obstacles.size(); ++k) {
          const double d = to_obstacle(world.obstacles[k], p);
          nearest = std::min(nearest, d);
          if (d <= std::sqrt(3.0) * kRes) ++witnessed[k];
        }
        farthest_off = std::max(farthest_off, nearest);
      }
      if (clouds_before_witness < 0) clouds_before_witness = clouds_seen;
      if (maps_before_witness < 0) maps_before_witness = maps_seen;
      // Once the map has settled (three frames), against the simulator's truth.
      if (clouds_seen < 3 || !std::isfinite(truth)) return;
      worst_above = std::max(worst_above, r.min_distance - truth);
      worst_below = std::max(worst_below, truth - r.min_distance);
      ++compared;
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  runner.join();
  std::printf("%s: clouds %d, maps %d, reports %llu, first witness after %d clouds and %d maps, up to %d witnesses (%.1f mm off the nearest\n"
              "real obstacle at most); true distance %.4f m; reported minus true: at most %+.2f mm above, at most\n"
              "%.2f mm below, over %d reports\n",
              GetParam().c_str(), clouds_seen, maps_seen, static_cast<unsigned long long>(reports_seen), clouds_before_witness,
              maps_before_witness,
              most_witnesses, 1e3 * farthest_off, truth, 1e3 * worst_above, 1e3 * worst_below, compared);
  ASSERT_GE(clouds_seen, 20);
  ASSERT_GT(compared, 1000);
  EXPECT_GE(clouds_before_witness, 1);
  // The report follows the map: the witness comes with the first map (it holds the obstacle),
  // or with the second when the monitor's snapshot of the first was still being built. The
  // test's reader may see a map a little after the monitor did: one more is allowed for that.
  EXPECT_GE(maps_before_witness, 0);
  EXPECT_LE(maps_before_witness, 3) << "the obstacle reached the report only after " << maps_before_witness
                                    << " maps; the run:\n" << run_output;
  // Every witness lies on a real obstacle (no residue of the arm), and every obstacle is seen.
  EXPECT_LE(farthest_off, std::sqrt(3.0) * kRes) << "a witness off every real obstacle";
  for (std::size_t k = 0; k < world.obstacles.size(); ++k)
    EXPECT_GT(witnessed[k], 1000) << world.obstacles[k].name << " never witnessed";
  EXPECT_LE(worst_above, 1e-3) << "the monitor overstated the distance";
  EXPECT_LE(worst_below, std::sqrt(3.0) * kRes) << "more than one voxel diagonal below the truth";
  std::remove(graph.c_str());
  if (GetParam() != "panel") std::remove(scene.c_str());
}

INSTANTIATE_TEST_SUITE_P(Scenes, PerceptionInTheSimulator, ::testing::Values("panel", "panel_and_ball"));

}  // namespace
