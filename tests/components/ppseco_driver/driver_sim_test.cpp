// Acceptance of the driver with the colleague's arm_simulator on the other end of the bus (MuJoCo,
// an independent physics engine), in graphs run by `selfmotion run` (domain 52):
//  - gravity compensation from the project's own dynamics holds the simulated arm still: tip
//    drift under 0.1 mm over 5 s (lockstep and realtime), while a 5 % mass mismatch in the plant
//    makes it sag by far more (the measurement sees a wrong model);
//  - a joint of the simulator that falls silent (frozen status) brings the driver to safe hold,
//    naming the joint;
//  - lockstep runs give the same recorded trajectory (a swinging arm), bit for bit, on an idle
//    machine and on one loaded with busy loops;
//  - the in-process link gives the UDP run's trajectory bit for bit, accounts for every injected
//    loss of an answer exactly, and is refused where it cannot work.
// The tip position is the project's forward kinematics of the simulator's true joint angles.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "support/udp_port.hpp"
#include "graph_support.hpp"
#include "selfmotion/arm/data.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/runtime/messages.hpp"

namespace {

using namespace selfmotion;
using namespace selfmotion::testing;

constexpr int kDomain = 52;
constexpr std::uint64_t kFirstTorqueCycle = 501;  // the fixture holds states 1..499
constexpr std::uint64_t kWindowCycles = 5000;     // 5 s at 1 ms
constexpr std::uint64_t kLastCycle = 6000;        // the fixture stops the lockstep graph here

std::vector<std::string> bus_sets(const std::string& out_dir) {
  const std::uint16_t driver_port = free_udp_port();
  std::uint16_t sim_port = free_udp_port();
  while (sim_port == driver_port) sim_port = free_udp_port();
  return {"sim.urdf=" + kHitArm,
          "sim.local_port=" + std::to_string(sim_port),
          "sim.peer_port=" + std::to_string(driver_port),
          "driver.local_port=" + std::to_string(driver_port),
          "driver.peer_port=" + std::to_string(sim_port),
          "truth_recorder.output_dir=" + out_dir + "/truth",
          "state_recorder.output_dir=" + out_dir + "/state"};
}

struct TipTrack {
  std::size_t samples = 0;
  double max_drift_m = 0;  // largest distance of the tip from where it was at the window's start
};

// Tip drift from the simulator's true joint states, over the samples selected by `in_window`
// (given cycle and time_ns), relative to the first selected sample.
template <class F>
TipTrack tip_drift(const Csv& truth, F&& in_window) {
  static const arm::ArmModel model = arm::ArmModel::from_urdf_file(kHitArm);
  arm::ArmData data(model);
  const int c_cycle = truth.column("cycle"), c_time = truth.column("time_ns"), c_q0 = truth.column("q0");
  EXPECT_GE(c_q0, 0);
  TipTrack t;
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  for (const auto& row : truth.rows) {
    const std::uint64_t cycle = std::stoull(row[static_cast<std::size_t>(c_cycle)]);
    const std::int64_t time_ns = std::stoll(row[static_cast<std::size_t>(c_time)]);
    if (!in_window(cycle, time_ns)) continue;
    arm::Vector7 q;
    for (int i = 0; i < 7; ++i) q[i] = std::stod(row[static_cast<std::size_t>(c_q0 + i)]);
    arm::forward_kinematics(model, data, q);
    const Eigen::Vector3d p = data.X_BT.translation();
    if (t.samples++ == 0) p0 = p;
    t.max_drift_m = std::max(t.max_drift_m, (p - p0).norm());
  }
  return t;
}

TipTrack lockstep_drift(const Csv& truth) {
  return tip_drift(truth, [](std::uint64_t c, std::int64_t) {
    return c >= kFirstTorqueCycle && c <= kFirstTorqueCycle + kWindowCycles;
  });
}

GraphRun run_lockstep(const std::string& out_dir, std::vector<std::string> extra = {}) {
  std::filesystem::remove_all(out_dir);
  std::vector<std::string> sets = bus_sets(out_dir);
  sets.insert(sets.end(), extra.begin(), extra.end());
  return run_graph("sim_gravity_lockstep.yaml", kDomain, sets, 50.0, out_dir + "_summary.json", 80);
}

TEST(PpsecoDriverWithSimulator, GravityCompensationHoldsTheArmStillInLockstep) {
  const std::string dir = "/tmp/ppseco_driver_sim_gravity";
  const GraphRun r = run_lockstep(dir);
  ASSERT_EQ(r.process.exit_code, 0) << r.process.out;
  EXPECT_GE(summary_int(r.summary, "driver.operating_cycles"), static_cast<std::int64_t>(kLastCycle - 5));
  EXPECT_EQ(summary_int(r.summary, "driver.safe_hold_cycles"), 0);
  EXPECT_EQ(summary_int(r.summary, "driver.fault_cycles"), 0);
  EXPECT_EQ(summary_int(r.summary, "driver.status_timeouts"), 0);
  const TipTrack t = lockstep_drift(read_csv(dir + "/truth/joint_state.csv"));
  EXPECT_EQ(t.samples, kWindowCycles + 1);
  EXPECT_LT(t.max_drift_m, 1e-4);
  std::printf("lockstep gravity compensation: tip drift %.3g m over %zu cycles\n", t.max_drift_m, t.samples);
}

TEST(PpsecoDriverWithSimulator, AMassMismatchInThePlantMakesTheArmSag) {
  const std::string dir = "/tmp/ppseco_driver_sim_mismatch";
  const GraphRun r = run_lockstep(dir, {"sim.mass_scale=1.05"});
  // The falling arm drives a joint over its velocity limit: the joint latches the fault, the
  // driver brakes and the run ends faulted (exit 1), the fault named in the summary.
  EXPECT_EQ(r.process.exit_code, 1) << r.process.out;
  EXPECT_EQ(r.summary.value("outcome", std::string()), "faulted") << r.process.out;
  const std::string fault = r.summary.value("fault", std::string());
  EXPECT_NE(fault.find("faulted: velocity_limit (fault bits 0x08) at cycle "), std::string::npos) << fault;
  EXPECT_EQ(r.summary.value("driver.fault_bits", std::string()), "velocity_limit");
  EXPECT_GT(summary_int(r.summary, "driver.fault_cycle"), static_cast<std::int64_t>(kFirstTorqueCycle + 500));
  const TipTrack t = tip_drift(read_csv(dir + "/truth/joint_state.csv"), [](std::uint64_t c, std::int64_t) {
    return c >= kFirstTorqueCycle && c <= kFirstTorqueCycle + 500;
  });
  EXPECT_GT(t.max_drift_m, 1e-2);  // 5 % too little gravity compensation: the arm falls
  std::printf("with 5 %% more mass: tip moved %.3g m in 0.5 s; then %s\n", t.max_drift_m, fault.c_str());
}

TEST(PpsecoDriverWithSimulator, AJointOfTheSimulatorFallingSilentLeadsToSafeHoldAndIsNamed) {
  const std::string dir = "/tmp/ppseco_driver_sim_silent";
  const GraphRun r = run_lockstep(dir, {"sim.silent_joint=3", "sim.silent_after_cycles=1000", "sim.silent_mode=frozen",
                                        "controller.stop_after_cycles=2000"});
  ASSERT_EQ(r.process.exit_code, 0) << r.process.out;
  EXPECT_EQ(r.summary.value("driver.final_state", std::string()), "safe_hold") << r.process.out;
  EXPECT_GT(summary_int(r.summary, "driver.safe_hold_cycles"), 900);
  EXPECT_EQ(summary_int(r.summary, "driver.fault_cycles"), 0);
  EXPECT_EQ(summary_int(r.summary, "driver.rejected_commands"), 0);
  EXPECT_NE(r.process.out.find("joint 3 silent"), std::string::npos) << r.process.out;
  // The published states mark joint 3, and only joint 3, as stale.
  const Csv state = read_csv(dir + "/state/joint_state.csv");
  const auto& last = state.rows.back();
  for (int i = 0; i < 7; ++i) {
    const auto bits = std::stoul(last[static_cast<std::size_t>(state.column("status" + std::to_string(i)))]);
    EXPECT_EQ((bits & selfmotion_msgs_kJointStatusStale) != 0, i == 2) << "joint " << i + 1;
  }
}

TEST(PpsecoDriverWithSimulator, GravityCompensationHoldsTheArmStillInRealtime) {
  const std::string dir = "/tmp/ppseco_driver_sim_gravity_rt";
  std::filesystem::remove_all(dir);
  // A shared test machine is no real-time system. A stall longer than K cycles makes the driver
  // hold (rightly), and the hold's transient leaves the arm a small velocity that pure gravity
  // compensation, which has no damping, never takes out again: a few mm over 5 s. So here K, the
  // joints' watchdog and the link-loss bound ride out stalls of 20-50 ms instead of 3-5 (for an
  // arm at rest a 20 ms old state is as good as a new one); the state bound has its own tests.
  std::vector<std::string> sets = bus_sets(dir);
  sets.insert(sets.end(), {"driver.max_state_age_cycles=20", "driver.command_timeout_cycles=20",
                           "driver.watchdog_cycles=50", "driver.link_loss_cycles=100"});
  const GraphRun r = run_graph("sim_gravity_realtime.yaml", kDomain, sets, 6.5, dir + "_summary.json", 60);
  ASSERT_EQ(r.process.exit_code, 0) << r.process.out;
  EXPECT_EQ(summary_int(r.summary, "driver.fault_cycles"), 0) << r.process.out;
  const Csv truth = read_csv(dir + "/truth/joint_state.csv");
  // The simulator stamps its samples with the host cycle it last heard and CLOCK_MONOTONIC.
  std::int64_t t0 = -1;
  for (const auto& row : truth.rows) {
    if (std::stoull(row[static_cast<std::size_t>(truth.column("cycle"))]) >= kFirstTorqueCycle) {
      t0 = std::stoll(row[static_cast<std::size_t>(truth.column("time_ns"))]);
      break;
    }
  }
  ASSERT_GE(t0, 0);
  const TipTrack t = tip_drift(truth, [&](std::uint64_t, std::int64_t time_ns) {
    return time_ns >= t0 && time_ns <= t0 + 5'000'000'000;
  });
  EXPECT_GT(t.samples, 4500u) << "the simulator ran behind";
  EXPECT_LT(t.max_drift_m, 1e-4);
  std::printf("realtime gravity compensation: tip drift %.3g m over %zu samples (5 s); %lld operating, "
              "%lld safe-hold cycles, %lld status timeouts\n",
              t.max_drift_m, t.samples, static_cast<long long>(summary_int(r.summary, "driver.operating_cycles")),
              static_cast<long long>(summary_int(r.summary, "driver.safe_hold_cycles")),
              static_cast<long long>(summary_int(r.summary, "driver.status_timeouts")));
}

// Busy loops in child processes, one more than there are cores, until destroyed.
class CpuHog {
 public:
  explicit CpuHog(int processes) {
    for (int i = 0; i < processes; ++i) {
      const pid_t pid = fork();
      if (pid == 0) {
        volatile std::uint64_t x = 0;
        for (;;) x = x + 1;
      }
      pids_.push_back(pid);
    }
  }
  ~CpuHog() {
    for (pid_t pid : pids_) kill(pid, SIGKILL);
    for (pid_t pid : pids_) waitpid(pid, nullptr, 0);
  }

