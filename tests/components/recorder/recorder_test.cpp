// The recorder in a real graph run by the CLI (domain 21): ping at 1 kHz -> recorder for 1.5 s.
// Every sample lands in the CSV (consecutive cycles from the first on, at least 50 rows whatever
// the machine's load, the queue taken every 7th step only), values parse and match the source's signal, decimation keeps every 10th
// of the full recording's cycles, and a folder that cannot be created fails configure by name.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/process.hpp"

namespace {

using selfmotion::testing::read_file;
using selfmotion::testing::run_process;

const std::string kCli = std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion";
const std::string kGraph = std::string(SELFMOTION_SOURCE_DIR) + "/tests/components/recorder/ping_recorder.yaml";

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

Csv read_csv(const std::string& path) {
  Csv c;
  std::ifstream f(path);
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::stringstream ss(l);
    for (std::string cell; std::getline(ss, cell, ',');) out.push_back(cell);
    return out;
  };
  if (std::getline(f, line)) c.header = split(line);
  while (std::getline(f, line)) c.rows.push_back(split(line));
  return c;
}

TEST(RecorderGraph, EverySampleOfA1kHzSourceIsRecorded) {
  const std::string dir = std::string(SELFMOTION_BINARY_DIR) + "/test_out/recorder";
  std::filesystem::remove_all(dir);
  const std::string summary = dir + "_summary.json";
  const auto r = run_process("SELFMOTION_DOMAIN=21 " + kCli + " run " + kGraph + " --duration 1.5 --summary " +
                                 summary + " --set recorder.output_dir=" + dir + "/all" +
                                 " --set recorder_every_10th.output_dir=" + dir + "/tenth",
                             60);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto s = nlohmann::json::parse(read_file(summary));
  std::uint64_t sent = 0;
  for (const auto& n : s["nodes"]) {
    if (n["name"] == "ping") sent = n["sent"]["out"].get<std::uint64_t>();
  }

  const Csv all = read_csv(dir + "/all/joint_state.csv");
  ASSERT_EQ(all.header.size(), 31u);
  EXPECT_EQ(all.header[0], "time_ns");
  EXPECT_EQ(all.header[1], "cycle");
  EXPECT_EQ(all.header[2], "q0");
  EXPECT_EQ(all.header[9], "q_dot0");
  EXPECT_EQ(all.header[30], "driver_state");
  // How many samples a loaded machine produces in 1.5 s varies; that none is lost does not.
  EXPECT_GE(all.rows.size(), 50u) << "1 kHz for 1.5 s";
  ASSERT_FALSE(all.rows.empty());
  const std::uint64_t first = std::stoull(all.rows.front()[1]);
  // Recorder and source share a process: everything from the first sample on is there.
  EXPECT_EQ(first + all.rows.size(), sent);
  std::int64_t prev_time = 0;
  for (std::size_t k = 0; k < all.rows.size(); ++k) {
    const auto& row = all.rows[k];
    ASSERT_EQ(row.size(), 31u) << k;
    ASSERT_EQ(std::stoull(row[1]), first + k) << "cycle not consecutive at row " << k;
    const std::int64_t t = std::stoll(row[0]);
    EXPECT_GT(t, prev_time);
    prev_time = t;
    // ping: q0 = A sin(w t), q0_dot = A w cos(w t), t = cycle x 1 ms.
    const double tt = static_cast<double>(first + k) * 1e-3, w = 2 * M_PI * 2.0;
    EXPECT_NEAR(std::stod(row[2]), 0.5 * std::sin(w * tt), 1e-12) << k;
    EXPECT_NEAR(std::stod(row[9]), 0.5 * w * std::cos(w * tt), 1e-11) << k;
    EXPECT_EQ(std::stod(row[3]), 0.0);
  }

  const Csv tenth = read_csv(dir + "/tenth/joint_state.csv");
  EXPECT_EQ(tenth.header, all.header);
  // Every 10th cycle of the same source (the two recorders start within a few cycles).
  ASSERT_GE(tenth.rows.size() + 2, all.rows.size() / 10);
  for (std::size_t k = 1; k < tenth.rows.size(); ++k) {
    EXPECT_EQ(std::stoull(tenth.rows[k][1]), std::stoull(tenth.rows[k - 1][1]) + 10) << k;
  }
  EXPECT_NE(r.out.find("joint_state: " + std::to_string(all.rows.size()) + " samples"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0 cycle gaps"), std::string::npos) << r.out;
}

// A folder that cannot be made is the graph's bad input: exit 2, at configure.
TEST(RecorderGraph, UncreatableFolderFailsConfigureByName) {
  const auto r = run_process("SELFMOTION_DOMAIN=23 " + kCli + " run " + kGraph +
                                 " --duration 5 --set recorder.output_dir=/proc/selfmotion_no_such/run",
                             60);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("node 'recorder' failed to configure: output_dir '/proc/selfmotion_no_such/run': cannot create: "
                       "No such file or directory"),
            std::string::npos)
      << r.out;
}

// A 200 Hz ping recorded by `rec` over a default connection (KEEP_LAST 1), with `params` added to
// the recorder's; runs 0.3 s in domain 24.
selfmotion::testing::ProcessResult run_over_a_shallow_connection(const std::string& name, const std::string& params) {
  const std::string file = "/tmp/selfmotion_recorder_" + name + ".yaml";
  selfmotion::testing::write_file(file,
                                  "nodes:\n"
                                  "  ping: {plugin: ping, rate: 200}\n"
                                  "  rec: {plugin: recorder, trigger: [joint_state], params: {output_dir: "
                                  "/tmp/selfmotion_recorder_" + name + params + "}}\n"
                                  "connections:\n  - ping.out -> rec.joint_state\n");
  return run_process("SELFMOTION_DOMAIN=24 " + kCli + " run " + file + " --duration 0.3", 60);
}

TEST(RecorderGraph, ShallowConnectionIsWarnedAbout) {
  const auto r = run_over_a_shallow_connection("shallow", "");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("input 'joint_state' keeps only 1 sample(s)"), std::string::npos) << r.out;
}

// Taking the queue every 7th step from a connection that keeps one sample: samples would be lost
// between takes, so the graph is refused before it runs.
TEST(RecorderGraph, DrainEveryDeeperThanTheQueueIsRefused) {
  const auto r = run_over_a_shallow_connection("drain", ", drain_every: 7");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("node 'rec' failed to configure: drain_every (7): input 'joint_state' keeps only 1 sample(s), "
                       "fewer than one take's; wire it with qos: {depth: 1000}"),
            std::string::npos)
      << r.out;
}

}  // namespace
