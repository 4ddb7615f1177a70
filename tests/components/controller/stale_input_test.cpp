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
using selfmotion::testing::ProcessResult;
using selfmotion::testing::read_file;
using selfmotion::testing::Spawned;
using selfmotion::testing::spawn_process;
using selfmotion::testing::stop_process;
using selfmotion::testing::write_file;

TEST(ControllerStaleInput, LostJointStateGivesASafeHold) {
  // Staleness at 250 ms (timeout 300 ms), not the 5 ms default: a loaded machine can hold the
  // source's 1 kHz ping back for tens of ms, and a hold in mid-run is not what is tested here.
  const std::string cli = std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion";
  const std::string graph = "/tmp/selfmotion_stale_input.yaml";
  write_file(graph, std::string("graph: stale_input\nhosts: {src: {}, ctl: {}}\nnodes:\n"
                                "  ping: {plugin: ping, host: src, rate: 1000, params: {amplitude: 0.0}}\n"
                                "  controller:\n    plugin: controller\n    host: ctl\n    trigger: [joint_state]\n"
                                "    timeout_ms: 300\n    params: {urdf: ") +
                        SELFMOTION_SOURCE_DIR + "/configs/robots/hit_arm.urdf, law: joint_trajectory, stale_state_ms: 250}\n"
                        "    laws: {joint_trajectory: {}}\nconnections:\n  - ping.out -> controller.joint_state\n");
  const std::string env = "SELFMOTION_DOMAIN=72 ";
  const std::string statuses = "/tmp/selfmotion_stale_status.jsonl";
  const std::string commands = "/tmp/selfmotion_stale_command.jsonl";
  std::remove(statuses.c_str());
  // Events, not wall-clock windows: the source runs until the controller has reported 600
  // normal cycles, and everything is stopped once it has reported 20 holds after them.
  auto count_modes = [&](int& normal, int& hold) {
    std::istringstream s(read_file(statuses));
    std::string line;
    normal = hold = 0;
    while (std::getline(s, line)) {
      if (line.empty() || line.back() != '}') continue;  // the last line may be half written
      (json::parse(line)["mode"].get<int>() == 5 ? hold : normal) += 1;
    }
  };
  auto wait_for = [&](auto done) {
    for (int i = 0; i < 4000 && !done(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return done();
  };
  Spawned controller = spawn_process(env + cli + " run " + graph + " --host ctl --log-level warn");
  Spawned watch_status = spawn_process(env + cli + " echo sm/controller/status > " + statuses);
  Spawned watch_command = spawn_process(env + cli + " echo sm/controller/command > " + commands);
  Spawned source = spawn_process(env + cli + " run " + graph + " --host src --log-level warn");
  int normal_seen = 0, hold_seen = 0;
  EXPECT_TRUE(wait_for([&] {
    count_modes(normal_seen, hold_seen);
    return normal_seen > 600;
  })) << "the controller never ran on its joint state";
  const ProcessResult src = stop_process(source);
  EXPECT_EQ(src.exit_code, 0) << src.out;
  EXPECT_TRUE(wait_for([&] {
    count_modes(normal_seen, hold_seen);
    return hold_seen > 20;
  })) << "no safe hold reported once the joint state stopped";
  const ProcessResult ctl = stop_process(controller);
  EXPECT_EQ(ctl.exit_code, 0) << ctl.out;
  stop_process(watch_status);
  stop_process(watch_command);

  // Normal operation while the source runs, then holds only.
  std::istringstream s(read_file(statuses));
  std::string line;
  int normal = 0, hold_after = 0, normal_after_hold = 0;
  bool held = false;
  while (std::getline(s, line)) {
    if (line.empty() || line.back() != '}') continue;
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
  EXPECT_GT(normal, 600) << "the controller ran while its joint state came";
  EXPECT_GT(hold_after, 20) << "safe hold reported once the joint state stopped";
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
