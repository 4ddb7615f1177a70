// configs/in_plane_obstacle.yaml end to end, in lockstep, run by the CLI: the simulator's truth
// is the oracle. With the fallback: no contact, the true distance never below d_lim, the goal
// pose reached to 1 mm, one solved plan. Without it (planner.enabled=false, shortened): the task
// stalls where self-motion left it, and nothing collides either.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "support/process.hpp"

namespace {

using nlohmann::json;
using selfmotion::testing::read_file;
using selfmotion::testing::run_process;

json run(const std::string& name, int domain, int port, const std::string& extra) {
  const std::string out = std::string(SELFMOTION_BINARY_DIR) + "/test_out/fallback_planner_" + name;
  const std::string ports = " --set sim.local_port=" + std::to_string(port + 1) + " --set sim.peer_port=" +
                            std::to_string(port) + " --set driver.local_port=" + std::to_string(port) +
                            " --set driver.peer_port=" + std::to_string(port + 1);
  const auto r = run_process("mkdir -p " + out + " && SELFMOTION_DOMAIN=" + std::to_string(domain) + " " +
                                 SELFMOTION_BINARY_DIR + "/bin/selfmotion run " + SELFMOTION_SOURCE_DIR +
                                 "/configs/in_plane_obstacle.yaml --summary " + out + "/summary.json" + ports +
                                 " --set recorder.output_dir=" + out + "/recording" + extra,
                             200);
  EXPECT_EQ(r.exit_code, 0) << r.out.substr(r.out.size() > 6000 ? r.out.size() - 6000 : 0);
  return json::parse(read_file(out + "/summary.json"));
}

TEST(InPlaneObstacle, FallbackPlanReachesTheGoalWithoutCollision) {
  const json s = run("fallback", 104, 47504, " --set task.settle_s=2.0");
  std::printf("min_distance %.2f mm, final_ee_error %.4f mm, plans %lld, solved %lld, solve %.1f ms, path %.2f s\n",
              s["min_distance_m"].get<double>() * 1e3, s["final_ee_error_m"].get<double>() * 1e3,
              static_cast<long long>(s["planner.plans"].get<std::int64_t>()),
              static_cast<long long>(s["planner.solved"].get<std::int64_t>()), s["planner.last_solve_ms"].get<double>(),
              s["planner.last_path_duration_s"].get<double>());
  EXPECT_FALSE(s["collided"].get<bool>());
  EXPECT_GE(s["min_distance_m"].get<double>(), 0.01);
  EXPECT_LE(s["final_ee_error_m"].get<double>(), 0.001);
  EXPECT_TRUE(s["task_done"].get<bool>());
  EXPECT_FALSE(s["stalled"].get<bool>());
  EXPECT_GE(s["planner.solved"].get<std::int64_t>(), 1);
  EXPECT_EQ(s["planner.last_status"].get<std::string>(), "solved");
}

TEST(InPlaneObstacle, WithoutTheFallbackTheTaskStallsAndNothingCollides) {
  const json s = run("no_fallback", 105, 47506, " --set planner.enabled=false --set task.max_duration_s=10.0");
  std::printf("min_distance %.2f mm, fallback_requested_cycles %lld\n", s["min_distance_m"].get<double>() * 1e3,
              static_cast<long long>(s["fallback_requested_cycles"].get<std::int64_t>()));
  EXPECT_TRUE(s["stalled"].get<bool>());
  EXPECT_FALSE(s["task_done"].get<bool>());
  EXPECT_FALSE(s["collided"].get<bool>());
  EXPECT_GT(s["fallback_requested_cycles"].get<std::int64_t>(), 0);
  EXPECT_EQ(s["planner.plans"].get<std::int64_t>(), 0);
}

}  // namespace
