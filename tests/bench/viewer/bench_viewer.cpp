// The controller's timing with the viewer attached against without it, in one invocation: the
// paper's experiment (configs/solar_panel.yaml through bench.yaml, whose controller is
// timed_controller: the controller's own step, timed), run alternately without and with `--view`,
// a WebSocket client reading the viewer's stream throughout the viewed runs.
//
// Two clocks. realtime (the default; bench_realtime.yaml): as deployed, the bus at 1 kHz of wall
// time, the torque loop at SCHED_FIFO, the viewer at 30 Hz of wall time. lockstep (bench.yaml):
// the experiment as fast as the machine goes, every core busy and the viewer's 30 Hz counted in
// simulated time (several times its deployed rate): a stress case, not the deployment.
//
// Per run: the controller's update time (p50, p99, mean over every step), the run's deadline
// misses (the runtime's count over the graph's periodic nodes, the viewer's own left out), the
// frames the client received. The runs alternate so that the load of a shared machine weighs on
// both alike.
//
// usage: bench_viewer [PAIRS] [--clock realtime|lockstep]
//        (default 8 pairs: sixteen runs, some 10 s each in real time, 5 to 60 s in lockstep)
#include <civetweb.h>

#include <algorithm>
#include <cctype>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "support/permutation_test.hpp"
#include "support/process.hpp"

