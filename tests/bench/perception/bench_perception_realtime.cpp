// Perception in real time beside the 1 kHz torque loop: the paper's experiment from the map alone
// (realtime.yaml: two 160 x 120 depth cameras at 30 Hz, fusion, the distance monitor on the map),
// on the real-time clock, run alternately with perception and without it (the cameras take one
// scan at the start and none after, the monitor measures the known panel): the same graph, the
// same torque loop, the perception load switched off.
//
// Per run, from the run summary:
//   clouds fused per second    fusion.clouds_fused over the run's simulated time (the real time
//                              from the first joint state on; the cameras' clouds beside it),
//                              clouds lost (serial gaps) and dropped (no arm pose)
//   frame latency              controller.frame_latency_*: from the capture of a map's newest
//                              frame (the joint state the scan was posed at) to the first control
//                              cycle that used that map, i.e. the first repulsion that can
//                              account for the frame (CLOCK_MONOTONIC, one host)
//   deadline misses            driver.late_commands: cycles that began before the controller's
//                              command for the previous state had arrived (its 1 ms deadline, as
//                              the bus sees it); driver.step_overruns; the periodic nodes' misses
//   the run's outcome and its least true distance (the simulator's)
//
// usage: bench_perception_realtime [PAIRS]   (default 5 pairs: ten runs of some 12 s)
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/permutation_test.hpp"
#include "support/process.hpp"
#include "support/udp_port.hpp"

