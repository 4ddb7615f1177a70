// `selfmotion run` ends each way and says so: the paper's graph (configs/solar_panel.yaml, in
// lockstep) done; a joint that faults on purpose (the simulator's silent_mode internal_fault)
// faulted, with exit 1 and the fault named; --duration shorter than the task stopped; the task
// monitor's max_duration_s mid-motion timed_out. The oracles are outside the judge: the
// recorder's joint states (what the driver published, the simulator's status bits in them) and
// the simulated clock (lockstep: cycle x 1 ms). The stalled outcome is tested with the task that
// stalls by construction (tests/components/fallback_planner/end_to_end_test.cpp, no fallback).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/process.hpp"

namespace {

using nlohmann::json;
using selfmotion::testing::read_file;
using selfmotion::testing::run_process;

struct RunResult {
  int exit_code = -1;
  std::string out;
  json summary;
  std::string dir;
};

// configs/solar_panel.yaml with its own DDS domain and bus ports, a summary and a recording.
RunResult run(const std::string& name, int domain, int port, const std::string& extra) {
  RunResult r;
  r.dir = std::string(SELFMOTION_BINARY_DIR) + "/test_out/run_outcome_" + name;
  std::filesystem::remove_all(r.dir);
  std::filesystem::create_directories(r.dir);
  const std::string ports = " --set sim.local_port=" + std::to_string(port + 1) + " --set sim.peer_port=" +
                            std::to_string(port) + " --set driver.local_port=" + std::to_string(port) +
                            " --set driver.peer_port=" + std::to_string(port + 1);
  const auto p = run_process("SELFMOTION_DOMAIN=" + std::to_string(domain) + " " + SELFMOTION_BINARY_DIR +
                                 "/bin/selfmotion run " + SELFMOTION_SOURCE_DIR + "/configs/solar_panel.yaml --summary " +
                                 r.dir + "/summary.json --set recorder.output_dir=" + r.dir + "/recording" + ports +
                                 " --log-level warn" + extra,
                             400);
  r.exit_code = p.exit_code;
  r.out = p.out;
  const std::string text = read_file(r.dir + "/summary.json");
  if (!text.empty()) r.summary = json::parse(text);
  return r;
}

std::string tail(const std::string& s) { return s.substr(s.size() > 4000 ? s.size() - 4000 : 0); }

TEST(RunOutcome, ThePapersTaskIsDone) {
  const RunResult r = run("done", 176, 47621, "");
  ASSERT_EQ(r.exit_code, 0) << tail(r.out);
  const json& s = r.summary;
  EXPECT_EQ(s["outcome"], "done");
  EXPECT_EQ(s["fault"], "");
  EXPECT_TRUE(s["task_done"].get<bool>());
  EXPECT_TRUE(s["reference_done"].get<bool>());
  EXPECT_FALSE(s["stalled"].get<bool>());
  EXPECT_FALSE(s["timed_out"].get<bool>());
  // Done means the tool got there: within the monitor's 1 mm, and at rest.
  EXPECT_LE(s["final_ee_error_m"].get<double>(), 0.001);
  EXPECT_LE(s["final_tool_speed_m_s"].get<double>(), 0.001);
  // The measured error covers the whole task: the 2 s start hold, the 6 s motion and the 4 s
  // settle, one judged cycle per millisecond (lockstep pairs every joint state with its
  // reference), and it is the one the controller computed from the same state and reference.
  EXPECT_GE(s["ee_error_cycles"].get<std::int64_t>(), 11900);
  EXPECT_GE(s["max_ee_error_m"].get<double>(), s["max_ee_error_moving_m"].get<double>());
  EXPECT_NEAR(s["max_ee_error_m"].get<double>(), s["controller_max_ee_error_m"].get<double>(), 1e-6);
  EXPECT_GE(s["simulated_time_s"].get<double>(), 12.0);  // 2 s hold + 6 s motion + 4 s at rest
}

TEST(RunOutcome, AJointFaultEndsTheRunFaultedWithItsJointBitsCycleAndTime) {
  // Joint 5 latches an internal fault 3000 cycles after the first command (1 s into the motion).
  const RunResult r = run("faulted", 177, 47623,
                    " --set sim.silent_joint=5 --set sim.silent_after_cycles=3000 --set sim.silent_mode=internal_fault");
  EXPECT_EQ(r.exit_code, 1) << tail(r.out);
  ASSERT_TRUE(r.summary.is_object()) << tail(r.out);
  const json& s = r.summary;
  EXPECT_EQ(s["outcome"], "faulted");
  EXPECT_FALSE(s["task_done"].get<bool>());
  const std::string fault = s["fault"].get<std::string>();
  EXPECT_NE(fault.find("node 'driver'"), std::string::npos) << fault;
  EXPECT_NE(fault.find("joint 5 faulted: internal (fault bits 0x80)"), std::string::npos) << fault;
  EXPECT_NE(r.out.find("selfmotion run: " + fault), std::string::npos) << tail(r.out);
  EXPECT_EQ(s["driver.fault_reason"], "joint_fault");
  EXPECT_EQ(s["driver.fault_joint"], 5);
  EXPECT_EQ(s["driver.fault_bits"], "internal");
  const std::int64_t cycle = s["driver.fault_cycle"].get<std::int64_t>();
  EXPECT_NE(fault.find("at cycle " + std::to_string(cycle) + ", t = "), std::string::npos) << fault;
  EXPECT_NE(fault.find(" s (simulated)"), std::string::npos) << fault;
  // Lockstep time: one millisecond a cycle.
  EXPECT_NEAR(s["driver.fault_time_s"].get<double>(), static_cast<double>(cycle) * 1e-3, 1e-9);
  // The oracle: the first joint state the driver published with joint 5's fault bit (status4 &
  // kJointStatusFault), as the recorder wrote it, is of that cycle; 3000 cycles after the first
  // command, give or take the enumeration and enabling before it.
  std::ifstream csv(r.dir + "/recording/joint_state.csv");
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) header.push_back(c);
  }
  const auto col = [&](const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    return -1;
  };
  const int c_cycle = col("cycle"), c_status = col("status4");
  ASSERT_GE(c_cycle, 0);
  ASSERT_GE(c_status, 0);
  std::int64_t first_faulted = -1, first_cycle = -1;
  while (std::getline(csv, line) && first_faulted < 0) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (static_cast<int>(cells.size()) <= std::max(c_cycle, c_status)) continue;
    const std::int64_t c = std::stoll(cells[c_cycle]);
    if (first_cycle < 0) first_cycle = c;
    if (std::stoul(cells[c_status]) & 4u) first_faulted = c;
  }
  EXPECT_EQ(first_faulted, cycle);
  EXPECT_GE(cycle, 3000);
  EXPECT_LE(cycle, 3000 + first_cycle + 300);
  // The fault ends the run's figures: every cycle from the first state to the faulted one is
  // judged, none of those the braked arm runs until the stop lands (their number varies with
  // timing; the recording goes on to the last of them).
  EXPECT_EQ(s["ee_error_cycles"].get<std::int64_t>(), cycle - first_cycle + 1);
}