 private:
  std::vector<pid_t> pids_;
};

// 1500 cycles (1.5 s): 500 of hold, then gravity compensation of a plant 5 % heavier than the
// model, without joint limits, so the arm falls and swings: a trajectory that moves, where any
// difference in what reached the plant, and when, would grow. Short enough for a loaded machine.
constexpr std::uint64_t kShortLast = 1500;
const std::vector<std::string> kSwingingRun = {"controller.stop_after_cycles=1500", "sim.mass_scale=1.05",
                                               "sim.enforce_limits=false"};

// The recorded rows of cycles 1..last, as text (shortest round-trip numbers).
std::vector<std::string> rows_up_to(const Csv& csv, std::uint64_t last) {
  std::vector<std::string> out;
  const int c = csv.column("cycle");
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    if (std::stoull(csv.rows[i][static_cast<std::size_t>(c)]) <= last) out.push_back(csv.lines[i]);
  }
  return out;
}

TEST(PpsecoDriverWithSimulator, LockstepGivesTheSameTrajectoryOnAnIdleAndOnALoadedMachine) {
  const auto t0 = std::chrono::steady_clock::now();
  const GraphRun idle = run_lockstep("/tmp/ppseco_driver_sim_idle", kSwingingRun);
  const double idle_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(idle.process.exit_code, 0) << idle.process.out;
  double loaded_s = 0;
  GraphRun loaded;
  {
    CpuHog hog(static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)));
    const auto t1 = std::chrono::steady_clock::now();
    loaded = run_lockstep("/tmp/ppseco_driver_sim_loaded", kSwingingRun);
    loaded_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  }
  ASSERT_EQ(loaded.process.exit_code, 0) << loaded.process.out;
  std::printf("lockstep run of %llu cycles: %.2f s idle, %.2f s with %ld busy loops\n",
              static_cast<unsigned long long>(kShortLast), idle_s, loaded_s, sysconf(_SC_NPROCESSORS_ONLN));
  for (const char* file : {"/state/joint_state.csv", "/truth/joint_state.csv"}) {
    const auto a = rows_up_to(read_csv(std::string("/tmp/ppseco_driver_sim_idle") + file), kShortLast);
    const auto b = rows_up_to(read_csv(std::string("/tmp/ppseco_driver_sim_loaded") + file), kShortLast);
    ASSERT_GE(a.size(), kShortLast - 5) << file;
    ASSERT_EQ(a.size(), b.size()) << file;
    std::size_t differing = 0;
    for (std::size_t i = 0; i < a.size(); ++i) differing += a[i] == b[i] ? 0 : 1;
    EXPECT_EQ(differing, 0u) << file << ": first rows " << a.front() << " / " << b.front();
  }
  const TipTrack swing = tip_drift(read_csv("/tmp/ppseco_driver_sim_idle/truth/joint_state.csv"),
                                   [](std::uint64_t c, std::int64_t) { return c >= kFirstTorqueCycle; });
  EXPECT_GT(swing.max_drift_m, 0.05) << "the compared trajectory should move";
  std::printf("the compared trajectory: tip moved up to %.3f m\n", swing.max_drift_m);
}