namespace {

using selfmotion::testing::read_file;
using selfmotion::testing::run_process;

const std::string kCli = std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion";
const std::string kGraphs = std::string(SELFMOTION_SOURCE_DIR) + "/tests/bench/viewer/";
constexpr int kViewerPort = 47804;

struct Run {
  bool viewed = false;
  double p50_us = 0, p99_us = 0, mean_us = 0, cpu_us = 0;
  long long updates = 0, misses = 0, frames = 0;
  double wall_s = 0, min_distance_mm = 0;
  bool ok = false;
};

int on_frame(mg_connection*, int bits, char*, std::size_t, void* count) {
  if ((bits & 0x0f) == MG_WEBSOCKET_OPCODE_TEXT) static_cast<std::atomic<long long>*>(count)->fetch_add(1);
  return 1;
}

Run run_once(const std::string& graph, bool viewed, int index) {
  Run r;
  r.viewed = viewed;
  const std::string out = "/tmp/bench_viewer_" + std::to_string(index);
  std::string cmd = "SELFMOTION_DOMAIN=141 SELFMOTION_PLUGIN_PATH=" BENCH_PLUGIN_DIR " " + kCli + " run " + graph +
                    " --summary " + out + ".json --set recorder.output_dir=" + out +
                    " --set sim.local_port=47822 --set sim.peer_port=47823 --set driver.local_port=47823"
                    " --set driver.peer_port=47822 --set task.settle_s=0.5 --duration 200";
  if (viewed) cmd += " --view --set viewer.port=" + std::to_string(kViewerPort);
  std::atomic<bool> done{false};
  std::atomic<long long> frames{0};
  std::thread client([&] {
    if (!viewed) return;
    mg_connection* c = nullptr;
    char error[256];
    while (!done.load() && !c) {
      c = mg_connect_websocket_client("127.0.0.1", kViewerPort, 0, error, sizeof(error), "/ws", nullptr, on_frame,
                                      nullptr, &frames);
      if (!c) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    while (!done.load()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (c) mg_close_connection(c);
  });
  const auto t0 = std::chrono::steady_clock::now();
  const auto result = run_process(cmd + " 2>" + out + ".log", 300);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  done = true;
  client.join();
  r.frames = frames.load();
  if (result.exit_code != 0) {
    std::fprintf(stderr, "run %d failed (exit %d), see %s.log\n", index, result.exit_code, out.c_str());
    return r;
  }
  const auto j = nlohmann::json::parse(read_file(out + ".json"));
  r.p50_us = j.value("controller.update_p50_s", 0.0) * 1e6;
  r.p99_us = j.value("controller.update_p99_s", 0.0) * 1e6;
  r.mean_us = j.value("controller.update_mean_s", 0.0) * 1e6;
  r.cpu_us = j.value("controller.update_cpu_mean_s", 0.0) * 1e6;
  r.updates = j.value("controller.updates", 0LL);
  for (const auto& n : j["nodes"]) {  // the control loop's nodes: the viewer's own misses are not the loop's
    if (n.value("name", std::string()) != "viewer") r.misses += n.value("deadline_misses", 0LL);
  }
  r.min_distance_mm = j.value("min_distance_m", 0.0) * 1e3;
  r.ok = r.updates > 0;
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int pairs = 8;
  std::string clock = "realtime";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--clock" && i + 1 < argc) {
      clock = argv[++i];
    } else if (!a.empty() && std::isdigit(static_cast<unsigned char>(a[0]))) {
      pairs = std::max(1, std::atoi(a.c_str()));
    } else {
      std::fprintf(stderr, "usage: bench_viewer [PAIRS] [--clock realtime|lockstep]; got '%s'\n", a.c_str());
      return 2;
    }
  }
  if (clock != "realtime" && clock != "lockstep") {
    std::fprintf(stderr, "bench_viewer: --clock expects realtime or lockstep, got '%s'\n", clock.c_str());
    return 2;
  }
  const std::string graph = kGraphs + (clock == "realtime" ? "bench_realtime.yaml" : "bench.yaml");
  std::printf("bench_viewer: %d pairs, %s clock (%s)\n", pairs, clock.c_str(), graph.c_str());
  mg_init_library(0);
  std::vector<Run> runs;
  for (int i = 0; i < 2 * pairs; ++i) {
    runs.push_back(run_once(graph, i % 2 == 1, i));
    const Run& r = runs.back();
    std::printf("run %2d %-6s updates %6lld  p50 %6.1f us  p99 %6.1f us  mean %6.1f us  cpu %5.1f us  misses %lld  "
                "frames %4lld  wall %5.1f s  min distance %.2f mm\n",
                i, r.viewed ? "viewer" : "none", r.updates, r.p50_us, r.p99_us, r.mean_us, r.cpu_us, r.misses, r.frames,
                r.wall_s, r.min_distance_mm);
    std::fflush(stdout);
  }
  // Pairs (none, viewer) ran back to back: their ratios cancel the machine's slow drift in load.
  std::vector<double> p50[2], mean[2], p99[2], cpu[2], pair_mean, pair_cpu;
  long long misses[2] = {0, 0};
  bool ok = true;
  for (const Run& r : runs) {
    ok = ok && r.ok;
    p50[r.viewed].push_back(r.p50_us);
    mean[r.viewed].push_back(r.mean_us);
    p99[r.viewed].push_back(r.p99_us);
    cpu[r.viewed].push_back(r.cpu_us);
    misses[r.viewed] += r.misses;
  }
  for (int i = 0; i + 1 < static_cast<int>(runs.size()); i += 2) {
    pair_mean.push_back(runs[i + 1].mean_us / runs[i].mean_us);
    pair_cpu.push_back(runs[i + 1].cpu_us / runs[i].cpu_us);
  }
  std::printf("\ncontroller update, median over runs   without viewer   with viewer   ratio\n");
  const auto line = [](const char* name, const std::vector<double>* v) {
    std::printf("  %-34s %8.1f        %8.1f      %.3f\n", name, median(v[0]), median(v[1]), median(v[1]) / median(v[0]));
  };
  line("p50 wall [us]", p50);
  line("p99 wall [us]", p99);
  line("mean wall [us]", mean);
  line("mean CPU time [us]", cpu);
  std::printf("  median of the pairs' ratios: mean wall %.3f, mean CPU %.3f\n", median(pair_mean), median(pair_cpu));
  std::printf("deadline misses (all runs, viewer's own left out) %lld without, %lld with\n", misses[0], misses[1]);
  // A shared machine stalls now and then whatever runs, so a run's misses are noise around a
  // rate: "unchanged" is a test, not equality. Permutation test: how often would a random half
  // of the runs, labelled "viewer", hold at least as many misses as the viewed runs did? A small
  // p (under 0.05) means the viewer's runs missed more than chance explains.
  std::vector<long long> per_run;
  for (const Run& r : runs) per_run.push_back(r.misses);
  const double p_misses = selfmotion::testing::permutation_p(per_run, misses[1]);
  std::printf("  more misses with the viewer than chance explains? permutation test over the runs: p = %.3f\n", p_misses);
  const bool time_ok = ok && median(pair_mean) <= 1.05;
  const bool misses_ok = ok && p_misses >= 0.05;
  std::printf("\n%s update time within 5 %% (median pair ratio of the mean wall-clock update)\n"
              "%s deadline misses unchanged (no increase beyond the machine's own, p >= 0.05)\n",
              time_ok ? "PASS" : "FAIL", misses_ok ? "PASS" : "FAIL");
  mg_exit_library();
  return time_ok && misses_ok ? 0 : 1;
}
