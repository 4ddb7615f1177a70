// A controller whose joint state stops (its source's process ends) must command a safe hold and
// report it, instead of holding on to its last torques. Two processes split by --host, as a real
// deployment would lose a host.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "support/process.hpp"

namespace {

using nlohmann::json;
using selfmotion::testing::read_file;
using selfmotion::testing::run_process;
using selfmotion::testing::write_file;

TEST(ControllerStaleInput, LostJointStateGivesASafeHold) {
  const std::string cli = std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion";
  const std::string graph = "/tmp/selfmotion_stale_input.yaml";
  write_file(graph, std::string("graph: stale_input\nhosts: {src: {}, ctl: {}}\nnodes:\n"
                                "  ping: {plugin: ping, host: src, rate: 1000, params: {amplitude: 0.0}}\n"
                                "  controller:\n    plugin: controller\n    host: ctl\n    trigger: [joint_state]\n"
                                "    timeout_ms: 20\n    params: {urdf: ") +
                        SELFMOTION_SOURCE_DIR + "/configs/robots/hit_arm.urdf, law: joint_trajectory}\n"
                        "    laws: {joint_trajectory: {}}\nconnections:\n  - ping.out -> controller.joint_state\n");
  const std::string env = "SELFMOTION_DOMAIN=72 ";
  const std::string statuses = "/tmp/selfmotion_stale_status.jsonl";
  const std::string commands = "/tmp/selfmotion_stale_command.jsonl";
  std::thread controller([&] {
    const auto r = run_process(env + cli + " run " + graph + " --host ctl --duration 5 --log-level warn 2>&1", 60);
    EXPECT_EQ(r.exit_code, 0) << r.out;
  });
  std::thread watch_status([&] { run_process(env + cli + " echo sm/controller/status --timeout 5 > " + statuses, 60); });
  std::thread watch_command([&] { run_process(env + cli + " echo sm/controller/command --timeout 5 > " + commands, 60); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto source = run_process(env + cli + " run " + graph + " --host src --duration 2 --log-level warn 2>&1", 60);
  EXPECT_EQ(source.exit_code, 0) << source.out;
  controller.join();
  watch_status.join();
  watch_command.join();

  // Normal operation while the source runs, then holds only.
  std::istringstream s(read_file(statuses));
  std::string line;
  int normal = 0, hold_after = 0, normal_after_hold = 0;
  bool held = false;
  while (std::getline(s, line)) {
    if (line.empty()) continue;
    const int mode = json::parse(line)["mode"].get<int>();
    if (mode == 5) {
      held = true;
      ++hold_after;
    } else if (!held) {
      ++normal;
    } else {
      ++normal_after_hold;
    }
  }
  EXPECT_GT(normal, 500) << "the controller ran while its joint state came";
  EXPECT_GT(hold_after, 10) << "safe hold reported once the joint state stopped";
  EXPECT_EQ(normal_after_hold, 0);
  // The last commands are holds (mode 0), not torques.
  std::istringstream c(read_file(commands));
  std::string last;
  while (std::getline(c, line)) {
    if (!line.empty()) last = line;
  }
  ASSERT_FALSE(last.empty());
  EXPECT_EQ(json::parse(last)["mode"].get<int>(), 0) << last;
}

}  // namespace