// The rows of one recording file of two runs, cycles 1..last, compared line by line.
void expect_same_rows(const std::string& dir_a, const std::string& dir_b, const char* file, std::uint64_t last) {
  const auto a = rows_up_to(read_csv(dir_a + file), last);
  const auto b = rows_up_to(read_csv(dir_b + file), last);
  ASSERT_GE(a.size(), last - 5) << file;
  ASSERT_EQ(a.size(), b.size()) << file;
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differing += a[i] == b[i] ? 0 : 1;
  EXPECT_EQ(differing, 0u) << file << ": first rows " << a.front() << " / " << b.front();
}

const std::vector<std::string> kInProcess = {"sim.transport=in_process", "driver.transport=in_process"};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

TEST(PpsecoDriverWithSimulator, TheInProcessLinkGivesTheUdpRunBitForBit) {
  const GraphRun udp = run_lockstep("/tmp/ppseco_driver_sim_udp", kSwingingRun);
  ASSERT_EQ(udp.process.exit_code, 0) << udp.process.out;
  const GraphRun in_process = run_lockstep("/tmp/ppseco_driver_sim_in_process", with(kSwingingRun, kInProcess));
  ASSERT_EQ(in_process.process.exit_code, 0) << in_process.process.out;
  EXPECT_NE(in_process.process.out.find("in-process link 'ppseco'"), std::string::npos) << in_process.process.out;
  for (const char* file : {"/state/joint_state.csv", "/truth/joint_state.csv"})
    expect_same_rows("/tmp/ppseco_driver_sim_udp", "/tmp/ppseco_driver_sim_in_process", file, kShortLast);
  EXPECT_EQ(summary_int(in_process.summary, "driver.status_timeouts"), 0);
}