namespace {

using selfmotion::testing::read_file;
using selfmotion::testing::run_process;

const std::string kCli = std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion";
const std::string kGraph = std::string(SELFMOTION_SOURCE_DIR) + "/tests/bench/perception/realtime.yaml";

struct Run {
  bool perception = false;
  bool ok = false;
  std::string outcome;
  double wall_s = 0, scans_per_s = 0, fused_per_s = 0;
  long long clouds_sent = 0, clouds_fused = 0, clouds_lost = 0, clouds_dropped = 0;
  long long frames_used = 0;
  double latency_p50_ms = 0, latency_p99_ms = 0, latency_max_ms = 0;
  long long late_commands = 0, overruns = 0, node_misses = 0, cycles = 0;
  double min_distance_mm = 0;
};

// A node's count of samples sent on one of its ports (the summary's "nodes" list).
long long sent_on(const nlohmann::json& j, const std::string& node, const char* port) {
  for (const auto& n : j["nodes"]) {
    if (n.value("name", std::string()) == node && n.contains("sent")) return n["sent"].value(port, 0LL);
  }
  return 0;
}

Run run_once(bool perception, int index) {
  Run r;
  r.perception = perception;
  const std::string out = "/tmp/bench_perception_realtime_" + std::to_string(index);
  const std::uint16_t sim_port = selfmotion::testing::free_udp_port();
  std::uint16_t driver_port = selfmotion::testing::free_udp_port();
  while (driver_port == sim_port) driver_port = selfmotion::testing::free_udp_port();
  std::string cmd = "SELFMOTION_DOMAIN=142 " + kCli + " run " + kGraph + " --summary " + out +
                    ".json --set recorder.output_dir=" + out + " --set sim.local_port=" + std::to_string(sim_port) +
                    " --set sim.peer_port=" + std::to_string(driver_port) +
                    " --set driver.local_port=" + std::to_string(driver_port) +
                    " --set driver.peer_port=" + std::to_string(sim_port) + " --duration 120";
  if (!perception) cmd += " --set camera.rate_hz=0.01 --set known.fixtures=../../../configs/known/solar_panel.yaml";
  const auto result = run_process(cmd + " 2>" + out + ".log", 300);
  r.wall_s = result.seconds;
  if (result.exit_code != 0) {
    std::fprintf(stderr, "run %d exited %d, see %s.log\n", index, result.exit_code, out.c_str());
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file(out + ".json"));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "run %d: no summary (%s)\n", index, e.what());
    return r;
  }
  r.outcome = j.value("outcome", std::string("?"));
  const double duration_s = j.value("duration_s", 0.0);
  r.clouds_sent = sent_on(j, "camera", "points");
  r.clouds_fused = j.value("fusion.clouds_fused", 0LL);
  r.clouds_lost = j.value("fusion.clouds_lost", 0LL);
  r.clouds_dropped = j.value("fusion.clouds_dropped_no_pose", 0LL);
  // The cameras start with the first joint state, when simulated time starts (in real time it
  // runs with the wall clock).
  const double active_s = std::max(1e-3, j.value("simulated_time_s", duration_s));
  r.scans_per_s = static_cast<double>(r.clouds_sent) / active_s;
  r.fused_per_s = static_cast<double>(r.clouds_fused) / active_s;
  r.frames_used = j.value("controller.frames_used", 0LL);
  r.latency_p50_ms = j.value("controller.frame_latency_p50_ms", 0.0);
  r.latency_p99_ms = j.value("controller.frame_latency_p99_ms", 0.0);
  r.latency_max_ms = j.value("controller.frame_latency_max_ms", 0.0);
  r.late_commands = j.value("driver.late_commands", 0LL);
  r.overruns = j.value("driver.step_overruns", 0LL);
  r.cycles = j.value("driver.operating_cycles", 0LL);
  for (const auto& n : j["nodes"]) r.node_misses += n.value("deadline_misses", 0LL);
  r.min_distance_mm = j.value("min_distance_m", 0.0) * 1e3;
  r.ok = result.exit_code == 0 && r.outcome == "done";
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int pairs = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (!a.empty() && std::isdigit(static_cast<unsigned char>(a[0]))) {
      pairs = std::max(1, std::atoi(a.c_str()));
    } else {
      std::fprintf(stderr, "usage: bench_perception_realtime [PAIRS]; got '%s'\n", a.c_str());
      return 2;
    }
  }
  std::printf("bench_perception_realtime: %d pairs, realtime clock (%s)\n", pairs, kGraph.c_str());
  std::vector<Run> runs;
  for (int i = 0; i < 2 * pairs; ++i) {
    runs.push_back(run_once(i % 2 == 1, i));
    const Run& r = runs.back();
    std::printf("run %2d %-10s %-8s scans %4lld (%5.1f/s) fused %4lld (%5.1f/s) lost %lld dropped %lld | frame latency "
                "p50 %6.1f p99 %6.1f max %6.1f ms (%lld maps) | late commands %lld of %lld cycles, overruns %lld, node "
                "misses %lld | min distance %.1f mm, wall %.1f s\n",
                i, r.perception ? "perception" : "none", r.outcome.c_str(), r.clouds_sent, r.scans_per_s, r.clouds_fused,
                r.fused_per_s, r.clouds_lost, r.clouds_dropped, r.latency_p50_ms, r.latency_p99_ms, r.latency_max_ms,
                r.frames_used, r.late_commands, r.cycles, r.overruns, r.node_misses, r.min_distance_mm, r.wall_s);
    std::fflush(stdout);
  }
  bool ok = true;
  std::vector<double> fused, scans, p50, p99, max;
  long long late[2] = {0, 0}, cycles[2] = {0, 0}, lost = 0, sent = 0, fused_total = 0;
  std::vector<long long> per_run;
  for (const Run& r : runs) {
    ok = ok && r.ok;
    late[r.perception] += r.late_commands;
    cycles[r.perception] += r.cycles;
    per_run.push_back(r.late_commands);
    if (!r.perception) continue;
    fused.push_back(r.fused_per_s);
    scans.push_back(r.scans_per_s);
    p50.push_back(r.latency_p50_ms);
    p99.push_back(r.latency_p99_ms);
    max.push_back(r.latency_max_ms);
    lost += r.clouds_lost + r.clouds_dropped;
    sent += r.clouds_sent;
    fused_total += r.clouds_fused;
  }
  std::printf("\nperception (median over the %d runs with it)\n", pairs);
  std::printf("  clouds taken per second   %6.1f  (2 cameras x 30 Hz = 60)\n", median(scans));
  std::printf("  clouds fused per second   %6.1f  (%lld of %lld taken, %lld lost or dropped)\n", median(fused),
              fused_total, sent, lost);
  std::printf("  frame to control cycle    p50 %.1f ms, p99 %.1f ms, max %.1f ms (median of the runs'; worst max %.1f)\n",
              median(p50), median(p99), median(max), max.empty() ? 0.0 : *std::max_element(max.begin(), max.end()));
  const double p = selfmotion::testing::permutation_p(per_run, late[1]);
  std::printf("controller deadline misses (driver.late_commands): %lld in %lld cycles without perception, %lld in %lld "
              "with\n  more with perception than chance explains? permutation test over the runs: p = %.3f\n",
              late[0], cycles[0], late[1], cycles[1], p);
  // Keeping up: every cloud taken is fused, at the cameras' rate, and the latency stays within
  // a few frames (a fusion that fell behind would show a growing backlog here).
  const bool keeps_up = ok && lost == 0 && fused_total == sent && median(fused) >= 0.95 * 60.0 && median(p99) < 100.0;
  const bool misses_ok = ok && p >= 0.05;
  std::printf("\n%s fusion keeps up: every cloud fused, at least 57 per second, p99 frame latency under 100 ms\n"
              "%s controller deadline misses unchanged by perception (p >= 0.05)\n",
              keeps_up ? "PASS" : "FAIL", misses_ok ? "PASS" : "FAIL");
  return keeps_up && misses_ok ? 0 : 1;
}
