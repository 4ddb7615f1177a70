// The driver in graphs run by `selfmotion run` (the real loader, executor and DDS; domain 51),
// against FakeJoints in this process over UDP on 127.0.0.1, with a test controller whose torques
// name the state they were computed from (fixtures/linear_torque.cpp).
#include <gtest/gtest.h>

#include <cstdio>

#include "support/udp_port.hpp"
#include "fake_joints.hpp"
#include "graph_support.hpp"

namespace {

using namespace selfmotion::testing;
using selfmotion::ppseco::JointMode;

constexpr int kDomain = 51;
constexpr std::uint64_t kK = 3;

struct Bus {
  explicit Bus(const FakeJointsOptions& o) : peer(o), driver_port(free_udp_port()) {
    peer.connect(driver_port);
    peer.start();
  }
  std::vector<std::string> sets() const {
    return {"driver.local_port=" + std::to_string(driver_port), "driver.peer_port=" + std::to_string(peer.port())};
  }
  FakeJoints peer;
  std::uint16_t driver_port;
};

// Every torque frame: each joint's torque computed from a state at most `bound` cycles older
// than the frame, and one the joints had reported. Returns the number of torque frames.
std::size_t torques_within(const FakeJoints& peer, std::uint64_t bound) {
  std::size_t frames = 0;
  for (const ReceivedCommand& rc : peer.commands()) {
    if (rc.frame.joints[0].mode != JointMode::torque) continue;
    ++frames;
    for (std::size_t i = 0; i < 7; ++i) {
      const std::uint64_t s = FakeJoints::state_cycle_of_torque(rc.frame.joints[i].torque);
      EXPECT_LE(s, rc.newest_status_sent) << "frame " << rc.frame.cycle;
      EXPECT_LE(rc.frame.cycle - s, bound) << "frame " << rc.frame.cycle << " joint " << i + 1;
    }
  }
  return frames;
}

TEST(PpsecoDriverGraph, RealtimeAt1kHzWithOnePercentDropsKeepsOperatingWithinTheBound) {
  FakeJointsOptions o;
  o.command_drop = 0.01;
  o.status_drop = 0.01;
  o.seed = 21;
  Bus bus(o);
  const GraphRun r = run_graph("fake_joints_realtime.yaml", kDomain, bus.sets(), 3.0, "/tmp/ppseco_driver_graph_rt.json");
  bus.peer.stop();
  ASSERT_EQ(r.process.exit_code, 0) << r.process.out;
  const std::int64_t cycles = summary_int(r.summary, "driver.cycles");
  const std::int64_t operating = summary_int(r.summary, "driver.operating_cycles");
  EXPECT_GT(cycles, 1500) << r.process.out;
  EXPECT_GT(operating, cycles * 9 / 10) << r.process.out;
  EXPECT_EQ(summary_int(r.summary, "driver.fault_cycles"), 0);
  const std::uint64_t drops = bus.peer.commands_dropped() + bus.peer.statuses_dropped();
  EXPECT_GT(drops, 5u);
  // Every dropped frame costs the driver a status timeout, except the drop of its power-down
  // frame at deactivate, or of that frame's answer: the driver does not wait for one.
  const std::uint64_t awaited_drops = drops - bus.peer.drops_of_last_power_down();
  std::printf("drops %llu (commands %llu, statuses %llu; of the power-down frame %llu), status timeouts %lld\n",
              static_cast<unsigned long long>(drops), static_cast<unsigned long long>(bus.peer.commands_dropped()),
              static_cast<unsigned long long>(bus.peer.statuses_dropped()),
              static_cast<unsigned long long>(bus.peer.drops_of_last_power_down()),
              static_cast<long long>(summary_int(r.summary, "driver.status_timeouts")));
  EXPECT_GE(summary_int(r.summary, "driver.status_timeouts"), static_cast<std::int64_t>(awaited_drops));
  EXPECT_GT(torques_within(bus.peer, kK), static_cast<std::size_t>(operating) * 9 / 10);
}

TEST(PpsecoDriverGraph, LockstepRunsOneBusCyclePerControllerAnswer) {
  Bus bus({});
  const GraphRun r = run_graph("fake_joints_lockstep.yaml", kDomain, bus.sets(), 40.0, "/tmp/ppseco_driver_graph_ls.json");
  bus.peer.stop();
  ASSERT_EQ(r.process.exit_code, 0) << r.process.out;
  EXPECT_GE(summary_int(r.summary, "driver.operating_cycles"), 1495) << r.process.out;
  EXPECT_EQ(summary_int(r.summary, "driver.status_timeouts"), 0) << r.process.out;
  EXPECT_EQ(summary_int(r.summary, "driver.command_timeouts"), 0) << r.process.out;
  // The controller stops the graph once it has answered state cycle 1500, so the joints saw the
  // frames up to 1500; whether the driver sent one more before it stopped is a race.
  const auto commands = bus.peer.commands();
  ASSERT_GE(commands.size(), 1500u);
  std::size_t torque_frames = 0;
  for (std::size_t i = 1; i < commands.size(); ++i) {
    ASSERT_EQ(commands[i].frame.cycle, commands[i - 1].frame.cycle + 1);
    if (commands[i].frame.joints[0].mode != JointMode::torque) continue;
    ++torque_frames;
    // In lockstep every torque is computed from the state of the cycle just before.
    for (std::size_t j = 0; j < 7; ++j) {
      ASSERT_EQ(FakeJoints::state_cycle_of_torque(commands[i].frame.joints[j].torque), commands[i].frame.cycle - 1);
    }
  }
  EXPECT_GE(torque_frames, 1495u);
}

TEST(PpsecoDriverGraph, ValidatesAndDescribesThroughTheCli) {
  const auto d = run_process(kCli + " plugins --describe ppseco_driver", 30);
  ASSERT_EQ(d.exit_code, 0) << d.out;
  EXPECT_NE(d.out.find("max_state_age_cycles"), std::string::npos);
  const auto v = run_process("SELFMOTION_PLUGIN_PATH=" + kFixtures + " " + kCli + " validate " + kGraphs +
                                 "fake_joints_lockstep.yaml --set driver.transport=serial",
                             30);
  EXPECT_NE(v.exit_code, 0);
  EXPECT_NE(v.out.find("transport"), std::string::npos) << v.out;
}

}  // namespace