TEST(RunOutcome, ADurationShorterThanTheTaskStopsIt) {
  // A ten-minute motion and no time limit of the monitor: in lockstep a fast machine simulates
  // far more than 3 s within the 3 s of wall time --duration gives, but never the whole task.
  const RunResult r = run("stopped", 178, 47625, " --duration 3 --set trajectory.durations=[600.0] --set task.max_duration_s=100000.0");
  ASSERT_EQ(r.exit_code, 0) << tail(r.out);
  const json& s = r.summary;
  EXPECT_EQ(s["outcome"], "stopped");
  EXPECT_EQ(s["fault"], "");
  EXPECT_FALSE(s["task_done"].get<bool>());
  EXPECT_FALSE(s["reference_done"].get<bool>());
  EXPECT_FALSE(s["timed_out"].get<bool>());
}

TEST(RunOutcome, MaxDurationMidMotionTimesOut) {
  // 5 s of simulated time: the 6 s motion from 2 s on is half done and still going.
  const RunResult r = run("timed_out", 179, 47627, " --set task.max_duration_s=5.0");
  ASSERT_EQ(r.exit_code, 0) << tail(r.out);
  const json& s = r.summary;
  EXPECT_EQ(s["outcome"], "timed_out");
  EXPECT_TRUE(s["timed_out"].get<bool>());
  EXPECT_FALSE(s["task_done"].get<bool>());
  EXPECT_FALSE(s["stalled"].get<bool>());
  EXPECT_GE(s["simulated_time_s"].get<double>(), 5.0);
  EXPECT_LT(s["simulated_time_s"].get<double>(), 5.5);
}

}  // namespace
