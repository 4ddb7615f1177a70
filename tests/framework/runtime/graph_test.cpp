// Bad graph files: each must be refused by `selfmotion validate` with exit code 2 and a
// diagnostic at the right FILE:LINE:COL. The expected places were read off the files by hand.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "support/process.hpp"

namespace {

namespace fs = std::filesystem;
using selfmotion::testing::run_process;
using selfmotion::testing::write_file;

struct BadGraph {
  const char* name;
  const char* yaml;
  const char* where;    // "LINE:COL"
  const char* message;  // a part of the diagnostic
  const char* extra_args = "";
};

// A valid graph the cases below break one way each (line numbers refer to the case's text).
const BadGraph kCases[] = {
    {"yaml_syntax", "nodes:\n  ping: {plugin: ping, rate: 10\n", "3:1", "YAML syntax"},
    {"unknown_top_key", "graph: g\nnodez:\n  ping: {plugin: ping, rate: 10}\n", "2:1", "unknown key 'nodez'"},
    {"unknown_node_key", "nodes:\n  ping:\n    plugin: ping\n    rat: 10\n", "4:5", "unknown key 'rat'"},
    {"unknown_plugin", "nodes:\n  ping:\n    plugin: pong\n    rate: 10\n", "3:13", "unknown plugin 'pong'"},
    {"unknown_output_port",
     "nodes:\n  ping: {plugin: ping, rate: 10}\n  relay: {plugin: relay, trigger: [in]}\nconnections:\n"
     "  - ping.output -> relay.in\n",
     "5:5", "has no output port 'output'"},
    {"unknown_input_port",
     "nodes:\n  ping: {plugin: ping, rate: 10}\n  relay: {plugin: relay, trigger: [in]}\nconnections:\n"
     "  - ping.out -> relay.in\n  - from: relay.out\n    to: ping.echoes\n",
     "7:9", "has no input port 'echoes'"},
    {"type_mismatch",
     "nodes:\n  ping: {plugin: ping, rate: 10}\n  sink: {plugin: status_sink, rate: 10, params: {threshold: 0.5}}\n"
     "connections:\n  - ping.out -> sink.status\n",
     "5:5", "type mismatch: output is selfmotion::msgs::JointState, input expects selfmotion::msgs::ControllerStatus"},
    // The simulator's true distances into a node that is neither simulation nor an observer.
    {"ground_truth_to_the_control_side",
     "nodes:\n  sim: {plugin: arm_simulator, rate: 1}\n  sink: {plugin: status_sink, rate: 10, params: {threshold: 0.5}}\n"
     "connections:\n  - sim.truth -> sink.truth\n",
     "5:5", "connection sim.truth -> sink.truth: 'truth' is the simulation's ground truth, and node 'sink' (plugin "
            "'status_sink') is on the control side"},
    {"input_wired_twice",
     "nodes:\n  a: {plugin: ping, rate: 10}\n  b: {plugin: ping, rate: 10}\n  relay: {plugin: relay, trigger: [in]}\n"
     "connections:\n  - a.out -> relay.in\n  - b.out -> relay.in\n",
     "7:5", "input relay.in is wired twice"},
    {"required_input_unconnected", "nodes:\n  ping: {plugin: ping, rate: 10}\n  relay: {plugin: relay, trigger: [in]}\n",
     "3:3", "required input 'in'"},
    {"missing_required_parameter", "nodes:\n  sink:\n    plugin: status_sink\n    rate: 10\n", "2:3",
     "missing required parameter 'threshold'"},
    {"wrong_parameter_type", "nodes:\n  ping:\n    plugin: ping\n    rate: 10\n    params:\n      amplitude: big\n",
     "6:18", "expected double, got 'big'"},
    {"parameter_out_of_range", "nodes:\n  ping:\n    plugin: ping\n    rate: 10\n    params: {amplitude: 50}\n",
     "5:25", "out of range [0, 10]"},
    {"unknown_parameter", "nodes:\n  ping:\n    plugin: ping\n    rate: 10\n    params:\n      amplitud: 1\n", "6:17",
     "unknown parameter 'amplitud'"},
    {"list_for_scalar_parameter", "nodes:\n  ping:\n    plugin: ping\n    rate: 10\n    params: {amplitude: [1, 2]}\n",
     "5:25", "expected double, got a list"},
    {"duplicate_node", "nodes:\n  ping: {plugin: ping, rate: 10}\n  ping: {plugin: ping, rate: 20}\n", "3:3",
     "duplicate node 'ping'"},
    {"unknown_host", "hosts: {a: {}, b: {}}\nnodes:\n  ping: {plugin: ping, rate: 10, host: c}\n", "3:40",
     "unknown host 'c'"},
    {"bad_qos_reliability",
     "nodes:\n  ping: {plugin: ping, rate: 10}\n  relay: {plugin: relay, trigger: [in]}\nconnections:\n"
     "  - from: ping.out\n    to: relay.in\n    qos: {reliability: sometimes}\n",
     "7:24", "expected reliable or best_effort"},
    {"bad_qos_depth",
     "nodes:\n  ping: {plugin: ping, rate: 10}\n  relay: {plugin: relay, trigger: [in]}\nconnections:\n"
     "  - from: ping.out\n    to: relay.in\n    qos:\n      depth: 0\n",
     "8:14", "qos depth"},
    {"unknown_qos_key",
     "nodes:\n  ping: {plugin: ping, rate: 10}\n  relay: {plugin: relay, trigger: [in]}\nconnections:\n"
     "  - from: ping.out\n    to: relay.in\n    qos: {deadline: 5}\n",
     "7:11", "unknown key 'deadline' in qos"},
    {"rate_and_trigger", "nodes:\n  ping:\n    plugin: ping\n    rate: 10\n    trigger: [echo]\n", "4:11",
     "either rate: or trigger:"},
    {"no_activation", "nodes:\n  ping:\n    plugin: ping\n", "2:3", "needs rate:"},
    {"trigger_not_an_input", "nodes:\n  relay:\n    plugin: relay\n    trigger: [out]\n", "4:14",
     "trigger 'out' is not an input"},
    {"bad_rate", "nodes:\n  ping:\n    plugin: ping\n    rate: -5\n", "4:11", "expected a rate in (0, 100000]"},
    {"connection_unknown_node", "nodes:\n  ping: {plugin: ping, rate: 10}\nconnections:\n  - ping.out -> ghost.in\n",
     "4:5", "unknown node 'ghost'"},
    {"connection_syntax", "nodes:\n  ping: {plugin: ping, rate: 10}\nconnections:\n  - ping.out => ping.echo\n", "4:5",
     "expected 'NODE.PORT -> NODE.PORT'"},
    {"endpoint_without_port", "nodes:\n  ping: {plugin: ping, rate: 10}\nconnections:\n  - ping -> ping.echo\n", "4:5",
     "expected NODE.PORT"},
    {"missing_include", "include: [no_such_base.yaml]\nnodes:\n  ping: {plugin: ping, rate: 10}\n", "1:11",
     "cannot read graph file"},
    // Found by runtime_fuzz_graph_loader: a folder (here the file's own; an empty name too) threw
    // from its first read out of the loader.
    {"include_folder", "include: .\nnodes:\n  ping: {plugin: ping, rate: 10}\n", "1:10", "cannot read graph file"},
    {"bad_clock", "clock: sundial\nnodes:\n  ping: {plugin: ping, rate: 10}\n", "1:8", "expected realtime or lockstep"},
    {"bad_log_level", "nodes:\n  ping: {plugin: ping, rate: 10, log_level: loud}\n", "2:45", "log_level"},
    {"bad_realtime_priority", "nodes:\n  ping:\n    plugin: ping\n    rate: 10\n    realtime: {priority: 200}\n",
     "5:26", "realtime priority"},
};

class BadGraphTest : public ::testing::TestWithParam<BadGraph> {};

std::string cli() { return std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion"; }
std::string env() { return std::string("SELFMOTION_PLUGIN_PATH=") + FIXTURE_PLUGIN_DIR + "/good "; }

TEST_P(BadGraphTest, RefusedWithPlaceAndExitCode2) {
  const BadGraph& c = GetParam();
  const fs::path dir = fs::temp_directory_path() / "selfmotion_bad_graphs";
  fs::create_directories(dir);
  const std::string file = (dir / (std::string(c.name) + ".yaml")).string();
  write_file(file, c.yaml);
  const auto r = run_process(env() + cli() + " validate " + file + " " + c.extra_args + " 2>&1");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  const std::string expected = file + ":" + c.where + ": error: ";
  EXPECT_NE(r.out.find(expected), std::string::npos) << "expected '" << expected << "' in:\n" << r.out;
  EXPECT_NE(r.out.find(c.message), std::string::npos) << "expected '" << c.message << "' in:\n" << r.out;
}

INSTANTIATE_TEST_SUITE_P(Cases, BadGraphTest, ::testing::ValuesIn(kCases),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(GraphTest, ReportsEveryErrorInOnePass) {
  const std::string file = (fs::temp_directory_path() / "selfmotion_three_errors.yaml").string();
  write_file(file,
             "nodes:\n  ping: {plugin: ping, rate: 10, params: {amplitude: 99}}\n  ghost: {plugin: nope, rate: 1}\n"
             "connections:\n  - ping.out -> relay.in\n");
  const auto r = run_process(env() + cli() + " validate " + file + " 2>&1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find(file + ":2:54: error:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(file + ":3:19: error:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(file + ":5:5: error:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3 errors"), std::string::npos) << r.out;
}

TEST(GraphTest, ErrorInIncludedFileNamesThatFile) {
  const fs::path dir = fs::temp_directory_path() / "selfmotion_include";
  fs::create_directories(dir);
  write_file((dir / "base.yaml").string(), "nodes:\n  ping:\n    plugin: ping\n    rate: 10\n    params: {amplitude: 11}\n");
  write_file((dir / "top.yaml").string(), "include: base.yaml\nnodes:\n  ping:\n    rate: 20\n");
  const auto r = run_process(env() + cli() + " validate " + (dir / "top.yaml").string() + " 2>&1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find((dir / "base.yaml").string() + ":5:25: error:"), std::string::npos) << r.out;
}

TEST(GraphTest, IncludeOverridesAndSetOverride) {
  const fs::path dir = fs::temp_directory_path() / "selfmotion_include_ok";
  fs::create_directories(dir);
  write_file((dir / "base.yaml").string(), "nodes:\n  ping:\n    plugin: ping\n    rate: 10\n    params: {amplitude: 11}\n");
  write_file((dir / "top.yaml").string(), "include: base.yaml\nnodes:\n  ping:\n    params: {amplitude: 2}\n");
  auto r = run_process(env() + cli() + " validate " + (dir / "top.yaml").string() + " 2>&1");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  r = run_process(env() + cli() + " validate " + (dir / "top.yaml").string() + " --set ping.amplitude=12 2>&1");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--set ping.amplitude=12: error: node 'ping' parameter 'amplitude': value 12 out of range"),
            std::string::npos)
      << r.out;
  r = run_process(env() + cli() + " validate " + (dir / "top.yaml").string() + " --set ghost.x=1 2>&1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("unknown node 'ghost'"), std::string::npos) << r.out;
}

TEST(GraphTest, ProjectGraphsValidate) {
  for (const char* g : {"configs/examples/ping_relay.yaml", "configs/examples/roundtrip.yaml"}) {
    const auto r = run_process(cli() + " validate " + std::string(SELFMOTION_SOURCE_DIR) + "/" + g + " 2>&1");
    EXPECT_EQ(r.exit_code, 0) << g << ":\n" << r.out;
  }
}

TEST(GraphTest, DotOutputHasClustersAndTypedEdges) {
  const auto r =
      run_process(cli() + " graph " + std::string(SELFMOTION_SOURCE_DIR) + "/configs/examples/ping_relay.yaml");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("digraph \"ping_relay\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("label=\"host: a\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"ping\" -> \"relay\" [label=\"out -> in\\nJointState\"]"), std::string::npos) << r.out;
}

}  // namespace
