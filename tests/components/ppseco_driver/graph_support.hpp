// Running the driver's test graphs (tests/components/ppseco_driver/graphs) with `selfmotion run`:
// the test fixtures' plugin folder on SELFMOTION_PLUGIN_PATH, a test-unique DDS domain, parameter
// overrides, the summary as JSON, and the recorder's CSV files.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "support/process.hpp"

namespace selfmotion::testing {

const std::string kCli = std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion";
const std::string kGraphs = std::string(SELFMOTION_SOURCE_DIR) + "/tests/components/ppseco_driver/graphs/";
const std::string kFixtures = std::string(SELFMOTION_BINARY_DIR) + "/lib/selfmotion/test_plugins/ppseco_driver";
const std::string kHitArm = std::string(SELFMOTION_SOURCE_DIR) + "/configs/robots/hit_arm.urdf";

struct GraphRun {
  ProcessResult process;
  nlohmann::json summary;
};

inline GraphRun run_graph(const std::string& graph, int domain, const std::vector<std::string>& sets,
                          double duration_s, const std::string& summary_path, double time_limit_s = 60) {
  std::string cmd = "SELFMOTION_PLUGIN_PATH=" + kFixtures + " SELFMOTION_DOMAIN=" + std::to_string(domain) + " " + kCli +
                    " run " + kGraphs + graph + " --duration " + std::to_string(duration_s) + " --summary " +
                    summary_path;
  for (const auto& s : sets) cmd += " --set " + s;
  GraphRun r;
  std::filesystem::remove(summary_path);
  r.process = run_process(cmd, time_limit_s);
  if (std::filesystem::exists(summary_path)) r.summary = nlohmann::json::parse(read_file(summary_path));
  return r;
}

inline std::int64_t summary_int(const nlohmann::json& s, const std::string& key) {
  return s.contains(key) ? s[key].get<std::int64_t>() : -1;
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::string> lines;  // data rows as written
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
};

inline Csv read_csv(const std::string& path) {
  Csv c;
  std::ifstream f(path);
  auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::stringstream ss(l);
    for (std::string cell; std::getline(ss, cell, ',');) out.push_back(cell);
    return out;
  };
  std::string line;
  if (std::getline(f, line)) c.header = split(line);
  while (std::getline(f, line)) {
    c.lines.push_back(line);
    c.rows.push_back(split(line));
  }
  return c;
}

}  // namespace selfmotion::testing
