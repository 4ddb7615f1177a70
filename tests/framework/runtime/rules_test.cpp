// The manifests' rules: what configure() would refuse, `selfmotion validate` refuses first, at the
// parameter's FILE:LINE:COL with exit code 2, and the runtime refuses the same before configure
// (Status::Invalid), with the same diagnostic.
//
// Each case is a small graph that includes configs/solar_panel.yaml and overrides one parameter
// (or a law's parameter) with a bad value. It lives in a temporary folder where robots/ and
// scenes/ link to the project's, so the included graph's relative paths resolve as they do in
// configs/. The expected place is found in the case's own text (the line of the override, the
// column of its value), not asked of the loader.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "selfmotion/runtime/graph.hpp"
#include "selfmotion/runtime/runtime.hpp"
#include "support/process.hpp"

namespace {

namespace fs = std::filesystem;
using selfmotion::testing::run_process;
using selfmotion::testing::write_file;

const std::string kSource = SELFMOTION_SOURCE_DIR;
std::string cli() { return std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion"; }

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The hit arm's URDF with joint_4's lower= and upper= removed (urdfdom reads that as [0, 0]).
std::string urdf_without_limits() {
  std::string xml = read(kSource + "/configs/robots/hit_arm.urdf");
  const std::string limits = "lower=\"-2.9671\" upper=\"2.9671\" ";
  const std::size_t at = xml.find(limits, xml.find("<joint name=\"joint_4\""));
  if (at == std::string::npos) return "joint_4's limits not found";
  return xml.erase(at, limits.size());
}

struct RuleCase {
  const char* name;
  const char* node;      // node whose parameter is overridden
  const char* section;   // "params" or "laws:\n      LAW"
  const char* param;
  const char* value;     // YAML text of the bad value
  const char* message;   // a part of the diagnostic
  const char* file = nullptr;     // a file the case writes beside the graph (name)
  const char* content = nullptr;  // and its text (nullptr with a file name: urdf_without_limits())
  const char* detail = "";        // a later part of the diagnostic (the file's own error)
};

const RuleCase kCases[] = {
    {"d_lim_above_d_safe", "controller", "laws", "d_lim", "0.06",
     "node 'controller' law 'nullspace_avoidance' parameter 'd_lim': expected d_lim < d_safe"},
    {"five_waypoint_values", "trajectory", "params", "waypoints", "[0.2, 0.0, -0.5, 0.0, 0.0]",
     "node 'trajectory' parameter 'waypoints': expected x,y,z triples, at least 2 points (6 values), got 5 values"},
    {"one_waypoint", "trajectory", "params", "waypoints", "[0.2, 0.0, -0.5]",
     "node 'trajectory' parameter 'waypoints': expected x,y,z triples, at least 2 points (6 values), got 3 values"},
    {"duration_count", "trajectory", "params", "durations", "[3.0, 3.0]",
     "node 'trajectory' parameter 'durations': expected one duration per segment (waypoints / 3 - 1 values), got 2 "
     "values for 6 values of waypoints (expected 1)"},
    {"orientation_count", "trajectory", "params", "orientation_wxyz", "[0.0, 1.0, 0.0, 0.0, 1.0]",
     "node 'trajectory' parameter 'orientation_wxyz': expected 4 values (one orientation for every waypoint) or 4 "
     "per waypoint, unit quaternions w,x,y,z, got 5 values for 2 waypoints"},
    {"missing_urdf", "controller", "params", "urdf", "robots/no_such_arm.urdf",
     "node 'controller' parameter 'urdf': URDF: no such file"},
    {"corrupt_urdf", "driver", "params", "urdf", "corrupt.urdf",
     "node 'driver' parameter 'urdf': URDF: ", "corrupt.urdf", "<robot name=\"x\"><link name=\"a\">",
     "corrupt.urdf: expected a URDF robot description, got one urdfdom cannot parse"},
    {"urdf_without_limits", "controller", "params", "urdf", "no_limits.urdf",
     "node 'controller' parameter 'urdf': URDF: ", "no_limits.urdf", nullptr,
     "no_limits.urdf: joint 'joint_4': expected a revolute joint's <limit> with lower < upper, got [0, 0]"},
    {"missing_fixtures", "monitor", "params", "fixtures", "known/no_such_fixtures.yaml",
     "node 'monitor' parameter 'fixtures': scene: no such file"},
    {"corrupt_scene", "sim", "params", "scene", "corrupt.scene.yaml", "node 'sim' parameter 'scene': scene: ",
     "corrupt.scene.yaml", "scene: corrupt\nobstacles:\n  - {name: box, id: 1, type: boxx, size: [0.1, 0.1, 0.1], position: [0, 0, 0]}\n",
     "corrupt.scene.yaml:3:"},
    {"missing_geometry", "monitor", "params", "geometry", "robots/no_such.geometry.yaml",
     "node 'monitor' parameter 'geometry': arm geometry: no such file"},
    {"corrupt_geometry", "monitor", "params", "geometry", "corrupt.geometry.yaml",
     "node 'monitor' parameter 'geometry': arm geometry: ", "corrupt.geometry.yaml",
     "robot: hit_arm\nurdf: robots/hit_arm.urdf\ncapsules:\n  - {name: a, from: nowhere, to: S, radius: 0.04, links: [link_1]}\n",
     "corrupt.geometry.yaml:4:21: expected a point S, E, W, base, tip or {frame: F, xyz: [x, y, z]}, got 'nowhere'"},
};

struct Written {
  std::string file;
  std::string where;  // "LINE:COL" of the bad value
};

Written write_case(const RuleCase& c) {
  // A folder of this process's own, with links into this checkout's configs: a link left by a
  // run from another (perhaps removed) checkout would point elsewhere, or nowhere.
  const fs::path dir = fs::temp_directory_path() / ("selfmotion_rules_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (const char* link : {"robots", "scenes"}) {
    if (fs::is_symlink(fs::symlink_status(dir / link))) fs::remove(dir / link);
    fs::create_directory_symlink(kSource + "/configs/" + link, dir / link);
  }
  if (c.file) write_file((dir / c.file).string(), c.content ? c.content : urdf_without_limits());
  std::string text = "include: " + kSource + "/configs/solar_panel.yaml\nnodes:\n  " + c.node + ":\n";
  std::string line;
  if (std::string(c.section) == "laws") {
    text += "    laws:\n";
    line = "      nullspace_avoidance: {" + std::string(c.param) + ": ";
  } else {
    line = "    params: {" + std::string(c.param) + ": ";
  }
  const int line_number = std::string(c.section) == "laws" ? 5 : 4;
  const std::string where = std::to_string(line_number) + ":" + std::to_string(line.size() + 1);
  text += line + c.value + "}\n";
  const std::string file = (dir / (std::string(c.name) + ".yaml")).string();
  write_file(file, text);
  return {file, where};
}

class RuleTest : public ::testing::TestWithParam<RuleCase> {};

TEST_P(RuleTest, ValidateRefusesAtTheParameterWithExitCode2) {
  const RuleCase& c = GetParam();
  const Written w = write_case(c);
  const auto r = run_process(cli() + " validate " + w.file + " 2>&1");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  const std::string expected = w.file + ":" + w.where + ": error: ";
  EXPECT_NE(r.out.find(expected + c.message), std::string::npos) << "expected '" << expected << c.message << "' in:\n"
                                                                  << r.out;
  EXPECT_NE(r.out.find(c.detail), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 error in"), std::string::npos) << r.out;
}

// The runtime checks the same rules before it configures any node: a graph run without
// `validate` (here: validation's diagnostics ignored) is refused as bad input at the same place.
TEST_P(RuleTest, RuntimeRefusesBeforeConfigureWithTheSameDiagnostic) {
  using namespace selfmotion;
  const RuleCase& c = GetParam();
  const Written w = write_case(c);
  Diagnostics diag;
  const GraphSpec spec = load_graph_file(w.file, diag);
  ASSERT_TRUE(diag.empty()) << diag.str();
  PluginRegistry plugins;
  const ResolvedGraph resolved = validate_graph(spec, plugins, diag);
  ASSERT_EQ(diag.list().size(), 1u) << diag.str();
  const std::string expected = w.file + ":" + w.where + ": error: " + c.message;
  ASSERT_EQ(diag.list()[0].str().rfind(expected, 0), 0u) << diag.str();

  Runtime runtime(resolved, RunOptions{});
  const Status s = runtime.start();
  EXPECT_FALSE(s.ok());
  EXPECT_TRUE(s.invalid()) << s.reason();
  EXPECT_EQ(s.reason(), diag.list()[0].str());
}

INSTANTIATE_TEST_SUITE_P(Cases, RuleTest, ::testing::ValuesIn(kCases),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

// A conflict between an included value (d_lim: 0.01 in solar_panel.yaml) and an override of the
// other parameter (d_safe: 0.008 here): reported at d_lim, naming where d_safe was given.
TEST(RuleRun, AConflictNamesBothPlaces) {
  const RuleCase c{"d_safe_below_d_lim", "controller", "laws", "d_safe", "0.008", ""};
  const Written w = write_case(c);
  const auto r = run_process(cli() + " validate " + w.file + " 2>&1");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  // d_lim's place in the included file, read off configs/solar_panel.yaml.
  const std::string included = kSource + "/configs/solar_panel.yaml";
  const std::string text = read(included);
  const std::size_t at = text.find("d_lim: 0.01");
  ASSERT_NE(at, std::string::npos);
  const std::size_t line_start = text.rfind('\n', at) + 1;
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
  const std::string d_lim_at = std::to_string(line) + ":" + std::to_string(at - line_start + 8);
  EXPECT_NE(r.out.find(included + ":" + d_lim_at + ": error: node 'controller' law 'nullspace_avoidance' parameter "
                                                   "'d_lim': expected d_lim < d_safe"),
            std::string::npos)
      << d_lim_at << "\n" << r.out;
  EXPECT_NE(r.out.find("got d_lim = 0.01 >= d_safe = 0.008 ('d_safe' at " + w.file + ":" + w.where + ")"),
            std::string::npos)
      << r.out;
}

// `run` takes the same path as `validate`: exit 2 and the place, before any node starts.
TEST(RuleRun, RunRefusesTheSameGraphWithExitCode2) {
  const Written w = write_case(kCases[0]);
  const auto r = run_process(cli() + " run " + w.file + " --duration 5 2>&1");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(w.file + ":" + w.where + ": error: " + kCases[0].message), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("configured"), std::string::npos) << r.out;
}

// A file that breaks after validation is refused by the runtime, not by the component's own
// load (which would be a runtime failure, exit 1): the rule runs again before configure.
TEST(RuleRun, AFileBrokenAfterValidationIsRefusedBeforeConfigure) {
  using namespace selfmotion;
  const RuleCase c{"broken_later", "controller", "params", "urdf", "later.urdf", "", "later.urdf",
                   "(this case checks its own message)"};
  const Written w = write_case(c);
  const fs::path urdf = fs::path(w.file).parent_path() / "later.urdf";
  write_file(urdf.string(), read(kSource + "/configs/robots/hit_arm.urdf"));
  Diagnostics diag;
  const GraphSpec spec = load_graph_file(w.file, diag);
  PluginRegistry plugins;
  const ResolvedGraph resolved = validate_graph(spec, plugins, diag);
  ASSERT_TRUE(diag.empty()) << diag.str();
  write_file(urdf.string(), urdf_without_limits());
  Runtime runtime(resolved, RunOptions{});
  const Status s = runtime.start();
  EXPECT_TRUE(s.invalid()) << s.reason();
  EXPECT_EQ(s.reason().rfind(w.file + ":" + w.where + ": error: node 'controller' parameter 'urdf': URDF: ", 0), 0u)
      << s.reason();
  EXPECT_NE(s.reason().find("joint 'joint_4'"), std::string::npos) << s.reason();
}

TEST(RuleRun, ProjectGraphsPassTheirRules) {
  for (const char* g : {"solar_panel.yaml", "solar_panel_baseline.yaml", "in_plane_obstacle.yaml", "iiwa14_panel.yaml",
                        "solar_panel_map_only.yaml", "solar_panel_distributed.yaml"}) {
    const auto r = run_process(cli() + " validate " + kSource + "/configs/" + g + " 2>&1");
    EXPECT_EQ(r.exit_code, 0) << g << ":\n" << r.out;
  }
}

}  // namespace
