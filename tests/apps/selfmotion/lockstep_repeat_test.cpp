// Lockstep covers the whole loop, perception and planning included: the map-only graph
// (configs/solar_panel_map_only.yaml: two cameras, fusion, the monitor on the map alone) and the
// fallback graph (configs/in_plane_obstacle.yaml: the controller stalls, the OMPL planner plans,
// the trajectory follows the path) each run twice, the second time beside two threads that keep
// both of CI's cores busy, and give the same summary figures and the same recorded rows. The
// oracle is the first run; what may differ is listed: wall-clock figures, and the cycles the
// loop ran between the task's verdict and the graph's stop (the recordings are then one the
// other's prefix).
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "support/process.hpp"

namespace {

using nlohmann::json;
using selfmotion::testing::read_file;
using selfmotion::testing::run_process;

struct GraphRun {
  int exit_code = -1;
  std::string out, dir;
  json summary;
};

GraphRun run_graph(const std::string& graph, const std::string& name) {
  GraphRun r;
  r.dir = std::string(SELFMOTION_BINARY_DIR) + "/test_out/lockstep_repeat_" + name;
  std::filesystem::remove_all(r.dir);
  std::filesystem::create_directories(r.dir);
  const auto p = run_process("SELFMOTION_DOMAIN=181 " + std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion run " +
                                 SELFMOTION_SOURCE_DIR + "/configs/" + graph + " --summary " + r.dir +
                                 "/summary.json --set recorder.output_dir=" + r.dir +
                                 "/recording --set sim.local_port=47641 --set sim.peer_port=47640"
                                 " --set driver.local_port=47640 --set driver.peer_port=47641 --log-level warn",
                             600);
  r.exit_code = p.exit_code;
  r.out = p.out;
  const std::string text = read_file(r.dir + "/summary.json");
  if (!text.empty()) r.summary = json::parse(text);
  return r;
}

// Keys that are not the run's figures: wall clock, and counts of every cycle the loop ran,
// which go on after the verdict until the graph has stopped.
bool machine_dependent(const std::string& key) {
  static const std::set<std::string> kCounts = {"nodes",          "duration_s",       "driver.cycles",
                                                "driver.frames_accepted", "driver.operating_cycles", "sim.commands",
                                                "sim.steps",      "sim.torque_frames", "fusion.clouds_fused",
                                                "controller.frames_used"};
  return kCounts.count(key) > 0 || key.find("step_time") != std::string::npos ||
         key.find("wait_max_ms") != std::string::npos || key.find("wait_total_ms") != std::string::npos ||
         key.find("solve_ms") != std::string::npos;
}

std::vector<std::string> lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// Runs `graph` idle, then beside two busy threads; both must end done, with the same figures.
std::pair<GraphRun, GraphRun> run_idle_and_loaded(const std::string& graph, const std::string& name) {
  GraphRun idle = run_graph(graph, name + "_idle");
  std::atomic<bool> done{false};
  std::vector<std::thread> hogs;
  for (int i = 0; i < 2; ++i)
    hogs.emplace_back([&done] {
      volatile std::uint64_t x = 0;
      while (!done.load(std::memory_order_relaxed)) x = x + 1;
    });
  GraphRun loaded = run_graph(graph, name + "_loaded");
  done = true;
  for (auto& h : hogs) h.join();
  return {std::move(idle), std::move(loaded)};
}

void expect_the_same_run(const GraphRun& idle, const GraphRun& loaded) {
  ASSERT_EQ(idle.exit_code, 0) << idle.out;
  ASSERT_TRUE(idle.summary.is_object()) << idle.out;
  ASSERT_EQ(loaded.exit_code, 0) << loaded.out;
  ASSERT_TRUE(loaded.summary.is_object()) << loaded.out;
  // Every cloud fused in both: none lost, none dropped for want of its pose.
  for (const GraphRun* r : {&idle, &loaded}) {
    EXPECT_EQ(r->summary["outcome"], "done");
    EXPECT_EQ(r->summary["fusion.clouds_lost"], 0);
    EXPECT_EQ(r->summary["fusion.clouds_dropped_no_pose"], 0);
    EXPECT_EQ(r->summary["recorder.cycle_gaps"], 0);  // the recording is whole
  }
  int compared = 0;
  for (const auto& [key, value] : idle.summary.items()) {
    if (machine_dependent(key)) continue;
    ASSERT_TRUE(loaded.summary.contains(key)) << key;
    EXPECT_EQ(loaded.summary[key], value) << key;
    ++compared;
  }
  EXPECT_GT(compared, 40);
  EXPECT_EQ(idle.summary.size(), loaded.summary.size());

  for (const char* file : {"joint_state", "command", "reference", "distance", "status", "truth"}) {
    const auto a = lines(idle.dir + "/recording/" + file + ".csv");
    const auto b = lines(loaded.dir + "/recording/" + file + ".csv");
    ASSERT_GE(std::min(a.size(), b.size()), 12000u) << file;  // 12 s at 1 kHz and the header
    std::size_t same = 0;
    while (same < std::min(a.size(), b.size()) && a[same] == b[same]) ++same;
    EXPECT_EQ(same, std::min(a.size(), b.size())) << file << ": first difference in line " << same + 1 << ":\n"
                                                   << a[same] << "\n"
                                                   << b[same];
  }
}

TEST(LockstepRepeat, TheMapOnlyRunRepeatsOnALoadedMachine) {
  const auto [idle, loaded] = run_idle_and_loaded("solar_panel_map_only.yaml", "map_only");
  expect_the_same_run(idle, loaded);
  // In simulated time a frame reaches the controller exactly the monitor's map_latency_ms (100 ms)
  // after it was taken: the cycle that first uses a scan is the one whose t - L is its stamp.
  for (const GraphRun* r : {&idle, &loaded}) {
    EXPECT_GT(r->summary.value("controller.frames_used", 0), 100);  // 12 s of two cameras at 10 Hz
    EXPECT_EQ(r->summary.value("controller.frame_latency_p50_ms", 0.0), 100.0);
    EXPECT_EQ(r->summary.value("controller.frame_latency_max_ms", 0.0), 100.0);
  }
}

// The planner plans at the same cycle, from the same state and map, the same path (seeded OMPL,
// a count of iterations instead of a time budget), due at the same simulated time.
TEST(LockstepRepeat, TheFallbackPlanRepeatsOnALoadedMachine) {
  const auto [idle, loaded] = run_idle_and_loaded("in_plane_obstacle.yaml", "in_plane");
  expect_the_same_run(idle, loaded);
  for (const GraphRun* r : {&idle, &loaded}) {
    EXPECT_EQ(r->summary["planner.solved"], 1) << r->out;
    EXPECT_EQ(r->summary["planner.statuses_lost"], 0);
    EXPECT_EQ(r->summary["task_done"], true);
  }
}

}  // namespace
