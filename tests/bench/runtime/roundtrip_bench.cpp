// Round-trip latency of a 7-joint JointState between two processes on loopback, through the
// framework (ping -> relay -> probe, configs/examples/roundtrip.yaml), against Cyclone's own
// ddsperf ping/pong on the same loopback configuration, at the same 1 kHz rate and sample size,
// in one invocation. ddsperf prints half the round trip as "latency": it is doubled here.
//
// usage: bench_roundtrip [SECONDS]   (default 10 per measurement)
#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "selfmotion/runtime/dds.hpp"
#include "selfmotion/runtime/messages.hpp"
#include "support/process.hpp"

namespace {

using selfmotion::testing::read_file;
using selfmotion::testing::run_process;

struct Figures {
  double median_us = 0, p99_us = 0;
  std::size_t samples = 0;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// ddsperf prints one line per second: "... size N mean Xus min Yus 50% Zus 90% Uus 99% Vus max Wus cnt C".
// Its percentiles are per second; the run's figure is the median over the seconds (the first
// second, discovery, left out), doubled to a round trip.
Figures parse_ddsperf(const std::string& out) {
  std::vector<double> p50, p99;
  std::size_t count = 0;
  std::istringstream lines(out);
  std::string line;
  bool first = true;
  while (std::getline(lines, line)) {
    const auto a = line.find(" 50% ");
    const auto b = line.find(" 99% ");
    const auto c = line.find(" cnt ");
    if (a == std::string::npos || b == std::string::npos || c == std::string::npos) continue;
    if (first) {
      first = false;
      continue;
    }
    p50.push_back(2 * std::stod(line.substr(a + 5)));
    p99.push_back(2 * std::stod(line.substr(b + 5)));
    count += std::stoul(line.substr(c + 5));
  }
  return {median(p50), median(p99), count};
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::stod(argv[1]) : 10.0;
  const std::string cli = std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion";
  const std::string graph = std::string(SELFMOTION_SOURCE_DIR) + "/configs/examples/roundtrip.yaml";
  const std::string config = "/tmp/selfmotion_bench_loopback.xml";
  selfmotion::testing::write_file(config, selfmotion::dds::loopback_config_xml());
  const std::size_t sample_size = sizeof(selfmotion::msg::JointState);
  const std::string dur = std::to_string(static_cast<int>(seconds + 1));

  std::printf("round trip of a %zu-byte JointState at 1 kHz, loopback, %.0f s each\n", sample_size, seconds);

  // ddsperf pong in the background, ping in the foreground, one domain of their own.
  const std::string env = "CYCLONEDDS_URI=file://" + config + " ";
  std::thread pong([&] { run_process(env + "ddsperf -D " + std::to_string(static_cast<int>(seconds + 3)) + " -i 91 pong", seconds + 30); });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto ping = run_process(env + "ddsperf -D " + dur + " -i 91 ping 1000Hz size " + std::to_string(sample_size),
                                seconds + 30);
  pong.join();
  const Figures dds = parse_ddsperf(ping.out);

  // The framework: relay on host b, ping and probe on host a, two processes.
  const std::string report = "/tmp/selfmotion_bench_probe.json";
  std::thread relay([&] {
    run_process("SELFMOTION_DOMAIN=92 " + cli + " run " + graph + " --host b --log-level warn --duration " +
                    std::to_string(seconds + 2),
                seconds + 30);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  run_process("SELFMOTION_DOMAIN=92 " + cli + " run " + graph + " --host a --log-level warn --duration " + dur +
                  " --set probe.warmup=1000 --set probe.report_file=" + report,
              seconds + 30);
  relay.join();
  const auto j = nlohmann::json::parse(read_file(report));
  const Figures fw{j["median_us"].get<double>(), j["p99_us"].get<double>(), j["samples"].get<std::size_t>()};

  // The same graph in one process (DDS delivers locally, no sockets).
  const std::string report_local = "/tmp/selfmotion_bench_probe_local.json";
  run_process("SELFMOTION_DOMAIN=93 " + cli + " run " + graph + " --log-level warn --duration " + dur +
                  " --set probe.warmup=1000 --set probe.report_file=" + report_local,
              seconds + 30);
  const auto jl = nlohmann::json::parse(read_file(report_local));

  std::printf("%-44s %12s %12s %10s\n", "", "median [us]", "p99 [us]", "samples");
  std::printf("%-44s %12.1f %12.1f %10zu\n", "ddsperf ping/pong (round trip = 2 x latency)", dds.median_us,
              dds.p99_us, dds.samples);
  std::printf("%-44s %12.1f %12.1f %10zu\n", "selfmotion ping -> relay -> probe, 2 processes", fw.median_us,
              fw.p99_us, fw.samples);
  std::printf("%-44s %12.1f %12.1f %10zu\n", "selfmotion, same graph in one process", jl["median_us"].get<double>(),
              jl["p99_us"].get<double>(), jl["samples"].get<std::size_t>());
  if (dds.median_us <= 0 || fw.samples == 0) {
    std::printf("FAILED: a measurement produced no samples\n");
    return 1;
  }
  const double ratio = fw.median_us / dds.median_us;
  std::printf("framework / ddsperf median: %.2fx (goal <= 1.30x): %s\n", ratio, ratio <= 1.3 ? "met" : "NOT met");
  return 0;
}
