// configs/in_plane_obstacle.yaml end to end, in lockstep, run by the CLI: the simulator's truth
// is the oracle. With the fallback: no contact, the true distance never below d_lim, the goal
// pose reached to 1 mm, one solved plan. Without it (planner.enabled=false, shortened): the task
// stalls where self-motion left it, and nothing collides either.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/process.hpp"

namespace {

using nlohmann::json;
using selfmotion::testing::read_file;
using selfmotion::testing::run_process;

// One recorded CSV as rows of named columns.
std::vector<std::map<std::string, std::string>> read_csv(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  std::vector<std::string> names;
  std::vector<std::map<std::string, std::string>> rows;
  auto split = [](const std::string& l) {
    std::vector<std::string> v;
    std::stringstream ss(l);
    for (std::string c; std::getline(ss, c, ',');) v.push_back(c);
    return v;
  };
  if (std::getline(f, line)) names = split(line);
  while (std::getline(f, line)) {
    const auto v = split(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < v.size() && i < names.size(); ++i) row[names[i]] = v[i];
    rows.push_back(std::move(row));
  }
  return rows;
}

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
  EXPECT_EQ(s["outcome"], "done");
  EXPECT_GE(s["planner.solved"].get<std::int64_t>(), 1);
  EXPECT_EQ(s["planner.last_status"].get<std::string>(), "solved");

  // The hand-over in the recording: nullspace_avoidance, joint_trajectory while the path runs,
  // nullspace_avoidance again to the end; the switch back adds no torque step (the blend).
  const std::string rec = std::string(SELFMOTION_BINARY_DIR) + "/test_out/fallback_planner_fallback/recording/";
  const auto status = read_csv(rec + "status.csv");
  ASSERT_GT(status.size(), 1000u);
  std::vector<std::string> laws;
  std::uint64_t back_cycle = 0;
  for (const auto& r : status) {
    if (laws.empty() || laws.back() != r.at("law")) {
      laws.push_back(r.at("law"));
      if (laws.size() == 3) back_cycle = std::stoull(r.at("cycle"));
    }
  }
  EXPECT_EQ(laws, (std::vector<std::string>{"nullspace_avoidance", "joint_trajectory", "nullspace_avoidance"}));
  const auto command = read_csv(rec + "command.csv");
  double step_at_switch = 0, step_after = 0;
  for (std::size_t i = 1; i < command.size(); ++i) {
    const std::uint64_t c = std::stoull(command[i].at("state_cycle"));
    double d = 0;
    for (int j = 0; j < 7; ++j) {
      const std::string k = "tau" + std::to_string(j);
      d = std::max(d, std::abs(std::stod(command[i].at(k)) - std::stod(command[i - 1].at(k))));
    }
    if (c >= back_cycle && c < back_cycle + 25) step_at_switch = std::max(step_at_switch, d);
    if (c >= back_cycle + 25 && c < back_cycle + 1000) step_after = std::max(step_after, d);
  }
  std::printf("switch back at cycle %llu: torque step %.3f N m per cycle (%.3f N m in the second after)\n",
              static_cast<unsigned long long>(back_cycle), step_at_switch, step_after);
  EXPECT_LT(step_at_switch, 5.0);  // 5 N m against effort limits of 100-150 N m
}

TEST(InPlaneObstacle, WithoutTheFallbackTheTaskStallsAndNothingCollides) {
  const json s = run("no_fallback", 105, 47506, " --set planner.enabled=false --set task.max_duration_s=10.0");
  std::printf("min_distance %.2f mm, fallback_requested_cycles %lld\n", s["min_distance_m"].get<double>() * 1e3,
              static_cast<long long>(s["fallback_requested_cycles"].get<std::int64_t>()));
  EXPECT_TRUE(s["stalled"].get<bool>());
  EXPECT_FALSE(s["task_done"].get<bool>());
  EXPECT_EQ(s["outcome"], "stalled");
  EXPECT_FALSE(s["collided"].get<bool>());
  EXPECT_GT(s["fallback_requested_cycles"].get<std::int64_t>(), 0);
  EXPECT_EQ(s["planner.plans"].get<std::int64_t>(), 0);
}

}  // namespace
