// Loading and validating a generated graph of N nodes (N/2 ping -> relay pairs wired both ways,
// each ping with two parameters, two hosts): time and resident memory against N. Linear growth
// shows as a constant time per node from 10k to 100k nodes and in the complexity fit (O(N)).
// Not a ctest test: run build/bin/bench_graph_scale by hand (docs/ARCHITECTURE.md has the figures).
//
//   build/bin/bench_graph_scale                                   1k, 10k, 100k nodes (fit), 300k once
//   build/bin/bench_graph_scale --benchmark_filter='LoadAndValidate/100000$'   one size: its own peak RSS
// rss_MB is what one load+validate adds to the resident set (freed memory the allocator kept from
// an earlier size hides part of it: run one size alone for its figure); peak_rss_MB is VmHWM.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "selfmotion/runtime/graph.hpp"

namespace {

namespace fs = std::filesystem;
using namespace selfmotion;

// The graph text: hosts a and b, pings on a, relays on b.
std::string generate(std::int64_t nodes) {
  const std::int64_t pairs = nodes / 2;
  std::string y = "graph: scale\nhosts: {a: {}, b: {}}\nnodes:\n";
  y.reserve(static_cast<std::size_t>(nodes) * 110);
  for (std::int64_t i = 0; i < pairs; ++i) {
    const std::string k = std::to_string(i);
    y += "  ping" + k + ": {plugin: ping, host: a, rate: 100, params: {amplitude: 0.5, frequency_hz: 1.0}}\n";
    y += "  relay" + k + ": {plugin: relay, host: b, trigger: [in], dispatch: inline}\n";
  }
  y += "connections:\n";
  for (std::int64_t i = 0; i < pairs; ++i) {
    const std::string k = std::to_string(i);
    y += "  - ping" + k + ".out -> relay" + k + ".in\n";
    y += "  - relay" + k + ".out -> ping" + k + ".echo\n";
  }
  return y;
}

// Resident set size now, in MB (/proc/self/statm).
double rss_mb() {
  long pages = 0, resident = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / 1e6;
}

void LoadAndValidate(benchmark::State& state) {
  const std::int64_t n = state.range(0);
  const fs::path file = fs::temp_directory_path() / ("selfmotion_scale_" + std::to_string(n) + ".yaml");
  std::ofstream(file) << generate(n);
  PluginRegistry plugins;
  double rss_growth = 0;
  for (auto _ : state) {
    const double before = rss_mb();
    Diagnostics diag;
    GraphSpec spec = load_graph_file(file.string(), diag);
    ResolvedGraph resolved = validate_graph(spec, plugins, diag);
    rss_growth = std::max(rss_growth, rss_mb() - before);
    if (!diag.empty() || resolved.nodes.size() != static_cast<std::size_t>(n)) {
      state.SkipWithError(("the generated graph does not validate: " + diag.str().substr(0, 500)).c_str());
      break;
    }
    benchmark::DoNotOptimize(resolved);
  }
  fs::remove(file);
  state.SetComplexityN(n);
  state.counters["us_per_node"] =
      benchmark::Counter(static_cast<double>(n) / 1e6,
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["rss_MB"] = rss_growth;
  state.counters["peak_rss_MB"] = [] {
    long kb = 0;
    std::ifstream status("/proc/self/status");
    for (std::string line; std::getline(status, line);) {
      if (line.rfind("VmHWM:", 0) == 0) kb = std::stol(line.substr(6));
    }
    return static_cast<double>(kb) / 1e3;
  }();
}

// The floor: yaml-cpp parsing the same text into its node tree, nothing of ours.
void YamlParseOnly(benchmark::State& state) {
  const std::int64_t n = state.range(0);
  const fs::path file = fs::temp_directory_path() / ("selfmotion_scale_yaml_" + std::to_string(n) + ".yaml");
  std::ofstream(file) << generate(n);
  for (auto _ : state) {
    YAML::Node root = YAML::LoadFile(file.string());
    benchmark::DoNotOptimize(root);
  }
  fs::remove(file);
  state.SetComplexityN(n);
  state.counters["us_per_node"] =
      benchmark::Counter(static_cast<double>(n) / 1e6,
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(YamlParseOnly)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

BENCHMARK(LoadAndValidate)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);
BENCHMARK(LoadAndValidate)->Name("LoadAndValidate300k")->Arg(300000)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
