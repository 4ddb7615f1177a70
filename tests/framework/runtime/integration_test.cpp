// The example graph ping <-> relay, run by the real CLI: in one process, and split over two
// processes with --host, messages flowing both ways; clean shutdown on SIGINT.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <thread>

#include "support/process.hpp"

namespace {

using nlohmann::json;
using selfmotion::testing::read_file;
using selfmotion::testing::run_process;

const std::string kCli = std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion";
const std::string kGraph = std::string(SELFMOTION_SOURCE_DIR) + "/configs/examples/ping_relay.yaml";

const json* node(const json& summary, const std::string& name) {
  for (const auto& n : summary["nodes"]) {
    if (n["name"] == name) return &n;
  }
  return nullptr;
}

TEST(RuntimeIntegration, OneProcessMessagesFlowBothWays) {
  const std::string summary = "/tmp/selfmotion_it_one.json";
  const auto r = run_process("SELFMOTION_DOMAIN=11 " + kCli + " run " + kGraph + " --duration 1.5 --summary " + summary, 30);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const json s = json::parse(read_file(summary));
  const json* ping = node(s, "ping");
  const json* relay = node(s, "relay");
  ASSERT_TRUE(ping && relay) << s.dump(2);
  EXPECT_GT((*ping)["sent"]["out"].get<int>(), 1000);           // 1 kHz for 1.5 s
  EXPECT_GT((*relay)["received"]["in"].get<int>(), 1000);       // ping -> relay
  EXPECT_GT((*ping)["received"]["echo"].get<int>(), 1000);      // relay -> ping
  EXPECT_EQ(s["fault"], "");
}

TEST(RuntimeIntegration, TwoProcessesSplitByHost) {
  const std::string sa = "/tmp/selfmotion_it_a.json", sb = "/tmp/selfmotion_it_b.json";
  std::thread b([&] {
    const auto r = run_process("SELFMOTION_DOMAIN=12 " + kCli + " run " + kGraph + " --host b --duration 3 --summary " + sb, 30);
    EXPECT_EQ(r.exit_code, 0) << r.out;
  });
  const auto r = run_process("SELFMOTION_DOMAIN=12 " + kCli + " run " + kGraph + " --host a --duration 3 --summary " + sa, 30);
  b.join();
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const json a_summary = json::parse(read_file(sa));
  const json b_summary = json::parse(read_file(sb));
  ASSERT_EQ(a_summary["nodes"].size(), 1u);
  ASSERT_EQ(b_summary["nodes"].size(), 1u);
  const json* ping = node(a_summary, "ping");
  const json* relay = node(b_summary, "relay");
  ASSERT_TRUE(ping && relay);
  EXPECT_GT((*relay)["received"]["in"].get<int>(), 500);   // a -> b across processes
  EXPECT_GT((*ping)["received"]["echo"].get<int>(), 500);  // b -> a
}

TEST(RuntimeIntegration, SigintStopsEverythingWithinOneSecond) {
  const auto r = run_process("SELFMOTION_DOMAIN=13 " + kCli + " run " + kGraph +
                                 " --summary /tmp/selfmotion_it_sig.json & pid=$!; sleep 1.5; "
                                 "t0=$(date +%s%N); kill -INT $pid; wait $pid; rc=$?; t1=$(date +%s%N); "
                                 "echo \"rc=$rc stop_ms=$(( (t1 - t0) / 1000000 ))\"",
                             30);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("rc=0 "), std::string::npos) << r.out;
  const auto pos = r.out.find("stop_ms=");
  ASSERT_NE(pos, std::string::npos) << r.out;
  EXPECT_LT(std::stoi(r.out.substr(pos + 8)), 1000) << r.out;
  EXPECT_NE(r.out.find("(signal)"), std::string::npos) << r.out;
}

TEST(RuntimeIntegration, ConfigureFailureIsReportedAndNothingKeepsRunning) {
  const std::string file = "/tmp/selfmotion_it_throw.yaml";
  selfmotion::testing::write_file(file,
                                  "nodes:\n  ping: {plugin: ping, rate: 100}\n  bad: {plugin: throws_on_configure, rate: 10}\n");
  const auto r = run_process(std::string("SELFMOTION_DOMAIN=14 SELFMOTION_PLUGIN_PATH=") + FIXTURE_PLUGIN_DIR +
                                 "/good " + kCli + " run " + file + " --duration 5",
                             30);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("node 'bad' failed to configure: fixture refuses to configure"), std::string::npos) << r.out;
  EXPECT_LT(r.seconds, 3.0);
}

TEST(RuntimeIntegration, EchoPrintsJsonLines) {
  std::thread runner([] {
    run_process("SELFMOTION_DOMAIN=15 " + kCli + " run " + kGraph + " --duration 4", 30);
  });
  const auto r = run_process("SELFMOTION_DOMAIN=15 " + kCli + " echo sm/ping/out --count 3 --timeout 3.5", 30);
  runner.join();
  ASSERT_EQ(r.exit_code, 0) << r.out;
  int lines = 0;
  std::size_t start = 0;
  for (std::size_t nl; (nl = r.out.find('\n', start)) != std::string::npos; start = nl + 1) {
    const json j = json::parse(r.out.substr(start, nl - start));
    EXPECT_EQ(j["q"].size(), 7u);
    ++lines;
  }
  EXPECT_EQ(lines, 3) << r.out;
}

}  // namespace