TEST(PpsecoDriverWithSimulator, OverTheInProcessLinkEveryLostAnswerIsOneTimeout) {
  // Answers lost or corrupted on their way to the driver, from the simulator's seeded generator:
  // no answer is ever late in-process, so each loss is one status timeout of the driver, and each
  // corruption one CRC error. All but one: the answer to the frame that powers the joints down
  // at the end is never read (how many cycles run before it varies with the stop, so which frame
  // the generator's decisions fall on does too).
  const std::string dir = "/tmp/ppseco_driver_sim_in_process_lossy";
  const GraphRun r = run_lockstep(dir, with(with(kSwingingRun, kInProcess),
                                            {"sim.status_drop_probability=0.003", "sim.status_corrupt_probability=0.003",
                                             "sim.fault_seed=11"}));
  ASSERT_EQ(r.process.exit_code, 0) << r.process.out;
  const std::int64_t drops = summary_int(r.summary, "sim.injected_drops");
  const std::int64_t corruptions = summary_int(r.summary, "sim.injected_corruptions");
  EXPECT_GT(drops, 0);
  EXPECT_GT(corruptions, 0);
  const std::int64_t crc_errors = summary_int(r.summary, "driver.crc_errors");
  const std::int64_t timeouts = summary_int(r.summary, "driver.status_timeouts");
  EXPECT_TRUE(crc_errors == corruptions || crc_errors + 1 == corruptions) << crc_errors << " / " << corruptions;
  EXPECT_TRUE(timeouts == drops + corruptions || timeouts + 1 == drops + corruptions)
      << timeouts << " / " << drops << " + " << corruptions;
  std::printf("in-process, lossy: %lld answers dropped, %lld corrupted; driver: %lld timeouts, %lld CRC errors\n",
              static_cast<long long>(drops), static_cast<long long>(corruptions),
              static_cast<long long>(summary_int(r.summary, "driver.status_timeouts")),
              static_cast<long long>(summary_int(r.summary, "driver.crc_errors")));
}

