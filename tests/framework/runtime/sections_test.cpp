// The graph's shared sections (robot:, world:, known:) and the truth firewall: nodes take the
// sections' entries unless they set their own, an included graph's sections keep naming its
// files, and a control-side node that reads the world: file is refused at the place that names
// it, FILE:LINE:COL, with exit code 2. The expected places are found in each case's own text.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <stdexcept>
#include <string>

#include "selfmotion/runtime/graph.hpp"
#include "selfmotion/runtime/manifest.hpp"
#include "support/process.hpp"

namespace {

namespace fs = std::filesystem;
using namespace selfmotion;
using selfmotion::testing::run_process;
using selfmotion::testing::write_file;

const std::string kConfigs = std::string(SELFMOTION_SOURCE_DIR) + "/configs";
std::string cli() { return std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion"; }

// A graph file in a folder of this process's own (not configs/: its relative paths would then
// resolve against another folder than the included graph's).
std::string write_graph(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("selfmotion_sections_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string file = (dir / (name + ".yaml")).string();
  write_file(file, text);
  return file;
}

std::string canonical(const std::string& p) { return fs::weakly_canonical(p).string(); }

struct Validated {
  Diagnostics diag;
  GraphSpec spec;
  ResolvedGraph resolved;
};

void validate(const std::string& file, Validated& v, const std::vector<std::string>& sets = {}) {
  v.spec = load_graph_file(file, v.diag);
  for (const auto& s : sets) apply_override(v.spec, s, v.diag);
  PluginRegistry plugins;
  v.resolved = validate_graph(v.spec, plugins, v.diag);
}

// What a node's string parameter names, as the node's Context resolves it.
std::string path_of(const Validated& v, const std::string& node, const std::string& param) {
  const ResolvedNode* n = v.resolved.find(node);
  if (!n) throw std::runtime_error("no node " + node);
  return canonical(resolve_graph_path(v.spec, n->params.get_string(param)));
}

TEST(GraphSections, NodesTakeTheEntriesTheirManifestsBind) {
  Validated v;
  validate(kConfigs + "/solar_panel.yaml", v);
  ASSERT_TRUE(v.diag.empty()) << v.diag.str();
  const std::string urdf = canonical(kConfigs + "/robots/hit_arm.urdf");
  for (const char* node : {"sim", "driver", "camera", "fusion", "monitor", "trajectory", "controller", "task"}) {
    EXPECT_EQ(path_of(v, node, "urdf"), urdf) << node;
  }
  const std::string geometry = canonical(kConfigs + "/robots/hit_arm.geometry.yaml");
  for (const char* node : {"sim", "camera", "fusion", "monitor"}) EXPECT_EQ(path_of(v, node, "geometry"), geometry) << node;
  // The world for the simulation side, the declared fixtures for the control side.
  EXPECT_EQ(path_of(v, "sim", "scene"), canonical(kConfigs + "/scenes/solar_panel.yaml"));
  EXPECT_EQ(path_of(v, "camera", "scene"), canonical(kConfigs + "/scenes/solar_panel.yaml"));
  EXPECT_EQ(path_of(v, "monitor", "fixtures"), canonical(kConfigs + "/known/solar_panel.yaml"));
  const std::vector<double> q0{100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3};
  EXPECT_EQ(v.resolved.find("sim")->params.get_doubles("q0_deg"), q0);
  EXPECT_EQ(v.resolved.find("camera")->params.get_doubles("q0_deg"), q0);
}

TEST(GraphSections, ANodeKeepsItsOwnValueAndAnIncludedGraphItsFiles) {
  // Written outside configs/: the included graph's robot: and world: still name configs' files.
  const std::string file = write_graph("own_value", "include: " + kConfigs +
                                                        "/solar_panel.yaml\n"
                                                        "nodes:\n"
                                                        "  sim:\n"
                                                        "    params: {q0_deg: [0, 0, 0, 0, 0, 0, 0]}\n");
  Validated v;
  validate(file, v);
  ASSERT_TRUE(v.diag.empty()) << v.diag.str();
  EXPECT_EQ(v.resolved.find("sim")->params.get_doubles("q0_deg"), std::vector<double>(7, 0.0));
  EXPECT_EQ(v.resolved.find("camera")->params.get_doubles("q0_deg").front(), 100.8);
  EXPECT_EQ(path_of(v, "sim", "scene"), canonical(kConfigs + "/scenes/solar_panel.yaml"));
  EXPECT_EQ(path_of(v, "driver", "urdf"), canonical(kConfigs + "/robots/hit_arm.urdf"));
}

TEST(GraphSections, AnOverrideSetsAnEntryForEveryNodeThatTakesIt) {
  Validated v;
  validate(kConfigs + "/solar_panel.yaml", v, {"world.scene=scenes/moving_ball.yaml"});
  ASSERT_TRUE(v.diag.empty()) << v.diag.str();
  EXPECT_EQ(path_of(v, "sim", "scene"), canonical(kConfigs + "/scenes/moving_ball.yaml"));
  EXPECT_EQ(path_of(v, "camera", "scene"), canonical(kConfigs + "/scenes/moving_ball.yaml"));

  Validated bad;
  bad.spec = load_graph_file(kConfigs + "/solar_panel.yaml", bad.diag);
  apply_override(bad.spec, "world.scenery=x.yaml", bad.diag);
  ASSERT_EQ(bad.diag.list().size(), 1u);
  EXPECT_EQ(bad.diag.list()[0].str().rfind("--set world.scenery=x.yaml: error: unknown section entry 'world.scenery'", 0),
            0u)
      << bad.diag.str();
}

TEST(GraphSections, UnknownKeysAndReservedNodeNamesAreRefusedAtTheirPlace) {
  const std::string file = write_graph("bad_keys", "include: " + kConfigs +
                                                       "/solar_panel.yaml\n"
                                                       "robot: {urdf: robots/hit_arm.urdf, arm: x}\n"
                                                       "nodes:\n"
                                                       "  world: {plugin: ping, rate: 1}\n");
  Diagnostics diag;
  load_graph_file(file, diag);
  EXPECT_NE(diag.str().find(file + ":2:36: error: unknown key 'arm' in robot:"), std::string::npos) << diag.str();
  EXPECT_NE(diag.str().find(file + ":4:3: error: node name 'world' is reserved for the graph's world: section"),
            std::string::npos)
      << diag.str();
}

// The acceptance case: the monitor told to read the simulator's world file.
TEST(TruthFirewall, AMonitorThatReadsTheWorldFileFailsValidate) {
  const std::string world = kConfigs + "/scenes/solar_panel.yaml";
  const std::string line = "    params: {fixtures: ";
  const std::string file = write_graph("monitor_reads_world", "include: " + kConfigs +
                                                                  "/solar_panel.yaml\n"
                                                                  "nodes:\n"
                                                                  "  monitor:\n" +
                                                                  line + world + "}\n");
  const auto r = run_process(cli() + " validate " + file + " 2>&1");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  const std::string where = file + ":4:" + std::to_string(line.size() + 1);
  EXPECT_NE(r.out.find(where + ": error: node 'monitor' (plugin 'distance_monitor') parameter 'fixtures' reads the "
                               "world: file '" +
                       world + "', but the node is on the control side"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("1 error in"), std::string::npos) << r.out;
}

// The controller, with the world file spelled another way: the same file is the same file.
TEST(TruthFirewall, AControllerThatReadsTheWorldFileFailsValidate) {
  const std::string other_spelling = kConfigs + "/robots/../scenes/./solar_panel.yaml";
  const std::string line = "    params: {urdf: ";
  const std::string file = write_graph("controller_reads_world", "include: " + kConfigs +
                                                                     "/solar_panel.yaml\n"
                                                                     "nodes:\n"
                                                                     "  controller:\n" +
                                                                     line + other_spelling + "}\n");
  const auto r = run_process(cli() + " validate " + file + " 2>&1");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(file + ":4:" + std::to_string(line.size() + 1) +
                       ": error: node 'controller' (plugin 'controller') parameter 'urdf' reads the world: file"),
            std::string::npos)
      << r.out;
}

// Fixtures declared in the world's own file reach every control-side node that takes them: each
// is refused at the known: entry.
TEST(TruthFirewall, KnownFixturesThatAreTheWorldFileAreRefused) {
  const std::string line = "known: {fixtures: ";
  const std::string file = write_graph("known_is_world", "include: " + kConfigs + "/in_plane_obstacle.yaml\n" + line +
                                                             kConfigs + "/scenes/in_plane_obstacle.yaml}\n");
  Validated v;
  validate(file, v);
  const std::string where = file + ":2:" + std::to_string(line.size() + 1) + ": error: ";
  EXPECT_NE(v.diag.str().find(where + "node 'monitor' (plugin 'distance_monitor') parameter 'fixtures' reads the world"),
            std::string::npos)
      << v.diag.str();
  EXPECT_NE(v.diag.str().find(where + "node 'planner' (plugin 'fallback_planner') parameter 'fixtures' reads the world"),
            std::string::npos)
      << v.diag.str();
  EXPECT_EQ(v.diag.list().size(), 2u) << v.diag.str();
}

// The simulator, the simulated camera (and the viewer, a display) may read it.
TEST(TruthFirewall, TheSimulationSideMayReadTheWorld) {
  const std::string file = write_graph("sim_reads_world", "include: " + kConfigs +
                                                              "/solar_panel.yaml\n"
                                                              "nodes:\n"
                                                              "  sim:\n"
                                                              "    params: {scene: " +
                                                              kConfigs + "/scenes/in_plane_obstacle.yaml}\n");
  Validated v;
  validate(file, v);
  EXPECT_TRUE(v.diag.empty()) << v.diag.str();
}

TEST(TruthFirewall, OnlyASimulationManifestMayTakeAWorldEntry) {
  auto manifest = [](bool simulation, const std::string& entry, ParamType type) {
    ManifestBuilder b("probe", PluginKind::kComponent, "a test manifest");
    if (type == ParamType::kString) b.param_string("file", std::string(), {}, "a file");
    else b.param_doubles("q", std::vector<double>{}, std::nullopt, -1e3, 1e3, "", "values");
    b.from_section(entry);
    if (simulation) b.simulation();
    return b.build();
  };
  EXPECT_THROW(manifest(false, "world.scene", ParamType::kString), std::logic_error);
  EXPECT_TRUE(manifest(true, "world.scene", ParamType::kString).simulation);
  EXPECT_EQ(manifest(false, "known.fixtures", ParamType::kString).params[0].section, "known.fixtures");
  EXPECT_THROW(manifest(false, "robot.arm", ParamType::kString), std::logic_error);        // no such entry
  EXPECT_THROW(manifest(false, "robot.q0_deg", ParamType::kString), std::logic_error);     // a list, not a string
  EXPECT_NO_THROW(manifest(false, "robot.q0_deg", ParamType::kDoubleList));
}

TEST(TruthFirewall, GroundTruthOutputsAndObserversAreDeclaredConsistently) {
  EXPECT_THROW(ManifestBuilder("probe", PluginKind::kComponent, "x")
                   .output<msg::SimTruth>("truth", "true distances")
                   .ground_truth()
                   .build(),
               std::logic_error);  // ground truth from a plugin that is not simulation()
  EXPECT_TRUE(ManifestBuilder("probe", PluginKind::kComponent, "x")
                  .simulation()
                  .output<msg::SimTruth>("truth", "true distances")
                  .ground_truth()
                  .build()
                  .outputs[0]
                  .ground_truth);
  EXPECT_THROW(ManifestBuilder("probe", PluginKind::kComponent, "x")
                   .observer()
                   .output<msg::JointState>("out", "an output an observer may not have")
                   .build(),
               std::logic_error);
  EXPECT_THROW(ManifestBuilder("probe", PluginKind::kComponent, "x").ground_truth(), std::logic_error);
  // The project's plugins: the simulator's truth is ground truth; the task monitor and the
  // recorder, which read it, are observers.
  PluginRegistry plugins;
  std::string error;
  const auto sim = plugins.find("arm_simulator", PluginKind::kComponent, error);
  ASSERT_TRUE(sim) << error;
  EXPECT_TRUE(sim->manifest().find_output("truth")->ground_truth);
  EXPECT_FALSE(sim->manifest().find_output("joint_state_truth")->ground_truth);
  for (const char* name : {"task_monitor", "recorder"}) {
    const auto lib = plugins.find(name, PluginKind::kComponent, error);
    ASSERT_TRUE(lib) << error;
    EXPECT_TRUE(lib->manifest().observer) << name;
  }
}

// Every shipped graph passes the firewall (and the rest of validation).
TEST(TruthFirewall, EveryShippedGraphPasses) {
  int graphs = 0;
  for (const auto& e : fs::directory_iterator(kConfigs)) {
    if (e.path().extension() != ".yaml") continue;
    ++graphs;
    const auto r = run_process(cli() + " validate " + e.path().string() + " 2>&1");
    EXPECT_EQ(r.exit_code, 0) << e.path() << ":\n" << r.out;
  }
  EXPECT_GE(graphs, 15);
}

// The robot, the world and the task are each declared once per graph file: no file names its
// URDF, geometry, q0, world or fixtures twice, and none repeats the task's goal for the planner.
TEST(GraphSections, EveryShippedGraphNamesEachThingOnce) {
  const std::regex key(R"(\b(urdf|geometry|q0_deg|scene|fixtures|goal_position):)");
  for (const auto& e : fs::directory_iterator(kConfigs)) {
    if (e.path().extension() != ".yaml") continue;
    std::ifstream in(e.path());
    std::map<std::string, int> count;
    for (std::string line; std::getline(in, line);) {
      if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
      for (std::sregex_iterator it(line.begin(), line.end(), key), end; it != end; ++it) {
        ++count[(*it)[1]];
      }
    }
    for (const auto& [name, n] : count) EXPECT_LE(n, 1) << e.path() << " names " << name << " " << n << " times";
    EXPECT_EQ(count["goal_position"], 0) << e.path() << ": the planner takes the trajectory's goal";
  }
}

}  // namespace
