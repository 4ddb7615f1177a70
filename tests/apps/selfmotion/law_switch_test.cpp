// A runtime switch from inverse_dynamics to nullspace_avoidance in the middle of the paper's
// task, requested over DDS with `selfmotion switch`: the torque command may not step by more
// than 1 % of a joint's effort limit from one cycle to the next around the switch.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "support/process.hpp"

namespace {

using selfmotion::testing::run_process;

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
};

Table read_csv(const std::string& path) {
  Table t;
  std::ifstream f(path);
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream ss(l);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    return cells;
  };
  if (std::getline(f, line)) t.header = split(line);
  while (std::getline(f, line)) t.rows.push_back(split(line));
  return t;
}

TEST(LawSwitch, InverseDynamicsToNullspaceAvoidanceIsBumpless) {
  const std::string cli = std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion";
  // Under the build tree: a folder in /tmp would be shared with every other checkout's run.
  const std::string out = std::string(SELFMOTION_BINARY_DIR) + "/test_out/law_switch";
  std::filesystem::remove_all(out);
  // Ports of its own; and a slow task (60 s instead of 6 s), so that however late the switch
  // comes on a loaded machine, it comes mid-motion and long before the elbow reaches the panel.
  const std::string ports =
      " --set sim.local_port=47312 --set sim.peer_port=47311 --set driver.local_port=47311 --set driver.peer_port=47312"
      " --set trajectory.durations=[60.0] --set task.max_duration_s=12";
  std::thread run([&] {
    const auto r = run_process("SELFMOTION_DOMAIN=71 " + cli + " run " + SELFMOTION_SOURCE_DIR +
                                   "/configs/solar_panel.yaml --set controller.law=inverse_dynamics --set "
                                   "recorder.output_dir=" + out + ports + " --log-level warn 2>&1",
                               240);
    EXPECT_EQ(r.exit_code, 0) << r.out;
  });
  // Switch once the task is moving (t >= 3 s of simulated time, before the elbow reaches the
  // panel): `selfmotion echo` ends after 3000 of the controller's statuses (one per simulated
  // millisecond), which is the event the switch waits for, however slow the machine.
  const auto watched = run_process("SELFMOTION_DOMAIN=71 " + cli +
                                       " echo sm/controller/status --type selfmotion::msgs::ControllerStatus --count 3000"
                                       " --timeout 200 > /dev/null",
                                   220);
  EXPECT_EQ(watched.exit_code, 0) << watched.out;
  const auto sw = run_process("SELFMOTION_DOMAIN=71 " + cli + " switch controller nullspace_avoidance --timeout 20 2>&1", 60);
  run.join();
  ASSERT_EQ(sw.exit_code, 0) << sw.out;

  const Table status = read_csv(out + "/status.csv");
  const Table command = read_csv(out + "/command.csv");
  const int law = status.column("law");
  ASSERT_GE(law, 0);
  std::size_t switch_row = 0;
  for (std::size_t i = 1; i < status.rows.size(); ++i) {
    if (status.rows[i][law] == "nullspace_avoidance" && status.rows[i - 1][law] == "inverse_dynamics") switch_row = i;
  }
  ASSERT_GT(switch_row, 0u) << "no switch recorded";
  // The status's diagnostics keep their columns across the switch: the union of both laws'
  // (inverse_dynamics declares psi; nullspace_avoidance psi, x_N, f_N, Q). A value the active law
  // does not compute is nan: x_N before the switch; psi is computed by both.
  const int psi = status.column("psi"), x_N = status.column("x_N"), Q = status.column("Q");
  ASSERT_GE(psi, 0);
  ASSERT_GE(x_N, 0);
  ASSERT_GE(Q, 0);
  auto value = [&](std::size_t row, int column) { return std::stod(status.rows[row][static_cast<std::size_t>(column)]); };
  const int mode = status.column("mode");
  std::size_t first = 0;  // the first cycle the law ran (a safe hold carries no diagnostics)
  while (first < switch_row && status.rows[first][static_cast<std::size_t>(mode)] == "5") ++first;
  for (std::size_t i : {first, switch_row - 1}) {
    EXPECT_TRUE(std::isfinite(value(i, psi))) << "row " << i;
    EXPECT_TRUE(std::isnan(value(i, x_N))) << "row " << i << ": inverse_dynamics has no x_N";
  }
  for (std::size_t i : {switch_row, status.rows.size() - 1}) {
    EXPECT_TRUE(std::isfinite(value(i, psi))) << "row " << i;
    EXPECT_TRUE(std::isfinite(value(i, x_N))) << "row " << i;
    EXPECT_TRUE(std::isfinite(value(i, Q))) << "row " << i;
  }
  // Effort limits from the robot description, through the CLI.
  const auto robot = run_process(cli + " robot " + SELFMOTION_SOURCE_DIR + "/configs/robots/hit_arm.urdf --json", 30);
  const auto joints = nlohmann::json::parse(robot.out)["joints"];
  double effort[7];
  for (int j = 0; j < 7; ++j) effort[j] = joints[static_cast<std::size_t>(j)]["effort"].get<double>();
  int tau[7];
  for (int j = 0; j < 7; ++j) tau[j] = command.column("tau" + std::to_string(j));
  // The command rows carry the same cycles as the status rows (both once per computed cycle).
  // The window: 20 cycles before the switch to 30 after the 20 ms cross-fade.
  const std::size_t from = switch_row > 20 ? switch_row - 20 : 1;
  const std::size_t to = std::min(command.rows.size(), switch_row + 50);
  double worst_ratio = 0;
  for (std::size_t i = from; i < to; ++i) {
    for (int j = 0; j < 7; ++j) {
      const double step = std::abs(std::stod(command.rows[i][tau[j]]) - std::stod(command.rows[i - 1][tau[j]]));
      worst_ratio = std::max(worst_ratio, step / effort[j]);
    }
  }
  EXPECT_LT(worst_ratio, 0.01) << "largest torque step around the switch: " << worst_ratio * 100 << " % of the effort limit";
  std::printf("switch at status row %zu; largest torque step %.4f %% of the effort limit\n", switch_row, worst_ratio * 100);
}

}  // namespace