TEST(PpsecoDriverWithSimulator, AnInProcessLinkNobodyServesIsRefusedBeforeAnyFrame) {
  const std::string dir = "/tmp/ppseco_driver_sim_in_process_unserved";
  const GraphRun r = run_lockstep(dir, with(kSwingingRun, {"sim.transport=in_process", "sim.link=left",
                                                           "driver.transport=in_process", "driver.link=right"}));
  EXPECT_EQ(r.process.exit_code, 2) << r.process.out;
  EXPECT_NE(r.process.out.find("node 'driver' failed to activate: parameter 'link' (right): no arm_simulator in this "
                               "process serves that link"),
            std::string::npos)
      << r.process.out;
}

TEST(PpsecoDriverWithSimulator, TheInProcessLinkIsRefusedInARealtimeGraph) {
  const std::string dir = "/tmp/ppseco_driver_sim_in_process_realtime";
  std::filesystem::remove_all(dir);
  const GraphRun r = run_graph("sim_gravity_realtime.yaml", kDomain, with(bus_sets(dir), {"sim.transport=in_process"}),
                               1.0, dir + "_summary.json", 60);
  EXPECT_EQ(r.process.exit_code, 2) << r.process.out;
  EXPECT_NE(r.process.out.find("node 'sim' failed to configure: parameter 'transport' (in_process): needs clock: "
                               "lockstep"),
            std::string::npos)
      << r.process.out;
}

}  // namespace
